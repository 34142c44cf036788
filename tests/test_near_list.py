"""GA's near list (docs/performance.md#ga-near-list): the interactions of the asperity-level
list closer than ``d0 + near_skin``, filtered from it (``models.ga.near_interactions``) and
evaluated instead of it. Checked against a plain filter, bit for bit against the whole list,
and at the level of quenches: with the list in canonical order, no bit of a packing depends
on either skin."""

import math

import numpy as np
import pytest

from fricjam import geometry
from fricjam.models import ga
from fricjam.protocol import QuenchParameters, quench
from test_ga import BOX, LE_OFFSET, _listed, dense_config, grazing_config

CASES = [(1e-3, 32, "rim"), (0.1, 8, "rim"), (1.0, 16, "rim"), (10.0, 16, "inner"),
         (1.0, 16, "none")]


def _wide(c, skin, x=None, y=None, th=None, canonical=True):
    x, y, th = (c.x if x is None else x), (c.y if y is None else y), (c.th if th is None else th)
    return ga.interaction_list(x, y, th, c.s, c.rim, c.asp, c.core, c.nasp, BOX, c.offset,
                               c.pi, c.pj, skin, c.buf, canonical)


def _near(c, wide, skin, x=None, y=None, th=None):
    x, y, th = (c.x if x is None else x), (c.y if y is None else y), (c.th if th is None else th)
    images = geometry.pair_images(x, y, BOX, c.offset, c.pi, c.pj)
    return ga.near_interactions(x, y, th, c.rim, c.asp, c.core, BOX, c.offset, c.pi, c.pj,
                                images, *wide, np.empty((wide[3].shape[0], 3)), skin)


def _named(c, lists):
    """Each interaction as ``(pair, asperity of i, asperity of j)`` (-1: a core), in list
    order, and each listed point as ``(disk, asperity, direction)``."""
    first, ends, point_first, asperity, direction = lists
    pair = np.repeat(np.arange(len(c.pi)), np.diff(first))
    interactions = [(int(p), int(asperity[a]), int(asperity[b]))
                    for p, (a, b) in zip(pair, ends)]
    disk = np.repeat(np.arange(c.n), np.diff(point_first))
    points = [(int(d), int(k), tuple(v)) for d, k, v in zip(disk, asperity, direction)]
    return interactions, points


def _plain_filter(c, wide, skin, x, y, th):
    """The wide list's interactions whose points are closer than ``d0 + skin`` at ``(x, y,
    th)``, by name in list order, computed plainly from the disks' geometry."""
    first, ends, point_first, asperity, direction = wide
    disk = np.repeat(np.arange(c.n), np.diff(point_first))
    kept = []
    for name, (a, b) in zip(_named(c, wide)[0], ends):
        p = name[0]
        i, j = c.pi[p], c.pj[p]
        assert disk[a] == i and disk[b] == j
        dx, dy = geometry.minimum_image(x[j] - x[i], y[j] - y[i], BOX, c.offset)
        arms = []
        for q, d in ((a, i), (b, j)):
            angle = th[d] + 2 * math.pi * asperity[q] / c.nasp[d]
            arms.append((0.0, 0.0) if asperity[q] < 0 else
                        (c.rim[d] * math.cos(angle), c.rim[d] * math.sin(angle)))
        d0 = sum(c.core[d] if asperity[q] < 0 else c.asp[d] for q, d in ((a, i), (b, j)))
        gap = math.hypot(arms[0][0] - dx - arms[1][0], arms[0][1] - dy - arms[1][1]) - d0
        if gap < skin * (1 - 1e-9):  # (clear of the boundary: rounding decides there)
            kept.append(name)
        elif gap < skin * (1 + 1e-9):
            pytest.skip("an interaction on the near skin's boundary")
    return kept


def _moved(c, g, length):
    """Coordinates moved by ``length`` in random directions, rims turned by ``length``."""
    ang = g.uniform(0, 2 * np.pi, c.n)
    return (c.x + length * np.cos(ang), c.y + length * np.sin(ang),
            c.th + g.choice([-1, 1], c.n) * length / c.rim)


@pytest.mark.parametrize("mu_eff,na,core", CASES)
def test_near_list_is_the_close_part_of_the_list_in_its_order(mu_eff, na, core):
    """The near list names exactly the interactions a plain computation finds within the
    near skin, in the wide list's order, and lists each point they use once, by disk, with
    the wide list's asperity and direction."""
    g = np.random.default_rng(2)
    for c in (dense_config(mu_eff, na, LE_OFFSET, 3, core=core),
              grazing_config(mu_eff, na, 4, core=core)):
        skin = 0.1 * c.rim.min()
        wide = _wide(c, skin)
        x, y, th = _moved(c, g, 0.05 * skin)
        near = _near(c, wide, 0.3 * skin, x, y, th)
        interactions, points = _named(c, near)
        assert interactions == _plain_filter(c, wide, 0.3 * skin, x, y, th)
        assert 0 < len(interactions) < len(_named(c, wide)[0])  # the test can fail
        assert near[1].shape == (near[0][-1], 2)
        wide_points = set(_named(c, wide)[1])
        assert set(points) <= wide_points and len(set(points)) == len(points)
        assert np.array_equal(np.unique(near[1]), np.arange(len(points)))
        assert points == sorted(points, key=lambda point: (point[0], point[1]))


@pytest.mark.parametrize("mu_eff,na,core", CASES)
def test_near_list_gives_the_whole_lists_forces_bit_for_bit(mu_eff, na, core):
    """Over the near list the listed kernel adds the same overlapping interactions in the
    same order as over the list it was filtered from: the same energy and forces, bit for
    bit, at the filter's state and after moves within half its skin."""
    g = np.random.default_rng(7)
    for canonical in (True, False):
        for c in (dense_config(mu_eff, na, 0.0, 5, core=core),
                  grazing_config(mu_eff, na, 6, core=core)):
            skin = 0.1 * c.rim.min()
            wide = _wide(c, skin, canonical=canonical)
            near = _near(c, wide, 0.2 * skin)
            for x, y, th in ((c.x, c.y, c.th), _moved(c, g, 0.04 * skin)):
                whole = _listed(c, skin, x, y, th, lists=wide)
                part = _listed(c, skin, x, y, th, lists=near)
                assert whole[0] == part[0]
                for got, want in zip(part[1:], whole[1:]):
                    assert np.array_equal(got, want)


@pytest.mark.parametrize("mu_eff,na", [(1e-3, 32), (1.0, 16)])
def test_canonical_order_does_not_depend_on_the_skin_or_the_build(mu_eff, na):
    """Canonical lists built with different skins and at different states, filtered at one
    state with one near skin, are the same arrays; in scan order they are not always
    (windows around the whole rim start where the line of centres points, and a wider
    window starts lower), which is why a near list needs the canonical order."""
    g = np.random.default_rng(3)
    differs = False
    for seed in range(3):
        c = dense_config(mu_eff, na, LE_OFFSET, seed)
        skin = 0.1 * c.rim.min()
        x, y, th = _moved(c, g, 0.02 * skin)
        for canonical in (True, False):
            built = [_wide(c, skin, canonical=canonical),
                     _wide(c, 0.6 * skin, canonical=canonical),
                     _wide(c, skin, x, y, th, canonical=canonical)]
            near = [_near(c, w, 0.1 * skin, x, y, th) for w in built]
            same = all(np.array_equal(a, b) for other in near[1:]
                       for a, b in zip(near[0], other))
            if canonical:
                assert same
            differs |= not same
    assert differs or mu_eff > 0.01  # the scan order does depend on them at small mu_eff


def _quench(mu_eff, na, seed, **overrides):
    return quench("ga", 16, mu_eff, na, np.random.default_rng(seed),
                  QuenchParameters(**overrides))


@pytest.mark.parametrize("mu_eff,na", [(1e-3, 32), (1.0, 16), (10.0, 8)])
def test_no_bit_of_a_ga_packing_depends_on_the_skins(mu_eff, na):
    """Quenches with the near list are identical bit for bit whatever the near skin and the
    list's skin; the packing's energy is that of the window kernel, to rounding (no
    interaction was missed)."""
    for seed in range(2):
        packings = [_quench(mu_eff, na, seed, near_skin=near, asperity_skin=skin)
                    for near, skin in ((0.01, 0.05), (0.003, 0.05), (0.04, 0.05), (0.01, 0.1))]
        first = packings[0]
        for other in packings[1:]:
            for name in ("x", "y", "theta"):
                assert np.array_equal(getattr(first, name), getattr(other, name))
            assert (first.phi, first.energy, first.n_force_evaluations) == \
                (other.phi, other.energy, other.n_force_evaluations)
        p = first.particles
        s, rim, asp, core = p.outer_radius, p.rim_radius, p.asperity_radius, p.core_radius
        pi, pj = geometry.candidate_pairs(first.x, first.y, s, 1.0, 0.0, 0.1 * s.min())
        n = len(first.x)
        e = ga.energy_forces(first.x, first.y, first.theta, s, rim, asp, core,
                             p.n_asperities, 1.0, 0.0, pi, pj, np.zeros(n), np.zeros(n),
                             np.zeros(n), ga.scratch_buffer(p.n_asperities))
        assert e == pytest.approx(first.energy, rel=1e-9)


def test_identity_says_only_whether_ga_uses_a_near_list():
    """Any near skin > 0 gives the same GA packings, so the same identity; 0 (the previous
    engine) another; CS and frictionless packings never read it."""
    from fricjam.stages.pack import quench_identity

    default = QuenchParameters()
    assert default.near_skin > 0
    assert quench_identity(QuenchParameters(near_skin=0.03), "ga") == \
        quench_identity(default, "ga")
    assert quench_identity(QuenchParameters(near_skin=0.0), "ga") != \
        quench_identity(default, "ga")
    for model in ("cs", "frictionless"):
        assert quench_identity(QuenchParameters(near_skin=0.0), model) == \
            quench_identity(default, model)


@pytest.mark.parametrize("value", [-0.01, math.inf])
def test_a_bad_near_skin_is_refused_by_name(value):
    with pytest.raises(ValueError, match="near_skin"):
        QuenchParameters(near_skin=value).validate()
