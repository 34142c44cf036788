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

``soft_mode_rows`` (``soft_modes`` for many files) says why GA packings fail: for every ``ok`` packing that is not stable,
the soft modes of its dynamical matrix (eigenvalues at or below ``eigen_tolerance`` times
the largest, the two global translations projected out), and one row per disk that carries
at least ``share`` of their weight, with its contacts by kind (``SOFT_MODE_COLUMNS``).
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
SOFT_MODE_COLUMNS = ("model", "N", "Na", "mu", "seed", "packing", "n_nonrattlers",
                     "n_soft_modes", "lowest_eigenvalue", "n_free_rotations", "disk",
                     "species", "weight", "rotational_share", "free_rotation", "neighbours",
                     "asperity_asperity", "others_on_core", "own_on_cores")


def packing_table(packing_datasets: Sequence, stability_datasets: Sequence) -> list[dict]:
    """One row per packing (``TABLE_COLUMNS``) of paired packing and stability datasets.

    Raises ``ValueError`` when the lists differ in length or a stability dataset does not
    belong to its packing dataset (key attributes or statuses differ).
    """
    from ..io import point_of, status_names

    rows = []
    for pk, st in _pairs(packing_datasets, stability_datasets):
        key = {**point_of(pk)._asdict(), "seed": int(pk.attrs["seed"])}
        status = status_names(pk)
        stable = np.asarray(st["mechanically_stable"].values)
        cond = (np.asarray(st["condition_number"].values, dtype=float)
                if "condition_number" in st else np.full(len(status), math.nan))
        for k, name in enumerate(status):
            category = name if name != "ok" else ("ok" if stable[k] == 1 else "unstable")
            rows.append({
                **key, "packing": k,
                "status": str(name), "category": category,
                "phi": float(pk["phi"].values[k]),
                "n_force_evaluations": int(pk["n_force_evaluations"].values[k]),
                "n_minimizations": int(pk["n_minimizations"].values[k]),
                "n_nonrattlers": int(st["n_nonrattlers"].values[k]),
                "condition_number": float(cond[k]),
            })
    return rows


def _pairs(packing_datasets: Sequence, stability_datasets: Sequence) -> list[tuple]:
    """The ``(packing, stability)`` pairs, each checked to belong together (key attributes
    and statuses); ``ValueError`` otherwise, or when the lists differ in length."""
    from ..io import mismatch, point_of, status_names

    if len(packing_datasets) != len(stability_datasets):
        raise ValueError(f"{len(packing_datasets)} packing files but "
                         f"{len(stability_datasets)} stability files")
    for pk, st in zip(packing_datasets, stability_datasets):
        key = {**point_of(pk)._asdict(), "seed": int(pk.attrs["seed"])}
        why = mismatch(pk, st)
        if why is not None:
            raise ValueError(f"stability file of {key}: {why}")
        if list(status_names(pk)) != list(status_names(st)):
            raise ValueError(f"stability file of {key} has other statuses than its packings")
    return list(zip(packing_datasets, stability_datasets))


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


def soft_mode_rows(packing_ds, stability_ds, share: float = 0.05) -> list[dict]:
    """The disks that carry the soft modes of the unstable ``ok`` GA packings of one
    packing file and its stability file (module docstring; ``SOFT_MODE_COLUMNS``).

    Per packing: ``n_soft_modes``, the dimension of the soft subspace without the two
    translations; ``lowest_eigenvalue``, its lowest eigenvalue over the largest of the
    packing; ``n_free_rotations`` (``analysis.free_rotations``). Per disk: ``weight``, its
    share of the soft subspace (``sum`` over an orthonormal basis of the subspace of its
    squared components, over ``n_soft_modes``: the weights add up to 1), the rotational part
    of it, whether its rotation is free, its contacting ``neighbours`` among the
    non-rattlers, and their asperity-level contacts by kind: ``asperity_asperity``,
    ``others_on_core`` (another disk's asperity on its core, a force through its centre)
    and ``own_on_cores`` (its asperities on other disks' cores).
    """
    from ..analysis import ContactSummary
    from ..analysis.modes import dynamical_matrix
    from ..io import packing_state, point_of, status_names
    from ._common import packing_offset

    if str(packing_ds.attrs.get("model")) != "ga":
        raise ValueError("soft modes are a GA question: the packing file is "
                         f"{packing_ds.attrs.get('model')!r}")
    tolerance = float(stability_ds.attrs["eigen_tolerance"])
    attrs = packing_ds.attrs
    key = {**point_of(packing_ds)._asdict(), "seed": int(attrs["seed"])}
    stable = np.asarray(stability_ds["mechanically_stable"].values)
    rows = []
    for k, status in enumerate(status_names(packing_ds)):
        if status != "ok" or stable[k] == 1:
            continue
        state = packing_state(packing_ds, k)
        offset = packing_offset(packing_ds, k)
        rattler = np.asarray(stability_ds["rattler"].values[k]).astype(bool)
        summary = ContactSummary().compute("ga", state, rule=stability_ds.attrs["rattler_rule"],
                                           offset=offset)
        if not np.array_equal(summary.rattlers, rattler):
            raise ValueError(f"packing {k} of {key}: the stability file's rattlers are not "
                             "those of its rule")
        eigenvalues, vectors = np.linalg.eigh(dynamical_matrix("ga", state, rattler, offset))
        basis = _soft_basis(vectors[:, eigenvalues <= tolerance * eigenvalues[-1]])
        disks = np.flatnonzero(~rattler)
        weights = (basis**2).reshape(len(disks), 3, -1).sum(axis=2) / max(basis.shape[1], 1)
        bonds = summary.bonds.select(summary.nonrattler_bonds)
        small = float(np.min(state.outer_radius))
        for index in np.flatnonzero(weights.sum(axis=1) >= share):
            disk = int(disks[index])
            first, second = bonds.i == disk, bonds.j == disk
            rows.append({
                **key, "packing": k, "n_nonrattlers": len(disks), "n_soft_modes": basis.shape[1],
                "lowest_eigenvalue": float(eigenvalues[0] / eigenvalues[-1]),
                "n_free_rotations": summary.n_free_rotations, "disk": disk,
                "species": "small" if state.outer_radius[disk] <= small else "large",
                "weight": float(weights[index].sum()),
                "rotational_share": float(weights[index, 2] / weights[index].sum()),
                "free_rotation": int(summary.free_rotations[disk]),
                "neighbours": int(first.sum() + second.sum()),
                "asperity_asperity": int(bonds.n_aa[first | second].sum()),
                "others_on_core": int(bonds.n_ca[first].sum() + bonds.n_ac[second].sum()),
                "own_on_cores": int(bonds.n_ac[first].sum() + bonds.n_ca[second].sum()),
            })
    return rows


def check_share(share: float) -> None:
    """``ValueError`` unless ``share`` (the least share of the soft modes a listed disk
    carries) lies in ``(0, 1]``."""
    if not (math.isfinite(share) and 0 < share <= 1):
        raise ValueError(f"must lie in (0, 1], got {share:g}")


def soft_modes(packing_datasets: Sequence, stability_datasets: Sequence,
               share: float = 0.05) -> list[dict]:
    """``soft_mode_rows`` of every pair of packing and stability datasets, the pairs checked
    as ``packing_table`` checks them (``ValueError`` when they do not belong together)."""
    check_share(share)
    return [row for packings, stability in _pairs(packing_datasets, stability_datasets)
            for row in soft_mode_rows(packings, stability, share)]


def _soft_basis(vectors: np.ndarray) -> np.ndarray:
    """An orthonormal basis of the span of ``vectors`` (rows ``3 * disk + (x, y, u)``)
    without the two uniform translations."""
    n_rows = vectors.shape[0]
    translations = np.zeros((n_rows, 2))
    translations[0::3, 0] = translations[1::3, 1] = 1.0 / np.sqrt(n_rows / 3)
    rest = vectors - translations @ (translations.T @ vectors)
    if not rest.size:
        return rest
    left, singular, _ = np.linalg.svd(rest, full_matrices=False)
    return left[:, singular > 1e-6]
