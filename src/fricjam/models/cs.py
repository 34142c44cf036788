"""Cundall-Strack (CS) model: smooth disks, linear normal spring, tangential spring.

For a pair ``i < j`` with ``n`` the unit vector from ``i`` to ``j`` and ``t = (-n_y, n_x)``:

- normal force on ``j``: ``f_n n`` with ``f_n = k_n (sigma_ij - r_ij)``, ``k_n = 1/sigma_ij**2``;
- tangential: ``u_t`` (a scalar along ``t``; in 2D that keeps it in the tangent plane) grows by
  the relative tangential displacement of the contact points,
  ``((dr_i - dr_j) . t + du_i + du_j)`` with ``du = s dtheta``; the force on ``j`` is
  ``+k_t u_t t`` and on ``i`` is ``-k_t u_t t``; both disks feel torque ``-s k_t u_t``;
- Coulomb: if ``k_t |u_t| > mu f_n`` then ``u_t`` is rescaled to ``|k_t u_t| = mu f_n``
  (the contact slides);
- ``u_t = 0`` when the pair does not overlap.

Energy: ``sum k_n/2 (sigma - r)**2 + k_t/2 u_t**2``. The history ``ut`` is a dense
``(N, N)`` array read at ``[i, j]`` with ``i < j``; growing or shrinking the disks leaves it
unchanged.
"""

import math
from typing import NamedTuple

import numpy as np

from .._numeric import jit, jit_inline
from ..geometry import pair_separation
from .disks import add_pair_block, pair_geometry


class CSContacts(NamedTuple):
    """Overlapping CS pairs, arrays of shape ``(M,)``: the disks ``i < j`` (int64), the
    force on ``j`` along ``n`` and ``t`` (``f_n``, ``f_t``), the history ``u_t``, whether
    the contact slides (``k_t |u_t| = mu f_n`` to 1e-9) and the relative overlap
    ``(sigma_ij - r_ij) / sigma_ij``."""

    i: np.ndarray
    j: np.ndarray
    f_n: np.ndarray
    f_t: np.ndarray
    u_t: np.ndarray
    sliding: np.ndarray
    overlap: np.ndarray


@jit_inline
def _contact_frame(dx, dy, r, sig, kt_ratio):
    """A contact's normal ``n`` (along ``r_j - r_i = (dx, dy)``, ``|r| = r``), tangent
    ``t = (-n_y, n_x)``, springs ``k_n = 1 / sigma**2`` and ``k_t = kt_ratio k_n`` and
    normal force ``f_n = k_n (sigma - r)``: ``(nx, ny, tx, ty, kn, kt, fn)``."""
    nx, ny = dx / r, dy / r
    kn = 1.0 / (sig * sig)
    return nx, ny, -ny, nx, kn, kt_ratio * kn, kn * (sig - r)


@jit
def energy_forces(x, y, s, box, offset, pi, pj, images, ut, kt_ratio, mu, fx, fy, fu,
                  ddx, ddy, ddu, update):
    """Total energy; fills generalized forces over the candidate pairs ``pi, pj`` in their
    periodic images ``images`` (``geometry.pair_images``). With ``update``, first advance
    ``ut``.

    ``ddx, ddy, ddu`` are the displacements of the step just taken (used only with
    ``update``); the history is capped by Coulomb and reset on open contacts either way.
    """
    fx[:] = 0.0
    fy[:] = 0.0
    fu[:] = 0.0
    energy = 0.0
    for p in range(pi.shape[0]):
        i, j = pi[p], pj[p]
        dx, dy = pair_separation(x, y, i, j, images, p, box, offset)
        sig = s[i] + s[j]
        r2 = dx * dx + dy * dy
        if r2 >= sig * sig:
            ut[i, j] = 0.0
            continue
        r = math.sqrt(r2)
        nx, ny, tx, ty, kn, kt, fn = _contact_frame(dx, dy, r, sig, kt_ratio)
        u = ut[i, j]
        if update:
            u += (ddx[i] - ddx[j]) * tx + (ddy[i] - ddy[j]) * ty + ddu[i] + ddu[j]
        cap = mu * fn / kt
        if u > cap:
            u = cap
        elif u < -cap:
            u = -cap
        ut[i, j] = u
        ft = kt * u
        energy += 0.5 * kn * (sig - r) ** 2 + 0.5 * kt * u * u
        fjx = fn * nx + ft * tx
        fjy = fn * ny + ft * ty
        fx[i] -= fjx
        fy[i] -= fjy
        fx[j] += fjx
        fy[j] += fjy
        fu[i] -= ft
        fu[j] -= ft
    return energy


@jit
def forget_unlisted(ut, pi, pj):
    """Zero the history of every pair outside the new pair list ``pi, pj``: a pair that left
    the list without being seen open (a step longer than the skin) has opened."""
    kept = np.empty(pi.shape[0])
    for p in range(pi.shape[0]):
        kept[p] = ut[pi[p], pj[p]]
    ut[:, :] = 0.0
    for p in range(pi.shape[0]):
        ut[pi[p], pj[p]] = kept[p]


@jit
def contact_table(x, y, s, box, offset, pi, pj, ut, kt_ratio, mu):
    """The ``CSContacts`` of the overlapping pairs among the candidates ``pi``, ``pj``."""
    npairs = pi.shape[0]
    ci = np.empty(npairs, np.int64)
    cj = np.empty(npairs, np.int64)
    fn_out = np.empty(npairs)
    ft_out = np.empty(npairs)
    u_out = np.empty(npairs)
    sliding = np.zeros(npairs, np.bool_)
    overlap = np.empty(npairs)
    c = 0
    for p in range(npairs):
        i, j = pi[p], pj[p]
        dx, dy, sig, r2 = pair_geometry(x, y, s, i, j, box, offset)
        if r2 >= sig * sig:
            continue
        r = math.sqrt(r2)
        kn = 1.0 / (sig * sig)
        fn = kn * (sig - r)
        ft = kt_ratio * kn * ut[i, j]
        ci[c] = i
        cj[c] = j
        fn_out[c] = fn
        ft_out[c] = ft
        u_out[c] = ut[i, j]
        sliding[c] = abs(ft) >= mu * fn * (1.0 - 1e-9)
        overlap[c] = (sig - r) / sig
        c += 1
    return CSContacts(ci[:c].copy(), cj[:c].copy(), fn_out[:c].copy(), ft_out[:c].copy(),
                      u_out[:c].copy(), sliding[:c].copy(), overlap[:c].copy())


@jit
def stiffness(x, y, s, box, offset, pi, pj, ut, kt_ratio, mu, index):
    """Stiffness matrix ``K = -dF/dq`` at the stored history, over ``index[i] >= 0``.

    Rows ``3*index[i] + (0, 1, 2)`` are ``(x_i, y_i, u_i = s_i theta_i)``; shape
    ``(3M, 3M)``. ``F`` are the generalized forces of ``energy_forces`` when the history
    advances with the displacement (``update``), so a sticking contact contributes, with
    ``d = r_j - r_i``, ``r = |d|``, ``A = k_n n n^T + (k_t - f_n/r) t t^T + (f_t/r) n t^T``:
    ``K[j, j] = K[i, i] = A`` and ``K[i, j] = K[j, i] = -A`` on the translations, and the
    tangential spring couples rotations: ``K[(i|j)_xy, u_i] = K[(i|j)_xy, u_j] = -/+ k_t t``,
    ``K[u_(i|j), (i|j)_xy] = -/+ k_t t^T``, ``K[u_a, u_b] = k_t`` (``a, b`` in ``i, j``).
    A sliding contact (``k_t |u_t| = mu f_n`` to 1e-9) slips: the normal spring only,
    ``A = k_n n n^T - (f_n/r) t t^T``. The ``(f_t/r) n t^T`` term, the rotation of the
    tangential force with the contact, makes ``K`` slightly non-symmetric.
    """
    m_kept = 0
    for v in index:
        if v >= 0:
            m_kept += 1
    K = np.zeros((3 * m_kept, 3 * m_kept))
    block = np.empty((2, 2))
    for p in range(pi.shape[0]):
        i, j = pi[p], pj[p]
        if index[i] < 0 or index[j] < 0:
            continue
        dx, dy, sig, r2 = pair_geometry(x, y, s, i, j, box, offset)
        if r2 >= sig * sig:
            continue
        r = math.sqrt(r2)
        nx, ny, tx, ty, kn, kt, fn = _contact_frame(dx, dy, r, sig, kt_ratio)
        ft = kt * ut[i, j]
        sliding = abs(ft) >= mu * fn * (1.0 - 1e-9)
        ktt = -fn / r if sliding else kt - fn / r
        twist = 0.0 if sliding else ft / r
        block[0, 0] = kn * nx * nx + ktt * tx * tx + twist * nx * tx
        block[0, 1] = kn * nx * ny + ktt * tx * ty + twist * nx * ty
        block[1, 0] = kn * ny * nx + ktt * ty * tx + twist * ny * tx
        block[1, 1] = kn * ny * ny + ktt * ty * ty + twist * ny * ty
        a, b = 3 * index[i], 3 * index[j]
        add_pair_block(K, a, b, block)
        if sliding:
            continue
        t = (tx, ty)
        for u in range(2):
            for rot in (a + 2, b + 2):
                K[a + u, rot] += kt * t[u]
                K[b + u, rot] -= kt * t[u]
                K[rot, a + u] += kt * t[u]
                K[rot, b + u] -= kt * t[u]
        for ra in (a + 2, b + 2):
            for rb in (a + 2, b + 2):
                K[ra, rb] += kt
    return K
