"""Slow, plain reference implementations of the physics in docs/model.md, for the tests.

Nothing here imports from ``fricjam``: every formula is written out again from
docs/model.md, as literally as possible and without the shortcuts of the kernels (no
angular windows, no cell lists, images found by brute force).

Lees-Edwards convention (docs/model.md#units-and-symbols, geometry.py): the periodic image
of a point ``(x, y)`` labelled ``(m, n)`` sits at ``(x + n L + m delta, y + m L)``; images
above the box (``m = 1``) are shifted by ``+delta`` in x.
"""

import itertools
import math

import numpy as np

IMAGE_RANGE = range(-2, 3)


# ---------------------------------------------------------------------------------------
# Geometry
# ---------------------------------------------------------------------------------------


def images(dx, dy, box, offset, span=IMAGE_RANGE):
    """All periodic images ``(dx + n L + m delta, dy + m L)`` of a separation vector."""
    for m, n in itertools.product(span, span):
        yield dx + n * box + m * offset, dy + m * box


def nearest_image(dx, dy, box, offset):
    """The image of ``(dx, dy)`` of smallest length, by brute force over 5 x 5 images."""
    best = None
    for ex, ey in images(dx, dy, box, offset):
        r2 = ex * ex + ey * ey
        if best is None or r2 < best[0]:
            best = (r2, ex, ey)
    return best[1], best[2]


def pairs_brute(x, y, s, box, offset, skin):
    """Set of pairs ``i < j`` having an image closer than ``s_i + s_j + skin``."""
    out = set()
    n = len(x)
    for i in range(n - 1):
        for j in range(i + 1, n):
            cut = s[i] + s[j] + skin
            dx, dy = nearest_image(x[j] - x[i], y[j] - y[i], box, offset)
            if math.hypot(dx, dy) < cut:
                out.add((i, j))
    return out


def nearest_image_array(dx, dy, box, offset):
    """Vectorized brute-force nearest image over the neighbouring images.

    Enough for separations of points that lie in (or within one box of) the box.
    """
    dx = np.asarray(dx, float)
    dy = np.asarray(dy, float)
    best2 = np.full(np.broadcast(dx, dy).shape, np.inf)
    bx = np.zeros_like(best2)
    by = np.zeros_like(best2)
    # an LE row shift can need one more column of images: 3 rows x 5 columns
    for m, n in itertools.product((-1, 0, 1), range(-2, 3)):
        ex = dx + n * box + m * offset
        ey = dy + m * box
        r2 = ex * ex + ey * ey
        better = r2 < best2
        best2 = np.where(better, r2, best2)
        bx = np.where(better, ex, bx)
        by = np.where(better, ey, by)
    return bx, by


# ---------------------------------------------------------------------------------------
# Areas
# ---------------------------------------------------------------------------------------


def lens_union_area(r1, r2, d):
    """Closed-form area of the union of two disks of radii r1, r2 at centre distance d."""
    if d >= r1 + r2:
        return math.pi * (r1 * r1 + r2 * r2)
    if d <= abs(r1 - r2):
        return math.pi * max(r1, r2) ** 2
    a1 = r1 * r1 * math.acos((d * d + r1 * r1 - r2 * r2) / (2 * d * r1))
    a2 = r2 * r2 * math.acos((d * d + r2 * r2 - r1 * r1) / (2 * d * r2))
    a3 = 0.5 * math.sqrt((-d + r1 + r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2))
    return math.pi * (r1 * r1 + r2 * r2) - (a1 + a2 - a3)


def union_area_monte_carlo(cx, cy, radius, n_points, rng):
    """Monte Carlo area of a union of disks: ``(estimate, standard error)``."""
    cx, cy, radius = (np.asarray(v, float) for v in (cx, cy, radius))
    x0, x1 = np.min(cx - radius), np.max(cx + radius)
    y0, y1 = np.min(cy - radius), np.max(cy + radius)
    box_area = (x1 - x0) * (y1 - y0)
    inside = 0
    chunk = 250_000
    done = 0
    while done < n_points:
        m = min(chunk, n_points - done)
        px = rng.uniform(x0, x1, m)
        py = rng.uniform(y0, y1, m)
        hit = np.zeros(m, bool)
        for a, b, r in zip(cx, cy, radius):
            hit |= (px - a) ** 2 + (py - b) ** 2 < r * r
        inside += int(hit.sum())
        done += m
    p = inside / n_points
    return box_area * p, box_area * math.sqrt(p * (1 - p) / n_points)


def _chord_union_length(xs, cx, cy, radius):
    """Length of the union of the chords cut by the vertical lines ``x = xs`` (vectorized)."""
    h2 = radius[None, :] ** 2 - (xs[:, None] - cx[None, :]) ** 2
    ok = h2 > 0
    h = np.sqrt(np.where(ok, h2, 0.0))
    lo = np.where(ok, cy[None, :] - h, -1e300)
    hi = np.where(ok, cy[None, :] + h, -1e300)
    order = np.argsort(lo, axis=1)
    lo = np.take_along_axis(lo, order, 1)
    hi = np.take_along_axis(hi, order, 1)
    reach = np.maximum.accumulate(hi, axis=1)
    prev = np.concatenate([np.full((len(xs), 1), -1e300), reach[:, :-1]], axis=1)
    start = np.maximum(lo, prev)
    piece = np.maximum(hi - start, 0.0)  # sentinels (no chord) give 0
    return piece.sum(axis=1)


def union_area_quadrature(cx, cy, radius, order=24):
    """Area of a union of disks by integrating the chord length over x.

    Between the x positions of all disk edges and all pairwise circle intersections the
    chord length is smooth except for square-root endpoints, removed by the substitution
    ``x = a + (b - a) (3 t^2 - 2 t^3)``; each piece is then integrated by Gauss-Legendre.
    Accurate to about 1e-12 relative.
    """
    cx, cy, radius = (np.asarray(v, float) for v in (cx, cy, radius))
    breaks = list(cx - radius) + list(cx + radius)
    n = len(radius)
    for i in range(n):
        for j in range(i + 1, n):
            dx, dy = cx[j] - cx[i], cy[j] - cy[i]
            d = math.hypot(dx, dy)
            if d == 0 or d >= radius[i] + radius[j] or d <= abs(radius[i] - radius[j]):
                continue
            a = (d * d + radius[i] ** 2 - radius[j] ** 2) / (2 * d)
            h = math.sqrt(max(radius[i] ** 2 - a * a, 0.0))
            mx = cx[i] + a * dx / d
            breaks += [mx - h * dy / d, mx + h * dy / d]
    breaks = np.unique(np.array(breaks))
    nodes, weights = np.polynomial.legendre.leggauss(order)
    t = 0.5 * (nodes + 1.0)
    w = 0.5 * weights
    a = breaks[:-1, None]
    b = breaks[1:, None]
    xs = a + (b - a) * (3 * t**2 - 2 * t**3)
    jac = (b - a) * (6 * t - 6 * t**2)
    f = _chord_union_length(xs.ravel(), cx, cy, radius).reshape(xs.shape)
    return float(np.sum(f * jac * w))


def ga_shape_disks(rim, asp, n_asp, body=None):
    """Centres and radii of the central disk (radius ``body``, by default the rim radius)
    and the asperity disks of one GA particle at the origin."""
    ang = 2 * math.pi * np.arange(n_asp) / n_asp
    cx = np.concatenate([[0.0], rim * np.cos(ang)])
    cy = np.concatenate([[0.0], rim * np.sin(ang)])
    r = np.concatenate([[rim if body is None else body], np.full(n_asp, asp)])
    return cx, cy, r


# ---------------------------------------------------------------------------------------
# GA energy
# ---------------------------------------------------------------------------------------


def asperity_centres(x, y, theta, rim, n_asp):
    """``r_i^k = r_i + R_i (cos, sin)(theta_i + 2 pi k / n_i)``, ``k = 0 .. n_i - 1``."""
    return [(x + rim * math.cos(theta + 2 * math.pi * k / n_asp),
             y + rim * math.sin(theta + 2 * math.pi * k / n_asp)) for k in range(n_asp)]


def _harmonic(d0, r, sigma):
    """``eps/(2 sigma^2) (d0 - r)^2`` for ``r < d0``, else 0 (eps = 1)."""
    if r < d0:
        return (d0 - r) ** 2 / (2.0 * sigma * sigma)
    return 0.0


def _simple_min_image(dx, dy, box, offset):
    """Nearest image in y first (fixes the LE x shift), then in x."""
    m = round(dy / box)
    dy -= m * box
    dx -= m * offset
    dx -= round(dx / box) * box
    return dx, dy


def ga_energy_loops(x, y, th, s, rim, asp, core, nasp, box, offset):
    """Literal GA energy (docs/model.md#ga-energy) with explicit loops over every asperity
    of every pair; ``core``: the core radii, 0 for a disk without a core.

    Returns ``(V, counts)`` where ``counts[(i, j)] = [n_asp_asp, n_asp(i)_core(j),
    n_core(i)_asp(j)]`` for pairs with at least one overlapping interaction.
    """
    n = len(x)
    total = 0.0
    counts = {}
    for i in range(n - 1):
        pts_i = asperity_centres(x[i], y[i], th[i], rim[i], nasp[i])
        for j in range(i + 1, n):
            pts_j = asperity_centres(x[j], y[j], th[j], rim[j], nasp[j])
            sig = s[i] + s[j]
            c = [0, 0, 0]
            # (kind, point of i's side, point of j's side, contact distance)
            terms = [(0, p, q, asp[i] + asp[j]) for p in pts_i for q in pts_j]
            if core[j] > 0:  # asperities of i, core of j
                terms += [(1, p, (x[j], y[j]), asp[i] + core[j]) for p in pts_i]
            if core[i] > 0:  # asperities of j, core of i
                terms += [(2, q, (x[i], y[i]), core[i] + asp[j]) for q in pts_j]
            for kind, (px, py), (qx, qy), d0 in terms:
                dx, dy = _simple_min_image(px - qx, py - qy, box, offset)
                r = math.hypot(dx, dy)
                total += _harmonic(d0, r, sig)
                c[kind] += r < d0
            if sum(c):
                counts[(i, j)] = c
    return total, counts


def _points_array(x, y, th, rim, n_asp):
    k = np.arange(n_asp)
    phi = th + 2 * np.pi * k / n_asp
    return x + rim * np.cos(phi), y + rim * np.sin(phi)


def ga_pair_energy(i, j, x, y, th, s, rim, asp, core, nasp, box, offset):
    """GA energy of pair ``(i, j)``: all asperity pairs and both asperity-core sums (none
    on a disk whose core radius is 0)."""
    pix, piy = _points_array(x[i], y[i], th[i], rim[i], nasp[i])
    pjx, pjy = _points_array(x[j], y[j], th[j], rim[j], nasp[j])
    k = 0.5 / (s[i] + s[j]) ** 2
    dx, dy = nearest_image_array(pix[:, None] - pjx[None, :], piy[:, None] - pjy[None, :],
                                 box, offset)
    gap = np.maximum(asp[i] + asp[j] - np.hypot(dx, dy), 0.0)
    v = k * np.sum(gap * gap)
    dx, dy = nearest_image_array(pix - x[j], piy - y[j], box, offset)
    gap = np.maximum(asp[i] + core[j] - np.hypot(dx, dy), 0.0) * (core[j] > 0)
    v += k * np.sum(gap * gap)
    dx, dy = nearest_image_array(pjx - x[i], pjy - y[i], box, offset)
    gap = np.maximum(core[i] + asp[j] - np.hypot(dx, dy), 0.0) * (core[i] > 0)
    v += k * np.sum(gap * gap)
    return float(v)


def ga_energy(x, y, th, s, rim, asp, core, nasp, box, offset):
    """Total GA energy, sum of ``ga_pair_energy`` over all pairs ``i < j``."""
    n = len(x)
    return sum(ga_pair_energy(i, j, x, y, th, s, rim, asp, core, nasp, box, offset)
               for i in range(n - 1) for j in range(i + 1, n))


def ga_energy_of(p, x, y, th, s, rim, asp, core, nasp, box, offset):
    """Energy of all pairs containing particle ``p`` (the part of V that depends on q_p)."""
    return sum(ga_pair_energy(min(p, j), max(p, j), x, y, th, s, rim, asp, core, nasp, box,
                              offset)
               for j in range(len(x)) if j != p)


def ga_forces_fd(x, y, th, s, rim, asp, core, nasp, box, offset, rel_step=1e-7):
    """Minus central finite differences of the reference energy in ``q = (x, y, s theta)``.

    Returns ``(fx, fy, fu)``. The step is ``rel_step * s_p`` for particle ``p``.
    """
    n = len(x)
    out = np.zeros((3, n))
    for p in range(n):
        h = rel_step * s[p]
        for comp in range(3):
            vals = []
            for sign in (1.0, -1.0):
                xx, yy, tt = x.copy(), y.copy(), th.copy()
                if comp == 0:
                    xx[p] += sign * h
                elif comp == 1:
                    yy[p] += sign * h
                else:
                    tt[p] += sign * h / s[p]  # u = s theta
                vals.append(ga_energy_of(p, xx, yy, tt, s, rim, asp, core, nasp, box, offset))
            out[comp, p] = -(vals[0] - vals[1]) / (2 * h)
    return out[0], out[1], out[2]


# ---------------------------------------------------------------------------------------
# Smooth disks (frictionless and the normal part of CS)
# ---------------------------------------------------------------------------------------


def disks_energy(x, y, s, box, offset):
    """``sum_{i<j} 1/(2 sigma^2) (sigma - r)^2`` over overlapping pairs (brute-force images)."""
    n = len(x)
    total = 0.0
    for i in range(n - 1):
        for j in range(i + 1, n):
            dx, dy = nearest_image(x[j] - x[i], y[j] - y[i], box, offset)
            total += _harmonic(s[i] + s[j], math.hypot(dx, dy), s[i] + s[j])
    return total
