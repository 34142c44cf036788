"""The coarse approach (``QuenchParameters.approach``): its grid, the return to the latest
empty state at its first overshoot, the stopping criterion and the model defaults."""

import numpy as np
import pytest

from fricjam.protocol import HISTORY_APPROACH, QuenchParameters, default_approach, quench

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
    """A packing of the approach stops where single steps' do: Vtol < V/N < window Vtol and
    mean overlap below the cap, in fewer relaxations."""
    for seed in range(2):
        fast = quench(model, 12, mu, 16, np.random.default_rng(seed),
                      QuenchParameters(approach=10))
        default = quench(model, 12, mu, 16, np.random.default_rng(seed),
                         QuenchParameters(approach=1))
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


@pytest.mark.parametrize("model,mu,approach", [("frictionless", 0.0, 1), ("ga", 0.1, 1),
                                               ("cs", 0.5, 10)])
def test_the_default_approach_is_the_models(model, mu, approach):
    """``approach = 0`` (the default) is the model's (``default_approach``): single steps
    for GA and frictionless disks, ``HISTORY_APPROACH`` grid steps for CS, the same packing
    bit for bit as that ``approach`` given explicitly."""
    assert QuenchParameters().approach == 0
    assert QuenchParameters().resolved_approach(model) == default_approach(model) == approach
    packing, rows = traced(model, mu, approach=approach)
    first = int(np.argmax(rows[:, 1] >= VTOL))
    steps = np.round(np.diff(rows[:first + 1, 0]) / DPHI)
    assert np.all(steps == approach)
    default = quench(model, 12, mu, 16, np.random.default_rng(0))
    assert default.phi == packing.phi
    np.testing.assert_array_equal(default.x, packing.x)
    assert HISTORY_APPROACH == 10


def test_the_resolved_approach_leaves_the_packing_identity_of_other_models():
    """A new model default for the approach reruns only the packings it changes: the
    identity of GA and frictionless packings is that of an explicit ``approach: 1``, CS's
    that of ``approach: 10``."""
    from fricjam.stages.pack import quench_identity

    for model, approach in (("ga", 1), ("frictionless", 1), ("cs", 10)):
        assert quench_identity(QuenchParameters(), model) == quench_identity(
            QuenchParameters(approach=approach), model)
    assert quench_identity(QuenchParameters(), "cs") != quench_identity(
        QuenchParameters(approach=1), "cs")


@pytest.mark.parametrize("value", [-3, 1.5])
def test_a_bad_approach_is_refused_by_name(value):
    with pytest.raises(ValueError, match="approach"):
        QuenchParameters(approach=value).validate()
