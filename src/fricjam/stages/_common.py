"""What every per-packing stage shares: checking that a stability file belongs to its
packing file, the rebuilt states, and the assembly of the output dataset; and how the
side studies read their inputs (``read_source``).

A stage over packing files has one shape: ``check_inputs`` (the model of the packing file
and the stability file that belongs to it), a loop over ``packing_states`` or the stored
statuses, per-packing arrays and flat per-contact or per-mode columns collected in Python
lists, then ``status_variable``, ``flat_variables`` and ``stage_attributes`` to finish the
dataset.
"""

from __future__ import annotations

import os

import numpy as np

from ..io import mismatch, stage_of


def read_source(source, stage: str):
    """The dataset of ``stage`` that ``source`` is, or that the file at path ``source``
    holds (``io.read_packings``); ``ValueError`` when there is no such file or it is of
    another stage. The side studies read their files one at a time through a function of
    this shape, so the command line can put its own error lines in its place."""
    from .. import io

    if isinstance(source, (str, os.PathLike)):
        if not os.path.isfile(source):
            raise ValueError(f"no such file: {os.fspath(source)}")
        dataset = io.read_packings(source)
        found = stage_of(dataset)
        if found != stage:
            raise ValueError(f"{os.fspath(source)} is a {found} file, not a {stage} file")
        return dataset
    found = stage_of(source)
    if found != stage:
        raise ValueError(f"a {found} dataset, not a {stage} dataset")
    return source


def packing_offset(packing_ds, k: int) -> float:
    """Lees-Edwards offset of packing ``k``: ``shear_strain * box_length`` (0 for quenches)."""
    if "shear_strain" not in packing_ds:
        return 0.0
    return float(packing_ds["shear_strain"].values[k]) * float(packing_ds.attrs["box_length"])


def finite_state(state) -> bool:
    """Whether every coordinate, radius and stored spring of a packing state is finite."""
    arrays = [state.x, state.y, state.theta, state.outer_radius]
    if state.ut is not None:
        arrays.append(state.ut)
    return all(np.all(np.isfinite(a)) for a in arrays)


def state_particles(state):
    """The ``particles.Particles`` of a packing state, with exact areas."""
    from ..particles import Particles

    return Particles.from_radii(state.outer_radius, state.rim_radius, state.asperity_radius,
                                state.n_asperities, state.core_radius)


def packing_states(packing_ds):
    """``(k, state, offset)`` for every packing of a packing dataset whose state is finite
    (``io.packing_state``, ``packing_offset``)."""
    from .. import io

    for k in range(packing_ds.sizes["packing"]):
        state = io.packing_state(packing_ds, k)
        if finite_state(state):
            yield k, state, packing_offset(packing_ds, k)


def stability_mismatch(packing_ds, stability_ds) -> str | None:
    """Why ``stability_ds`` does not belong to ``packing_ds`` (None when it does)."""
    stage = stage_of(stability_ds)
    if stage != "stability":
        return f"it is a {stage} file, not a stability file"
    if "rattler" not in stability_ds:
        return "it has no rattler variable"
    why = mismatch(packing_ds, stability_ds)
    if why is not None:
        return why
    if stability_ds.sizes.get("particle") != packing_ds.sizes["particle"]:
        return "particle count differs"
    if not np.array_equal(np.asarray(stability_ds["status"].values),
                          np.asarray(packing_ds["status"].values)):
        return "status differs"
    return None


def check_inputs(packing_ds, stability_ds) -> str:
    """The model of a packing dataset and the stability dataset that belongs to it;
    ``ValueError`` naming what does not fit."""
    stage = stage_of(packing_ds)
    if stage != "packing":
        raise ValueError(f"the packing dataset is a {stage} file, not a packing file")
    why = stability_mismatch(packing_ds, stability_ds)
    if why is not None:
        raise ValueError(f"the stability dataset does not belong to the packing dataset: {why}")
    return str(packing_ds.attrs["model"])


def stage_attributes(packing_ds, stability_ds, line: str, **attrs) -> dict:
    """Attributes of a stage computed from a packing file and its stability file: the
    packing file's, then ``attrs``, and ``history``: ``line`` above the stability file's
    history (which ends with the packing file's)."""
    out = dict(packing_ds.attrs)
    previous = str(stability_ds.attrs.get("history", "") or out.get("history", "") or "")
    out.update(attrs)
    out["history"] = line + ("\n" + previous if previous else "")
    return out


def status_variable(packing_ds) -> dict:
    """The packing file's ``status`` variable, to copy into a stage's dataset."""
    status = packing_ds["status"]
    return {"status": (("packing",), np.asarray(status.values), dict(status.attrs))}


def flat_variables(columns: dict, attributes: dict, dim: str, dtypes: dict) -> dict:
    """Data variables along the flat dimension ``dim`` (``contact`` or ``mode``): each
    column's list of per-packing parts concatenated in packing order, as ``dtypes`` says
    (float64 otherwise), with its entry of ``attributes``."""
    out = {}
    for name, parts in columns.items():
        dtype = dtypes.get(name, np.float64)
        values = np.concatenate(parts).astype(dtype) if parts else np.zeros(0, dtype)
        out[name] = ((dim,), values, attributes[name])
    return out
