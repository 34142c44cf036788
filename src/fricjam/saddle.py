"""Escaping the saddles a relaxation can stop on (docs/model.md#saddle-escape).

The stopping rule judges the forces, and near a saddle whose unstable curvature is tiny
the force that drives a state off it is second order in the distance: a relaxation can end
on the saddle. At jamming onset this happens to a disk held by contacts that are
(nearly) collinear and carry almost no force: its motion across them is a mechanism of
the contact springs, and the prestress of the contacts makes its curvature slightly
negative, so the stability test finds one positive mode too few (GA, mu_eff 3.16 and 10,
docs/ga_geometry.md). A relaxation from there with a tighter tolerance moves the disk off
its contacts by about 1e-10 disk radii and it becomes a rattler.

``escape_saddles`` runs on a converged packing of a model with a dynamical matrix (the pack
stage calls it after the quench, ``stages.pack.make_packing``; it uses the stability
analysis, so it sits in the analysis layer, above the quench): it
counts the positive modes as the stability stage does (``stability_deficit``: the
constraint-counting rattlers, ``analysis.modes.EIGEN_TOLERANCE``, free rotations exempt)
and, while one is missing, kicks the state along the softest mode that is neither a global
translation nor a free rotation, by ``KICK`` times the smallest diameter, and relaxes it
again at the same size. A kick after which the state is no longer jammed (``V/N`` out of
the quench window) is undone and ends the escape; so does the budget of escapes.
"""

from __future__ import annotations

import numpy as np

#: Size of a kick along a soft mode: the largest displacement, in smallest diameters.
KICK = 1e-3
#: A mode is taken as one of the soft subspace's translations or free rotations when more
#: than this share of its weight lies on them.
MOSTLY = 0.5


def stability_deficit(model, state, offset: float = 0.0):
    """``(deficit, eigenvalues, vectors, rattler, free)`` of a packing state
    (``io.PackingState``): the positive modes missing from ``dofs N' - 2 - F`` (the
    stability stage's count, ``stages.validate``), the ascending eigenvalues and the
    eigenvectors of the dynamical matrix over the non-rattlers, the rattler mask and the
    free-rotation mask (both ``(N,)``)."""
    from .analysis import ContactSummary
    from .analysis.modes import EIGEN_TOLERANCE, dynamical_matrix, expected_positive_modes
    from .models import get_model

    m = get_model(model)
    summary = ContactSummary().compute(m.name, state, rule="constraints", offset=offset)
    rattler = np.asarray(summary.rattlers, dtype=bool)
    free = np.asarray(summary.free_rotations, dtype=bool)
    held = int((~rattler).sum())
    if held == 0:
        return 0, np.zeros(0), np.zeros((0, 0)), rattler, free
    eigenvalues, vectors = np.linalg.eigh(dynamical_matrix(m.name, state, rattler, offset))
    positive = int(np.sum(eigenvalues > EIGEN_TOLERANCE * eigenvalues[-1]))
    expected = expected_positive_modes(m.dofs, held, summary.n_free_rotations)
    return expected - positive, eigenvalues, vectors, rattler, free


def softest_escape_mode(eigenvalues, vectors, dofs: int, free_held) -> np.ndarray | None:
    """The eigenvector of lowest eigenvalue that is mostly neither a global translation nor
    a free rotation (``free_held``: the free-rotation mask over the non-rattlers), or None.
    Rows ``dofs * index + coordinate`` (``analysis.modes.dynamical_matrix``)."""
    n_held = vectors.shape[0] // dofs
    for column in range(vectors.shape[1]):
        v = vectors[:, column]
        translation = (v[0::dofs].sum() ** 2 + v[1::dofs].sum() ** 2) / n_held
        rotation = np.sum(v[2::dofs][free_held] ** 2) if dofs == 3 else 0.0
        if translation < MOSTLY and rotation < MOSTLY:
            return v
    return None


def escape_saddles(model, state, budget: int, relax, jammed, offset: float = 0.0) -> int:
    """Kick and relax ``state`` (an ``io.PackingState``, its ``x``, ``y``, ``theta`` changed
    in place) until the stability count holds or ``budget`` escapes are spent (module
    docstring); returns the escapes made (kept or undone).

    ``relax(x, y, theta)``: relaxes in place and returns ``(energy, outcome)``;
    ``jammed(energy, outcome)``: whether a relaxed state is still a packing at onset.
    """
    from .models import get_model

    dofs = get_model(model).dofs
    escapes = 0
    while escapes < budget:
        deficit, eigenvalues, vectors, rattler, free = stability_deficit(model, state, offset)
        if deficit <= 0:
            break
        mode = softest_escape_mode(eigenvalues, vectors, dofs, free[~rattler])
        if mode is None:
            break
        held = np.flatnonzero(~rattler)
        amplitude = KICK * 2.0 * float(np.min(state.outer_radius)) / np.max(np.abs(mode))
        saved = state.x.copy(), state.y.copy(), state.theta.copy()
        state.x[held] += amplitude * mode[0::dofs]
        state.y[held] += amplitude * mode[1::dofs]
        if dofs == 3:  # the coordinate is u = s theta
            state.theta[held] += amplitude * mode[2::dofs] / state.outer_radius[held]
        energy, outcome = relax(state.x, state.y, state.theta)
        escapes += 1
        if not jammed(energy, outcome):
            state.x[:], state.y[:], state.theta[:] = saved
            break
    return escapes
