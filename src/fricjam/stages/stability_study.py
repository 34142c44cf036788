"""The stability study (``figs/stability.pdf``; ``fricjam stability-study``): where the
methods fail, against friction.

Every packing falls in one category: its protocol status (``protocol.STATUSES``) when that
is not ``ok``; otherwise ``ok`` when the stability check passes and ``unstable`` when it
fails (GA: not exactly ``3N' - 2`` positive modes; CS: force or torque balance residual
above ``balance_tolerance``). ``packing_table`` gives one row per packing of paired packing
and stability files, ``summary`` the category counts and iteration and condition-number
ranges per point, and ``friction_rows`` the two-disk sliding test's measured effective
friction of the three GA pair types at every nominal ``mu_eff`` (CSV columns ``Na, mu_eff,
pair, measured``).
"""

from __future__ import annotations

import csv
import math
from typing import Sequence

import numpy as np

#: Category order of the stacked bars: ok, failing the stability check, protocol statuses.
CATEGORIES = ("ok", "unstable", "not_converged", "max_minimizations",
              "max_force_evaluations", "dphi_underflow", "non_finite", "minimum_image",
              "interpenetrated")
TABLE_COLUMNS = ("model", "N", "Na", "mu", "seed", "packing", "status", "category",
                 "phi", "n_force_evaluations", "n_minimizations", "n_nonrattlers",
                 "condition_number")
FRICTION_COLUMNS = ("Na", "mu_eff", "pair", "measured")


def packing_table(packing_datasets: Sequence, stability_datasets: Sequence) -> list[dict]:
    """One row per packing (``TABLE_COLUMNS``) of paired packing and stability datasets.

    Raises ``ValueError`` when the lists differ in length or a stability dataset does not
    belong to its packing dataset (key attributes or statuses differ).
    """
    from ..io import status_names

    if len(packing_datasets) != len(stability_datasets):
        raise ValueError(f"{len(packing_datasets)} packing files but "
                         f"{len(stability_datasets)} stability files")
    rows = []
    for pk, st in zip(packing_datasets, stability_datasets):
        key = {name: pk.attrs.get(name) for name in ("model", "N", "Na", "mu", "seed")}
        for name, value in key.items():
            if st.attrs.get(name) != value:
                raise ValueError(f"stability file of {key} has {name} = "
                                 f"{st.attrs.get(name)!r}")
        status = status_names(pk)
        if list(status) != list(status_names(st)):
            raise ValueError(f"stability file of {key} has other statuses than its packings")
        stable = np.asarray(st["mechanically_stable"].values)
        cond = (np.asarray(st["condition_number"].values, dtype=float)
                if "condition_number" in st else np.full(len(status), math.nan))
        for k, name in enumerate(status):
            category = name if name != "ok" else ("ok" if stable[k] == 1 else "unstable")
            rows.append({
                "model": str(key["model"]), "N": int(key["N"]), "Na": int(key["Na"]),
                "mu": float(key["mu"]), "seed": int(key["seed"]), "packing": k,
                "status": str(name), "category": category,
                "phi": float(pk["phi"].values[k]),
                "n_force_evaluations": int(pk["n_force_evaluations"].values[k]),
                "n_minimizations": int(pk["n_minimizations"].values[k]),
                "n_nonrattlers": int(st["n_nonrattlers"].values[k]),
                "condition_number": float(cond[k]),
            })
    return rows


def friction_rows(n_asperities: int, mu_values: Sequence[float], overlap: float = 1e-6,
                  geometry=None) -> list[dict]:
    """Measured effective friction per pair type at every nominal ``mu_eff``, of GA disks
    under the readings ``geometry`` (``particles.GAGeometry``; None: the default)."""
    from ..particles import GAGeometry
    from ..slide import measured_effective_friction

    rows = []
    for mu in mu_values:
        measured = measured_effective_friction(mu, n_asperities, overlap,
                                               geometry or GAGeometry())
        rows += [{"Na": int(n_asperities), "mu_eff": float(mu), "pair": pair,
                  "measured": float(value)} for pair, value in measured.items()]
    return rows


def read_friction(path) -> list[dict]:
    """Rows of a ``friction`` CSV; ``ValueError`` naming the file when a column is missing."""
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle))
    need = set(FRICTION_COLUMNS)
    if not rows or not need <= set(rows[0]):
        raise ValueError(f"{path} is not a friction table (columns {sorted(need)})")
    return [{"Na": int(r["Na"]), "mu_eff": float(r["mu_eff"]), "pair": r["pair"],
             "measured": float(r["measured"])} for r in rows]


def summary(rows: Sequence[dict]) -> dict:
    """Per ``(model, Na, N, mu)``: packing count, category counts, medians and ranges of
    the iteration counts and of the condition number over ``ok`` packings."""
    groups: dict = {}
    for row in rows:
        groups.setdefault((row["model"], row["Na"], row["N"], row["mu"]), []).append(row)
    out = {}
    for key, items in groups.items():
        cats = {c: sum(r["category"] == c for r in items) for c in CATEGORIES}
        entry = {"count": len(items), "categories": cats}
        for name in ("n_force_evaluations", "n_minimizations"):
            values = np.array([r[name] for r in items], dtype=float)
            entry[name] = (float(np.median(values)), float(values.min()), float(values.max()))
        cond = np.array([r["condition_number"] for r in items if r["category"] == "ok"])
        cond = cond[np.isfinite(cond)]
        entry["condition_number"] = ((float(np.median(cond)), float(cond.min()),
                                      float(cond.max())) if cond.size else None)
        out[key] = entry
    return out
