"""Vibrational modes: mode character, D(omega) normalization, the modes stage."""

import numpy as np
import pytest

from fricjam import io
from fricjam.analysis import modes as md
from fricjam.models import cs
from fricjam.stages import validate
from fricjam.stages.modes import mode_dataset

from helpers import validated_files

CASES = {"ga": ("ga", 10, 0.01, 16), "frictionless": ("frictionless", 10, 0.0, 0),
         "cs": ("cs", 10, 0.1, 0)}


@pytest.fixture(scope="module")
def stages(tmp_path_factory):
    files = validated_files(tmp_path_factory.mktemp("modes"), CASES, seeds=(0, 1, 2, 3))
    return {key: (ds, stab, mode_dataset(ds, stab)) for key, (ds, _, stab) in files.items()}


# ------------------------------------------------------------------ mode character

def _unit(v):
    return v / np.linalg.norm(v)


def test_q_opt_of_co_and_counter_rotating_patterns():
    # a ring of 6 disks, neighbours in contact; pure rotations
    bonds_i, bonds_j = np.arange(6), (np.arange(6) + 1) % 6
    co = np.zeros((18, 1))
    co[2::3, 0] = 1.0
    counter = np.zeros((18, 1))
    counter[2::3, 0] = [1, -1, 1, -1, 1, -1]
    q_co = md.mode_character(_unit(co), 3, bonds_i, bonds_j)["q_opt"][0]
    q_counter = md.mode_character(_unit(counter), 3, bonds_i, bonds_j)["q_opt"][0]
    assert q_co == pytest.approx(1.0) and q_counter == pytest.approx(-1.0)
    # incoherent: random signs over many bonds average towards 0
    rng = np.random.default_rng(3)
    n = 400
    rand = np.zeros((3 * n, 1))
    rand[2::3, 0] = rng.choice([-1.0, 1.0], n)
    q = md.mode_character(_unit(rand), 3, np.arange(n), (np.arange(n) + 1) % n)["q_opt"][0]
    assert abs(q) < 0.1


def test_q_opt_readings_on_a_ring():
    """Six disks in a ring (z = 2 each), pure rotations: the readings' closed forms."""
    n = 6
    bonds_i, bonds_j = np.arange(n), (np.arange(n) + 1) % n
    patterns = {"co": np.ones(n), "counter": np.array([1, -1, 1, -1, 1, -1.0])}
    expected = {  # reading: (co-rotating, counter-rotating)
        "q_opt": (1, -1), "q_opt_theta": (1, -1), "q_opt_asperity": (1, -1),
        "q_opt_mean_field": (1, -1), "q_opt_literal": (1 / 3, -1 / 3),
        "q_opt_global": (1 - 1 / n, -1 / n), "q_opt_unordered": (0.5, -0.5)}
    assert set(expected) == set(md.Q_READINGS)
    for k, name in enumerate(patterns):
        v = np.zeros((3 * n, 1))
        v[2::3, 0] = patterns[name]
        out = md.mode_character(_unit(v), 3, bonds_i, bonds_j)
        for reading, values in expected.items():
            assert out[reading][0] == pytest.approx(values[k]), (reading, name)
    # unequal disks: gears roll without slip, s_i theta_i = -s_k theta_k, so u = s theta
    # counter-rotates exactly while the angles do not
    radius = np.array([1.0, 1.4] * 3)
    v = np.zeros((3 * n, 1))
    v[2::3, 0] = patterns["counter"]
    out = md.mode_character(_unit(v), 3, bonds_i, bonds_j, radius=radius)
    assert out["q_opt"][0] == pytest.approx(-1.0)
    assert out["q_opt_theta"][0] == pytest.approx(-2 * 1.4 / (1 + 1.4**2))
    # weights: a double contact between co-rotating disks 0, 1 in a counter-rotating ring
    u = np.array([1, 1, -1, 1, -1, 1.0])
    v[2::3, 0] = u
    weight = np.array([2, 1, 1, 1, 1, 1])
    out = md.mode_character(_unit(v), 3, bonds_i, bonds_j, bond_weight=weight)
    a, b = u[bonds_i], u[bonds_j]
    assert out["q_opt_asperity"][0] == pytest.approx(2 * (weight * a * b).sum()
                                                     / (weight * (a * a + b * b)).sum())
    assert out["q_opt_asperity"][0] > out["q_opt"][0]


def _q_opt_naive(u, adjacency):
    """The printed double sum over ordered pairs of disks in contact, over ``sum_i z_i u_i**2``
    (each disk's own contact number in place of ``N``): loops, no vectorization."""
    n = len(u)
    numerator = sum(u[i] * u[k] for i in range(n) for k in range(n) if adjacency[i][k])
    denominator = sum(sum(adjacency[i]) * u[i] ** 2 for i in range(n))
    return numerator / denominator


def test_q_opt_is_the_ordered_pair_sum_and_bounded_by_one():
    """Random contact networks and random rotations: ``q_opt`` equals the naive double sum
    over ordered pairs, ``q_opt_unordered`` its half, and both stay within their bounds."""
    rng = np.random.default_rng(11)
    for _ in range(20):
        n = int(rng.integers(3, 12))
        adjacency = np.triu(rng.random((n, n)) < 0.4, 1)
        adjacency = adjacency | adjacency.T
        bond_i, bond_j = np.nonzero(np.triu(adjacency, 1))
        if len(bond_i) == 0:
            continue
        v = np.zeros((3 * n, 1))
        v[2::3, 0] = rng.normal(size=n)
        out = md.mode_character(_unit(v), 3, bond_i, bond_j)
        u = v[2::3, 0] / np.linalg.norm(v)
        assert out["q_opt"][0] == pytest.approx(_q_opt_naive(u, adjacency))
        assert out["q_opt_unordered"][0] == pytest.approx(out["q_opt"][0] / 2)
        assert -1 <= out["q_opt"][0] <= 1


def test_q_opt_on_a_triangle_cannot_reach_perfect_gearing():
    """Three disks in mutual contact: no pattern counter-rotates at every contact; the lowest
    q_opt is the adjacency matrix's lowest eigenvalue over z, -1 / 2, and uniform rotation
    still gives +1."""
    bond_i, bond_j = np.array([0, 0, 1]), np.array([1, 2, 2])
    adjacency = np.ones((3, 3)) - np.eye(3)
    values, vectors = np.linalg.eigh(adjacency)
    v = np.zeros((9, 3))
    v[2::3] = vectors
    q = md.mode_character(v, 3, bond_i, bond_j)["q_opt"]
    assert q == pytest.approx(values / 2)
    assert q.min() == pytest.approx(-0.5) and q.max() == pytest.approx(1.0)


def test_q_opt_of_a_localized_co_rotating_pair():
    """Two neighbours of a ring of 8 co-rotate, the rest stand still: the pair's contact counts
    twice over the z = 2 contacts of each, 1 / 2 on the ordered scale."""
    n = 8
    v = np.zeros((3 * n, 1))
    v[2, 0] = v[5, 0] = 1.0
    out = md.mode_character(_unit(v), 3, np.arange(n), (np.arange(n) + 1) % n)
    assert out["q_opt"][0] == pytest.approx(0.5)
    assert out["q_opt_unordered"][0] == pytest.approx(0.25)


def test_content_and_participation_of_hand_built_modes():
    n = 8
    localized = np.zeros((3 * n, 1))
    localized[2, 0] = 1.0  # one disk rotates
    extended = np.zeros((3 * n, 1))
    extended[0::3, 0] = 1.0  # every disk translates along x
    c_loc = md.mode_character(localized, 3)
    c_ext = md.mode_character(_unit(extended), 3)
    assert c_loc["rotational"][0] == pytest.approx(1.0)
    assert c_loc["participation_r"][0] == pytest.approx(1.0 / n)
    assert c_ext["translational"][0] == pytest.approx(1.0)
    assert c_ext["participation_t"][0] == pytest.approx(1.0)


@pytest.mark.parametrize("key", list(CASES))
def test_eigenvectors_orthonormal_and_content_sums_to_one(stages, key):
    ds, stab, _ = stages[key]
    k = int(np.flatnonzero(stab.mechanically_stable.values)[0])
    m = md.ModeAnalysis().compute(key, io.packing_state(ds, k), stab.rattler.values[k] == 1)
    size = m.vectors.shape[0]
    assert np.allclose(m.vectors.T @ m.vectors, np.eye(size), atol=1e-10)
    assert np.allclose(m.translational + m.rotational, 1.0)
    assert np.all((m.translational > -1e-12) & (m.translational < 1 + 1e-12))
    finite = np.isfinite(m.q_opt)
    assert np.all(np.abs(m.q_opt[finite]) <= 1 + 1e-12)
    if key == "frictionless":
        assert np.all(m.rotational == 0)


@pytest.mark.parametrize("key,dofs", [("ga", 3), ("frictionless", 2)])
def test_dos_area_is_the_number_of_nonzero_modes(stages, key, dofs):
    ds, stab, modes = stages[key]
    edges = np.logspace(-6, 3, 91)
    for k in np.flatnonzero(modes.analysed.values):
        sel = (modes.mode_packing.values == k) & (modes.positive.values == 1)
        dos = md.density_of_states(modes.omega.values[sel], edges)
        n_kept = int(modes.n_nonrattlers.values[k])
        assert np.sum(dos * np.diff(edges)) == pytest.approx(dofs * n_kept - 2)


def test_modes_stage_layout(stages):
    ds, stab, modes = stages["ga"]
    n = ds.sizes["particle"]
    assert modes.attrs["stage"] == "modes" and modes.attrs["dofs"] == 3
    assert modes.eigenvector.shape == (modes.sizes["mode"], 3 * n)
    analysed = modes.analysed.values == 1
    assert np.array_equal(analysed, (stab.mechanically_stable.values == 1)
                          & (ds.status.values == 0))
    for k in np.flatnonzero(analysed):
        sel = modes.mode_packing.values == k
        assert sel.sum() == 3 * modes.n_nonrattlers.values[k]
        assert np.all(np.diff(modes.eigenvalue.values[sel]) >= 0)
        # eigenvectors vanish on rattlers and reproduce the dynamical matrix
        vec = modes.eigenvector.values[sel]
        rattler = stab.rattler.values[k] == 1
        assert np.all(vec.reshape(-1, n, 3)[:, rattler] == 0)
        hess = validate.dynamical_matrix("ga", io.packing_state(ds, k), rattler)
        kept = vec.reshape(-1, n, 3)[:, ~rattler].reshape(sel.sum(), -1)
        lam = modes.eigenvalue.values[sel]
        assert np.allclose(kept @ hess @ kept.T, np.diag(lam), atol=1e-8 * lam.max())


def test_ga_stable_packings_have_two_zero_modes(stages):
    _, _, modes = stages["ga"]
    for k in np.flatnonzero(modes.analysed.values):
        assert modes.n_positive_modes.values[k] == modes.n_modes.values[k] - 2


def test_cs_modes_use_the_symmetric_stiffness(stages):
    ds, stab, modes = stages["cs"]
    k = int(np.flatnonzero(modes.analysed.values)[0])
    state = io.packing_state(ds, k)
    rattler = stab.rattler.values[k] == 1
    K = md.dynamical_matrix("cs", state, rattler)
    sel = modes.mode_packing.values == k
    lam = np.linalg.eigvalsh(0.5 * (K + K.T))
    assert np.allclose(modes.eigenvalue.values[sel], lam, atol=1e-10 * lam.max())
    assert 0 <= modes.asymmetry.values[k] < 1e-3  # prestress is tiny at jamming


def test_cumulative_overlap():
    omega = np.array([0.1, 1.0, 10.0])
    overlap = np.array([0.5, 0.25, 0.25])
    edges = np.array([0.01, 0.5, 5.0, 50.0])
    assert np.allclose(md.cumulative_overlap(omega, overlap, edges), [0.5, 0.75, 1.0])
    assert np.all(np.isnan(md.cumulative_overlap(omega, np.zeros(3), edges)))


def test_unknown_model_is_a_clear_error():
    with pytest.raises(ValueError, match="unknown model 'foo'"):
        md.dofs_of("foo")
