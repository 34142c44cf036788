"""Periodic box with Lees-Edwards offset: minimum image, wrapping, candidate pairs."""

import itertools
import math

import numpy as np
import pytest

import reference as ref
from fricjam import geometry

BOX = 1.0
OFFSETS = [0.0, 0.37, -0.61, 1.3]


def _image_indices(before, after, box, offset):
    """Integers ``(m, n)`` with ``after = before + (n L + m delta, m L)``; residuals too."""
    (bx, by), (ax, ay) = before, after
    m = (ay - by) / box
    mi = round(m)
    n = (ax - bx - mi * offset) / box
    ni = round(n)
    return mi, ni, abs(m - mi), abs(n - ni)


@pytest.mark.parametrize("offset", OFFSETS)
def test_minimum_image_is_nearest_image(rng, offset):
    """minimum_image returns a periodic (LE-shifted) image, the nearest one when it is < L/2."""
    seps = rng.uniform(-2.5, 2.5, size=(400, 2))
    seps[:50] *= 0.2  # plenty of short separations
    n_short = 0
    for dx, dy in seps:
        mx, my = geometry.minimum_image(dx, dy, BOX, offset)
        m, n, em, en = _image_indices((dx, dy), (mx, my), BOX, offset)
        assert em < 1e-9 and en < 1e-9, "result is not an image of the input"
        assert abs(my) <= 0.5 * BOX + 1e-12
        assert abs(mx) <= 0.5 * BOX + 1e-12
        bx, by = ref.nearest_image(dx, dy, BOX, offset)
        if math.hypot(bx, by) < 0.5 * BOX:
            n_short += 1
            assert mx == pytest.approx(bx, abs=1e-12)
            assert my == pytest.approx(by, abs=1e-12)
    assert n_short > 50


def test_minimum_image_le_sign_convention():
    """An image above the box (m = +1) is shifted by +delta in x."""
    # j sits just below the top of the box, i just above the bottom: the nearest image of j
    # is the one below the box (m = -1), shifted by -delta.
    xi, yi, xj, yj, delta = 0.5, 0.05, 0.5, 0.95, 0.2
    dx, dy = geometry.minimum_image(xj - xi, yj - yi, BOX, delta)
    assert dy == pytest.approx(-0.1, abs=1e-14)
    assert dx == pytest.approx(-delta, abs=1e-14)
    # and the other way round: the image of i above the box is shifted by +delta
    dx, dy = geometry.minimum_image(xi - xj, yi - yj, BOX, delta)
    assert dy == pytest.approx(0.1, abs=1e-14)
    assert dx == pytest.approx(delta, abs=1e-14)


def test_minimum_image_offset_of_one_box_is_no_offset(rng):
    """A Lees-Edwards offset of exactly L is the unsheared box."""
    for dx, dy in rng.uniform(-1.5, 1.5, size=(200, 2)):
        a = geometry.minimum_image(dx, dy, BOX, 0.0)
        b = geometry.minimum_image(dx, dy, BOX, BOX)
        assert a[1] == pytest.approx(b[1], abs=1e-12)
        diff = (a[0] - b[0]) / BOX
        assert diff - round(diff) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("offset", OFFSETS)
def test_wrap_positions_into_box_as_images(rng, offset):
    """wrap_positions puts every position in [0, L) and keeps it an image of the original."""
    x = rng.uniform(-3.0, 4.0, 500)
    y = rng.uniform(-3.0, 4.0, 500)
    x[:5] = [0.0, 1.0, -1.0, 2.0, 0.3]
    y[:5] = [1.0, 0.0, -2.0, 0.5, 3.0]
    x0, y0 = x.copy(), y.copy()
    geometry.wrap_positions(x, y, BOX, offset)
    assert np.all((x >= 0.0) & (x < BOX))
    assert np.all((y >= 0.0) & (y < BOX))
    for k in range(len(x)):
        _, _, em, en = _image_indices((x0[k], y0[k]), (x[k], y[k]), BOX, offset)
        assert em < 1e-9 and en < 1e-9, f"position {k} moved to a non-image"


@pytest.mark.parametrize("offset", [0.3, 0.37, -0.61])
def test_wrap_positions_y_just_below_zero(offset):
    """A particle a rounding error below y = 0 wraps to y = 0 without an LE shift in x."""
    x = np.array([0.5, 0.5, 0.5])
    y = np.array([-1e-17, -5e-17, -1e-300])
    geometry.wrap_positions(x, y, BOX, offset)
    assert np.all((y >= 0.0) & (y < BOX))
    # y moved by (almost) nothing, so the image row is m = 0 and x must stay at 0.5;
    # (y = 1 - 1e-17 is not representable, so the only valid result is (0.5, 0.0)).
    np.testing.assert_allclose(x, 0.5, atol=1e-12)


def test_wrap_positions_preserves_minimum_image_separations(rng):
    """Wrapping changes no physical separation (minimum images before = after)."""
    offset = 0.37
    x = rng.uniform(-2.0, 3.0, 60)
    y = rng.uniform(-2.0, 3.0, 60)
    xw, yw = x.copy(), y.copy()
    geometry.wrap_positions(xw, yw, BOX, offset)
    for i, j in itertools.combinations(range(60), 2):
        a = geometry.minimum_image(x[j] - x[i], y[j] - y[i], BOX, offset)
        b = geometry.minimum_image(xw[j] - xw[i], yw[j] - yw[i], BOX, offset)
        if math.hypot(*a) < 0.45:
            assert a == pytest.approx(b, abs=1e-12)


def _pairs_brute_vectorized(x, y, s, box, offset, skin):
    """All pairs i < j with some periodic image closer than s_i + s_j + skin."""
    i, j = np.triu_indices(len(x), 1)
    dx = x[j] - x[i]
    dy = y[j] - y[i]
    best = np.full(len(i), np.inf)
    for m, n in itertools.product(range(-1, 2), range(-4, 5)):
        best = np.minimum(best, np.hypot(dx + n * box + m * offset, dy + m * box))
    keep = best < s[i] + s[j] + skin
    return set(zip(i[keep].tolist(), j[keep].tolist()))


def _as_set(pi, pj):
    pairs = list(zip(pi.tolist(), pj.tolist()))
    assert len(pairs) == len(set(pairs)), "duplicate pairs"
    assert all(a < b for a, b in pairs), "pairs must have i < j"
    return set(pairs)


CELL_CASES = [  # (N, small radius, skin, offset)
    (200, 0.02, 0.0, 0.0),
    (200, 0.02, 0.01, 0.37),
    (256, 0.03, 0.005, -0.23),
    (300, 0.015, 0.02, 1.61),
    (220, 0.085, 0.0, 0.41),  # few cells (ncell = 4)
    (210, 0.06, 0.003, 0.77),
]


@pytest.mark.parametrize("n,radius,skin,offset", CELL_CASES)
def test_cell_list_equals_all_pairs_and_brute_force(rng, n, radius, skin, offset):
    """Cell-list and all-pairs candidate lists are the same set, equal to brute force."""
    x = rng.uniform(0.0, BOX, n)
    y = rng.uniform(0.0, BOX, n)
    s = np.where(np.arange(n) < n // 2, radius, 1.4 * radius)
    ncell = int(BOX / (2 * s.max() + skin))
    assert ncell >= 4, "test must exercise the cell path"
    brute = _pairs_brute_vectorized(x, y, s, BOX, offset, skin)
    assert len(brute) > n // 4
    cells = _as_set(*geometry._pairs_cells(x, y, s, BOX, offset, skin))
    allp = _as_set(*geometry._pairs_all(x, y, s, BOX, offset, skin))
    assert allp == brute
    assert cells == brute
    assert _as_set(*geometry.candidate_pairs(x, y, s, BOX, offset, skin)) == brute


def test_pairs_near_sheared_boundary(rng):
    """Pairs straddling the sheared top/bottom boundary are found by both paths."""
    n = 240
    offset = 0.37
    x = rng.uniform(0.0, BOX, n)
    y = np.concatenate([rng.uniform(0.0, 0.04, n // 2), rng.uniform(0.96, BOX, n // 2)])
    s = np.full(n, 0.02)
    brute = _pairs_brute_vectorized(x, y, s, BOX, offset, 0.0)
    across = {(i, j) for i, j in brute if abs(y[i] - y[j]) > 0.5}
    assert len(across) > 50
    assert _as_set(*geometry._pairs_cells(x, y, s, BOX, offset, 0.0)) == brute
    assert _as_set(*geometry._pairs_all(x, y, s, BOX, offset, 0.0)) == brute


def test_small_system_pairs_match_reference(rng):
    """The plain double loop agrees with the scalar brute-force reference (N = 30)."""
    n = 30
    x = rng.uniform(0.0, BOX, n)
    y = rng.uniform(0.0, BOX, n)
    s = rng.uniform(0.05, 0.12, n)
    for offset in (0.0, 0.29):
        got = _as_set(*geometry.candidate_pairs(x, y, s, BOX, offset, 0.01))
        assert got == ref.pairs_brute(x, y, s, BOX, offset, 0.01)


@pytest.mark.parametrize("offset", OFFSETS)
def test_pair_separation_is_minimum_image_bit_for_bit(rng, offset):
    """The separation in a pair's stored image is ``minimum_image``'s, to the last bit, at
    the positions the images were taken and after moves that keep every close pair's
    minimum image; a pair whose separation crossed half a box keeps its old image."""
    n = 60
    x, y = rng.uniform(-0.3, 1.3, n), rng.uniform(-0.3, 1.3, n)  # some outside the box
    pi, pj = np.triu_indices(n, 1)
    images = geometry.pair_images(x, y, BOX, offset, pi, pj)
    assert images.shape == (len(pi), 2)
    moved_x = x + rng.uniform(-1e-3, 1e-3, n)
    moved_y = y + rng.uniform(-1e-3, 1e-3, n)
    kept = 0
    for p, (i, j) in enumerate(zip(pi, pj)):
        for xs, ys in ((x, y), (moved_x, moved_y)):
            expected = geometry.minimum_image(xs[j] - xs[i], ys[j] - ys[i], BOX, offset)
            got = geometry.pair_separation(xs, ys, i, j, images, p, BOX, offset)
            if xs is x or max(map(abs, expected)) < 0.45 * BOX:
                assert got == expected  # exact, not approximate
                kept += xs is not x
    assert kept > len(pi) // 2
    # a pair moved across half a box stays in the image it was taken in
    x2, y2 = np.array([0.0, 0.49]), np.array([0.0, 0.0])
    images = geometry.pair_images(x2, y2, BOX, 0.0, np.array([0]), np.array([1]))
    x2[1] = 0.51
    assert geometry.pair_separation(x2, y2, 0, 1, images, 0, BOX, 0.0)[0] == pytest.approx(0.51)
    assert geometry.minimum_image(0.51, 0.0, BOX, 0.0)[0] == pytest.approx(-0.49)
