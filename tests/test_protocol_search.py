"""The secant jamming search: stopping criterion, statuses, determinism, agreement with
bisection within the width of the energy window."""

import math

import numpy as np
import pytest

from fricjam.protocol import STATUSES, QuenchParameters, quench


def make(model, n=12, mu=0.1, seed=0, **kwargs):
    return quench(model, n, mu, 16, np.random.default_rng(seed), QuenchParameters(**kwargs))


def onset_slope(packing, model, mu, delta=1e-9):
    """``c = d sqrt(V/N) / d phi`` of a jammed packing: relax it once more at
    ``phi + delta`` (FIRE, the protocol's own relaxation) and difference ``sqrt(V/N)``."""
    from fricjam.minimize import CONVERGED, Shapes, relax_state, rotational_masses
    from fricjam.protocol import relaxation_settings

    s = packing.particles
    n = len(packing.x)
    grow = math.sqrt((packing.phi + delta) / packing.phi)
    x, y, th = packing.x.copy(), packing.y.copy(), packing.theta.copy()
    grown = Shapes(s.outer_radius * grow, s.rim_radius * grow, s.asperity_radius * grow,
                   s.n_asperities, s.core_radius * grow)
    energy, outcome, *_ = relax_state(model, grown, x, y, th,
                                      relaxation_settings(QuenchParameters(minimizer="fire"),
                                                          model),
                                      rotational_masses(s, model, mu))
    assert outcome == CONVERGED
    return (math.sqrt(energy / n) - math.sqrt(packing.energy / n)) / delta


@pytest.mark.parametrize("model,mu", [("frictionless", 0.0), ("ga", 0.1), ("cs", 0.5)])
def test_secant_packings_meet_the_stopping_criterion(model, mu):
    """An 'ok' secant packing has Vtol < V/N < window Vtol and mean overlap below the cap,
    for the default and for a looser window."""
    for window in (1.01, 1.1):
        p = make(model, mu=mu, search="secant", window=window)
        assert p.status == "ok"
        assert 1e-14 < p.energy / 12 < window * 1e-14
        assert 0 < p.mean_overlap < 1e-7


def test_secant_needs_fewer_relaxations_than_bisection():
    """Up to the first overshoot both searches take the same steps; after it the secant
    lands in the window in fewer relaxations (frictionless N = 12, four seeds)."""
    fewer = 0
    for seed in range(4):
        bisection = make("frictionless", seed=seed)
        secant = make("frictionless", seed=seed, search="secant")
        fewer += secant.n_minimizations < bisection.n_minimizations
    assert fewer == 4


@pytest.mark.parametrize("model,mu", [("frictionless", 0.0), ("ga", 0.1)])
def test_secant_agrees_with_bisection_within_the_window(model, mu):
    """Both searches stop with sqrt(V/N) in [sqrt(vtol), sqrt(window vtol)], i.e. phi in a
    band of width (sqrt(window) - 1) sqrt(vtol) / c above onset, c = d sqrt(V/N)/d phi. When
    both reach the same jammed state their phi differ by less than that width."""
    vtol, window = 1e-14, 1.01
    for seed in range(3):
        bisection = make(model, mu=mu, seed=seed)
        secant = make(model, mu=mu, seed=seed, search="secant")
        assert bisection.status == secant.status == "ok"
        width = (math.sqrt(window) - 1) * math.sqrt(vtol) / onset_slope(bisection, model, mu)
        assert abs(secant.phi - bisection.phi) < width


def test_secant_is_deterministic():
    """The same seed gives identical arrays."""
    a = make("ga", seed=2, search="secant")
    b = make("ga", seed=2, search="secant")
    assert a.phi == b.phi and a.n_force_evaluations == b.n_force_evaluations
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.theta, b.theta)


@pytest.mark.parametrize("kwargs,status", [
    ({"max_steps": 3}, "not_converged"),
    ({"max_minimizations": 50}, "max_minimizations"),
    ({"max_force_evaluations": 1000}, "max_force_evaluations"),
])
def test_secant_caps_report_their_status(kwargs, status):
    """Caps end a secant search with the same statuses as a bisection."""
    p = make("frictionless", search="secant", **kwargs)
    assert p.status == status and p.status in STATUSES


def test_secant_with_a_coarse_first_step():
    """From dphi = 1e-2 the search after the overshoot is long: the secant still ends 'ok'
    in the window, with fewer relaxations than bisection."""
    bisection = make("ga", dphi=1e-2)
    secant = make("ga", dphi=1e-2, search="secant")
    assert secant.status == bisection.status == "ok"
    assert 1e-14 < secant.energy / 12 < 1.01e-14
    assert secant.n_minimizations < bisection.n_minimizations


def test_bad_search_names_the_key():
    with pytest.raises(ValueError, match="search"):
        make("frictionless", search="newton")
