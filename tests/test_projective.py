"""Projective steps of the damped dynamics (``QuenchParameters.projective``)."""

import numpy as np
import pytest

from fricjam import geometry, minimize, particles
from fricjam.models import ga
from fricjam.protocol import QuenchParameters, parameter_vector, quench
from fricjam.stages.validate import validate_packings

BOX = 1.0


def naive_drift_steps(d1, d2, sigma_min, most):
    """``minimize._drift_steps`` written out on stacked ``(3, N)`` half-window sums."""
    if not np.sum(d2**2) > 0:
        return 0.0
    half = minimize.SETTLE // 2
    rate = np.linalg.norm(d2 - d1) / np.linalg.norm(d2) / half
    steps = most if rate == 0 else min(most, minimize.DRIFT_BUDGET / rate)
    return min(steps, minimize.JUMP_LENGTH * sigma_min * half / np.max(np.abs(d2)))


@pytest.mark.parametrize("seed", range(6))
def test_drift_steps_against_naive(seed):
    g = np.random.default_rng(seed)
    n = 10
    d2 = g.standard_normal((3, n)) * 10.0 ** g.uniform(-12, -6)
    d1 = d2 * (1 + 10.0 ** g.uniform(-6, 0) * g.standard_normal((3, n)))
    sigma_min, most = 0.05, 10.0 ** g.uniform(1, 6)
    got = minimize._drift_steps(*d1, *d2, sigma_min, most)
    assert got == pytest.approx(naive_drift_steps(d1, d2, sigma_min, most), rel=1e-12)
    # the jump never moves a particle further than JUMP_LENGTH sigma_min
    assert got * np.max(np.abs(d2)) / (minimize.SETTLE // 2) <= (
        minimize.JUMP_LENGTH * sigma_min * (1 + 1e-12))


def test_drift_steps_without_drift_or_change():
    zero = np.zeros(4)
    assert minimize._drift_steps(zero, zero, zero, zero, zero, zero, 0.1, 1e5) == 0.0
    d = np.full(4, 1e-12)
    # a drift that does not change is limited only by `most` and the jump length
    assert minimize._drift_steps(d, d, d, d, d, d, 0.1, 50.0) == 50.0


def _dense_cs(seed, n=16, phi=0.9):
    g = np.random.default_rng([seed, 11])
    p = particles.smooth_disks(n)
    s = p.outer_radius * np.sqrt(phi / np.sum(p.area))
    return g.uniform(0, BOX, n), g.uniform(0, BOX, n), np.zeros(n), s


def _relax_cs(x, y, th, s, mu, projective):
    n = x.size
    ut = np.zeros((n, n))
    nasp = np.zeros(n, np.int64)
    vec = parameter_vector(QuenchParameters(projective=projective), mu)
    e, outcome, evals = minimize.relax(
        minimize.DAMPED, 2, x, y, th, s, s.copy(), np.zeros(n), nasp, BOX, 0.0, ut,
        np.ones(n), np.full(n, 0.5), vec, ga.scratch_buffer(nasp))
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
    fricjam 2951660, the commit before projective steps (phi_J, force evaluations)."""
    off = quench("cs", 12, 0.5, 0, np.random.default_rng(3), QuenchParameters(projective=0))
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
