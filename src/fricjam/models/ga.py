"""Geometrical-asperity (GA) model: energy, generalized forces, Hessian, contact table.

Disk ``i`` has a rim of radius ``R_i`` and ``n_i`` asperities of radius ``a_i`` centred at
``r_i + R_i (cos, sin)(theta_i + 2 pi k / n_i)``. Every interaction is a harmonic repulsion
between two points ``P_i`` and ``P_j`` (asperity-asperity, asperity-core, core-asperity)::

    V = k_ij / 2 * (d0 - |P_i - P_j|)**2   for |P_i - P_j| < d0,   k_ij = 1 / sigma_ij**2

with ``d0 = a_i + a_j`` (asperity-asperity), ``a_i + C_j`` or ``C_i + a_j`` (an asperity on
a core of radius ``C``: ``R``, ``R - a`` or none, ``particles.GA_CORES``; a disk with
``C = 0`` has no core) and ``sigma_ij = s_i + s_j``. Generalized coordinates are
``(x_i, y_i, u_i = s_i theta_i)``; the generalized rotational force is ``tau_i / s_i``.

For a pair at centre distance ``d`` only asperities of ``i`` within ``a_i + s_j`` of ``r_j``
can touch ``j``; they lie in the angular window ``|phi - alpha| < acos(c)`` with
``c = (d**2 + R_i**2 - (a_i + s_j)**2) / (2 d R_i)`` around the direction ``alpha`` of the
line of centres. Only those are visited: the window is scanned outwards from the asperity
nearest to ``alpha``, with asperity positions from a cos/sin table and the disks'
orientations computed once per evaluation (no trigonometry per asperity).

Relaxations use an asperity-level neighbour list instead, with the same energy and forces
to rounding. ``interaction_list`` searches the same windows widened by a skin once per
rebuild and lists each interaction by its two points, rows of a table of the distinct
points (an asperity or the core of a disk) the list uses: a point serves every interaction
it is in (at ``mu_eff = 1e-4``, ``Na = 32`` a contact lists about 100 interactions between
about 10 asperities of each disk). ``energy_forces_listed`` computes each point's lever arm
once per evaluation, then visits only the listed interactions. ``near_interactions``
filters a list down to the interactions within a narrower skin, a list of its own that a
relaxation evaluates instead and filters again, at about the cost of one evaluation, when
it could have missed one (``minimize``): few of a wide list's interactions overlap (one in
twelve at ``mu_eff = 1e-4``, ``Na = 32``, where all of a disk's asperities lie within ``R``
of its centre and ``d0 = 2a >> R``).
"""

import math
from typing import NamedTuple

import numpy as np

from .._numeric import jit, jit_inline
from ..geometry import minimum_image, pair_separation

# Columns of the per-pair interaction buffer filled by ``_pair_interactions``.
LIX, LIY, LJX, LJY, DX, DY, DIST, D0, KIND, KI, KJ = range(11)
# Two more columns hold the lever arms of the window asperities of j while a pair is
# filled; two more hold the table cos, sin(2 pi k / n) at row n (n - 1) / 2 + k.
WJX, WJY, TAB_COS, TAB_SIN = 11, 12, 13, 14
N_COLUMNS = 15
KIND_ASPERITY_ASPERITY, KIND_ASPERITY_CORE, KIND_CORE_ASPERITY = 0, 1, 2

TWO_PI = 2.0 * math.pi


class GAContacts(NamedTuple):
    """Contacting GA pairs, arrays of shape ``(M,)``: the disks ``i < j`` (int64), their
    asperity-level interactions by kind (``n_aa``, ``n_ac``, ``n_ca``, int64), the total
    force ``fx``, ``fy`` on ``j`` from ``i`` and ``overlap``, the sum of ``(d0 - r) /
    sigma_ij`` over the pair's interactions."""

    i: np.ndarray
    j: np.ndarray
    n_aa: np.ndarray
    n_ac: np.ndarray
    n_ca: np.ndarray
    fx: np.ndarray
    fy: np.ndarray
    overlap: np.ndarray


@jit
def scratch_buffer(n_asperities):
    """Buffer for the interactions of any pair of these particles, with the trig table."""
    nmax = 1
    for v in n_asperities:
        nmax = max(nmax, v)
    rows = max(nmax * nmax + 2 * nmax, nmax * (nmax + 1) // 2)
    buf = np.zeros((rows, N_COLUMNS))
    for n in range(1, nmax + 1):
        for k in range(n):
            buf[n * (n - 1) // 2 + k, TAB_COS] = math.cos(TWO_PI * k / n)
            buf[n * (n - 1) // 2 + k, TAB_SIN] = math.sin(TWO_PI * k / n)
    return buf


@jit
def orientations(th):
    """``cos(theta_i), sin(theta_i)``: computed once per evaluation, not once per pair."""
    return np.cos(th), np.sin(th)


@jit_inline
def _lever(k, n, rim, cth, sth, buf):
    """Lever arm ``R (cos, sin)(theta + 2 pi k / n)`` from the table, ``0 <= k < n``."""
    row = n * (n - 1) // 2 + k
    c = buf[row, TAB_COS]
    sn = buf[row, TAB_SIN]
    return rim * (cth * c - sth * sn), rim * (sth * c + cth * sn)


@jit_inline
def _nearest(angle, n):
    """Index in ``[0, n)`` of the asperity nearest to ``angle`` (relative to theta), in
    floating point: integer division is slow in this innermost loop."""
    k = math.floor(angle * n / TWO_PI + 0.5)
    k -= n * math.floor(k / n)
    return min(int(k), n - 1)


@jit_inline
def _wrap(k, n):
    """``k mod n`` for ``0 <= k < 2n``."""
    return k - n if k >= n else k


@jit_inline
def _window(k_near, n, rim, cth, sth, reach, px, py, buf):
    """Asperities of a disk whose centres lie within ``reach`` of the point ``(px, py)``
    (relative to the disk centre): ``(first index, count, lever arm of the first)``.

    They form a contiguous arc around the asperity ``k_near`` nearest to the point's
    direction (``0 <= k_near < n``), so the arc is scanned outwards from it. The first
    index is returned in ``[0, n)``.
    """
    reach2 = reach * reach
    lx, ly = _lever(k_near, n, rim, cth, sth, buf)
    if (lx - px) ** 2 + (ly - py) ** 2 >= reach2:
        return k_near, 0, lx, ly
    step = n * (n - 1) // 2 + 1
    c = buf[step, TAB_COS]
    sn = buf[step, TAB_SIN]
    count = 1
    k_lo = k_near
    lo_x, lo_y = lx, ly
    while count < n:  # downwards
        ax, ay = lo_x * c + lo_y * sn, lo_y * c - lo_x * sn
        if (ax - px) ** 2 + (ay - py) ** 2 >= reach2:
            break
        lo_x, lo_y = ax, ay
        k_lo = k_lo - 1 if k_lo > 0 else n - 1
        count += 1
    hx, hy = lx, ly
    while count < n:  # upwards
        hx, hy = hx * c - hy * sn, hy * c + hx * sn
        if (hx - px) ** 2 + (hy - py) ** 2 >= reach2:
            break
        count += 1
    return k_lo, count, lo_x, lo_y


def pair_interactions(i, j, x, y, th, s, rim, asp, core, nasp, box, offset=0.0) -> np.ndarray:
    """The overlapping asperity-level interactions of pair ``(i, j)``, one row each with
    the columns ``LIX ... KJ`` of the pair routine that the energy, the Hessian and the
    contact table share: lever arms of both points, ``P_i - P_j``, its length, ``d0``, the
    kind and the asperity indices (-1 for a core). Shape ``(m, N_COLUMNS)``; a copy."""
    cth, sth = orientations(th)
    buf = scratch_buffer(nasp)
    m = _pair_interactions(i, j, x, y, th, cth, sth, s, rim, asp, core, nasp, box, offset, buf,
                           0.0)
    return buf[:m].copy()


@jit_inline
def _pair_interactions(i, j, x, y, th, cth, sth, s, rim, asp, core, nasp, box, offset, buf,
                       skin):
    """Fill ``buf`` with the interactions of pair ``(i, j)`` whose points are closer than
    ``d0 + skin`` (``skin = 0``: the overlapping ones); return their count.

    ``cth, sth`` are ``orientations(th)``. Row: lever arms of both points (from their disk
    centres), ``P_i - P_j``, its length, the contact distance ``d0``, the kind, and the
    asperity indices (-1 for a core).
    """
    cdx, cdy = minimum_image(x[j] - x[i], y[j] - y[i], box, offset)
    d2 = cdx * cdx + cdy * cdy
    sig = s[i] + s[j] + skin
    if d2 >= sig * sig:
        return 0
    alpha = math.atan2(cdy, cdx)
    ni, nj = nasp[i], nasp[j]
    ki0, kin, lix, liy = _window(_nearest(alpha - th[i], ni), ni, rim[i], cth[i], sth[i],
                                 asp[i] + s[j] + skin, cdx, cdy, buf)
    kj0, kjn, ljx, ljy = _window(_nearest(alpha + math.pi - th[j], nj), nj, rim[j], cth[j],
                                 sth[j], asp[j] + s[i] + skin, -cdx, -cdy, buf)
    # lever arms of the window asperities of j, rotated by recurrence
    step = nj * (nj - 1) // 2 + 1
    step_c = buf[step, TAB_COS]
    step_s = buf[step, TAB_SIN]
    for b in range(kjn):
        buf[b, WJX] = ljx
        buf[b, WJY] = ljy
        ljx, ljy = ljx * step_c - ljy * step_s, ljy * step_c + ljx * step_s
    count = 0
    d0 = core[i] + asp[j]
    reach = d0 + skin
    for b in range(kjn if core[i] > 0.0 else 0):
        ljx = buf[b, WJX]
        ljy = buf[b, WJY]
        dx = -cdx - ljx
        dy = -cdy - ljy
        r2 = dx * dx + dy * dy
        if r2 < reach * reach:
            _store(buf, count, 0.0, 0.0, ljx, ljy, dx, dy, math.sqrt(r2), d0,
                   KIND_CORE_ASPERITY, -1, _wrap(kj0 + b, nj))
            count += 1
    step = ni * (ni - 1) // 2 + 1
    step_c = buf[step, TAB_COS]
    step_s = buf[step, TAB_SIN]
    for a in range(kin):
        kk = _wrap(ki0 + a, ni)
        # asperity of i on the core of j
        dx = lix - cdx
        dy = liy - cdy
        d0 = asp[i] + core[j]
        reach = d0 + skin
        r2 = dx * dx + dy * dy
        if core[j] > 0.0 and r2 < reach * reach:
            _store(buf, count, lix, liy, 0.0, 0.0, dx, dy, math.sqrt(r2), d0,
                   KIND_ASPERITY_CORE, kk, -1)
            count += 1
        d0 = asp[i] + asp[j]
        reach = d0 + skin
        for b in range(kjn):
            ljx = buf[b, WJX]
            ljy = buf[b, WJY]
            dx = lix - cdx - ljx
            dy = liy - cdy - ljy
            r2 = dx * dx + dy * dy
            if r2 < reach * reach:
                _store(buf, count, lix, liy, ljx, ljy, dx, dy, math.sqrt(r2), d0,
                       KIND_ASPERITY_ASPERITY, kk, _wrap(kj0 + b, nj))
                count += 1
        lix, liy = lix * step_c - liy * step_s, liy * step_c + lix * step_s
    return count


@jit_inline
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
def energy_forces(x, y, th, s, rim, asp, core, nasp, box, offset, pi, pj, fx, fy, fu, buf):
    """Total energy; fills generalized forces ``fx, fy, fu`` (shape ``(N,)``, overwritten).

    ``pi, pj`` are candidate pairs (see ``geometry.candidate_pairs``).
    """
    fx[:] = 0.0
    fy[:] = 0.0
    fu[:] = 0.0
    energy = 0.0
    cth, sth = orientations(th)
    for p in range(pi.shape[0]):
        i, j = pi[p], pj[p]
        m = _pair_interactions(i, j, x, y, th, cth, sth, s, rim, asp, core, nasp, box, offset,
                               buf, 0.0)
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
def interaction_list(x, y, th, s, rim, asp, core, nasp, box, offset, pi, pj, skin, buf,
                     canonical=False):
    """Asperity-level neighbour list: the interactions of the candidate pairs ``pi, pj``
    whose points are closer than ``d0 + skin``, each given by its two points, rows of a
    table of the points the list uses.

    A pair's interactions come in the order its asperity windows are scanned, from the
    lowest asperity of each window, which depends on the window's width and, for a window
    around the whole rim (``a >> R``), on where the line of centres points when the list is
    built; ``canonical`` orders them by their points instead (the core, then asperity 0 to
    ``n - 1`` of ``i``, the same on ``j`` within): then the sums of
    ``energy_forces_listed``, and so the relaxation's every bit, do not depend on the skin
    or on when the list was built.

    Returns ``(first, ends, point_first, asperity, direction)``. The interactions of pair
    ``p`` are rows ``first[p]:first[p + 1]`` (``first`` has shape ``(P + 1,)``) of ``ends``
    (shape ``(M, 2)``, int64): the table rows of the point on ``i`` and of the point on
    ``j``. The points of disk ``d`` are the table rows ``point_first[d]:point_first[d + 1]``
    (``point_first`` has shape ``(N + 1,)``), its core first, then its asperities in
    increasing order: ``asperity`` (shape ``(Q,)``, int64) is the asperity index ``k``, -1
    for the core (an interaction's kind is that of its points), and ``direction`` (shape
    ``(Q, 2)``) the body-frame direction ``(cos, sin)(2 pi k / n)`` (zero for the core). The
    list stays complete while no point has moved by more than ``skin / 2`` relative to
    another, counting the growth of ``d0`` (``minimize``).
    """
    npairs = pi.shape[0]
    n = x.shape[0]
    first = np.zeros(npairs + 1, np.int64)
    capacity = 4 * npairs + 16
    ends = np.empty((capacity, 2), np.int64)
    # every possible point has a slot: start[d] for the core of disk d, start[d] + 1 + k
    # for its asperity k; the interactions hold slots until the used ones are numbered
    start = np.zeros(n + 1, np.int64)
    for d in range(n):
        start[d + 1] = start[d] + nasp[d] + 1
    row_of = np.full(start[n], -1, np.int64)  # 0 once used, then the table row
    npoints = 0
    cth, sth = orientations(th)
    c = 0
    for p in range(npairs):
        i, j = pi[p], pj[p]
        m = _pair_interactions(i, j, x, y, th, cth, sth, s, rim, asp, core, nasp, box, offset,
                               buf, skin)
        if c + m > capacity:
            capacity = 2 * (c + m)
            ends2 = np.empty((capacity, 2), np.int64)
            ends2[:c] = ends[:c]
            ends = ends2
        for row in range(m):
            for side, d, column in ((0, i, KI), (1, j, KJ)):
                slot = start[d] + 1 + int(buf[row, column])
                ends[c, side] = slot
                if row_of[slot] < 0:
                    row_of[slot] = 0
                    npoints += 1
            c += 1
        if canonical and c - first[p] > 1:
            keys = ends[first[p]:c, 0] * start[n] + ends[first[p]:c, 1]
            ends[first[p]:c] = ends[first[p]:c][np.argsort(keys)]
        first[p + 1] = c
    point_first = np.zeros(n + 1, np.int64)
    asperity = np.empty(npoints, np.int64)
    direction = np.zeros((npoints, 2))
    q = 0
    for d in range(n):
        for k in range(-1, nasp[d]):
            slot = start[d] + 1 + k
            if row_of[slot] == 0:
                row_of[slot] = q
                asperity[q] = k
                if k >= 0:  # the core keeps its zero direction
                    table_row = nasp[d] * (nasp[d] - 1) // 2 + k
                    direction[q, 0] = buf[table_row, TAB_COS]
                    direction[q, 1] = buf[table_row, TAB_SIN]
                q += 1
        point_first[d + 1] = q
    ends = ends[:c].copy()
    for e in range(c):
        ends[e, 0] = row_of[ends[e, 0]]
        ends[e, 1] = row_of[ends[e, 1]]
    return first, ends, point_first, asperity, direction


@jit_inline
def _point_table(th, rim, asp, core, point_first, asperity, direction, pts):
    """Fill the flat view ``pts`` of a ``(Q, 3)`` table with each listed point's lever arm
    and radius (``energy_forces_listed``): once per point, not once per interaction, for a
    point serves many interactions; no trigonometry for a disk without listed points."""
    direction_flat = direction.reshape(-1)
    for d in range(th.shape[0]):
        if point_first[d] == point_first[d + 1]:
            continue
        cd = math.cos(th[d])
        sd = math.sin(th[d])
        rd = rim[d]
        ad = asp[d]
        core_d = core[d]
        for q in range(point_first[d], point_first[d + 1]):
            dc = direction_flat[2 * q]
            ds = direction_flat[2 * q + 1]
            pts[3 * q] = rd * (cd * dc - sd * ds)
            pts[3 * q + 1] = rd * (sd * dc + cd * ds)
            pts[3 * q + 2] = core_d if asperity[q] < 0 else ad


@jit
def near_interactions(x, y, th, rim, asp, core, box, offset, pi, pj, images, first, ends,
                      point_first, asperity, direction, points, skin):
    """The interactions of an ``interaction_list`` ``(first, ends, point_first, asperity,
    direction)`` whose points are now closer than ``d0 + skin``, as an interaction list of
    their own: the same pairs, the kept interactions in their order, the points they use
    renumbered in theirs. ``points`` (shape ``(Q, 3)``) receives the lever arms of the
    given list's points (``energy_forces_listed``); the pairs are in their periodic
    ``images``.

    A subset in the same order: over it ``energy_forces_listed`` adds the same overlapping
    interactions in the same order, so the same energy and forces bit for bit, while it is
    complete (no point has moved by more than ``skin / 2`` relative to another since).
    Filtering a list costs about one evaluation over it, against a window search per pair
    for ``interaction_list``: a relaxation can keep a wide list and evaluate a narrow one.
    """
    n = th.shape[0]
    npairs = pi.shape[0]
    pts = points.reshape(-1)
    _point_table(th, rim, asp, core, point_first, asperity, direction, pts)
    near_first = np.zeros(npairs + 1, np.int64)
    kept = np.empty(ends.shape[0], np.int64)
    used = np.zeros(asperity.shape[0], np.bool_)
    c_near = 0
    for p in range(npairs):
        if first[p] != first[p + 1]:
            i, j = pi[p], pj[p]
            cdx, cdy = pair_separation(x, y, i, j, images, p, box, offset)
            for c in range(first[p], first[p + 1]):
                a = ends[c, 0]
                b = ends[c, 1]
                dx = pts[3 * a] - cdx - pts[3 * b]
                dy = pts[3 * a + 1] - cdy - pts[3 * b + 1]
                reach = pts[3 * a + 2] + pts[3 * b + 2] + skin
                if dx * dx + dy * dy < reach * reach:
                    kept[c_near] = c
                    used[a] = True
                    used[b] = True
                    c_near += 1
        near_first[p + 1] = c_near
    row_of = np.full(asperity.shape[0], -1, np.int64)
    near_point_first = np.zeros(n + 1, np.int64)
    q_near = 0
    for d in range(n):
        for q in range(point_first[d], point_first[d + 1]):
            if used[q]:
                row_of[q] = q_near
                q_near += 1
        near_point_first[d + 1] = q_near
    near_asperity = np.empty(q_near, np.int64)
    near_direction = np.empty((q_near, 2))
    for q in range(asperity.shape[0]):
        if used[q]:
            near_asperity[row_of[q]] = asperity[q]
            near_direction[row_of[q], 0] = direction[q, 0]
            near_direction[row_of[q], 1] = direction[q, 1]
    near_ends = np.empty((c_near, 2), np.int64)
    for e in range(c_near):
        near_ends[e, 0] = row_of[ends[kept[e], 0]]
        near_ends[e, 1] = row_of[ends[kept[e], 1]]
    return near_first, near_ends, near_point_first, near_asperity, near_direction


@jit
def energy_forces_listed(x, y, th, s, rim, asp, core, box, offset, pi, pj, images, first,
                         ends, point_first, asperity, direction, fx, fy, fu, points):
    """``energy_forces`` over an ``interaction_list`` ``(first, ends, point_first,
    asperity, direction)``: the same energy and forces (to rounding) while the list is
    complete, without searching asperity windows; the pairs in their periodic images
    ``images`` (``geometry.pair_images``).

    ``points`` (shape ``(Q, 3)``) receives, for each listed point of disk ``d`` with
    direction ``(c, s)``, its lever arm ``R_d (cos(theta_d) c - sin(theta_d) s,
    sin(theta_d) c + cos(theta_d) s)`` and its radius (``a_d``; the core radius for the
    core), so that an interaction's ``d0`` is the sum of its points' radii.
    """
    # flat views: numba indexes a 2-D array through its run-time strides, which made this
    # kernel 10 to 15% slower at mu_eff = 1e-4, Na = 32
    ends_flat = ends.reshape(-1)
    pts = points.reshape(-1)
    fx[:] = 0.0
    fy[:] = 0.0
    fu[:] = 0.0
    energy = 0.0
    _point_table(th, rim, asp, core, point_first, asperity, direction, pts)
    for p in range(pi.shape[0]):
        if first[p] == first[p + 1]:
            continue
        i, j = pi[p], pj[p]
        cdx, cdy = pair_separation(x, y, i, j, images, p, box, offset)
        sig = s[i] + s[j]
        k = 1.0 / (sig * sig)
        for c in range(first[p], first[p + 1]):
            a = 3 * ends_flat[2 * c]
            b = 3 * ends_flat[2 * c + 1]
            lix = pts[a]
            liy = pts[a + 1]
            ljx = pts[b]
            ljy = pts[b + 1]
            d0 = pts[a + 2] + pts[b + 2]
            dx = lix - cdx - ljx
            dy = liy - cdy - ljy
            r2 = dx * dx + dy * dy
            if r2 >= d0 * d0:
                continue
            r = math.sqrt(r2)
            gap = d0 - r
            energy += 0.5 * k * gap * gap
            mag = k * gap / r
            ffx = mag * dx
            ffy = mag * dy
            fx[i] += ffx
            fy[i] += ffy
            fx[j] -= ffx
            fy[j] -= ffy
            fu[i] += (lix * ffy - liy * ffx) / s[i]
            fu[j] -= (ljx * ffy - ljy * ffx) / s[j]
    return energy


@jit
def hessian(x, y, th, s, rim, asp, core, nasp, box, offset, pi, pj, index, buf):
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
    cth, sth = orientations(th)
    for p in range(pi.shape[0]):
        i, j = pi[p], pj[p]
        if index[i] < 0 or index[j] < 0:
            continue
        m = _pair_interactions(i, j, x, y, th, cth, sth, s, rim, asp, core, nasp, box, offset,
                               buf, 0.0)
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
def contact_table(x, y, th, s, rim, asp, core, nasp, box, offset, pi, pj, buf):
    """The ``GAContacts`` of the contacting pairs among the candidates ``pi``, ``pj``."""
    npairs = pi.shape[0]
    ci = np.empty(npairs, np.int64)
    cj = np.empty(npairs, np.int64)
    counts = np.zeros((npairs, 3), np.int64)
    force = np.zeros((npairs, 2))
    overlap = np.zeros(npairs)
    c = 0
    cth, sth = orientations(th)
    for p in range(npairs):
        i, j = pi[p], pj[p]
        m = _pair_interactions(i, j, x, y, th, cth, sth, s, rim, asp, core, nasp, box, offset,
                               buf, 0.0)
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
    return GAContacts(ci[:c].copy(), cj[:c].copy(), counts[:c, 0].copy(),
                      counts[:c, 1].copy(), counts[:c, 2].copy(), force[:c, 0].copy(),
                      force[:c, 1].copy(), overlap[:c].copy())
