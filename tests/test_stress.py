"""Stress tests: every method driven to its limits ends with a status or a one-line error.

Iteration caps, nearly singular dynamical matrices, extreme friction, the smallest sizes, a
GA disk trapped inside another's core and non-finite coordinates. Each test states the
failure it guards against; numbers measured with these seeds are in the docstrings.
"""

import math

import numpy as np
import pytest

from fricjam import io, minimize, protocol, slide
from fricjam.particles import GAGeometry
from fricjam.stages import validate

P = protocol.QuenchParameters
SMALL = {"ga": ("ga", 0.1, 16), "cs": ("cs", 0.1, 0), "frictionless": ("frictionless", 0.0, 0)}


def quench(model, n, mu, na, seed=0, **params):
    return protocol.quench(model, n, mu, na, np.random.default_rng(seed), P(**params))


def dataset(packings, model, mu, na):
    return io.build_dataset(packings, {"model": model, "Na": na, "mu": mu, "seed": 0},
                            params=P())


def relax(model, mu, particles, x, y, theta, ut=None, **params):
    """``minimize.relax_state`` with the model's default method (CS: the history ``ut``);
    returns its ``RelaxResult``."""
    history = None if ut is None else minimize.History(ut, P(**params).kt_ratio, mu)
    return minimize.relax_state(model, particles, x, y, theta,
                                protocol.relaxation_settings(P(**params), model),
                                minimize.rotational_masses(particles, model, mu),
                                history=history)


def assert_finite_state(packing):
    assert math.isfinite(packing.phi) and packing.phi > 0
    assert np.all(np.isfinite(packing.x)) and np.all(np.isfinite(packing.y))


# ------------------------------------------------------------------ iteration caps


@pytest.mark.parametrize("model", sorted(SMALL))
@pytest.mark.parametrize("cap, status", [
    ({"max_steps": 5}, "not_converged"),
    ({"max_minimizations": 3}, "max_minimizations"),
    ({"max_force_evaluations": 50}, "max_force_evaluations"),
])
def test_iteration_caps_end_with_their_status(model, cap, status):
    """A tiny cap ends the quench at once with the cap's status (N = 12: GA needed 678
    relaxations before one took more than 5 steps; 3 relaxations; 53 evaluations)."""
    packing = quench(*SMALL[model][:1], 12, *SMALL[model][1:], **cap)
    assert packing.status == status
    assert_finite_state(packing)
    if "max_minimizations" in cap:
        assert packing.n_minimizations == 3
    if "max_force_evaluations" in cap:
        # checked after each relaxation: at most one relaxation beyond the cap
        assert 50 <= packing.n_force_evaluations < 50 + 10 * packing.n_minimizations
    if "max_steps" in cap:
        assert packing.n_force_evaluations <= 7 * packing.n_minimizations


@pytest.mark.parametrize("model", sorted(SMALL))
def test_relaxation_step_cap_returns_max_steps(model):
    """An overlapping configuration relaxed with max_steps = 3 stops after 4 evaluations."""
    model, mu, na = SMALL[model]
    particles = protocol.make_particles(model, 12, mu, na).scaled(0.12)
    x, y, theta = protocol.initial_state(12, np.random.default_rng(3))
    ut = np.zeros((12, 12)) if model == "cs" else None
    energy, outcome, evaluations, _ = relax(model, mu, particles, x, y, theta, ut, max_steps=3)
    assert outcome == minimize.MAX_STEPS
    assert evaluations == 4
    assert math.isfinite(energy) and energy > 0


def test_capped_packings_are_not_validated():
    """Packings with a cap status keep it through the validate stage, never stable, with
    NaN mode numbers and condition number."""
    packings = [quench("ga", 12, 0.1, 16, seed, max_minimizations=3) for seed in (0, 1)]
    st = validate.validate_packings(dataset(packings, "ga", 0.1, 16))
    assert list(io.status_names(st)) == ["max_minimizations"] * 2
    assert np.all(st["mechanically_stable"].values == 0)
    assert np.all(np.isnan(st["condition_number"].values))
    assert np.all(np.isnan(st["n_positive_modes"].values))


def test_cap_parameters_below_one_are_one_line_errors():
    for name in ("max_steps", "max_minimizations", "max_force_evaluations"):
        with pytest.raises(ValueError, match=f"^{name} must be >= 1"):
            quench("ga", 6, 0.1, 16, **{name: 0})


# ------------------------------------------------------------------ nearly singular matrices


@pytest.fixture(scope="module")
def ga_with_rattlers():
    """GA N = 12, mu_eff = 0.1: seeds whose packings have rattlers (seed 1: 2 rattlers)."""
    packings = [quench("ga", 12, 0.1, 16, seed) for seed in (1, 2)]
    ds = dataset(packings, "ga", 0.1, 16)
    return ds, validate.validate_packings(ds)


def test_rattlers_kept_in_make_the_dynamical_matrix_singular(ga_with_rattlers):
    """With the rattlers kept, each rattler adds zero or negative modes: fewer than 3N - 2
    positive modes and an infinite (or > 1e10) condition number; without them the same
    packing is stable with a condition number near 1e3."""
    ds, st = ga_with_rattlers
    checked = 0
    for k in range(ds.sizes["packing"]):
        if st["n_rattlers"].values[k] == 0 or io.status_names(ds)[k] != "ok":
            continue
        state = io.packing_state(ds, k)
        hess = validate.dynamical_matrix("ga", state, np.zeros(state.n, bool))
        eig = np.linalg.eigvalsh(hess)
        counts = validate.count_modes(hess)
        assert counts["n_positive_modes"] < 3 * state.n - 2
        assert validate.condition_number(eig) > 1e10
        assert st["mechanically_stable"].values[k] == 1
        assert 1 < st["condition_number"].values[k] < 1e6
        checked += 1
    assert checked > 0


def test_condition_number_definition():
    """Largest over smallest after dropping the 2 eigenvalues of smallest magnitude."""
    assert validate.condition_number(np.array([-1e-17, 1e-16, 2.0, 8.0])) == 4.0
    assert validate.condition_number(np.array([1e-17, 0.0, 1e-15, 8.0])) == 8.0 / 1e-15
    assert validate.condition_number(np.array([0.0, 0.0, 0.0, 8.0])) == math.inf
    assert validate.condition_number(np.array([1e-17, 1e-17, -1e-3, 8.0])) == math.inf
    assert math.isnan(validate.condition_number(np.array([0.0, 1.0])))


def test_opened_contacts_leave_no_matrix_and_no_crash(ga_with_rattlers):
    """Shrinking every disk of an ok packing by 1e-4 opens every contact: every disk is a
    rattler, nothing is left to hold, the packing is not stable, the matrix is empty."""
    ds, _ = ga_with_rattlers
    spread = ds.copy(deep=True)
    for name in ("outer_radius", "rim_radius", "asperity_radius"):
        spread[name].values = spread[name].values * (1 - 1e-4)
    st = validate.validate_packings(spread)
    ok = io.status_names(ds) == "ok"
    assert ok.any()
    np.testing.assert_array_equal(st["n_nonrattlers"].values[ok], 0)
    np.testing.assert_array_equal(st["mechanically_stable"].values[ok], 0)
    assert np.all(np.isnan(st["condition_number"].values[ok]))


# ------------------------------------------------------------------ extreme friction


def test_ga_huge_mu_eff_is_capped_by_the_core_and_stable():
    """mu_eff = 1e3 (a/R = 0.098): the core caps the measured small-small friction near
    1.45 (Na = 16); an N = 6 packing is ok and stable, condition number about 1e3."""
    measured = slide.largest_ratio("small-small", 1e3, 16)
    assert 1.3 < measured < 1.6
    packing = quench("ga", 6, 1e3, 16, 0)
    assert packing.status == "ok"
    st = validate.validate_packings(dataset([packing], "ga", 1e3, 16))
    assert st["mechanically_stable"].values[0] == 1
    assert 10 < st["condition_number"].values[0] < 1e5


def test_ga_tiny_mu_eff_respects_the_caps():
    """mu_eff = 1e-6 (a/R = 1e5: every asperity reaches every neighbour, about 10x the
    cost per evaluation) still stops at its evaluation cap."""
    packing = quench("ga", 6, 1e-6, 16, 0, max_force_evaluations=20_000)
    assert packing.status == "max_force_evaluations"
    assert_finite_state(packing)


@pytest.mark.slow
def test_ga_tiny_mu_eff_modes_reach_the_eigen_tolerance():
    """Documented limit: the condition number grows as about 3 / mu_eff**2 (3e6 at 1e-3),
    so at mu_eff = 1e-6 the soft rotations sit within a decade of eigen_tolerance = 1e-12
    of the largest eigenvalue (seed 2, N = 6: a condition number of 8e11 on one machine,
    3e12 on another, where 2 of the 16 modes fell below it). The verdict there is at the
    edge of resolution, so the test pins what holds on every machine: the condition number
    reaches the tolerance's decade and the verdict follows the mode count."""
    packing = quench("ga", 6, 1e-6, 16, 2)
    assert packing.status == "ok"
    st = validate.validate_packings(dataset([packing], "ga", 1e-6, 16))
    assert st["condition_number"].values[0] > 0.1 / validate.EIGEN_TOLERANCE
    full = st["n_positive_modes"].values[0] == st["n_expected_positive"].values[0]
    assert st["mechanically_stable"].values[0] == int(full)


@pytest.mark.parametrize("mu, seed", [(1e-6, 2), (1e3, 2)])
def test_cs_extreme_mu_is_ok_and_balanced(mu, seed):
    """CS at mu = 1e-6 and 1e3 (N = 6): ok packings in force and torque balance."""
    packing = quench("cs", 6, mu, 0, seed)
    assert packing.status == "ok"
    st = validate.validate_packings(dataset([packing], "cs", mu, 0))
    assert st["mechanically_stable"].values[0] == 1
    assert st["force_residual"].values[0] < 1e-4


@pytest.mark.parametrize("model, na", [("ga", 16), ("cs", 0)])
@pytest.mark.parametrize("mu", [0.0, -1.0, math.inf, math.nan])
def test_bad_mu_is_a_one_line_error(model, na, mu):
    with pytest.raises(ValueError, match="^mu must be a positive finite number"):
        quench(model, 6, mu, na)


# ------------------------------------------------------------------ smallest N


@pytest.mark.parametrize("n", [2, 4])
@pytest.mark.parametrize("model", ["ga", "cs", "frictionless"])
def test_two_and_four_disks_stop_at_the_minimum_image_limit(model, n):
    """N = 2 and 4 cannot jam before a contact distance reaches L/2 (N = 4 at phi near
    0.59): status minimum_image, never ok, for every seed tried."""
    mu, na = {"ga": (0.1, 16), "cs": (0.1, 0), "frictionless": (0.0, 0)}[model]
    for seed in range(3):
        packing = quench(model, n, mu, na, seed)
        assert packing.status == "minimum_image"
        assert math.isfinite(packing.phi) and 0 < packing.phi < 0.7


@pytest.mark.parametrize("model", ["ga", "cs", "frictionless"])
def test_six_disks_jam_within_the_minimum_image_limit(model):
    mu, na = {"ga": (0.1, 16), "cs": (0.1, 0), "frictionless": (0.0, 0)}[model]
    packing = quench(model, 6, mu, na, 0)
    assert packing.status == "ok"
    assert 2 * packing.particles.outer_radius.max() < 0.5 * packing.box_length
    st = validate.validate_packings(dataset([packing], model, mu, na))
    assert st["mechanically_stable"].values[0] == 1


@pytest.mark.parametrize("n, match", [(0, "N must be an integer >= 2"),
                                      (1, "N must be an integer >= 2"),
                                      (3, "N must be even"), (2.5, "N must be an integer")])
def test_bad_n_is_a_one_line_error(n, match):
    with pytest.raises(ValueError, match=f"^{match}"):
        protocol.make_particles("ga", n, 0.1, 16)


# ------------------------------------------------------------------ disk trapped in a core


def trapped_pair(mu_eff, offset=0.3):
    """A small and a large GA disk (outer radii 0.05, 0.07) in a unit box, the centre of
    the large one ``offset`` of its core radius away from the small one's centre; one a/R
    for both (``common_rho``), the geometry these tests describe."""
    particles = protocol.make_particles(
        "ga", 2, mu_eff, 16, GAGeometry(large_asperity_size="common_rho")).scaled(0.05)
    x = np.array([0.5, 0.5 + offset * particles.rim_radius[1]])
    return particles, x, np.array([0.5, 0.5]), np.array([0.0, 0.1])


def test_trapped_ga_disk_relaxes_into_the_core_and_is_not_stable():
    """GA has no core-core term: at mu_eff = 1 (a/R = 0.14) a disk whose centre starts
    inside another's core slides to the concentric position, a local minimum with
    V/N = 0.16; relax reports it converged. The validate stage must not call it stable
    (measured: 2 positive modes of 4, condition number inf)."""
    particles, x, y, theta = trapped_pair(1.0)
    energy, outcome, *_ = relax("ga", 1.0, particles, x, y, theta)
    assert outcome == minimize.CONVERGED
    assert energy / 2 > 1e-3
    assert math.hypot(x[1] - x[0], y[1] - y[0]) < 1e-3 * particles.rim_radius[1]
    packing = protocol.Packing(particles=particles, x=x, y=y, theta=theta, phi=0.1,
                               energy=energy, status="ok", n_minimizations=1,
                               n_force_evaluations=1, wall_time_s=0.0, mean_overlap=0.0,
                               model="ga", mu=1.0)
    st = validate.validate_packings(dataset([packing], "ga", 1.0, 16))
    assert st["mechanically_stable"].values[0] == 0


def test_trapped_ga_disk_is_expelled_at_small_mu_eff():
    """At mu_eff = 0.1 (a/R = 0.98) the asperities push the disk out: zero energy."""
    particles, x, y, theta = trapped_pair(0.1)
    energy, outcome, *_ = relax("ga", 0.1, particles, x, y, theta)
    assert outcome == minimize.ZERO_ENERGY and energy == 0.0


def test_quench_from_a_trapped_start_is_not_ok(monkeypatch):
    """Two coincident start points at mu_eff = 1: decompression cannot free the trapped
    pair (V is scale invariant), so the quench must end with a failure status, within its
    caps: decompression reaches phi = 0 and the packing is 'interpenetrated'."""
    start = protocol.initial_state

    def coincident(n, rng, box=1.0):
        x, y, theta = start(n, rng, box)
        x[1], y[1] = x[0] + 1e-9, y[0]
        return x, y, theta

    monkeypatch.setattr(protocol, "initial_state", coincident)
    packing = quench("ga", 6, 1.0, 16, 0, max_steps=2_000)
    assert packing.status == "interpenetrated"
    assert packing.n_minimizations < 1000


# ------------------------------------------------------------------ non-finite coordinates


@pytest.mark.parametrize("bad", [math.nan, math.inf])
@pytest.mark.parametrize("model", ["ga", "cs", "frictionless"])
def test_validate_flags_non_finite_coordinates(model, bad):
    """An ok packing whose stored x holds NaN or inf: not stable, counts -1, no matrix."""
    mu, na = SMALL[model][1:]
    packing = quench(model, 6, mu, na, 0)
    ds = dataset([packing, packing], model, mu, na)
    ds["x"].values[0, 3] = bad
    st = validate.validate_packings(ds)
    assert list(st["mechanically_stable"].values) == [0, 1]
    assert st["n_rattlers"].values[0] == -1 and st["n_nonrattlers"].values[0] == -1
    assert math.isnan(st["condition_number"].values[0])


@pytest.mark.parametrize("bad", [math.nan, math.inf])
@pytest.mark.parametrize("model", ["ga", "cs", "frictionless"])
def test_relax_with_non_finite_coordinates_is_non_finite(model, bad):
    mu, na = SMALL[model][1:]
    particles = protocol.make_particles(model, 12, mu, na).scaled(0.12)
    x, y, theta = protocol.initial_state(12, np.random.default_rng(3))
    x[3] = bad
    ut = np.zeros((12, 12)) if model == "cs" else None
    outcome = relax(model, mu, particles, x, y, theta, ut, max_steps=10_000).outcome
    assert outcome == minimize.NON_FINITE


@pytest.mark.parametrize("model", ["ga", "frictionless"])
def test_quench_from_a_non_finite_start_is_non_finite(model, monkeypatch):
    start = protocol.initial_state

    def broken(n, rng, box=1.0):
        x, y, theta = start(n, rng, box)
        x[1] = math.nan
        return x, y, theta

    monkeypatch.setattr(protocol, "initial_state", broken)
    mu, na = SMALL[model][1:]
    packing = quench(model, 12, mu, na, 0, max_minimizations=20_000)
    assert packing.status == "non_finite"
