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

import numpy as np

from .._numeric import jit
from ..geometry import minimum_image


@jit
def energy_forces(x, y, s, box, offset, pi, pj, ut, kt_ratio, mu, fx, fy, fu,
                  ddx, ddy, ddu, update):
    """Total energy; fills generalized forces. With ``update``, first advance ``ut``.

    ``ddx, ddy, ddu`` are the displacements of the step just taken (used only with
    ``update``); the history is capped by Coulomb and reset on open contacts either way.
    """
    fx[:] = 0.0
    fy[:] = 0.0
    fu[:] = 0.0
    energy = 0.0
    for p in range(pi.shape[0]):
        i, j = pi[p], pj[p]
        dx, dy = minimum_image(x[j] - x[i], y[j] - y[i], box, offset)
        sig = s[i] + s[j]
        r2 = dx * dx + dy * dy
        if r2 >= sig * sig:
            ut[i, j] = 0.0
            continue
        r = math.sqrt(r2)
        nx, ny = dx / r, dy / r
        tx, ty = -ny, nx
        kn = 1.0 / (sig * sig)
        kt = kt_ratio * kn
        fn = kn * (sig - r)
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
def contact_table(x, y, s, box, offset, pi, pj, ut, kt_ratio, mu):
    """Per overlapping pair: ``i, j``, ``f_n``, ``f_t`` (force on ``j`` along ``n``, ``t``),
    ``u_t``, a sliding flag (``k_t |u_t| = mu f_n`` to 1e-9) and the relative overlap."""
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
        dx, dy = minimum_image(x[j] - x[i], y[j] - y[i], box, offset)
        sig = s[i] + s[j]
        r2 = dx * dx + dy * dy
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
    return (ci[:c].copy(), cj[:c].copy(), fn_out[:c].copy(), ft_out[:c].copy(),
            u_out[:c].copy(), sliding[:c].copy(), overlap[:c].copy())
