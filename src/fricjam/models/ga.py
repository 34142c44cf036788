"""Geometrical-asperity (GA) model: energy, generalized forces, Hessian, contact table.

Disk ``i`` has a core of radius ``R_i`` and ``n_i`` asperities of radius ``a_i`` centred at
``r_i + R_i (cos, sin)(theta_i + 2 pi k / n_i)``. Every interaction is a harmonic repulsion
between two points ``P_i`` and ``P_j`` (asperity-asperity, asperity-core, core-asperity)::

    V = k_ij / 2 * (d0 - |P_i - P_j|)**2   for |P_i - P_j| < d0,   k_ij = 1 / sigma_ij**2

with ``d0 = a_i + a_j`` (asperity-asperity), ``a_i + R_j`` or ``R_i + a_j`` (with a core) and
``sigma_ij = s_i + s_j``. Generalized coordinates are ``(x_i, y_i, u_i = s_i theta_i)``;
the generalized rotational force is ``tau_i / s_i``.

For a pair at centre distance ``d`` only asperities of ``i`` within ``a_i + s_j`` of ``r_j``
can touch ``j``; they lie in the angular window ``|phi - alpha| < acos(c)`` with
``c = (d**2 + R_i**2 - (a_i + s_j)**2) / (2 d R_i)`` around the direction ``alpha`` of the
line of centres. Only those are visited.
"""

import math

import numpy as np

from .._numeric import jit
from ..geometry import minimum_image

# Columns of the per-pair interaction buffer filled by ``_pair_interactions``.
LIX, LIY, LJX, LJY, DX, DY, DIST, D0, KIND, KI, KJ = range(11)
# two more columns hold the lever arms of the window asperities of j while a pair is filled
WJX, WJY = 11, 12
N_COLUMNS = 13
KIND_ASPERITY_ASPERITY, KIND_ASPERITY_CORE, KIND_CORE_ASPERITY = 0, 1, 2

TWO_PI = 2.0 * math.pi


@jit
def _window(theta, n, rim, reach, d, alpha):
    """First asperity index and count of asperities of a disk within ``reach`` of a point.

    The point lies at distance ``d`` in direction ``alpha`` from the disk centre.
    """
    c = (d * d + rim * rim - reach * reach) / (2.0 * d * rim)
    if c <= -1.0:
        return 0, n
    if c >= 1.0:
        return 0, 0
    half = math.acos(c)
    scale = n / TWO_PI
    k_lo = math.ceil((alpha - half - theta) * scale)
    k_hi = math.floor((alpha + half - theta) * scale)
    return k_lo, min(k_hi - k_lo + 1, n)


@jit
def scratch_buffer(n_asperities):
    """Buffer large enough for every interaction of any pair of these particles."""
    nmax = 1
    for v in n_asperities:
        nmax = max(nmax, v)
    return np.empty((nmax * nmax + 2 * nmax, N_COLUMNS))


@jit
def _pair_interactions(i, j, x, y, th, s, rim, asp, nasp, box, offset, buf):
    """Fill ``buf`` with the overlapping interactions of pair ``(i, j)``; return their count.

    Row: lever arms of both points (from their disk centres), ``P_i - P_j``, its length,
    the contact distance ``d0``, the kind, and the asperity indices (-1 for a core).
    """
    cdx, cdy = minimum_image(x[j] - x[i], y[j] - y[i], box, offset)
    d2 = cdx * cdx + cdy * cdy
    sig = s[i] + s[j]
    if d2 >= sig * sig:
        return 0
    d = math.sqrt(d2)
    alpha = math.atan2(cdy, cdx)
    ni, nj = nasp[i], nasp[j]
    ki0, kin = _window(th[i], ni, rim[i], asp[i] + s[j], d, alpha)
    kj0, kjn = _window(th[j], nj, rim[j], asp[j] + s[i], d, alpha + math.pi)
    # Lever arms of the window asperities of j (rotated by recurrence: no trig per asperity).
    step_c = math.cos(TWO_PI / nj)
    step_s = math.sin(TWO_PI / nj)
    psi = th[j] + TWO_PI * kj0 / nj
    cj = rim[j] * math.cos(psi)
    sj = rim[j] * math.sin(psi)
    for b in range(kjn):
        buf[b, WJX] = cj
        buf[b, WJY] = sj
        cj, sj = cj * step_c - sj * step_s, sj * step_c + cj * step_s
    count = 0
    d0 = rim[i] + asp[j]
    for b in range(kjn):
        ljx = buf[b, WJX]
        ljy = buf[b, WJY]
        dx = -cdx - ljx
        dy = -cdy - ljy
        r2 = dx * dx + dy * dy
        if r2 < d0 * d0:
            _store(buf, count, 0.0, 0.0, ljx, ljy, dx, dy, math.sqrt(r2), d0,
                   KIND_CORE_ASPERITY, -1, (kj0 + b) % nj)
            count += 1
    step_c = math.cos(TWO_PI / ni)
    step_s = math.sin(TWO_PI / ni)
    phi = th[i] + TWO_PI * ki0 / ni
    lix = rim[i] * math.cos(phi)
    liy = rim[i] * math.sin(phi)
    for a in range(kin):
        kk = (ki0 + a) % ni
        # asperity of i on the core of j
        dx = lix - cdx
        dy = liy - cdy
        d0 = asp[i] + rim[j]
        r2 = dx * dx + dy * dy
        if r2 < d0 * d0:
            _store(buf, count, lix, liy, 0.0, 0.0, dx, dy, math.sqrt(r2), d0,
                   KIND_ASPERITY_CORE, kk, -1)
            count += 1
        d0 = asp[i] + asp[j]
        for b in range(kjn):
            ljx = buf[b, WJX]
            ljy = buf[b, WJY]
            dx = lix - cdx - ljx
            dy = liy - cdy - ljy
            r2 = dx * dx + dy * dy
            if r2 < d0 * d0:
                _store(buf, count, lix, liy, ljx, ljy, dx, dy, math.sqrt(r2), d0,
                       KIND_ASPERITY_ASPERITY, kk, (kj0 + b) % nj)
                count += 1
        lix, liy = lix * step_c - liy * step_s, liy * step_c + lix * step_s
    return count


@jit
def _store(buf, row, lix, liy, ljx, ljy, dx, dy, dist, d0, kind, ki, kj):
    buf[row, LIX] = lix
    buf[row, LIY] = liy
    buf[row, LJX] = ljx
    buf[row, LJY] = ljy
    buf[row, DX] = dx
    buf[row, DY] = dy
    buf[row, DIST] = dist
    buf[row, D0] = d0
    buf[row, KIND] = kind
    buf[row, KI] = ki
    buf[row, KJ] = kj


@jit
def energy_forces(x, y, th, s, rim, asp, nasp, box, offset, pi, pj, fx, fy, fu, buf):
    """Total energy; fills generalized forces ``fx, fy, fu`` (shape ``(N,)``, overwritten).

    ``pi, pj`` are candidate pairs (see ``geometry.candidate_pairs``).
    """
    fx[:] = 0.0
    fy[:] = 0.0
    fu[:] = 0.0
    energy = 0.0
    for p in range(pi.shape[0]):
        i, j = pi[p], pj[p]
        m = _pair_interactions(i, j, x, y, th, s, rim, asp, nasp, box, offset, buf)
        if m == 0:
            continue
        sig = s[i] + s[j]
        k = 1.0 / (sig * sig)
        for row in range(m):
            r = buf[row, DIST]
            gap = buf[row, D0] - r
            energy += 0.5 * k * gap * gap
            mag = k * gap / r
            ffx = mag * buf[row, DX]
            ffy = mag * buf[row, DY]
            fx[i] += ffx
            fy[i] += ffy
            fx[j] -= ffx
            fy[j] -= ffy
            fu[i] += (buf[row, LIX] * ffy - buf[row, LIY] * ffx) / s[i]
            fu[j] -= (buf[row, LJX] * ffy - buf[row, LJY] * ffx) / s[j]
    return energy


@jit
def hessian(x, y, th, s, rim, asp, nasp, box, offset, pi, pj, index, buf):
    """Dense Hessian ``d2V/dq dq`` over the particles with ``index[i] >= 0``.

    Coordinates of particle ``i`` are rows ``3*index[i] + (0, 1, 2)`` for ``(x, y, u)``.
    Returns an array of shape ``(3M, 3M)``, ``M = count of index >= 0``.
    """
    m_kept = 0
    for v in index:
        if v >= 0:
            m_kept += 1
    hess = np.zeros((3 * m_kept, 3 * m_kept))
    jac = np.zeros((2, 6))
    for p in range(pi.shape[0]):
        i, j = pi[p], pj[p]
        if index[i] < 0 or index[j] < 0:
            continue
        m = _pair_interactions(i, j, x, y, th, s, rim, asp, nasp, box, offset, buf)
        if m == 0:
            continue
        sig = s[i] + s[j]
        k = 1.0 / (sig * sig)
        dofs = (3 * index[i], 3 * index[i] + 1, 3 * index[i] + 2,
                3 * index[j], 3 * index[j] + 1, 3 * index[j] + 2)
        for row in range(m):
            r = buf[row, DIST]
            gap = buf[row, D0] - r
            nx = buf[row, DX] / r
            ny = buf[row, DY] / r
            t = gap / r
            hxx = k * (nx * nx - t * (1.0 - nx * nx))
            hyy = k * (ny * ny - t * (1.0 - ny * ny))
            hxy = k * (nx * ny + t * nx * ny)
            # dDelta/dq for q = (x_i, y_i, u_i, x_j, y_j, u_j)
            jac[0, 0] = 1.0
            jac[1, 1] = 1.0
            jac[0, 2] = -buf[row, LIY] / s[i]
            jac[1, 2] = buf[row, LIX] / s[i]
            jac[0, 3] = -1.0
            jac[1, 4] = -1.0
            jac[0, 5] = buf[row, LJY] / s[j]
            jac[1, 5] = -buf[row, LJX] / s[j]
            gx = -k * gap * nx
            gy = -k * gap * ny
            for a in range(6):
                ha0 = hxx * jac[0, a] + hxy * jac[1, a]
                ha1 = hxy * jac[0, a] + hyy * jac[1, a]
                for b in range(6):
                    hess[dofs[a], dofs[b]] += ha0 * jac[0, b] + ha1 * jac[1, b]
            # second derivatives of the lever arms with respect to rotation
            hess[dofs[2], dofs[2]] -= (gx * buf[row, LIX] + gy * buf[row, LIY]) / (s[i] * s[i])
            hess[dofs[5], dofs[5]] += (gx * buf[row, LJX] + gy * buf[row, LJY]) / (s[j] * s[j])
    return hess


@jit
def contact_table(x, y, th, s, rim, asp, nasp, box, offset, pi, pj, buf):
    """Per contacting pair: ``i, j``, interaction counts by kind and the total force on ``j``.

    Returns ``(ci, cj, n_aa, n_ac, n_ca, fx, fy, overlap_sum)`` where
    ``fx, fy`` is the total force exerted by ``i`` on ``j`` and ``overlap_sum`` sums
    ``(d0 - r) / sigma_ij`` over the pair's interactions.
    """
    npairs = pi.shape[0]
    ci = np.empty(npairs, np.int64)
    cj = np.empty(npairs, np.int64)
    counts = np.zeros((npairs, 3), np.int64)
    force = np.zeros((npairs, 2))
    overlap = np.zeros(npairs)
    c = 0
    for p in range(npairs):
        i, j = pi[p], pj[p]
        m = _pair_interactions(i, j, x, y, th, s, rim, asp, nasp, box, offset, buf)
        if m == 0:
            continue
        sig = s[i] + s[j]
        k = 1.0 / (sig * sig)
        ci[c] = i
        cj[c] = j
        for row in range(m):
            r = buf[row, DIST]
            gap = buf[row, D0] - r
            counts[c, int(buf[row, KIND])] += 1
            force[c, 0] -= k * gap * buf[row, DX] / r
            force[c, 1] -= k * gap * buf[row, DY] / r
            overlap[c] += gap / sig
        c += 1
    return (ci[:c].copy(), cj[:c].copy(), counts[:c, 0].copy(), counts[:c, 1].copy(),
            counts[:c, 2].copy(), force[:c, 0].copy(), force[:c, 1].copy(), overlap[:c].copy())
