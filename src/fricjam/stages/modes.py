"""Vibrational modes of packings (``fricjam modes``; docs/model.md#vibrational-modes).

``mode_dataset(packing_ds, stability_ds)`` runs ``analysis.modes.ModeAnalysis`` on every
packing that has status ``ok`` and is mechanically stable (the stability file's verdict),
over the non-rattlers of the stability file's ``rattler`` mask. GA and frictionless use the
dynamical matrix, CS the symmetric part of its stiffness matrix (sliding contacts slip).

Output dataset: every attribute of the packing file, ``stage = 'modes'``,
``eigen_tolerance``, ``rattler_rule``, ``dofs`` (3 or 2) and a new ``history`` line followed
by the stability file's. Per packing: ``status``, ``mechanically_stable``, ``analysed``
(int8), ``n_nonrattlers``, ``n_modes``, ``n_positive_modes``, ``asymmetry``. Flat ``mode``
dimension, ordered by packing then ascending eigenvalue: ``mode_packing``, ``eigenvalue``,
``omega``, ``positive`` (int8), ``translational``, ``rotational``, ``participation_t``,
``participation_r``, ``q_opt`` and its other readings (``analysis.modes.Q_READINGS``);
``eigenvector(mode, coordinate)``, ``coordinate = dofs *
particle + (x, y[, u = s theta])``, zero on rattlers.
"""

from __future__ import annotations

import numpy as np

from ..analysis.modes import Q_READINGS
from ._common import (check_inputs, flat_variables, packing_offset, stage_attributes,
                      status_variable)

STAGE = "modes"

PER_PACKING = {
    "analysed": {"long_name": "modes computed (1: status ok and mechanically stable)",
                 "units": "1"},
    "n_nonrattlers": {"long_name": "number of non-rattlers N'", "units": "1"},
    "n_modes": {"long_name": "modes of the packing (dofs N'; 0 when not analysed)",
                "units": "1"},
    "n_positive_modes": {"long_name": "modes with eigenvalue > eigen_tolerance * largest",
                         "units": "1"},
    "asymmetry": {"long_name": "cs: max |K - K^T| / max |K| of the stiffness matrix (the "
                               "modes use its symmetric part); 0 otherwise", "units": "1"},
}

PER_MODE = {
    "mode_packing": {"long_name": "packing index of the mode", "units": "1"},
    "eigenvalue": {"long_name": "eigenvalue of the dynamical matrix (unit masses)",
                   "units": "1", "reduced_units": "eps L-2"},
    "omega": {"long_name": "frequency sqrt(max(eigenvalue, 0))", "units": "1",
              "reduced_units": "eps^1/2 L-1"},
    "positive": {"long_name": "eigenvalue > eigen_tolerance * largest (1) or not (0)",
                 "units": "1"},
    "translational": {"long_name": "translational content T", "units": "1"},
    "rotational": {"long_name": "rotational content R = 1 - T", "units": "1"},
    "participation_t": {"long_name": "participation ratio of the translations", "units": "1"},
    "participation_r": {"long_name": "participation ratio of the rotations (NaN "
                                     "frictionless)", "units": "1"},
}
PER_MODE.update({name: {"long_name": f"optical order parameter: {text} (NaN frictionless)",
                        "units": "1"} for name, text in Q_READINGS.items()})


def mode_dataset(packing_ds, stability_ds, *, command: str | None = None, progress=None):
    """The modes dataset of a packing file and its stability file (module docstring).

    ``progress``: optional callable ``progress(k)`` after each packing.
    """
    import xarray as xr

    from .. import io
    from ..analysis.modes import ModeAnalysis, dofs_of

    model = check_inputs(packing_ds, stability_ds)
    dofs = dofs_of(model)
    tolerance = float(stability_ds.attrs.get("eigen_tolerance", 1e-12))
    count = packing_ds.sizes["packing"]
    n = packing_ds.sizes["particle"]
    statuses = io.status_names(packing_ds)
    stable = np.asarray(stability_ds["mechanically_stable"].values).astype(bool)
    rattlers = np.asarray(stability_ds["rattler"].values).astype(bool)

    per_packing = {name: np.zeros(count, np.int32) for name in
                   ("analysed", "n_nonrattlers", "n_modes", "n_positive_modes")}
    per_packing["n_nonrattlers"][:] = np.asarray(stability_ds["n_nonrattlers"].values)
    asymmetry = np.zeros(count)
    columns = {name: [] for name in PER_MODE}
    vectors = []
    for k in range(count):
        if statuses[k] == "ok" and stable[k]:
            modes = ModeAnalysis(tolerance).compute(model, io.packing_state(packing_ds, k),
                                                    rattlers[k], packing_offset(packing_ds, k))
            size = modes.eigenvalues.size
            per_packing["analysed"][k] = 1
            per_packing["n_modes"][k] = size
            per_packing["n_positive_modes"][k] = modes.n_positive
            asymmetry[k] = modes.asymmetry
            columns["mode_packing"].append(np.full(size, k, np.int32))
            columns["eigenvalue"].append(modes.eigenvalues)
            columns["omega"].append(modes.omega)
            columns["positive"].append(modes.positive.astype(np.int8))
            for name in ("translational", "rotational", "participation_t", "participation_r",
                         *Q_READINGS):
                columns[name].append(getattr(modes, name))
            vectors.append(modes.full_vectors(n))
        if progress is not None:
            progress(k)

    dtypes = {"mode_packing": np.int32, "positive": np.int8}
    data_vars = {
        **status_variable(packing_ds),
        "mechanically_stable": (("packing",), stable.astype(np.int8),
                                dict(stability_ds["mechanically_stable"].attrs)),
        "asymmetry": (("packing",), asymmetry, PER_PACKING["asymmetry"]),
    }
    for name, values in per_packing.items():
        data_vars[name] = (("packing",), values, PER_PACKING[name])
    data_vars.update(flat_variables(columns, PER_MODE, "mode", dtypes))
    data_vars["eigenvector"] = (
        ("mode", "coordinate"),
        np.concatenate(vectors) if vectors else np.zeros((0, dofs * n)),
        {"long_name": "unit eigenvector; coordinate = dofs * particle + (x, y[, u = s "
                      "theta]), zero on rattlers", "units": "1"})
    ds = xr.Dataset(data_vars, coords={"packing": packing_ds["packing"]})
    line = io.history_line(command or "fricjam.stages.modes.mode_dataset()")
    ds.attrs.update(stage_attributes(
        packing_ds, stability_ds, line,
        title=f"fricjam {model} packings: vibrational modes", stage=STAGE,
        eigen_tolerance=tolerance,
        rattler_rule=str(stability_ds.attrs.get("rattler_rule", "constraints")), dofs=dofs,
        mode_layout="flat: entry m is a mode of packing mode_packing[m]; modes of one "
                    "packing are contiguous, by ascending eigenvalue",
        matrix={"ga": "dynamical matrix d2V/dq dq, q = (x, y, s theta), unit masses",
                "frictionless": "dynamical matrix d2V/dq dq, q = (x, y), unit masses",
                "cs": "symmetric part of the stiffness -dF/dq at the stored history, "
                      "q = (x, y, s theta); sliding contacts keep the normal spring only"
                }[model]))
    return ds
