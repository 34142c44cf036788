"""Vibrational modes of one packing (docs/model.md#vibrational-modes).

``ModeAnalysis().compute(model, packing, rattler)`` diagonalizes the dynamical matrix of the
non-rattlers (unit masses) and characterizes every mode:

- GA: ``M = d2V/dq dq`` over ``q = (x_i, y_i, u_i = s_i theta_i)`` (``models.ga.hessian``);
- frictionless: over ``(x_i, y_i)`` (``models.disks.hessian``);
- CS: the symmetric part of the stiffness matrix at the stored history
  (``models.cs.stiffness``: normal and tangential springs, sliding contacts slip); its
  relative asymmetry ``|K - K^T|_max / |K|_max`` is kept as ``asymmetry``.

Eigenvalues ``lam_j`` ascending, ``omega_j = sqrt(max(lam_j, 0))``; a mode is *positive*
when ``lam_j > eigen_tolerance * lam_max``. With unit eigenvector ``m_j`` and per-particle
weights ``w_t,i = (m_j^{x,i})**2 + (m_j^{y,i})**2``, ``w_r,i = (m_j^{u,i})**2``:

- translational and rotational content ``T_j = sum_i w_t,i``, ``R_j = 1 - T_j``;
- participation ratios ``P_j = (sum_i w_i)**2 / (N' sum_i w_i**2)`` for ``w_t`` and ``w_r``;
- optical order parameter over the contacts of each non-rattler, every contact counted
  from both ends (ordered pairs, docs/model.md#optical-order-parameter-readings):
  ``Q_opt_j = sum_i sum_{k ~ i} m^{u,i} m^{u,k} / sum_i z_i (m^{u,i})**2`` in ``[-1, 1]``.

The paper prints ``Q_opt_j = sum_{i,k} m^{theta,i} m^{theta,k} / [N sum_i (m^{theta,i})**2]``
(symbols garbled in the text) and quotes values near -1/2 and +1/2. The double sum over
two disk indices is the quadratic form of the contact network's adjacency matrix, which
visits every contact twice; for the quotient to stay of order one, ``N`` must count
contacts per disk (with ``N`` the number of disks it is bounded by ``z / N'``).
``Q_READINGS`` are the readings computed side by side, with ``u`` the rotational
components (the paper's coordinate ``(R + R^a) theta = s theta``), ``<ik>`` the contacting
non-rattler pairs counted once, ``z_i`` the contacts of disk ``i``, ``N'`` non-rattlers and
``Npp`` such pairs:

- ``q_opt``: ``2 sum_<ik> u_i u_k / sum_<ik> (u_i**2 + u_k**2)``; +1 for uniform
  co-rotation, -1 when every contact counter-rotates (gears on a network without odd
  loops);
- ``q_opt_theta``: the same with the angles ``theta_i = u_i / s_i``;
- ``q_opt_asperity``: the same with every pair weighted by its asperity-level contacts;
- ``q_opt_mean_field``: ``N' sum_<ik> u_i u_k / (Npp sum_i u_i**2)``, the mean contact
  number ``z = 2 Npp / N'`` in place of each disk's (equal to ``q_opt`` when all disks have
  ``z`` contacts) - the printed denominator with ``N`` read as ``z``;
- ``q_opt_literal``: ``2 sum_<ik> u_i u_k / (N' sum_i u_i**2)``, the printed formula with
  ``N = N'``, bounded by ``z / N'`` in magnitude;
- ``q_opt_global``: ``sum_{i != k} u_i u_k / (N' sum_i u_i**2)`` over all pairs of disks,
  ``((sum u)**2 - sum u**2) / (N' sum u**2)`` in ``[-1/N', 1 - 1/N']``: global coherence,
  which cannot be negative beyond ``-1/N'``;
- ``q_opt_unordered``: ``sum_<ik> u_i u_k / sum_<ik> (u_i**2 + u_k**2)``, every contact
  counted once: ``q_opt / 2``, in ``[-1/2, 1/2]`` (the main reading before the pair
  counting was derived).

Frictionless disks have no rotations: ``R = 0`` and ``P_r``, ``Q_opt`` are NaN.
"""

from __future__ import annotations

import math

import numpy as np

from ..models import KT_RATIO, get_model

#: Relative eigenvalue threshold of a positive mode (the stability stage's default).
EIGEN_TOLERANCE = 1e-12
#: Readings of the paper's optical order parameter (module docstring).
Q_READINGS = {
    "q_opt": "sum over the contacts of each non-rattler (ordered pairs) over "
             "sum_i z_i u_i^2, u = s theta (docs/model.md#optical-order-parameter-readings)",
    "q_opt_theta": "as q_opt with the angles theta = u / s",
    "q_opt_asperity": "as q_opt with pairs weighted by their asperity-level contacts",
    "q_opt_mean_field": "ordered contact sum over z sum_i u_i^2, z = 2 Npp / N'",
    "q_opt_literal": "ordered contact sum over N' sum_i u_i^2 (the printed formula, N = N')",
    "q_opt_global": "sum over all pairs of disks i != k over N' sum_i u_i^2",
    "q_opt_unordered": "as q_opt with every contact counted once: q_opt / 2",
}


def dofs_of(model) -> int:
    """Generalized coordinates per particle: 3 (GA, CS) or 2 (frictionless); ``ValueError``
    for an unknown model."""
    return get_model(model).dofs


def mode_character(vectors: np.ndarray, dofs: int, bond_i=None, bond_j=None, *,
                   radius=None, bond_weight=None) -> dict:
    """Per-mode content, participation ratios and the ``Q_opt`` readings (module docstring).

    ``vectors``: ``(dofs * M, K)`` unit eigenvectors in columns, rows ``dofs * p + (x, y[, u])``
    over ``M`` particles; ``bond_i``, ``bond_j``: particle indices ``0..M-1`` of contacting
    pairs (used by ``Q_opt``); ``radius``: outer radii ``(M,)`` (``q_opt_theta``; 1 when
    None); ``bond_weight``: asperity-level contacts per pair (``q_opt_asperity``; 1 when
    None). Returns arrays of shape ``(K,)``: ``translational``, ``rotational``,
    ``participation_t``, ``participation_r`` and every ``Q_READINGS`` name.
    """
    vectors = np.asarray(vectors, dtype=float)
    m = vectors.shape[0] // dofs
    comp = vectors.reshape(m, dofs, -1)
    w_t = comp[:, 0] ** 2 + comp[:, 1] ** 2
    translational = w_t.sum(axis=0)
    out = {"translational": translational,
           "participation_t": _participation(w_t)}
    nan = np.full(vectors.shape[1], math.nan)
    if dofs == 2:
        out.update(rotational=np.zeros(vectors.shape[1]), participation_r=nan)
        out.update({name: nan.copy() for name in Q_READINGS})
        return out
    rot = comp[:, 2]
    out["rotational"] = 1.0 - translational
    out["participation_r"] = _participation(rot**2)
    if bond_i is None or len(bond_i) == 0:
        out.update({name: nan.copy() for name in Q_READINGS})
        return out
    out.update(_q_readings(rot, np.asarray(bond_i), np.asarray(bond_j), radius, bond_weight))
    return out


def _q_readings(rot, bond_i, bond_j, radius, bond_weight) -> dict:
    """Every ``Q_READINGS`` of the rotational components ``rot`` ``(M, K)``."""
    m = rot.shape[0]
    weight = np.ones(len(bond_i)) if bond_weight is None else np.asarray(bond_weight, float)
    theta = rot / (np.ones(m) if radius is None else np.asarray(radius, float))[:, None]

    def pair_normalized(u, w):
        """Each contact from both ends: ``2 sum w u_i u_k / sum w (u_i**2 + u_k**2)``."""
        a, b = u[bond_i], u[bond_j]
        return 2 * (w[:, None] * a * b).sum(axis=0) / (w[:, None] * (a**2 + b**2)).sum(axis=0)

    ordered_sum = 2 * (rot[bond_i] * rot[bond_j]).sum(axis=0)
    squares = (rot**2).sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        q_opt = pair_normalized(rot, np.ones(len(bond_i)))
        return {
            "q_opt": q_opt,
            "q_opt_theta": pair_normalized(theta, np.ones(len(bond_i))),
            "q_opt_asperity": pair_normalized(rot, weight),
            "q_opt_mean_field": m * ordered_sum / (2 * len(bond_i) * squares),
            "q_opt_literal": ordered_sum / (m * squares),
            "q_opt_global": (rot.sum(axis=0) ** 2 - squares) / (m * squares),
            "q_opt_unordered": q_opt / 2,
        }


def _participation(w: np.ndarray) -> np.ndarray:
    """``(sum w)**2 / (M sum w**2)`` per column of ``w`` (shape ``(M, K)``); NaN if ``w = 0``."""
    with np.errstate(invalid="ignore", divide="ignore"):
        return w.sum(axis=0) ** 2 / (w.shape[0] * (w**2).sum(axis=0))


def nonrattler_index(rattler) -> np.ndarray:
    """Per particle: its index ``0..N'-1`` among the non-rattlers (particle order), -1 for
    rattlers."""
    rattler = np.asarray(rattler, dtype=bool)
    index = np.full(len(rattler), -1, dtype=np.int64)
    index[~rattler] = np.arange(int((~rattler).sum()), dtype=np.int64)
    return index


def positions_and_pairs(packing, offset: float = 0.0):
    """Wrapped copies of the positions, outer radii, box side and the touching pairs of a
    packing: ``(x, y, s, box, pi, pj)``."""
    from ..geometry import candidate_pairs, wrap_positions

    x = np.array(packing.x, dtype=float)
    y = np.array(packing.y, dtype=float)
    s = np.ascontiguousarray(packing.outer_radius, dtype=float)
    box = float(packing.box_length)
    wrap_positions(x, y, box, offset)
    pi, pj = candidate_pairs(x, y, s, box, offset, 0.0)
    return x, y, s, box, pi, pj


def expected_positive_modes(dofs: int, n_held: int, n_free: int = 0) -> int:
    """Positive modes of a mechanically stable packing of ``n_held`` non-rattlers:
    ``dofs N' - 2`` (the two global translations are zero modes) less ``n_free`` free
    rotations, each an exact zero mode (docs/model.md#mechanical-stability)."""
    return dofs * n_held - 2 - n_free


def dynamical_matrix(model, packing, rattler, offset: float = 0.0, mu=None,
                     kt_ratio=None) -> np.ndarray:
    """The matrix whose eigenmodes ``ModeAnalysis`` takes (module docstring), non-rattlers
    only, rows ``dofs * index + coordinate`` with ``index`` numbering them in particle order.

    For a model without a Hessian (CS) this is the full (non-symmetric) stiffness; ``mu``
    and ``kt_ratio`` default to the packing's.
    """
    from ..models import cs, disks, ga

    m = get_model(model)
    index = nonrattler_index(rattler)
    x, y, s, box, pi, pj = positions_and_pairs(packing, offset)
    if not m.hessian:
        mu = float(packing.mu if mu is None else mu)
        kt_ratio = float(getattr(packing, "kt_ratio", KT_RATIO) if kt_ratio is None
                         else kt_ratio)
        return cs.stiffness(x, y, s, box, offset, pi, pj, np.ascontiguousarray(packing.ut),
                            kt_ratio, mu, index)
    if m.asperities:
        th = np.ascontiguousarray(packing.theta, dtype=float)
        nasp = np.ascontiguousarray(packing.n_asperities, dtype=np.int64)
        return ga.hessian(x, y, th, s, np.ascontiguousarray(packing.rim_radius, dtype=float),
                          np.ascontiguousarray(packing.asperity_radius, dtype=float),
                          np.ascontiguousarray(packing.core_radius, dtype=float), nasp,
                          box, offset, pi, pj, index, ga.scratch_buffer(nasp))
    return disks.hessian(x, y, s, box, offset, pi, pj, index)


class ModeAnalysis:
    """Eigenmodes of one packing's non-rattlers and their character (module docstring).

    After ``compute``: ``eigenvalues`` ``(K,)`` ascending, ``omega`` ``(K,)``,
    ``vectors`` ``(K, K)`` unit eigenvectors in columns (rows ``dofs * index + coordinate``),
    ``positive`` ``(K,)`` bool, ``n_positive``, ``nonrattlers`` (particle indices, the order
    of ``index``), ``bond_i``, ``bond_j`` (contacting non-rattler pairs as indices into
    ``nonrattlers``), ``asymmetry`` (CS; 0 otherwise), and the arrays of ``mode_character``
    as attributes.
    """

    def __init__(self, eigen_tolerance: float = EIGEN_TOLERANCE):
        if not 0 < eigen_tolerance < 1:
            raise ValueError(f"eigen_tolerance must lie in (0, 1), got {eigen_tolerance!r}")
        self.eigen_tolerance = float(eigen_tolerance)

    def compute(self, model, packing, rattler, offset: float = 0.0, bonds=None):
        """Diagonalize; ``model``: a name or a ``models.Model``; ``bonds``: an
        ``analysis.BondTable`` of the packing (found when None)."""
        from .contacts import contact_bonds

        m = get_model(model)
        rattler = np.asarray(rattler, dtype=bool)
        matrix = dynamical_matrix(m, packing, rattler, offset)
        self.asymmetry = 0.0
        if not m.hessian:  # a stiffness: its symmetric part
            top = np.abs(matrix).max() if matrix.size else 0.0
            self.asymmetry = float(np.abs(matrix - matrix.T).max() / top) if top > 0 else 0.0
            matrix = 0.5 * (matrix + matrix.T)
        if bonds is None:
            bonds = contact_bonds(m, packing, offset=offset)
        index = nonrattler_index(rattler)
        kept = (index[bonds.i] >= 0) & (index[bonds.j] >= 0)
        self.model = m.name
        self.dofs = m.dofs
        self.nonrattlers = np.flatnonzero(~rattler)
        self.bond_i = index[bonds.i[kept]]
        self.bond_j = index[bonds.j[kept]]
        if matrix.shape[0]:
            self.eigenvalues, self.vectors = np.linalg.eigh(matrix)
        else:
            self.eigenvalues, self.vectors = np.zeros(0), np.zeros((0, 0))
        top = self.eigenvalues[-1] if self.eigenvalues.size else 0.0
        self.positive = self.eigenvalues > self.eigen_tolerance * top if top > 0 else \
            np.zeros(self.eigenvalues.size, bool)
        self.n_positive = int(self.positive.sum())
        self.omega = np.sqrt(np.clip(self.eigenvalues, 0.0, None))
        radius = np.asarray(packing.outer_radius, dtype=float)[self.nonrattlers]
        for name, values in mode_character(self.vectors, m.dofs, self.bond_i, self.bond_j,
                                           radius=radius,
                                           bond_weight=bonds.n_asperity_contacts[kept]
                                           ).items():
            setattr(self, name, values)
        return self

    def full_vectors(self, n_particles: int) -> np.ndarray:
        """Eigenvectors over every particle, shape ``(K, dofs * N)``: row ``j`` is mode ``j``
        with coordinate ``dofs * particle + (x, y[, u])``, zero on rattlers."""
        out = np.zeros((self.vectors.shape[1], self.dofs * n_particles))
        cols = (self.dofs * self.nonrattlers[:, None] + np.arange(self.dofs)).ravel()
        out[:, cols] = self.vectors.T
        return out


def density_of_states(omega: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """``D(omega)`` on bins ``[edges[k], edges[k+1])``: mode counts over bin widths, so that
    ``sum D * diff(edges)`` is the number of modes inside the bins. Shape ``(len(edges)-1,)``."""
    counts, _ = np.histogram(np.asarray(omega, dtype=float), bins=edges)
    return counts / np.diff(edges)


def cumulative_overlap(omega: np.ndarray, overlap: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """``Otilde`` at each upper bin edge: ``sum_{omega_j < e} O_j / sum_j O_j``.

    Shape ``(len(edges)-1,)``; NaN when every ``O_j`` is 0 or none is finite.
    """
    omega = np.asarray(omega, dtype=float)
    overlap = np.asarray(overlap, dtype=float)
    total = overlap.sum()
    if not (np.isfinite(total) and total > 0):
        return np.full(len(edges) - 1, math.nan)
    order = np.argsort(omega, kind="stable")
    cum = np.concatenate([[0.0], np.cumsum(overlap[order])])
    below = np.searchsorted(omega[order], edges[1:], side="left")
    return cum[below] / total
