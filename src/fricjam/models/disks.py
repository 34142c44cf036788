"""Frictionless smooth disks: ``V = 1/(2 sigma_ij**2) (sigma_ij - r_ij)**2`` for overlaps.

The ``mu = 0`` reference. Only translations carry forces; ``fu`` is zero.
"""

import math
from typing import NamedTuple

import numpy as np

from .._numeric import jit, jit_inline
from ..geometry import minimum_image, pair_separation


class DiskContacts(NamedTuple):
    """Overlapping pairs of smooth disks, arrays of shape ``(M,)``: the disks ``i < j``
    (int64), the force ``fx``, ``fy`` on ``j`` from ``i`` and the relative overlap
    ``(sigma_ij - r_ij) / sigma_ij``."""

    i: np.ndarray
    j: np.ndarray
    fx: np.ndarray
    fy: np.ndarray
    overlap: np.ndarray


@jit_inline
def pair_geometry(x, y, s, i, j, box, offset):
    """``(dx, dy, sigma_ij, r**2)`` of the pair ``i, j`` of smooth disks (outer radii ``s``)
    by the minimum image ``r_j - r_i``; they overlap when ``r**2 < sigma_ij**2``."""
    dx, dy = minimum_image(x[j] - x[i], y[j] - y[i], box, offset)
    sig = s[i] + s[j]
    return dx, dy, sig, dx * dx + dy * dy


@jit_inline
def add_pair_block(matrix, a, b, block):
    """Add a pair's 2x2 translational block: ``+block`` on the diagonal blocks at rows
    ``a`` and ``b``, ``-block`` on the two off-diagonal ones."""
    for u in range(2):
        for v in range(2):
            matrix[a + u, a + v] += block[u, v]
            matrix[b + u, b + v] += block[u, v]
            matrix[a + u, b + v] -= block[u, v]
            matrix[b + u, a + v] -= block[u, v]


@jit
def energy_forces(x, y, s, box, offset, pi, pj, images, fx, fy, fu):
    """Total energy; fills forces ``fx, fy`` (``fu`` set to zero), shapes ``(N,)``, over the
    candidate pairs ``pi, pj`` in their periodic images ``images``
    (``geometry.pair_images``)."""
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
            continue
        r = math.sqrt(r2)
        gap = sig - r
        k = 1.0 / (sig * sig)
        energy += 0.5 * k * gap * gap
        mag = k * gap / r
        fx[i] -= mag * dx
        fy[i] -= mag * dy
        fx[j] += mag * dx
        fy[j] += mag * dy
    return energy


@jit
def hessian(x, y, s, box, offset, pi, pj, index):
    """Dense Hessian over the translations of particles with ``index[i] >= 0``.

    Rows ``2*index[i] + (0, 1)`` are ``(x_i, y_i)``; shape ``(2M, 2M)``.
    """
    m_kept = 0
    for v in index:
        if v >= 0:
            m_kept += 1
    hess = np.zeros((2 * m_kept, 2 * m_kept))
    for p in range(pi.shape[0]):
        i, j = pi[p], pj[p]
        if index[i] < 0 or index[j] < 0:
            continue
        dx, dy, sig, r2 = pair_geometry(x, y, s, i, j, box, offset)
        if r2 >= sig * sig:
            continue
        r = math.sqrt(r2)
        k = 1.0 / (sig * sig)
        nx, ny = dx / r, dy / r
        t = (sig - r) / r
        block = np.empty((2, 2))
        block[0, 0] = k * (nx * nx - t * (1.0 - nx * nx))
        block[1, 1] = k * (ny * ny - t * (1.0 - ny * ny))
        block[0, 1] = k * (nx * ny + t * nx * ny)
        block[1, 0] = block[0, 1]
        add_pair_block(hess, 2 * index[i], 2 * index[j], block)
    return hess


@jit
def contact_table(x, y, s, box, offset, pi, pj):
    """The ``DiskContacts`` of the overlapping pairs among the candidates ``pi``, ``pj``."""
    npairs = pi.shape[0]
    ci = np.empty(npairs, np.int64)
    cj = np.empty(npairs, np.int64)
    fxj = np.empty(npairs)
    fyj = np.empty(npairs)
    overlap = np.empty(npairs)
    c = 0
    for p in range(npairs):
        i, j = pi[p], pj[p]
        dx, dy, sig, r2 = pair_geometry(x, y, s, i, j, box, offset)
        if r2 >= sig * sig:
            continue
        r = math.sqrt(r2)
        mag = (sig - r) / (sig * sig * r)
        ci[c] = i
        cj[c] = j
        fxj[c] = mag * dx
        fyj[c] = mag * dy
        overlap[c] = (sig - r) / sig
        c += 1
    return DiskContacts(ci[:c].copy(), cj[:c].copy(), fxj[:c].copy(), fyj[:c].copy(),
                        overlap[:c].copy())
