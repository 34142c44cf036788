"""Mechanical stability of packings (docs/model.md#mechanical-stability; ``fricjam validate``).

``validate_packings(packing_ds)`` rebuilds every packing of a schema-v1 packing dataset
(``io.packing_state``), finds its rattlers (``analysis.ContactSummary``: the chosen rule and
the paper's literal rule, for comparison) and checks that the non-rattlers are held:

- GA: the dynamical matrix ``M = d2V/dq dq`` over the ``3N'`` generalized coordinates
  ``(x, y, s theta)`` of the non-rattlers (``models.ga.hessian``, unit masses); its
  eigenvalues come from ``numpy.linalg.eigvalsh``. A mode is *positive* when its eigenvalue
  exceeds ``eigen_tolerance * max eigenvalue``. Stable iff exactly ``3N' - 2 - F`` are
  positive: the 2 zero modes are the global translations of the periodic box, and ``F`` is
  the number of free rotations (``analysis.free_rotations``: non-rattlers touched only by
  other disks' asperities on their core, whose orientation does not enter the energy), each
  an exact zero mode that, like a rattler, holds nothing (``free_rotations = "exempt"``, the
  default; ``"unstable"``, the rule before, counts ``F = 0``, so that a packing with one is
  unstable). The condition number
  ``lambda_max / lambda_min`` is taken over the eigenvalues left after dropping the 2 of
  smallest magnitude (the translations), independently of ``eigen_tolerance``; it is
  ``inf`` when one of them is ``<= 0`` (a further zero mode or an unstable direction). It
  grows as ``mu_eff**-2`` (soft rotations): about ``3e6`` at ``mu_eff = 1e-3``, so below
  ``mu_eff`` of a few ``1e-6`` the soft modes fall under the default tolerance ``1e-12``
  and stable packings would be counted unstable.
- frictionless: the same with ``models.disks.hessian`` over the ``2N'`` translations,
  stable iff exactly ``2N' - 2`` positive modes.
- CS: no Hessian (``n_modes = 0``; the tangential springs make the state path dependent).
  The net generalized forces at the stored state with the stored history, held fixed
  (``observables.forces``), give
  ``force_residual = max |F_i|`` and ``torque_residual = max |tau_i / s_i|`` over the
  non-rattlers, both divided by the mean ``f_n`` of the contacts between non-rattlers.
  Stable iff both are below ``BALANCE_TOLERANCE`` (attribute ``balance_tolerance``).

A packing whose status is not ``ok`` gets ``mechanically_stable = 0`` and NaN mode numbers
and residuals; its rattlers are still found when its coordinates are finite (``-1`` counts
and no rattlers otherwise). A packing with no non-rattler is not stable.

Output dataset (dims ``packing``, ``particle``): every attribute of the packing file, plus
``stage = 'stability'``, ``rattler_rule``, ``eigen_tolerance``, ``balance_tolerance`` and a
``free_rotations`` and a new ``history`` line (first, as ``fricjam.io`` writes it).
Variables: see ``VARIABLES``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..analysis.modes import (  # positive means > tol * max eigenvalue
    EIGEN_TOLERANCE, expected_positive_modes,
)
from ..io import stage_of
from ..models import get_model
from ._common import packing_states, status_variable

#: CS force and torque balance threshold (relative to the mean contact normal force).
BALANCE_TOLERANCE = 1e-3
#: What a free rotation does to the stability count (module docstring): ``exempt`` (its zero
#: mode is expected, like a rattler's) or ``unstable`` (the previous rule).
FREE_ROTATION_RULES = ("exempt", "unstable")
STAGE = "stability"


@dataclass(frozen=True)
class StabilityParameters:
    """The rattler rule (``analysis.rattlers.RULES``), the relative eigenvalue tolerance
    of a positive mode, in (0, 1), and what a free rotation does (``FREE_ROTATION_RULES``)."""

    rattler_rule: str = "constraints"
    eigen_tolerance: float = EIGEN_TOLERANCE
    free_rotations: str = "exempt"

    def validate(self) -> None:
        from ..analysis.rattlers import RULES

        if self.rattler_rule not in RULES:
            raise ValueError(f"rattler_rule must be one of {RULES}, got {self.rattler_rule!r}")
        if not (math.isfinite(self.eigen_tolerance) and 0 < self.eigen_tolerance < 1):
            raise ValueError(f"eigen_tolerance must lie in (0, 1), got {self.eigen_tolerance!r}")
        if self.free_rotations not in FREE_ROTATION_RULES:
            raise ValueError(f"free_rotations must be one of {FREE_ROTATION_RULES}, "
                             f"got {self.free_rotations!r}")

VARIABLES = {
    "rattler": {"long_name": "rattler under the rattler_rule attribute (1 rattler, 0 not)",
                "units": "1"},
    "rattler_paper": {"long_name": "rattler under the paper's literal rule (fewer than 3 "
                                   "interparticle contacts, applied once)", "units": "1"},
    "n_rattlers": {"long_name": "number of rattlers Nr (rattler_rule); -1 when the state is "
                                "not finite", "units": "1"},
    "n_rattlers_paper": {"long_name": "number of rattlers under the paper's literal rule; -1 "
                                      "when the state is not finite", "units": "1"},
    "n_nonrattlers": {"long_name": "number of non-rattlers N'; -1 when the state is not finite",
                      "units": "1"},
    "free_rotation": {"long_name": "GA non-rattler whose rotation no contact holds (1), "
                                   "else 0", "units": "1"},
    "n_free_rotations": {"long_name": "number of free rotations F (GA; 0 otherwise); -1 when "
                                      "the state is not finite", "units": "1"},
    "n_modes": {"long_name": "size of the dynamical matrix (3N' ga, 2N' frictionless, 0 cs); "
                             "NaN when not evaluated", "units": "1"},
    "n_positive_modes": {"long_name": "eigenvalues > eigen_tolerance * max eigenvalue; NaN "
                                      "when not evaluated", "units": "1"},
    "n_expected_positive": {"long_name": "positive modes of a stable packing (3N'-2-F ga, F "
                                         "the free rotations when exempt, 2N'-2 "
                                         "frictionless); NaN for cs", "units": "1"},
    "min_positive_eigenvalue": {"long_name": "smallest positive eigenvalue of the dynamical "
                                             "matrix", "units": "1", "reduced_units": "eps L-2"},
    "max_eigenvalue": {"long_name": "largest eigenvalue of the dynamical matrix", "units": "1",
                       "reduced_units": "eps L-2"},
    "condition_number": {"long_name": "largest over smallest non-zero eigenvalue of the "
                                      "dynamical matrix (the 2 translations dropped); inf "
                                      "when another eigenvalue is <= 0, NaN when not "
                                      "evaluated", "units": "1"},
    "mechanically_stable": {"long_name": "mechanically stable (1) or not (0)", "units": "1",
                            "flag_values": np.array([0, 1], np.int8),
                            "flag_meanings": "not_stable stable"},
    "force_residual": {"long_name": "cs: largest |net force| over non-rattlers / mean contact "
                                    "f_n; NaN otherwise", "units": "1"},
    "torque_residual": {"long_name": "cs: largest |net torque / s| over non-rattlers / mean "
                                     "contact f_n; NaN otherwise", "units": "1"},
}


def dynamical_matrix(model: str, state, rattler, offset: float = 0.0) -> np.ndarray:
    """Dense dynamical matrix over the non-rattlers (``rattler`` False) of a packing state.

    GA: rows ``3*index + (x, y, u = s theta)``; frictionless: ``2*index + (x, y)``, with
    ``index`` numbering the non-rattlers ``0..N'-1`` in particle order
    (``analysis.modes.dynamical_matrix``).
    """
    if not get_model(model).hessian:
        raise ValueError(f"no dynamical matrix for model {model!r}")
    from ..analysis.modes import dynamical_matrix as matrix

    return matrix(model, state, rattler, offset)


def count_modes(hess: np.ndarray, eigen_tolerance: float = EIGEN_TOLERANCE) -> dict:
    """Eigenvalue counts of a symmetric matrix: ``n_modes``, ``n_positive_modes``,
    ``min_positive_eigenvalue``, ``max_eigenvalue`` (positive: ``> tol * max eigenvalue``)."""
    return _counts(np.linalg.eigvalsh(hess) if hess.shape[0] else np.zeros(0), eigen_tolerance)


def condition_number(eigenvalues: np.ndarray, n_zero: int = 2) -> float:
    """``lambda_max / lambda_min`` of the eigenvalues left after dropping the ``n_zero`` of
    smallest magnitude (the global translations): ``inf`` when one left is ``<= 0``, NaN when
    none is left."""
    eig = np.asarray(eigenvalues, dtype=float)
    if eig.size <= n_zero:
        return math.nan
    rest = np.sort(eig[np.argsort(np.abs(eig), kind="stable")[n_zero:]])
    if not rest[0] > 0:
        return math.inf
    return float(rest[-1] / rest[0])


def _counts(eig: np.ndarray, eigen_tolerance: float) -> dict:
    """``count_modes`` of the ascending eigenvalues ``eig``."""
    n = eig.shape[0]
    if n == 0:
        return {"n_modes": 0, "n_positive_modes": 0, "min_positive_eigenvalue": math.nan,
                "max_eigenvalue": math.nan}
    top = float(eig[-1])
    positive = eig[eig > eigen_tolerance * top] if top > 0 else eig[:0]
    return {"n_modes": n, "n_positive_modes": int(positive.size),
            "min_positive_eigenvalue": float(positive[0]) if positive.size else math.nan,
            "max_eigenvalue": top}


def balance_residuals(state, rattler, bonds=None, offset: float = 0.0) -> tuple[float, float]:
    """CS ``(force_residual, torque_residual)`` of the non-rattlers (module docstring).

    The forces are those at the wrapped positions with the history ``state.ut`` held fixed
    (``observables.forces``). ``bonds``: the packing's ``BondTable`` (computed when None), for the mean ``f_n``.
    """
    from dataclasses import replace

    from ..analysis import contact_bonds
    from ..geometry import wrap_positions
    from ..observables import forces

    rattler = np.asarray(rattler, dtype=bool)
    if bonds is None:
        bonds = contact_bonds("cs", state, offset=offset)
    kept = ~(rattler[bonds.i] | rattler[bonds.j])
    if not kept.any() or rattler.all():
        return math.nan, math.nan
    scale = float(np.mean(np.abs(bonds.f_n[kept])))
    x, y = np.array(state.x, dtype=float), np.array(state.y, dtype=float)
    wrap_positions(x, y, float(state.box_length), offset)
    net = forces("cs", replace(state, x=x, y=y), offset)
    held = ~rattler
    force = float(np.max(np.hypot(net.fx[held], net.fy[held])))
    torque = float(np.max(np.abs(net.fu[held])))
    if not scale > 0:
        return math.inf, math.inf
    return force / scale, torque / scale


def _check_packing_ds(packing_ds) -> str:
    for key in ("model", "N", "mu", "box_length"):
        if key not in packing_ds.attrs:
            raise ValueError(f"the packing dataset has no {key!r} attribute")
    stage = stage_of(packing_ds)
    if stage != "packing":
        raise ValueError(f"the dataset is a {stage} file, not a packing file")
    return str(get_model(packing_ds.attrs["model"]).name)


def _judge(model, state, offset, summary, eigen_tolerance, free_rotations):
    """``(values, stable)`` of one ``ok`` packing (module docstring): its mode numbers, or
    for CS its balance residuals, keyed by variable name, and 1 when it is stable."""
    descriptor = get_model(model)
    kept = summary.n_nonrattlers
    if not descriptor.hessian:
        force, torque = balance_residuals(state, summary.rattlers, summary.bonds, offset)
        values = {"n_modes": 0, "force_residual": force, "torque_residual": torque}
        return values, int(kept > 0 and force < BALANCE_TOLERANCE
                           and torque < BALANCE_TOLERANCE)
    expected = expected_positive_modes(
        descriptor.dofs, kept, summary.n_free_rotations if free_rotations == "exempt" else 0)
    hess = dynamical_matrix(model, state, summary.rattlers, offset)
    eig = np.linalg.eigvalsh(hess) if hess.shape[0] else np.zeros(0)
    counts = _counts(eig, eigen_tolerance)
    values = {**counts, "condition_number": condition_number(eig),
              "n_expected_positive": expected}
    return values, int(kept > 0 and counts["n_positive_modes"] == expected)


def _attributes(packing_ds, model, rattler_rule, eigen_tolerance, free_rotations, command):
    """The stability dataset's attributes: the packing file's, the rules it was judged by,
    and its ``history`` with the new line first."""
    from .. import io

    attrs = dict(packing_ds.attrs)
    previous = str(attrs.get("history", "") or "")
    line = io.history_line(command or "fricjam.stages.validate.validate_packings("
                            f"rattler_rule={rattler_rule!r}, eigen_tolerance={eigen_tolerance!r}, "
                            f"free_rotations={free_rotations!r})")
    attrs.update({
        "title": f"fricjam {model} packings: rattlers and mechanical stability",
        "stage": STAGE,
        "rattler_rule": rattler_rule,
        "eigen_tolerance": eigen_tolerance,
        "free_rotations": free_rotations,
        "free_rotations_meaning": "exempt: a free rotation's zero mode is expected (3N'-2-F "
                                  "positive modes); unstable: it makes the packing unstable",
        "eigen_tolerance_meaning": "a mode is positive when its eigenvalue > eigen_tolerance "
                                   "* the largest eigenvalue of the packing",
        "balance_tolerance": BALANCE_TOLERANCE,
        "balance_tolerance_meaning": "cs: stable when force_residual and torque_residual are "
                                     "both below balance_tolerance",
        "history": line + ("\n" + previous if previous else ""),
    })
    return attrs


def validate_packings(packing_ds, rattler_rule: str = "constraints",
                      eigen_tolerance: float = EIGEN_TOLERANCE, free_rotations: str = "exempt",
                      *, command: str | None = None):
    """The stability dataset of a packing dataset (module docstring).

    ``rattler_rule``: ``constraints`` (default; the model's iterated constraint count) or
    ``paper``; ``eigen_tolerance``: relative threshold of a positive eigenvalue, in (0, 1);
    ``free_rotations``: ``exempt`` (default) or ``unstable`` (``FREE_ROTATION_RULES``).
    ``command`` goes into the new ``history`` line.
    """
    import xarray as xr

    from .. import io
    from ..analysis import ContactSummary

    eigen_tolerance = float(eigen_tolerance)
    StabilityParameters(rattler_rule, eigen_tolerance, free_rotations).validate()
    model = _check_packing_ds(packing_ds)
    count = packing_ds.sizes["packing"]
    n = packing_ds.sizes["particle"]
    statuses = io.status_names(packing_ds)

    rattler = np.zeros((count, n), np.int8)
    rattler_paper = np.zeros((count, n), np.int8)
    free_rotation = np.zeros((count, n), np.int8)
    ints = {name: np.full(count, -1, np.int32)
            for name in ("n_rattlers", "n_rattlers_paper", "n_nonrattlers", "n_free_rotations")}
    floats = {name: np.full(count, math.nan)
              for name in ("n_modes", "n_positive_modes", "n_expected_positive",
                           "min_positive_eigenvalue", "max_eigenvalue", "condition_number",
                           "force_residual", "torque_residual")}
    stable = np.zeros(count, np.int8)

    for k, state, offset in packing_states(packing_ds):
        summary = ContactSummary().compute(model, state, rule=rattler_rule, offset=offset)
        rattler[k] = summary.rattlers
        rattler_paper[k] = summary.rattlers_paper
        ints["n_rattlers"][k] = summary.n_rattlers
        ints["n_rattlers_paper"][k] = summary.n_rattlers_paper
        ints["n_nonrattlers"][k] = summary.n_nonrattlers
        free_rotation[k] = summary.free_rotations
        ints["n_free_rotations"][k] = summary.n_free_rotations
        if statuses[k] != "ok":
            continue
        values, stable[k] = _judge(model, state, offset, summary, eigen_tolerance,
                                   free_rotations)
        for name, value in values.items():
            floats[name][k] = value

    data_vars = status_variable(packing_ds)
    pp = ("packing", "particle")
    data_vars["rattler"] = (pp, rattler, VARIABLES["rattler"])
    data_vars["rattler_paper"] = (pp, rattler_paper, VARIABLES["rattler_paper"])
    data_vars["free_rotation"] = (pp, free_rotation, VARIABLES["free_rotation"])
    for name, values in ints.items():
        data_vars[name] = (("packing",), values, VARIABLES[name])
    for name in ("n_modes", "n_positive_modes", "n_expected_positive",
                 "min_positive_eigenvalue", "max_eigenvalue", "condition_number"):
        data_vars[name] = (("packing",), floats[name], VARIABLES[name])
    data_vars["mechanically_stable"] = (("packing",), stable, VARIABLES["mechanically_stable"])
    for name in ("force_residual", "torque_residual"):
        data_vars[name] = (("packing",), floats[name], VARIABLES[name])
    coords = {"packing": packing_ds["packing"]}
    ds = xr.Dataset(data_vars, coords=coords)
    ds.attrs.update(_attributes(packing_ds, model, rattler_rule, eigen_tolerance,
                                free_rotations, command))
    return ds
