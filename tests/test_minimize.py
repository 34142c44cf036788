"""The relaxation (minimize.py): FIRE and damped dynamics on frictionless disks, the step
cap, the neighbour-list staleness rule, rotational masses, and the projective steps of the
damped dynamics (``QuenchParameters.projective``)."""

import numpy as np
import pytest

from fricjam import geometry, minimize, particles
from fricjam.models import KT_RATIO, MODEL_ID, disks, ga
from fricjam.protocol import QuenchParameters, quench, relaxation_settings
from fricjam.stages.validate import validate_packings

BOX = 1.0


def relax_params(max_steps=200_000):
    """Every slot of the relaxation's settings, from a ``QuenchParameters`` (faster FIRE
    steps and stronger damping than the defaults, for small test systems)."""
    params = QuenchParameters(max_steps=max_steps, dt_max=0.7, dt_start=0.7, damping=1.0,
                              dt_damped=0.05)
    return relaxation_settings(params, "frictionless")


def smooth(s):
    """``minimize.Shapes`` of smooth disks of outer radii ``s``."""
    n = len(s)
    return minimize.Shapes(s, s.copy(), np.zeros(n), np.zeros(n, np.int64), s.copy())


def energy(x, y, s, pi, pj):
    n = len(x)
    return disks.energy_forces(x, y, s, BOX, 0.0, pi, pj,
                               geometry.pair_images(x, y, BOX, 0.0, pi, pj), np.zeros(n),
                               np.zeros(n), np.zeros(n))


def _relax_frictionless(method, phi, seed, n=16):
    g = np.random.default_rng([seed, 5])
    p = particles.smooth_disks(n)
    s = p.outer_radius * np.sqrt(phi * BOX**2 / np.sum(p.area))
    x, y = g.uniform(0, BOX, n), g.uniform(0, BOX, n)
    th = np.zeros(n)
    pi, pj = geometry.candidate_pairs(x, y, s, BOX, 0.0, 0.0)
    e0 = energy(x, y, s, pi, pj)
    settings = relax_params()._replace(method=method)
    e, outcome, evals, _ = minimize.relax_state("frictionless", smooth(s), x, y, th, settings,
                                                np.full(n, 0.5))
    return e0, e, outcome, evals, x, y, s


@pytest.mark.parametrize("method", [minimize.FIRE, minimize.DAMPED])
def test_relax_below_jamming_reaches_zero_energy(method):
    """Below jamming (phi = 0.6) relaxation removes every overlap: ZERO_ENERGY."""
    e0, e, outcome, evals, x, y, s = _relax_frictionless(method, 0.6, 1)
    assert e0 > 1e-6
    assert outcome == minimize.ZERO_ENERGY
    assert e < e0 and e / len(x) < 1e-14
    assert 1 < evals <= 200_001


@pytest.mark.parametrize("method", [minimize.FIRE, minimize.DAMPED])
def test_relax_above_jamming_converges_to_a_minimum(method):
    """Above jamming (phi = 0.95): CONVERGED, lower energy, small forces, stable Hessian."""
    e0, e, outcome, evals, x, y, s = _relax_frictionless(method, 0.95, 2)
    assert outcome == minimize.CONVERGED, (outcome, evals)
    assert 0 < e < e0
    xw, yw = x.copy(), y.copy()
    geometry.wrap_positions(xw, yw, BOX, 0.0)
    pi, pj = geometry.candidate_pairs(xw, yw, s, BOX, 0.0, 0.0)
    fx, fy = np.zeros(len(x)), np.zeros(len(x))
    e1 = disks.energy_forces(xw, yw, s, BOX, 0.0, pi, pj,
                             geometry.pair_images(xw, yw, BOX, 0.0, pi, pj), fx, fy,
                             np.zeros(len(x)))
    assert e1 == pytest.approx(e, rel=1e-9)
    f0 = np.sqrt(2 * e / len(x)) / (2 * np.mean(s))
    assert max(np.max(np.abs(fx)), np.max(np.abs(fy))) < 1e-6 * f0
    eig = np.linalg.eigvalsh(disks.hessian(xw, yw, s, BOX, 0.0, pi, pj, np.arange(len(x))))
    assert eig.min() > -1e-8 * eig.max()


def test_relax_max_steps_is_reported():
    """A relaxation cut short reports MAX_STEPS instead of claiming convergence."""
    n = 16
    g = np.random.default_rng(9)
    p = particles.smooth_disks(n)
    s = p.outer_radius * np.sqrt(0.95 / np.sum(p.area))
    x, y = g.uniform(0, 1, n), g.uniform(0, 1, n)
    outcome = minimize.relax_state("frictionless", smooth(s), x, y, np.zeros(n),
                                   relax_params(max_steps=5), np.full(n, 0.5)).outcome
    assert outcome == minimize.MAX_STEPS


def naive_drift_steps(d1, d2, sigma_min, most, budget):
    """``minimize._drift_steps`` written out on stacked ``(3, N)`` half-window sums."""
    if not np.sum(d2**2) > 0:
        return 0.0
    half = minimize.SETTLE // 2
    rate = np.linalg.norm(d2 - d1) / np.linalg.norm(d2) / half
    steps = most if rate == 0 else min(most, budget / rate)
    return min(steps, minimize.JUMP_LENGTH * sigma_min * half / np.max(np.abs(d2)))


@pytest.mark.parametrize("seed", range(6))
def test_drift_steps_against_naive(seed):
    g = np.random.default_rng(seed)
    n = 10
    d2 = g.standard_normal((3, n)) * 10.0 ** g.uniform(-12, -6)
    d1 = d2 * (1 + 10.0 ** g.uniform(-6, 0) * g.standard_normal((3, n)))
    sigma_min, most, budget = 0.05, 10.0 ** g.uniform(1, 6), 10.0 ** g.uniform(-1, 0.5)
    got = minimize._drift_steps((*d1, *d2), sigma_min, most, budget)
    assert got == pytest.approx(naive_drift_steps(d1, d2, sigma_min, most, budget), rel=1e-12)
    # the jump never moves a particle further than JUMP_LENGTH sigma_min
    assert got * np.max(np.abs(d2)) / (minimize.SETTLE // 2) <= (
        minimize.JUMP_LENGTH * sigma_min * (1 + 1e-12))


def test_drift_steps_without_drift_or_change():
    zero = np.zeros(4)
    assert minimize._drift_steps((zero,) * 6, 0.1, 1e5, 0.2) == 0.0
    d = np.full(4, 1e-12)
    # a drift that does not change is limited only by `most` and the jump length
    assert minimize._drift_steps((d,) * 6, 0.1, 50.0, 0.2) == 50.0


def _dense_cs(seed, n=16, phi=0.9):
    g = np.random.default_rng([seed, 11])
    p = particles.smooth_disks(n)
    s = p.outer_radius * np.sqrt(phi / np.sum(p.area))
    return g.uniform(0, BOX, n), g.uniform(0, BOX, n), np.zeros(n), s


def _relax_cs(x, y, th, s, mu, projective):
    n = x.size
    ut = np.zeros((n, n))
    settings = relaxation_settings(QuenchParameters(projective=projective), "cs")
    e, outcome, evals, _ = minimize.relax_state("cs", smooth(s), x, y, th, settings,
                                                np.full(n, 0.5),
                                                history=minimize.History(ut, KT_RATIO, mu))
    return e, outcome, evals, ut


@pytest.mark.parametrize("projective", [0.0, 1e5])
@pytest.mark.parametrize("seed", range(3))
def test_relaxation_keeps_coulomb_and_reset(seed, projective):
    """With the default steps (first steps of a dense random start are longer than the
    skin) and with projective steps a CS relaxation converges, every contact obeys
    ``k_t |u_t| <= mu f_n`` and open pairs carry no history."""
    mu, kt_ratio = 0.3, QuenchParameters().kt_ratio
    x, y, th, s = _dense_cs(seed)
    e, outcome, evals, ut = _relax_cs(x, y, th, s, mu, projective)
    assert outcome in (minimize.CONVERGED, minimize.ZERO_ENERGY), (outcome, evals)
    geometry.wrap_positions(x, y, BOX, 0.0)
    n = x.size
    for i in range(n - 1):
        for j in range(i + 1, n):
            dx, dy = geometry.minimum_image(x[j] - x[i], y[j] - y[i], BOX, 0.0)
            sig, r = s[i] + s[j], np.hypot(dx, dy)
            if r >= sig:
                assert ut[i, j] == 0.0
            else:
                assert kt_ratio * abs(ut[i, j]) <= mu * (sig - r) * (1 + 1e-9)


def test_projective_relaxation_reaches_the_same_minimum_without_friction_history():
    """At tiny mu (history negligible) a dense CS packing relaxes to the same energy with
    and without projective steps: the jumps follow the damped path's slow drift."""
    x, y, th, s = _dense_cs(4)
    e0, o0, n0, _ = _relax_cs(x.copy(), y.copy(), th.copy(), s, 1e-9, 0.0)
    e1, o1, n1, _ = _relax_cs(x.copy(), y.copy(), th.copy(), s, 1e-9, 1e5)
    assert o0 == o1 == minimize.CONVERGED
    assert e1 == pytest.approx(e0, rel=1e-6)


def test_projective_off_is_the_explicit_engine():
    """``projective = 0`` is the explicit engine bit for bit: the packing below as made by
    fricjam 2951660, the commit before projective steps (phi_J, force evaluations), whose
    quench had neither the expansion nor the approach."""
    off = quench("cs", 12, 0.5, 0, np.random.default_rng(3),
                 QuenchParameters(projective=0, expand=1.0, approach=1))
    assert (off.status, off.phi, off.n_force_evaluations) == ("ok", 0.728974237060547, 120591)


@pytest.mark.parametrize("mu", [0.01, 1.0])
def test_projective_packing_is_balanced(mu):
    """A CS packing made with projective steps ends ``ok`` and passes the force and torque
    balance check of the stability stage."""
    from fricjam import io

    params = QuenchParameters(projective=1e5)
    packing = quench("cs", 16, mu, 0, np.random.default_rng(7), params)
    assert packing.status == "ok"
    dataset = io.build_dataset([packing], {"model": "cs", "Na": 0, "mu": mu, "seed": 0},
                               params=params)
    assert bool(validate_packings(dataset)["mechanically_stable"].values[0])


def naive_stale(x, y, th, rim, growth, skin, asperity_skin, ref):
    """``minimize._stale`` written out: the largest displacement and the largest rim arc
    since the build, against the two skins."""
    xref, yref, thref, _ = ref
    moved = np.max(np.hypot(x - xref, y - yref))
    arc = np.max(rim * np.abs(th - thref))
    return bool(2 * (moved + growth) > skin or 2 * (moved + arc + growth) > asperity_skin)


@pytest.mark.parametrize("seed", range(8))
def test_stale_against_naive(seed):
    """Random displacements, rotations and growths on both sides of both skins."""
    g = np.random.default_rng(seed)
    n = 9
    ref = (g.uniform(0, 1, n), g.uniform(0, 1, n), g.uniform(0, 6, n), np.zeros(n))
    rim = g.uniform(0.01, 0.03, n)
    skin, asperity_skin = 0.01, 10.0 ** g.uniform(-4, -2)
    for scale in (1e-5, 1e-4, 1e-3, 1e-2):
        x = ref[0] + scale * g.standard_normal(n)
        y = ref[1] + scale * g.standard_normal(n)
        th = ref[2] + 10 * scale * g.standard_normal(n)
        growth = scale * g.uniform()
        got = minimize._stale(x, y, th, rim, growth, skin, asperity_skin, ref)
        assert got == naive_stale(x, y, th, rim, growth, skin, asperity_skin, ref)


def test_rotational_masses_follow_their_formula():
    """GA: ``(R/s)^2 min(1, 100 mu_eff)``; CS: a uniform disk's 1/2 in ``u = s theta``."""
    for mu in (1e-3, 0.05, 1.0):
        p = particles.ga_disks(8, mu, 16)
        expected = (p.rim_radius / p.outer_radius) ** 2 * min(1.0, 100 * mu)
        np.testing.assert_allclose(minimize.rotational_masses(p, "ga", mu), expected,
                                   rtol=1e-15)
    p = particles.smooth_disks(8)
    np.testing.assert_array_equal(minimize.rotational_masses(p, "cs", 1.0), np.full(8, 0.5))


@pytest.mark.parametrize("model,mu", [("ga", 0.1), ("cs", 0.5)])
def test_relax_state_is_the_kernel_with_the_models_defaults(model, mu):
    """``relaxation_settings`` takes the model's default method (FIRE for GA, damped
    dynamics for CS), and ``relax_state`` runs it on the kernels' records: the same state
    bit for bit as ``relax_with_pairs`` called by hand."""
    n = 10
    g = np.random.default_rng(4)
    p = particles.ga_disks(n, mu, 16) if model == "ga" else particles.smooth_disks(n)
    scale = np.sqrt(0.9 / np.sum(p.area))
    shapes = minimize.kernel_shapes_of(p.scaled(scale))
    start = g.uniform(0, 1, n), g.uniform(0, 1, n), g.uniform(0, 6, n)
    settings = relaxation_settings(QuenchParameters(), model)
    masses = minimize.rotational_masses(p, model, mu)
    history = model == "cs"
    assert settings.method == (minimize.DAMPED if history else minimize.FIRE)
    a = [v.copy() for v in start]
    ut_a = np.zeros((n, n))
    got = minimize.relax_state(model, shapes, *a, settings, masses,
                               history=minimize.History(ut_a, KT_RATIO, mu) if history else None)
    b = [v.copy() for v in start]
    ut_b = np.zeros((n, n))
    want = minimize.relax_with_pairs(
        MODEL_ID[model], minimize.Positions(*b), minimize.System(shapes, 1.0, 0.0),
        minimize.History(ut_b, KT_RATIO, mu) if history else minimize.no_history(), masses,
        settings, minimize.empty_neighbours(n), ga.scratch_buffer(shapes.n_asperities))
    assert got[:3] == want[:3]
    for u, v in zip(a, b):
        np.testing.assert_array_equal(u, v)
    if history:
        np.testing.assert_array_equal(ut_a, ut_b)


def naive_stop(energy, f, scale, vtol, ftol, sigma_mean, evaluations, max_steps):
    """The stopping rules of the module docstring, written out; ``f``: ``(3, N)`` forces
    (finite or infinite: a NaN force is caught by the energy after it, see
    ``test_coincident_disks_end_non_finite``), the rotational row judged times ``scale``."""
    n = f.shape[1]
    f = np.vstack([f[:2], f[2] * scale])
    if not np.isfinite(energy):
        return minimize.NON_FINITE
    if energy / n < vtol:
        return minimize.ZERO_ENERGY
    if not np.all(np.isfinite(f)):
        return minimize.NON_FINITE
    if np.max(np.abs(f)) < ftol * np.sqrt(2 * energy / n) / sigma_mean:
        return minimize.CONVERGED
    return minimize.MAX_STEPS if evaluations > max_steps else minimize.RUNNING


@pytest.mark.parametrize("seed", range(8))
def test_stop_against_naive(seed):
    g = np.random.default_rng([seed, 11])
    n = 12
    work = minimize.work_arrays(n)
    f = g.standard_normal((3, n)) * 10.0 ** g.uniform(-9, -3)
    if seed == 7:
        f[1, 3] = -np.inf
    work.fx[:], work.fy[:], work.fu[:] = f
    energy = [1e-20, 1e-10, np.inf, 1e-6][seed % 4] * n
    evaluations = int(g.integers(1, 20))
    scale = 10.0 ** g.uniform(0, 3, n)  # s / R of GA disks from 1 to 1000
    args = (1e-16, float(10.0 ** g.uniform(-4, 0)), 0.1, evaluations, 10)
    assert (minimize._stop(energy, work, scale, *args)
            == naive_stop(energy, f, scale, *args))


def test_rotation_scale_is_s_over_r_for_ga_with_the_asperity_residual_only():
    s, rim = np.array([1.0, 1.4]), np.array([0.01, 0.5])
    np.testing.assert_allclose(minimize._rotation_scale(MODEL_ID["ga"], s, rim, True),
                               s / rim)
    for model, asperity in (("ga", False), ("cs", True), ("frictionless", True)):
        np.testing.assert_array_equal(
            minimize._rotation_scale(MODEL_ID[model], s, rim, asperity), np.ones(2))


def test_a_torque_the_coordinate_rule_passes_the_asperity_rule_holds():
    """Forces balanced, one torque below the tolerance as ``tau / s`` but above it as
    ``tau / R`` (``s / R = 100``): the coordinate rule stops, the asperity rule runs on."""
    n = 4
    work = minimize.work_arrays(n)
    energy, ftol, sigma_mean = 1e-10 * n, 1e-6, 0.1
    threshold = ftol * np.sqrt(2 * energy / n) / sigma_mean
    work.fu[2] = 0.1 * threshold  # tau / s; tau / R is 10 thresholds
    scale = np.full(n, 100.0)
    args = (1e-16, ftol, sigma_mean, 1, 10)
    assert minimize._stop(energy, work, np.ones(n), *args) == minimize.CONVERGED
    assert minimize._stop(energy, work, scale, *args) == minimize.RUNNING


def _relaxed_ga(rule, seed=4, n=12, mu_eff=1e-3):
    """A dense random GA state at small ``mu_eff`` relaxed under ``rule``: the particles and
    the forces at the end."""
    g = np.random.default_rng([seed, 29])
    p = particles.ga_disks(n, mu_eff, 16)
    scale = np.sqrt(0.9 * BOX**2 / np.sum(p.area))
    shapes = minimize.Shapes(*(np.asarray(v, float) * scale for v in (
        p.outer_radius, p.rim_radius, p.asperity_radius)),
        np.asarray(p.n_asperities, np.int64), np.asarray(p.core_radius, float) * scale)
    x, y, th = g.uniform(0, BOX, n), g.uniform(0, BOX, n), g.uniform(0, 2 * np.pi, n)
    params = QuenchParameters(rotation_residual=rule)
    settings = relaxation_settings(params, "ga")
    masses = minimize.rotational_masses(p, "ga", mu_eff)
    energy, outcome, *_ = minimize.relax_state("ga", shapes, x, y, th, settings, masses)
    assert outcome == minimize.CONVERGED, outcome
    pi, pj = geometry.candidate_pairs(x, y, shapes.outer_radius, BOX, 0.0, 0.0)
    f = [np.zeros(n) for _ in range(3)]
    e = ga.energy_forces(x, y, th, *shapes[:3],
                         shapes.core_radius, shapes.n_asperities, BOX, 0.0, pi, pj, *f,
                         ga.scratch_buffer(shapes.n_asperities))
    threshold = params.ftol * np.sqrt(2 * e / n) / (2 * np.mean(shapes.outer_radius))
    return shapes, f, threshold


def test_the_asperity_rule_holds_every_ga_coordinate_on_the_asperity_scale():
    """At ``mu_eff = 1e-3`` (``s / R`` near 100): after a relaxation under the asperity rule
    every force and every ``tau / R`` is below the tolerance; under the coordinate rule the
    forces and ``tau / s`` are, but ``tau / R`` is not."""
    shapes, (fx, fy, fu), threshold = _relaxed_ga("asperity")
    tau_over_r = np.abs(fu) * shapes.outer_radius / shapes.rim_radius
    assert max(np.abs(fx).max(), np.abs(fy).max(), tau_over_r.max()) < threshold
    shapes, (fx, fy, fu), threshold = _relaxed_ga("coordinate")
    assert max(np.abs(fx).max(), np.abs(fy).max(), np.abs(fu).max()) < threshold
    assert (np.abs(fu) * shapes.outer_radius / shapes.rim_radius).max() > threshold


@pytest.mark.parametrize("method", [minimize.FIRE, minimize.DAMPED])
def test_coincident_disks_end_non_finite(method):
    """Two disks at one point: their force is 0/0, and the relaxation ends NON_FINITE
    instead of passing the NaN on as a converged state."""
    n = 6
    p = particles.smooth_disks(n)
    s = p.outer_radius * np.sqrt(0.5 / np.sum(p.area))
    x = np.array([0.3, 0.3, 0.8, 0.1, 0.6, 0.9])
    y = np.array([0.3, 0.3, 0.8, 0.9, 0.1, 0.4])
    outcome = minimize.relax_state("frictionless", smooth(s), x, y, np.zeros(n),
                                   relax_params()._replace(method=method), np.ones(n)).outcome
    assert outcome == minimize.NON_FINITE
