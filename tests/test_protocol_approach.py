"""The coarse approach (``QuenchParameters.approach``): its grid, the return to the latest
empty state at its first overshoot, the stopping criterion and the default left alone."""

import numpy as np
import pytest

from fricjam.protocol import QuenchParameters, quench

VTOL = 1e-14
DPHI = 1e-4


def traced(model, mu, approach, seed=0, n=12, rows=20_000):
    """The packing and the rows of its trace, ``(phi, V/N, evaluations)`` per relaxation."""
    trace = np.zeros((rows, 3))
    packing = quench(model, n, mu, 16, np.random.default_rng(seed),
                     QuenchParameters(approach=approach), trace=trace)
    return packing, trace[:packing.n_minimizations]


@pytest.mark.parametrize("model,mu", [("frictionless", 0.0), ("ga", 0.1), ("cs", 0.5)])
def test_the_approach_steps_coarsely_then_goes_back_to_single_steps(model, mu):
    """Below its first jammed state the approach relaxes at every 10th grid point; the next
    relaxation is one grid point above the latest empty one, and the quench then walks
    single grid steps up to its next overshoot."""
    packing, rows = traced(model, mu, approach=10)
    assert packing.status == "ok"
    phi, energy = rows[:, 0], rows[:, 1]
    first = int(np.argmax(energy >= VTOL))  # the approach's overshoot
    assert first >= 2
    steps = np.round(np.diff(phi[:first + 1]) / DPHI)
    assert np.all(steps == 10)
    assert np.round((phi[first + 1] - phi[first - 1]) / DPHI) == 1
    again = first + 1 + int(np.argmax(energy[first + 1:] >= VTOL))  # the first searched one
    single = np.round(np.diff(phi[first + 1:again + 1]) / DPHI)
    assert np.all(single == 1)


@pytest.mark.parametrize("model,mu", [("frictionless", 0.0), ("ga", 0.1), ("cs", 0.5)])
def test_approach_packings_meet_the_stopping_criterion(model, mu):
    """A packing of the approach stops where the default's do: Vtol < V/N < window Vtol and
    mean overlap below the cap, in fewer relaxations."""
    for seed in range(2):
        fast = quench(model, 12, mu, 16, np.random.default_rng(seed),
                      QuenchParameters(approach=10))
        default = quench(model, 12, mu, 16, np.random.default_rng(seed), QuenchParameters())
        assert fast.status == "ok"
        assert VTOL < fast.energy / 12 < 1.01 * VTOL
        assert 0 < fast.mean_overlap < 1e-7
        assert fast.n_minimizations < default.n_minimizations


@pytest.mark.parametrize("model,mu", [("ga", 0.1), ("cs", 1.0)])
def test_the_approach_goes_back_to_its_latest_empty_state(model, mu):
    """Stopped by the relaxation cap right after the approach's overshoot, the quench holds
    the latest empty state bit for bit, positions, orientations and CS history alike: the
    same state as a run stopped just before the overshoot."""
    _, rows = traced(model, mu, approach=10, seed=3)
    first = int(np.argmax(rows[:, 1] >= VTOL))

    def stopped(relaxations):
        return quench(model, 12, mu, 16, np.random.default_rng(3),
                      QuenchParameters(approach=10, max_minimizations=relaxations))

    before, after = stopped(first), stopped(first + 1)
    assert before.status == after.status == "max_minimizations"
    assert after.n_minimizations == first + 1
    assert after.phi == before.phi == rows[first - 1, 0]
    for name in ("x", "y", "theta") + (("ut",) if model == "cs" else ()):
        np.testing.assert_array_equal(getattr(after, name), getattr(before, name))
    if model == "cs":
        assert np.any(before.ut != 0.0)


def test_approach_one_is_the_default_protocol():
    """``approach = 1`` (the default) is the single-step protocol: same packing bit for bit
    as an explicit ``approach=1``, and the grid steps are single from the start."""
    packing, rows = traced("frictionless", 0.0, approach=1)
    first = int(np.argmax(rows[:, 1] >= VTOL))
    assert np.all(np.round(np.diff(rows[:first + 1, 0]) / DPHI) == 1)
    default = quench("frictionless", 12, 0.0, 16, np.random.default_rng(0))
    assert default.phi == packing.phi
    np.testing.assert_array_equal(default.x, packing.x)


@pytest.mark.parametrize("value", [0, -3])
def test_a_bad_approach_is_refused_by_name(value):
    with pytest.raises(ValueError, match="approach"):
        QuenchParameters(approach=value).validate()
