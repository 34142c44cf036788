"""Mechanical stability stage: eigenvalue counting, rattler removal, CS force balance."""

import math

import numpy as np
import pytest

from fricjam import io, protocol
from fricjam.stages import validate
from fricjam.analysis import ContactSummary, free_rotations
from fricjam.geometry import candidate_pairs
from fricjam.models import disks

from fricjam.particles import ga_disks

from helpers import SCALE, assert_round_trips, ga_pair, packing, write_file

# (model, N, mu, Na) of the small test batches
CASES = {"frictionless": ("frictionless", 10, 0.0, 0), "ga_low": ("ga", 10, 0.1, 16),
         "ga_high": ("ga", 8, 1.0, 16), "cs_low": ("cs", 10, 0.1, 0),
         "cs_high": ("cs", 8, 1.0, 0)}


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    directory = tmp_path_factory.mktemp("stability")
    return {key: write_file(directory / f"{key}.nc", *case) for key, case in CASES.items()}


@pytest.fixture(scope="module")
def results(files):
    return {key: validate.validate_packings(ds) for key, (ds, _) in files.items()}


# ------------------------------------------------------------------ eigenvalue counting


def test_two_touching_ga_disks_have_known_mode_counts():
    """Two isolated GA disks: one positive mode per independent asperity constraint, the two
    global translations exactly zero, the rest (stress terms) negative."""
    for mu_eff, kind, constraints in [(0.1, "single", 1), (1.0, "single", 1),
                                      (0.1, "double", 2), (1.0, "double", 2)]:
        p = ga_pair(mu_eff, kind)
        state = _state_of(p, "ga")
        hess = validate.dynamical_matrix("ga", state, np.zeros(2, bool))
        assert hess.shape == (6, 6)
        np.testing.assert_allclose(hess, hess.T, atol=1e-12 * np.abs(hess).max())
        counts = validate.count_modes(hess, 1e-12)
        assert counts["n_modes"] == 6
        assert counts["n_positive_modes"] == constraints, (mu_eff, kind)
        eig = np.linalg.eigvalsh(hess)
        assert np.sum(np.abs(eig) < 1e-12 * eig[-1]) == 2


def test_frictionless_packing_has_exactly_two_zero_modes(files, results):
    ds, packings = files["frictionless"]
    st = results["frictionless"]
    for k in range(ds.sizes["packing"]):
        state = io.packing_state(ds, k)
        mask = st["rattler"].values[k].astype(bool)
        hess = validate.dynamical_matrix("frictionless", state, mask)
        n_kept = int((~mask).sum())
        assert hess.shape == (2 * n_kept, 2 * n_kept)
        eig = np.linalg.eigvalsh(hess)
        zero = np.abs(eig) <= 1e-12 * eig[-1]
        assert zero.sum() == 2
        assert np.all(eig[~zero] > 0)


def test_removing_contacts_adds_a_zero_mode(files, results):
    """Frictionless jammed packings have Npp = 2N' - 1 contacts between non-rattlers: one more
    than the 2N' - 2 a rigid periodic network needs (the extra one carries the pressure).
    Dropping one contact from the Hessian leaves it rigid; dropping two leaves exactly one
    more zero mode (an eigenvalue at the prestress scale, ~overlap ~1e-7, so counted with a
    tolerance of 1e-5 here)."""
    ds, _ = files["frictionless"]
    st = results["frictionless"]
    tol = 1e-5
    checked = 0
    for k in range(ds.sizes["packing"]):
        state = io.packing_state(ds, k)
        mask = st["rattler"].values[k].astype(bool)
        summary = ContactSummary().compute("frictionless", state)
        n_kept = summary.n_nonrattlers
        assert summary.n_pp == 2 * n_kept - 1
        index = np.full(state.n, -1, np.int64)
        index[~mask] = np.arange(n_kept)
        pi, pj = candidate_pairs(state.x, state.y, state.outer_radius, 1.0, 0.0, 0.0)
        bonds = summary.bonds.select(summary.nonrattler_bonds)

        def positive(drop_bonds):
            drop = np.zeros(len(pi), bool)
            for c in drop_bonds:
                hit = (pi == bonds.i[c]) & (pj == bonds.j[c])
                assert hit.sum() == 1
                drop |= hit
            hess = disks.hessian(state.x, state.y, state.outer_radius, 1.0, 0.0,
                                 pi[~drop], pj[~drop], index)
            return validate.count_modes(hess, tol)["n_positive_modes"]

        assert positive([]) == 2 * n_kept - 2
        assert positive([0]) == 2 * n_kept - 2
        for c in range(1, len(bonds), 4):
            assert positive([0, c]) == 2 * n_kept - 3, (k, c)
            checked += 1
    assert checked > 0


def test_count_modes_threshold_is_relative():
    hess = np.diag([10.0, 1e-10, 0.0, -1e-11, 2.0])
    counts = validate.count_modes(hess, 1e-12)
    assert counts == {"n_modes": 5, "n_positive_modes": 3, "min_positive_eigenvalue": 1e-10,
                      "max_eigenvalue": 10.0}
    assert validate.count_modes(hess, 1e-9)["n_positive_modes"] == 2
    empty = validate.count_modes(np.zeros((0, 0)))
    assert empty["n_modes"] == 0 and empty["n_positive_modes"] == 0


# ------------------------------------------------------------------ free rotations


def _rotation_rows(state):
    """Largest |entry| of each disk's rotation row of the dynamical matrix over every disk,
    relative to the largest entry."""
    hess = validate.dynamical_matrix("ga", state, np.zeros(state.n, bool))
    return np.abs(hess[2::3]).max(axis=1) / np.abs(hess).max()


def test_an_asperity_on_the_core_alone_leaves_the_rotation_free():
    """Under the rim core at mu_eff = 10, an asperity of disk 1 placed in the gap between two
    asperities of disk 0, on the line of centres, touches only the core of 0: the force
    points through the centre of 0, whose rotation row of the dynamical matrix is exactly
    zero, and free_rotations flags 0 (not 1, whose own asperity carries a torque; both
    counted as non-rattlers here)."""
    p = ga_disks(2, 10.0, 16).scaled(SCALE)
    R, a = p.rim_radius, p.asperity_radius
    gap = math.pi / p.n_asperities[0]  # disk 0's asperities at +-gap around the x axis
    dist = R[0] + a[1] * (1.0 - 1e-4) + R[1]
    state = _state_of(packing(p, [0.3, 0.3 + dist], [0.5, 0.5], [gap, math.pi]), "ga")
    bonds = ContactSummary().compute("ga", state, mu=10.0).bonds
    assert len(bonds) == 1 and bonds.n_aa[0] == 0 and bonds.n_ac[0] == 0
    assert bonds.n_ca[0] == 1  # the asperity of j = 1 on the core of i = 0
    free = free_rotations(2, bonds.i, bonds.j, bonds.n_aa + bonds.n_ac,
                          bonds.n_aa + bonds.n_ca, np.zeros(2, bool))
    np.testing.assert_array_equal(free, [True, False])
    rows = _rotation_rows(state)
    assert rows[0] == 0.0 and rows[1] > 1e-6


@pytest.mark.parametrize("seed", range(6))
def test_free_rotations_are_the_zero_rotation_rows_of_the_dynamical_matrix(seed):
    """Random dense GA states at mu_eff = 10 (rim core: many asperity-core contacts):
    a disk is a free rotation exactly when its rotation row of the dynamical matrix
    vanishes (a nearly radial asperity contact can make a held row small, never zero)."""
    rng = np.random.default_rng(seed)
    n = 24
    p = ga_disks(n, 10.0, 16).scaled(0.07)
    x, y = rng.random(n), rng.random(n)
    state = _state_of(packing(p, x, y, rng.uniform(0, 2 * math.pi, n)), "ga")
    bonds = ContactSummary().compute("ga", state, mu=10.0).bonds
    free = free_rotations(n, bonds.i, bonds.j, bonds.n_aa + bonds.n_ac,
                          bonds.n_aa + bonds.n_ca, np.zeros(n, bool))
    touched = np.zeros(n, bool)
    touched[bonds.i] = touched[bonds.j] = True
    rows = _rotation_rows(state)
    assert free.any() and (touched & ~free).any()
    assert np.all(rows[free] == 0.0)
    assert np.all(rows[touched & ~free] > 0.0)


#: A quench with a free rotation among its non-rattlers (N = 10, mu_eff = 10, Na = 16, rim
#: core): found by a search over seeds; the test fails loudly if a change of the engine or
#: the default geometry loses it, and another seed must then be chosen.
FREE_ROTATION_CASE = ("ga", 10, 10.0, 16)
FREE_ROTATION_SEED = 9


@pytest.fixture(scope="module")
def free_rotation_file(tmp_path_factory):
    directory = tmp_path_factory.mktemp("free_rotation")
    ds, _ = write_file(directory / "free.nc", *FREE_ROTATION_CASE, seeds=(FREE_ROTATION_SEED,))
    return ds


def test_a_free_rotation_is_exempt_from_the_mode_count(free_rotation_file):
    """The free rotation's exact zero mode is expected under ``exempt`` (3N' - 2 - F positive
    modes, stable) and makes the packing unstable under ``unstable``; the soft-mode table
    then names the free disk as the carrier of the whole soft subspace."""
    from fricjam.stages import stability_study as study

    soft_mode_rows = study.soft_mode_rows
    ds = free_rotation_file
    assert io.status_names(ds)[0] == "ok"
    exempt = validate.validate_packings(ds)
    strict = validate.validate_packings(ds, free_rotations="unstable")
    free = exempt["n_free_rotations"].values[0]
    kept = exempt["n_nonrattlers"].values[0]
    assert free >= 1, "the case has lost its free rotation: choose another seed"
    assert exempt["free_rotation"].values[0].sum() == free
    assert exempt["n_expected_positive"].values[0] == 3 * kept - 2 - free
    assert exempt["n_positive_modes"].values[0] == 3 * kept - 2 - free
    assert exempt["mechanically_stable"].values[0] == 1
    assert strict["n_expected_positive"].values[0] == 3 * kept - 2
    assert strict["mechanically_stable"].values[0] == 0
    assert exempt.attrs["free_rotations"] == "exempt"
    assert strict.attrs["free_rotations"] == "unstable"
    assert soft_mode_rows(ds, exempt) == []
    rows = soft_mode_rows(ds, strict)
    disks = np.flatnonzero(exempt["free_rotation"].values[0])
    assert sorted(r["disk"] for r in rows) == sorted(disks)
    for row in rows:
        assert row["free_rotation"] == 1 and row["n_soft_modes"] == free
        assert row["rotational_share"] == pytest.approx(1.0, abs=1e-9)
        assert row["asperity_asperity"] == row["own_on_cores"] == 0
        assert row["others_on_core"] >= max(row["neighbours"], 3)
    assert sum(r["weight"] for r in rows) == pytest.approx(1.0, abs=1e-9)
    assert study.soft_modes([ds, ds], [exempt, strict]) == rows
    with pytest.raises(ValueError, match="^must lie in"):
        study.soft_modes([ds], [strict], share=0.0)


def test_soft_modes_verb_writes_the_carriers(free_rotation_file, tmp_path, capsys):
    """``fricjam stability-study soft-modes``: the table of the stage, one row per carrier;
    a stability file of another packing file is refused in one line."""
    from fricjam.cli import main
    from fricjam.stages import stability_study as study

    ds = free_rotation_file
    strict = validate.validate_packings(ds, free_rotations="unstable")
    paths = {}
    for name, data in (("packings", ds), ("strict", strict)):
        paths[name] = str(tmp_path / f"{name}.nc")
        io.write_dataset(paths[name], data)
    table = tmp_path / "soft.csv"
    assert main(["stability-study", "soft-modes", "--packings", paths["packings"],
                 "--stability", paths["strict"], "-o", str(table)]) == 0
    written = io.read_rows(table, ("model", "species"), "a soft-mode table", "disk")
    assert [int(r["disk"]) for r in written] == [r["disk"] for r in study.soft_modes(
        [ds], [strict])]
    other, _ = write_file(tmp_path / "other.nc", "ga", 6, 0.1, 16, seeds=(3,))
    capsys.readouterr()
    assert main(["stability-study", "soft-modes", "--packings", str(tmp_path / "other.nc"),
                 "--stability", paths["strict"], "-o", str(tmp_path / "x.csv")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "argument --stability: stability file of" in err


def test_bad_free_rotation_rule_is_refused():
    with pytest.raises(ValueError, match="^free_rotations must be one of"):
        validate.StabilityParameters(free_rotations="ignore").validate()


# ------------------------------------------------------------------ whole stage


@pytest.mark.parametrize("key", ["frictionless", "ga_low", "ga_high"])
def test_ok_ga_and_frictionless_packings_are_stable(files, results, key):
    ds, _ = files[key]
    st = results[key]
    model = CASES[key][0]
    dofs = 3 if model == "ga" else 2
    ok = io.status_names(ds) == "ok"
    assert ok.any()
    n_kept = st["n_nonrattlers"].values
    np.testing.assert_array_equal(st["n_modes"].values[ok], dofs * n_kept[ok])
    np.testing.assert_array_equal(st["n_expected_positive"].values[ok], dofs * n_kept[ok] - 2)
    np.testing.assert_array_equal(st["n_positive_modes"].values[ok],
                                  st["n_expected_positive"].values[ok])
    assert np.all(st["mechanically_stable"].values[ok] == 1)
    assert np.all(st["min_positive_eigenvalue"].values[ok] > 0)
    assert np.all(np.isnan(st["force_residual"].values))


@pytest.mark.parametrize("key", ["cs_low", "cs_high"])
def test_cs_ok_packings_balance_forces(files, results, key):
    ds, _ = files[key]
    st = results[key]
    ok = io.status_names(ds) == "ok"
    assert ok.any()
    assert np.all(st["force_residual"].values[ok] < 1e-4)
    assert np.all(st["torque_residual"].values[ok] < 1e-4)
    assert np.all(st["mechanically_stable"].values[ok] == 1)
    assert np.all(st["n_modes"].values[ok] == 0)
    assert np.all(np.isnan(st["n_positive_modes"].values))
    assert st.attrs["balance_tolerance"] == validate.BALANCE_TOLERANCE == 1e-3


def test_cs_perturbed_packing_is_out_of_balance(files):
    ds, _ = files["cs_low"]
    st0 = validate.validate_packings(ds)
    moved = ds.copy(deep=True)
    mask = st0["rattler"].values[0].astype(bool)
    i = int(np.flatnonzero(~mask)[0])
    s = float(ds["outer_radius"].values[0, i])
    x = moved["x"].values
    x[0, i] += 1e-5 * s
    moved["x"].values = x
    st = validate.validate_packings(moved)
    assert st["force_residual"].values[0] > 1.0
    assert st["mechanically_stable"].values[0] == 0
    np.testing.assert_array_equal(st["mechanically_stable"].values[1:],
                                  st0["mechanically_stable"].values[1:])


def test_rattlers_match_contact_summary(files, results):
    for key, (ds, packings) in files.items():
        st = results[key]
        model = CASES[key][0]
        for k, packing in enumerate(packings):
            summary = ContactSummary().compute(model, packing)
            np.testing.assert_array_equal(st["rattler"].values[k], summary.rattlers)
            np.testing.assert_array_equal(st["rattler_paper"].values[k],
                                          summary.rattlers_paper)
            assert st["n_rattlers"].values[k] == summary.n_rattlers
            assert st["n_rattlers_paper"].values[k] == summary.n_rattlers_paper
            assert st["n_nonrattlers"].values[k] == summary.n_nonrattlers
        assert st["rattler"].dtype == np.int8 and st["rattler_paper"].dtype == np.int8
        assert st["mechanically_stable"].dtype == np.int8


def test_paper_rule_and_attributes(files):
    ds, _ = files["ga_high"]
    st = validate.validate_packings(ds, rattler_rule="paper", eigen_tolerance=1e-10)
    np.testing.assert_array_equal(st["rattler"].values, st["rattler_paper"].values)
    assert st.attrs["rattler_rule"] == "paper" and st.attrs["eigen_tolerance"] == 1e-10
    assert st.attrs["stage"] == "stability"
    for key, value in ds.attrs.items():
        if key not in ("history", "title"):
            assert np.all(st.attrs[key] == value), key
    assert st.attrs["history"].endswith(ds.attrs["history"])
    assert st.attrs["history"].count("\n") == ds.attrs["history"].count("\n") + 1
    np.testing.assert_array_equal(st["status"].values, ds["status"].values)
    assert st["status"].attrs["flag_meanings"] == ds["status"].attrs["flag_meanings"]
    with pytest.raises(ValueError, match="rattler_rule"):
        validate.validate_packings(ds, rattler_rule="core")
    with pytest.raises(ValueError, match="eigen_tolerance"):
        validate.validate_packings(ds, eigen_tolerance=0.0)
    with pytest.raises(ValueError, match="stability file"):
        validate.validate_packings(st)


def test_non_ok_packings_are_not_stable(files):
    ds, _ = files["ga_low"]
    bad = ds.copy(deep=True)
    status = bad["status"].values
    status[1] = protocol.STATUSES.index("not_converged")
    bad["status"].values = status
    x = bad["x"].values
    x[2, 0] = math.nan
    bad["x"].values = x
    status[2] = protocol.STATUSES.index("non_finite")
    bad["status"].values = status
    st = validate.validate_packings(bad)
    assert list(st["mechanically_stable"].values) == [1, 0, 0]
    for name in ("n_modes", "n_positive_modes", "n_expected_positive",
                 "min_positive_eigenvalue", "max_eigenvalue"):
        assert np.isnan(st[name].values[1:]).all(), name
    assert st["n_nonrattlers"].values[1] >= 0  # finite: rattlers still found
    assert st["n_rattlers"].values[2] == -1 and st["rattler"].values[2].sum() == 0


def test_written_stability_file_round_trips(files, results, tmp_path):
    st = results["cs_high"]
    assert st.attrs["stage"] == "stability"
    assert_round_trips(st, tmp_path)


def _state_of(packing, model):
    """An io.PackingState of a hand-made protocol.Packing."""
    p = packing.particles
    return io.PackingState(model=model, mu=0.0, box_length=float(packing.box_length),
                           x=np.asarray(packing.x, float), y=np.asarray(packing.y, float),
                           theta=np.asarray(packing.theta, float),
                           outer_radius=np.asarray(p.outer_radius, float),
                           rim_radius=np.asarray(p.rim_radius, float),
                           asperity_radius=np.asarray(p.asperity_radius, float),
                           n_asperities=np.asarray(p.n_asperities, np.int64), ut=None,
                           core_radius=np.asarray(p.core_radius, float))
