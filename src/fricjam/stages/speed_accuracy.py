"""Speed against accuracy of protocol settings (``figs/speed_accuracy.pdf``).

Every setting (a set of ``QuenchParameters`` overrides) makes packings from the same seeds
as a *reference* setting, the strictest one, so packing ``k`` of seed ``S`` starts from the
same random configuration in both (``SeedSequence(S).spawn(count)[k]``). ``compare_settings``
pairs them up and measures, per packing:

- ``cpu_time_s``: CPU time of the quench (``cpu_time_s`` of the packing file; files without
  it fall back to ``wall_time_s``), one thread;
- ``phi_error = |phi_J - phi_J^ref|``;
- ``network_changed``: 1 when the set of contacting pairs ``(i, j)`` (all contacts, rattlers
  included, ``analysis.contact_bonds``) differs from the reference packing's, else 0;
- ``unstable``: 1 when the packing's status is not ``ok`` or it fails the stability check
  (``stability.validate_packings``: GA and frictionless ``3N' - 2`` / ``2N' - 2`` positive
  modes, CS force and torque balance), else 0;
- ``isostaticity_error``: GA and frictionless ``|nu - 1|`` (``nu = 1`` is isostatic in
  asperity contacts, docs/model.md#isostaticity); CS ``|z_pp - z_pp^ref|``. CS packings
  are hyperstatic at any finite ``mu`` (``z_pp`` between 3 and 4: sliding contacts carry
  one constraint, the others two), so no count is exact and ``z_pp - 3`` measures
  friction, not error: the meaningful error is the change of ``z_pp`` against the
  reference.

``phi_error``, ``network_changed`` and ``isostaticity_error`` are NaN when the packing or
its reference packing is not ``ok``; ``unstable`` and the time count every packing.
``summarize`` averages them per ``(setting, model)`` (and optionally per ``mu``):
the mean CPU time per packing, the mean ``phi_error``, the fractions of changed networks
and of unstable packings, the mean ``isostaticity_error``, each with the number of packings
it rests on, and the mean shift ``phi_J - phi_J^ref`` (bias of the ensemble). ``pareto_front`` marks the settings that no other setting beats in both time
and error.
"""

from __future__ import annotations

import math
from typing import Mapping, Sequence

import numpy as np

from ..models import get_model

ERRORS = ("phi_error", "network_changed", "unstable", "isostaticity_error")
#: ``(model, N, Na, mu, seed)`` attributes that pair a file with its reference file.
KEY_ATTRS = ("model", "N", "Na", "mu", "seed")
RECORD_VARIABLES = {
    "setting": {"long_name": "protocol setting"},
    "model": {"long_name": "model"},
    "N": {"long_name": "number of disks", "units": "1"},
    "Na": {"long_name": "asperities on a small disk (0 for smooth disks)", "units": "1"},
    "mu": {"long_name": "mu_eff (ga) or Coulomb mu (cs)", "units": "1"},
    "seed": {"long_name": "root seed", "units": "1"},
    "packing": {"long_name": "packing index within the seed's batch", "units": "1"},
    "packing_status": {"long_name": "protocol status of the packing"},
    "cpu_time_s": {"long_name": "CPU time of the quench (one thread)", "units": "s"},
    "n_force_evaluations": {"long_name": "force evaluations of the quench", "units": "1"},
    "phi": {"long_name": "packing fraction phi_J", "units": "1"},
    "phi_reference": {"long_name": "phi_J of the reference packing of the same seed",
                      "units": "1"},
    "phi_error": {"long_name": "|phi_J - phi_J^ref| (NaN unless both are ok)", "units": "1"},
    "network_changed": {"long_name": "set of contacting pairs differs from the reference's "
                                     "(1) or not (0); NaN unless both are ok", "units": "1"},
    "unstable": {"long_name": "status not ok or mechanically unstable (1), else 0",
                 "units": "1"},
    "isostaticity_error": {"long_name": "ga, frictionless: |nu - 1|; cs: |z_pp - z_pp^ref|; "
                                        "NaN unless both are ok", "units": "1"},
}


def _key(ds) -> tuple:
    a = ds.attrs
    missing = [k for k in KEY_ATTRS if k not in a]
    if missing:
        raise ValueError(f"packing dataset lacks the attribute {missing[0]!r}")
    return (str(a["model"]), int(a["N"]), int(a["Na"]), float(a["mu"]), int(a["seed"]))


def packing_measures(ds, rattler_rule: str = "constraints") -> list[dict]:
    """Per packing of one packing dataset: ``status``, ``phi``, ``cpu_time_s``,
    ``n_force_evaluations``, ``stable`` (bool), ``pairs`` (frozenset of contacting
    ``(i, j)``, None unless ok), ``nu`` and ``z_pp`` (NaN unless ok)."""
    from .. import io
    from ..analysis import ContactSummary
    from .validate import validate_packings

    model = str(ds.attrs["model"])
    statuses = io.status_names(ds)
    stability = validate_packings(ds, rattler_rule=rattler_rule)
    stable = np.asarray(stability["mechanically_stable"].values) == 1
    times = ds["cpu_time_s"] if "cpu_time_s" in ds else ds["wall_time_s"]
    out = []
    for k in range(ds.sizes["packing"]):
        row = {"status": str(statuses[k]), "phi": float(ds["phi"].values[k]),
               "cpu_time_s": float(times.values[k]),
               "n_force_evaluations": int(ds["n_force_evaluations"].values[k]),
               "stable": bool(stable[k]), "pairs": None, "nu": math.nan, "z_pp": math.nan}
        if row["status"] == "ok":
            summary = ContactSummary().compute(model, io.packing_state(ds, k), rule=rattler_rule)
            bonds = summary.bonds
            row["pairs"] = frozenset(zip(bonds.i.tolist(), bonds.j.tolist()))
            row["nu"] = float(summary.nu)
            row["z_pp"] = float(summary.z_pp)
        out.append(row)
    return out


def compare_settings(packings: Mapping[str, Sequence], reference: str = "reference",
                     rattler_rule: str = "constraints"):
    """Per-packing speed and errors of every setting against ``reference`` (module
    docstring).

    ``packings``: setting name -> packing datasets (``io.read_packings``), at most one per
    ``(model, N, Na, mu, seed)``; every dataset must have a reference dataset of the same
    key with at least as many packings. Returns an ``xarray.Dataset`` with dimension
    ``record`` (one per packing of every setting, the reference included, whose errors
    are 0) and the variables of ``RECORD_VARIABLES``; attribute ``reference``.
    """
    import xarray as xr

    if reference not in packings:
        raise ValueError(f"reference setting {reference!r} is not among the settings "
                         f"({', '.join(sorted(packings)) or 'none'})")
    measured = {}
    for setting, datasets in packings.items():
        for ds in datasets:
            key = _key(ds)
            if (setting, key) in measured:
                raise ValueError(f"setting {setting!r}: two datasets for model={key[0]}, "
                                 f"N={key[1]}, Na={key[2]}, mu={key[3]:g}, seed={key[4]}")
            measured[(setting, key)] = packing_measures(ds, rattler_rule)
    columns = {name: [] for name in RECORD_VARIABLES}
    for (setting, key), rows in sorted(measured.items(), key=lambda item: item[0]):
        ref_rows = measured.get((reference, key))
        if ref_rows is None:
            raise ValueError(f"setting {setting!r}: no reference ({reference!r}) dataset for "
                             f"model={key[0]}, N={key[1]}, Na={key[2]}, mu={key[3]:g}, "
                             f"seed={key[4]}")
        if len(ref_rows) < len(rows):
            raise ValueError(f"setting {setting!r}: {len(rows)} packings but the reference "
                             f"has {len(ref_rows)} for model={key[0]}, mu={key[3]:g}, "
                             f"seed={key[4]}")
        model = key[0]
        for k, (row, ref) in enumerate(zip(rows, ref_rows)):
            both = row["status"] == "ok" and ref["status"] == "ok"
            if both:
                phi_error = abs(row["phi"] - ref["phi"])
                changed = float(row["pairs"] != ref["pairs"])
                if not get_model(model).isostatic:
                    iso = abs(row["z_pp"] - ref["z_pp"])
                else:
                    iso = abs(row["nu"] - 1.0)
            else:
                phi_error = changed = iso = math.nan
            values = {
                "setting": setting, "model": model, "N": key[1], "Na": key[2], "mu": key[3],
                "seed": key[4], "packing": k, "packing_status": row["status"],
                "cpu_time_s": row["cpu_time_s"],
                "n_force_evaluations": row["n_force_evaluations"], "phi": row["phi"],
                "phi_reference": ref["phi"], "phi_error": phi_error,
                "network_changed": changed,
                "unstable": float(not (row["status"] == "ok" and row["stable"])),
                "isostaticity_error": iso,
            }
            for name, value in values.items():
                columns[name].append(value)
    data_vars = {}
    for name, meta in RECORD_VARIABLES.items():
        values = columns[name]
        if name in ("setting", "model", "packing_status"):
            array = np.array(values, dtype=object)
        elif name in ("N", "Na", "seed", "packing", "n_force_evaluations"):
            array = np.array(values, dtype=np.int64)
        else:
            array = np.array(values, dtype=float)
        data_vars[name] = (("record",), array, meta)
    ds = xr.Dataset(data_vars)
    ds.attrs.update({
        "title": "fricjam speed against accuracy of protocol settings",
        "stage": "speed_accuracy",
        "reference": reference,
        "rattler_rule": rattler_rule,
        "comment": "errors of each packing against the reference packing of the same seed "
                   "and index; see fricjam.stages.speed_accuracy",
    })
    return ds


def summarize(table, by: Sequence[str] = ("setting", "model")) -> list[dict]:
    """Averages of a ``compare_settings`` table per group of ``by`` columns.

    Each row: the ``by`` values, ``n_packings``, ``cpu_time_s`` (mean over all packings),
    ``n_force_evaluations`` (mean), ``ok_fraction``; per error ``e`` of ``ERRORS`` its mean
    ``e`` over the packings where it is defined (for the 0/1 errors: a fraction), ``e_sem``
    (standard error of that mean, NaN below 2 packings) and ``e_n`` (packings it rests on);
    ``phi_bias`` and ``phi_bias_sem``: mean and standard error of ``phi_J - phi_J^ref`` over
    the packings where ``phi_error`` is defined (a shift of the ensemble, where
    ``phi_error`` counts any change of packing). Rows are sorted by the ``by`` values.
    """
    columns = {name: np.asarray(table[name].values) for name in table.data_vars}
    for name in by:
        if name not in columns:
            raise ValueError(f"cannot group by {name!r}: not a column of the table")
    keys = sorted({tuple(columns[name][r] for name in by)
                   for r in range(table.sizes["record"])})
    rows = []
    for key in keys:
        mask = np.ones(table.sizes["record"], dtype=bool)
        for name, value in zip(by, key):
            mask &= columns[name] == value
        row = dict(zip(by, key))
        row["n_packings"] = int(mask.sum())
        row["cpu_time_s"] = float(np.mean(columns["cpu_time_s"][mask]))
        row["n_force_evaluations"] = float(np.mean(columns["n_force_evaluations"][mask]))
        row["ok_fraction"] = float(np.mean(columns["packing_status"][mask] == "ok"))
        for error in ERRORS:
            values = columns[error][mask].astype(float)
            values = values[np.isfinite(values)]
            row[error + "_n"] = int(values.size)
            row[error] = float(np.mean(values)) if values.size else math.nan
            row[error + "_sem"] = (float(np.std(values, ddof=1) / math.sqrt(values.size))
                                   if values.size > 1 else math.nan)
        ok = (columns["packing_status"][mask] == "ok") & np.isfinite(
            columns["phi_error"][mask].astype(float))
        bias = (columns["phi"][mask] - columns["phi_reference"][mask])[ok].astype(float)
        row["phi_bias"] = float(np.mean(bias)) if bias.size else math.nan
        row["phi_bias_sem"] = (float(np.std(bias, ddof=1) / math.sqrt(bias.size))
                               if bias.size > 1 else math.nan)
        rows.append(row)
    return rows


def pareto_front(times, errors) -> np.ndarray:
    """Bool mask of the points ``(time, error)`` that no other point dominates (another
    point is at most as slow and at most as wrong, and better in one). NaN points are
    never on the front and dominate nothing."""
    times = np.asarray(times, dtype=float)
    errors = np.asarray(errors, dtype=float)
    finite = np.isfinite(times) & np.isfinite(errors)
    front = finite.copy()
    for a in np.flatnonzero(finite):
        for b in np.flatnonzero(finite):
            if (times[b] <= times[a] and errors[b] <= errors[a]
                    and (times[b] < times[a] or errors[b] < errors[a])):
                front[a] = False
                break
    return front


def format_summary(rows: Sequence[dict], by: Sequence[str] = ("setting", "model")) -> str:
    """A plain-text table of ``summarize`` rows (time, then every error with its count)."""
    head = [*by, "packings", "cpu_s", "evals", *ERRORS, "phi_bias"]
    lines = ["  ".join(f"{h:>14}" for h in head)]
    for row in rows:
        cells = [f"{row[name]!s:>14}" for name in by]
        cells.append(f"{row['n_packings']:>14d}")
        cells.append(f"{row['cpu_time_s']:>14.3g}")
        cells.append(f"{row['n_force_evaluations']:>14.3g}")
        cells += [f"{row[e]:>9.2g} ({row[e + '_n']:>2d})" for e in ERRORS]
        cells.append(f"{row['phi_bias']:>+9.2g} +- {row['phi_bias_sem']:.1g}")
        lines.append("  ".join(cells))
    return "\n".join(lines)
