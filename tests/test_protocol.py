"""The compressive quench: stopping criterion, start equivalence, statuses, reproducibility."""

import numpy as np
import pytest

from fricjam.protocol import QuenchParameters, quench


def make(model, n=12, mu=0.3, seed=0, **kwargs):
    return quench(model, n, mu, 16, np.random.default_rng(seed), QuenchParameters(**kwargs))


@pytest.mark.parametrize("model", ["frictionless", "ga", "cs"])
def test_ok_packings_meet_the_stopping_criterion(model):
    """An 'ok' packing has Vtol < V/N < 1.01 Vtol and mean overlap below 1e-7."""
    p = make(model)
    assert p.status == "ok"
    assert 1e-14 < p.energy / 12 < 1.01e-14
    assert 0 < p.mean_overlap < 1e-7
    assert 0.6 < p.phi < 0.9
    assert p.extra["pressure"] > 0


@pytest.mark.parametrize("model,mu", [("frictionless", 1.0), ("ga", 0.1), ("cs", 0.5)])
def test_contact_start_matches_zero_density_start(model, mu):
    """Jumping to the first touching density skips only empty steps: the same packings up to
    rounding (chaotic relaxation may rarely amplify rounding into a neighbouring minimum).
    With single steps: an approach's coarse grid starts where the quench does."""
    same = 0
    for seed in range(3):
        zero = make(model, mu=mu, seed=seed, start="zero", approach=1)
        jump = make(model, mu=mu, seed=seed, start="contact", approach=1)
        assert jump.status == zero.status
        assert jump.n_minimizations < zero.n_minimizations
        assert abs(jump.phi - zero.phi) < 1e-4
        same += abs(jump.phi - zero.phi) < 1e-12 and np.abs(jump.x - zero.x).max() < 1e-9
    assert same >= 2


def test_same_seed_same_arrays():
    """The same key and seed give identical arrays."""
    a, b = make("ga", seed=3), make("ga", seed=3)
    assert a.phi == b.phi
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.theta, b.theta)


def test_capped_relaxation_reports_not_converged():
    """A relaxation cap turns into a status, never a hang or a silent ok."""
    assert make("frictionless", max_steps=3).status == "not_converged"


def test_minimization_cap_reports_its_status():
    """The cap on relaxations per packing has its own status."""
    assert make("frictionless", max_minimizations=50).status == "max_minimizations"


def test_force_evaluation_cap_reports_its_status():
    """The cap on force evaluations per packing has its own status."""
    assert make("ga", max_force_evaluations=1000).status == "max_force_evaluations"


def test_smallest_boxes_stop_at_the_minimum_image_limit():
    """N = 2 reaches sigma = L/2 before jamming: a clear status, not a wrong packing."""
    assert make("frictionless", n=2).status == "minimum_image"


@pytest.mark.parametrize("bad,message", [
    ({"dphi": 0}, "dphi"), ({"vtol": -1}, "vtol"), ({"window": 1.0}, "window"),
    ({"start": "middle"}, "start"), ({"minimizer": "newton"}, "minimizer"),
    ({"max_steps": 0}, "max_steps"), ({"asperity_skin": -0.1}, "asperity_skin"),
    ({"asperity_skin": float("nan")}, "asperity_skin"),
    ({"expand": 0.5}, "expand"), ({"expand": float("inf")}, "expand"),
])
def test_bad_parameters_name_the_key(bad, message):
    """Bad protocol parameters fail before any work, naming the parameter."""
    with pytest.raises(ValueError, match=message):
        make("frictionless", **bad)


@pytest.mark.parametrize("model,n,mu,na", [
    ("ga", 7, 0.1, 16), ("ga", 0, 0.1, 16), ("ga", 12, 0.1, 2), ("ga", 12, 0.0, 16),
    ("cs", 12, -1.0, 0), ("granite", 12, 0.1, 16),
])
def test_bad_keys_are_clear_errors(model, n, mu, na):
    """Odd or small N, Na < 3, mu <= 0 and unknown models are ValueErrors."""
    with pytest.raises(ValueError):
        quench(model, n, mu, na, np.random.default_rng(0))


def test_touch_scale_is_the_first_contact():
    """The jump target: just below the touch scale no pair overlaps, just above one does."""
    from fricjam.particles import smooth_disks
    from fricjam.protocol import _touch_scale

    disks = smooth_disks(20)
    x, y = np.random.default_rng(5).uniform(0, 1, (2, 20))
    touch = _touch_scale(x, y, disks.outer_radius, 1.0)
    dx = x[:, None] - x[None, :]
    dy = y[:, None] - y[None, :]
    dx -= np.round(dx)
    dy -= np.round(dy)
    dist = np.hypot(dx, dy) + np.eye(20) * 10
    sigma = disks.outer_radius[:, None] + disks.outer_radius[None, :]
    assert not np.any(dist < sigma * touch * (1 - 1e-12))
    assert np.sum(np.triu(dist < sigma * touch * (1 + 1e-9))) == 1


def test_capped_packing_reports_the_fraction_it_was_relaxed_at():
    """Whatever the status, phi describes the returned positions: rerelaxing them at that
    phi changes nothing (they are a relaxed state there)."""
    from fricjam.minimize import ZERO_ENERGY, relax_state
    from fricjam.protocol import relaxation_settings

    p = make("frictionless", max_minimizations=4000)
    assert p.status == "max_minimizations"
    s = p.particles
    x, y = p.x.copy(), p.y.copy()
    result = relax_state("frictionless", s, x, y, p.theta.copy(),
                         relaxation_settings(QuenchParameters(), "frictionless"), np.ones(12))
    assert result.outcome == ZERO_ENERGY and result.evaluations == 1


@pytest.mark.slow
def test_listed_and_windowed_ga_engines_give_equivalent_packings():
    """The asperity-level list (default) and the window search make packings of the same
    quality: both jammed, isostatic within the rattler count, same status. (Their phi_J
    differ seed by seed through rounding; the ensembles are compared in
    benchmarks/equivalence.py.)"""
    from fricjam.analysis import ContactSummary

    for skin in (QuenchParameters().asperity_skin, 0.0):
        packing = quench("ga", 12, 0.1, 16, np.random.default_rng(3),
                         QuenchParameters(asperity_skin=skin))
        assert packing.status == "ok"
        summary = ContactSummary().compute("ga", packing, mu=0.1)
        assert summary.n_caa >= summary.n_isostatic


def test_identity_follows_what_the_packings_depend_on():
    """The pack rules' rerun key: an explicit default is the default; a GA geometry
    reading changes the GA packings' identity and not the CS or frictionless ones';
    any other field changes every model's."""
    from fricjam.stages.pack import quench_identity

    default = QuenchParameters()
    geometry = QuenchParameters(ga_core="inner")
    step = QuenchParameters(dphi=2 * default.dphi)
    for model in ("ga", "cs", "frictionless"):
        assert quench_identity(QuenchParameters(ga_core=default.ga_core), model) == \
            quench_identity(default, model)
        assert quench_identity(step, model) != quench_identity(default, model)
    assert quench_identity(geometry, "ga") != quench_identity(default, "ga")
    assert quench_identity(geometry, "cs") == quench_identity(default, "cs")
    assert quench_identity(geometry, "frictionless") == quench_identity(default, "frictionless")
