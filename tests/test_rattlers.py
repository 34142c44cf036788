"""Rattler rules on hand-built contact networks."""

import itertools

import numpy as np
import pytest

from fricjam.analysis import (RattlerRule, find_rattlers, free_rotations, rattler_rule,
                              rattlers_by_rule)


def bonds(edges):
    e = np.array(edges, dtype=np.int64).reshape(-1, 2)
    return e[:, 0], e[:, 1]


def ring(n, start=0):
    return [(start + k, start + (k + 1) % n) for k in range(n)]


def triangle_patch():
    """Hexagonal piece of a triangular lattice: centre 0, rim 1..6 (centre degree 6, rim 3)."""
    return [(0, k) for k in range(1, 7)] + [(k, k % 6 + 1) for k in range(1, 7)]


def sequential_reference(n, edges, weight, threshold):
    """Remove one under-constrained disk at a time (the slow, obviously correct k-core)."""
    alive = np.ones(n, bool)
    while True:
        degree = np.zeros(n)
        for (i, j), w in zip(edges, weight):
            if alive[i] and alive[j]:
                degree[i] += w
                degree[j] += w
        low = np.flatnonzero(alive & (degree < threshold))
        if len(low) == 0:
            return ~alive
        alive[low[0]] = False


def test_rule_table():
    assert rattler_rule("ga") == RattlerRule(3, "asperity_contacts", True)
    assert rattler_rule("frictionless") == (3, "contacts", True)
    assert rattler_rule("cs", "constraints") == (2, "contacts", True)
    for model in ("ga", "cs", "frictionless"):
        assert rattler_rule(model, "paper") == (3, "contacts", False)
    with pytest.raises(ValueError, match="model"):
        rattler_rule("hertz")
    with pytest.raises(ValueError, match="rule"):
        rattler_rule("ga", "literal")


def test_ring_collapses_under_three_contact_rule_but_cs_keeps_it():
    n = 8
    bi, bj = bonds(ring(n))
    assert find_rattlers(n, bi, bj, 1.0, 3).all()
    assert not find_rattlers(n, bi, bj, 1.0, 2).any()
    ones = np.ones(n, np.int64)
    assert rattlers_by_rule("frictionless", n, bi, bj, ones).all()
    assert not rattlers_by_rule("cs", n, bi, bj, ones).any()


def test_open_chain_collapses_entirely_only_when_iterated():
    # An open chain 0-1-2-3-4-5: under the 2-contact rule only the ends fail at first, and
    # iterating peels the chain from both ends until nothing is left.
    n = 6
    bi, bj = bonds([(k, k + 1) for k in range(n - 1)])
    once = find_rattlers(n, bi, bj, 1.0, 2, iterate=False)
    assert once.tolist() == [True, False, False, False, False, True]
    assert find_rattlers(n, bi, bj, 1.0, 2).all()


def test_ring_with_tail_cs_keeps_ring_removes_tail():
    edges = ring(5) + [(0, 5), (5, 6), (6, 7)]
    bi, bj = bonds(edges)
    ratt = find_rattlers(8, bi, bj, 1.0, 2)
    assert ratt.tolist() == [False] * 5 + [True] * 3
    once = find_rattlers(8, bi, bj, 1.0, 2, iterate=False)
    assert once.tolist() == [False] * 7 + [True]


def test_triangle_lattice_piece_is_held():
    bi, bj = bonds(triangle_patch())
    assert not find_rattlers(7, bi, bj, 1.0, 3).any()
    # a disk resting on two rim disks (degree 2) is a rattler; the patch stays
    bi, bj = bonds(triangle_patch() + [(7, 1), (7, 2)])
    assert find_rattlers(8, bi, bj, 1.0, 3).tolist() == [False] * 7 + [True]
    # and a disk touching nothing is a rattler under every rule
    assert find_rattlers(9, bi, bj, 1.0, 3)[8]


def test_one_triple_asperity_bond_holds_a_ga_disk():
    # disk 7 touches the patch once, through three asperity-level contacts
    edges = triangle_patch() + [(0, 7)]
    bi, bj = bonds(edges)
    n_asp = np.array([1] * 12 + [3])
    assert not rattlers_by_rule("ga", 8, bi, bj, n_asp).any()
    assert rattlers_by_rule("ga", 8, bi, bj, n_asp, "paper").tolist() == [False] * 7 + [True]
    assert rattlers_by_rule("frictionless", 8, bi, bj, n_asp)[7]
    # two disks joined only by a triple contact hold each other under the GA rule
    assert not find_rattlers(2, [0], [1], [3], 3).any()
    assert find_rattlers(2, [0], [1], [2], 3).all()


def test_iterated_and_once_differ_where_expected():
    # K4 core (degree 3 each); disk 4 rests on two core disks and on disk 5; 5 only on 4.
    core = list(itertools.combinations(range(4), 2))
    edges = core + [(4, 0), (4, 1), (4, 5)]
    bi, bj = bonds(edges)
    once = find_rattlers(6, bi, bj, 1.0, 3, iterate=False)
    iterated = find_rattlers(6, bi, bj, 1.0, 3)
    assert once.tolist() == [False] * 5 + [True]
    assert iterated.tolist() == [False] * 4 + [True, True]
    # the paper rule is the once-applied one
    ones = np.ones(len(edges), np.int64)
    assert (rattlers_by_rule("cs", 6, bi, bj, ones, "paper") == once).all()
    assert (rattlers_by_rule("frictionless", 6, bi, bj, ones) == iterated).all()


def test_weights_count_per_bond_and_threshold_is_strict():
    # 0 has bonds of weight 1 and 2 -> 3 constraints: not below 3
    bi, bj = bonds([(0, 1), (0, 2), (1, 2)])
    ratt = find_rattlers(3, bi, bj, [1.0, 2.0, 2.0], 3)
    assert not ratt.any()
    assert find_rattlers(3, bi, bj, [1.0, 1.9, 2.0], 3).tolist() == [True, True, True]


@pytest.mark.parametrize("seed", range(20))
def test_iterated_rule_matches_sequential_removal(seed):
    rng = np.random.default_rng(seed)
    n = 15
    pairs = list(itertools.combinations(range(n), 2))
    chosen = rng.choice(len(pairs), size=rng.integers(10, 40), replace=False)
    edges = [pairs[c] for c in chosen]
    weight = rng.integers(1, 4, len(edges)).astype(float)
    bi, bj = bonds(edges)
    for threshold in (2, 3, 4):
        got = find_rattlers(n, bi, bj, weight, threshold)
        assert (got == sequential_reference(n, edges, weight, threshold)).all()
        # swapping the ends of a bond changes nothing
        assert (find_rattlers(n, bj, bi, weight, threshold) == got).all()


def test_edge_cases_and_errors():
    empty = np.array([], np.int64)
    assert find_rattlers(4, empty, empty, 1.0, 3).all()
    assert not find_rattlers(4, empty, empty, 1.0, 0).any()
    assert find_rattlers(0, empty, empty, 1.0, 3).shape == (0,)
    with pytest.raises(ValueError, match="range|lie in"):
        find_rattlers(2, [0], [2], 1.0, 3)
    with pytest.raises(ValueError, match="itself"):
        find_rattlers(2, [1], [1], 1.0, 3)
    with pytest.raises(ValueError, match="equal length"):
        find_rattlers(3, [0, 1], [1], 1.0, 3)
    with pytest.raises(ValueError, match="non-negative"):
        find_rattlers(2, [0], [1], -1.0, 3)
    with pytest.raises(ValueError, match="integer"):
        find_rattlers(2, [0.0], [1.0], 1.0, 3)


# ------------------------------------------------------------------ free rotations


def test_free_rotations_count_only_torque_bearing_contacts_between_nonrattlers():
    """Disk 0 is touched only through its core (no torque on it): free; disk 1 has one
    torque-bearing contact; disk 2's only torque-bearing contact is with a rattler (3): free;
    the rattler itself is never a free rotation."""
    bond_i = np.array([0, 1, 2, 2])
    bond_j = np.array([1, 2, 0, 3])
    torques_i = np.array([0, 1, 0, 1])
    torques_j = np.array([2, 0, 0, 1])
    rattler = np.array([False, False, False, True])
    free = free_rotations(4, bond_i, bond_j, torques_i, torques_j, rattler)
    np.testing.assert_array_equal(free, [True, False, True, False])
