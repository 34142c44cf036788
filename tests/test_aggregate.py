"""Aggregation stage against a direct numpy computation on hand-built contacts datasets."""

import numpy as np
import pytest
import xarray as xr

from fricjam.io import write_dataset
from fricjam.stages.aggregate import aggregate, cumulative_xi

from helpers import contacts_ds


@pytest.fixture
def inputs():
    rng = np.random.default_rng(7)
    a = contacts_ds(mu=0.1, seed=0, count=4, rng=rng, status=[0, 1, 0, 0])  # one not_converged
    b = contacts_ds(mu=0.1, seed=1, count=3, rng=rng, stable=[1, 0, 1])  # one unstable
    c = contacts_ds(mu=1.0, seed=0, count=5, rng=rng, status=[0, 0, 4, 0, 0])
    d = contacts_ds(mu=1.0, seed=1, count=2, rng=rng)
    return [c, a, d, b]  # unsorted on purpose


def direct(datasets, mu, xi_bins=50):
    """Straight numpy reference for one mu."""
    sel = [ds for ds in datasets if float(ds.attrs["mu"]) == mu]
    rows = {q: [] for q in ("phi", "z_pp", "rf", "nu", "ps", "pd", "pt", "pl", "ph")}
    xi = []
    for ds in sel:
        inc = (ds.status.values == 0) & (ds.mechanically_stable.values == 1)
        n = ds.attrs["N"]
        npp = ds.n_pp.values
        rows["phi"] += list(ds.phi.values[inc])
        rows["z_pp"] += list(ds.z_pp.values[inc])
        rows["rf"] += list(ds.n_rattlers.values[inc] / n)
        rows["nu"] += list(ds.nu.values[inc])
        rows["ps"] += list(ds.n_single.values[inc] / npp[inc])
        rows["pd"] += list(ds.n_double.values[inc] / npp[inc])
        rows["pt"] += list(ds.n_triple.values[inc] / npp[inc])
        rows["pl"] += list(ds.n_low.values[inc] / npp[inc])
        rows["ph"] += list(ds.n_high.values[inc] / npp[inc])
        inc_ids = np.flatnonzero(inc)
        xi += list(ds.xi.values[np.isin(ds.contact_packing.values, inc_ids)])
    ref = {}
    for q, v in rows.items():
        v = np.array(v)
        ref[q] = (v.mean(), v.std(ddof=1) / np.sqrt(len(v)))
    xi = np.array(xi)
    edges = np.linspace(1 / xi_bins, 1, xi_bins)
    a = np.array([np.mean(xi < e) for e in edges[:-1]] + [1.0])
    return ref, a


def test_aggregate_matches_direct_numpy(inputs):
    agg = aggregate(inputs)
    assert list(agg.mu.values) == [0.1, 1.0]
    assert agg.attrs["model"] == "ga" and agg.attrs["N"] == 12 and agg.attrs["Na"] == 16
    names = {"phi": "phi", "z_pp": "z_pp", "rf": "rattler_fraction", "nu": "nu",
             "ps": "p_single", "pd": "p_double", "pt": "p_triple", "pl": "p_low",
             "ph": "p_high"}
    for mu in (0.1, 1.0):
        ref, a = direct(inputs, mu)
        row = agg.sel(mu=mu)
        for short, name in names.items():
            np.testing.assert_allclose(row[f"{name}_mean"].item(), ref[short][0], rtol=1e-12)
            np.testing.assert_allclose(row[f"{name}_sem"].item(), ref[short][1], rtol=1e-12)
        np.testing.assert_allclose(row["A_xi"].values, a, rtol=1e-12)
    # counts: mu = 0.1 has 7 packings, one not_converged, one unstable
    r = agg.sel(mu=0.1)
    assert int(r.n_packings) == 7 and int(r.n_included) == 5
    assert int(r.n_excluded_not_converged) == 1 and int(r.n_excluded_unstable) == 1
    assert int(r.n_excluded_dphi_underflow) == 0
    r = agg.sel(mu=1.0)
    assert int(r.n_packings) == 7 and int(r.n_included) == 6
    assert int(r.n_excluded_dphi_underflow) == 1 and int(r.n_excluded_unstable) == 0
    total = agg.n_included + agg.n_excluded_unstable + sum(
        agg[v] for v in agg.data_vars if v.startswith("n_excluded_") and v != "n_excluded_unstable")
    np.testing.assert_array_equal(total.values, agg.n_packings.values)
    assert "n_excluded_ok" not in agg
    assert len(agg.attrs["config_hash"].split()) == 4


def test_a_xi_last_bin_one_and_monotone(inputs):
    agg = aggregate(inputs, xi_bins=20)
    assert agg.sizes["xi"] == 20
    np.testing.assert_allclose(agg.xi.values, np.linspace(0.05, 1, 20))
    a = agg.A_xi.values
    np.testing.assert_array_equal(a[:, -1], 1.0)
    assert np.all(np.diff(a, axis=1) >= 0)
    assert np.all((a >= 0) & (a <= 1))


def test_cumulative_xi_edges():
    # xi = 0.5 is high (>= 0.5), so not counted below the edge 0.5; xi >= 1 only in last bin
    a = cumulative_xi([0.1, 0.5, 1.0, 3.0], xi_bins=2)
    np.testing.assert_allclose(a, [0.25, 1.0])
    assert np.all(np.isnan(cumulative_xi([np.nan, np.nan], 4)))


def test_frictionless_a_xi_nan_and_single_packing_sem_nan():
    ds = contacts_ds(model="frictionless", na=0, mu=0.0, count=1, frictionless=True)
    agg = aggregate([ds])
    assert np.all(np.isnan(agg.A_xi.values))
    assert np.isnan(agg.p_low_mean.item()) and np.isnan(agg.p_high_mean.item())
    assert np.isfinite(agg.phi_mean.item()) and np.isnan(agg.phi_sem.item())
    assert agg.mu.values.tolist() == [0.0]


def test_mixed_inputs_raise():
    a = contacts_ds(model="ga", n=12, na=16, mu=0.1)
    with pytest.raises(ValueError, match="one \\(model, N, Na\\)"):
        aggregate([a, contacts_ds(model="ga", n=12, na=32, mu=1.0)])
    with pytest.raises(ValueError, match="mix"):
        aggregate([a, contacts_ds(model="cs", n=12, na=16, mu=1.0)])
    with pytest.raises(ValueError, match="mix"):
        aggregate([a, contacts_ds(model="ga", n=24, na=16, mu=1.0)])
    with pytest.raises(ValueError, match="at least one"):
        aggregate([])
    with pytest.raises(ValueError, match="given twice"):
        aggregate([a, a])


def test_aggregate_file_roundtrip(tmp_path, inputs):
    agg = aggregate(inputs)
    path = tmp_path / "agg.nc"
    write_dataset(path, agg)
    with xr.open_dataset(path) as back:
        back = back.load()
    np.testing.assert_allclose(back.phi_mean.values, agg.phi_mean.values)
    np.testing.assert_allclose(back.A_xi.values, agg.A_xi.values)
    assert back.attrs["model"] == "ga" and int(back.attrs["N"]) == 12


def test_aggregate_does_not_import_matplotlib():
    import subprocess
    import sys

    code = ("import sys, fricjam.stages.aggregate; "
            "sys.exit(1 if any(m.startswith('matplotlib') for m in sys.modules) else 0)")
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0


def _with_rule_and_measured_columns(ds, rng, xi_split=0.5):
    """Add the per-rule counts and xi_measured of a newer contacts file to ``contacts_ds``."""
    count = ds.sizes["packing"]
    n = ds.attrs["N"]
    n_r_paper = ds.n_rattlers.values + rng.integers(0, 3, count)
    xi_m = ds.xi.values * rng.uniform(0.5, 2.0, ds.sizes["contact"])
    cp = ds.contact_packing.values
    return ds.assign(
        z_pp_constraints=("packing", ds.z_pp.values),
        z_pp_paper=("packing", ds.z_pp.values + rng.uniform(0, 0.3, count)),
        n_rattlers_constraints=("packing", ds.n_rattlers.values),
        n_rattlers_paper=("packing", n_r_paper),
        xi_measured=("contact", xi_m),
        n_low_measured=("packing", np.bincount(cp[xi_m < xi_split], minlength=count)),
        n_high_measured=("packing", np.bincount(cp[xi_m >= xi_split], minlength=count)),
    ), n


def test_rule_and_measured_quantities_match_direct_numpy():
    rng = np.random.default_rng(3)
    parts = [_with_rule_and_measured_columns(contacts_ds(mu=1.0, seed=s, count=4, rng=rng,
                                                         status=[0, 0, 1, 0]), rng)
             for s in (0, 1)]
    xi_bins = 10
    out = aggregate([ds for ds, _ in parts], xi_bins=xi_bins)
    rows = {q: [] for q in ("zp", "rfp", "spp", "dpp", "plm", "top", "topm", "next")}
    xi_m = []
    for ds, n in parts:
        inc = np.flatnonzero((ds.status.values == 0) & (ds.mechanically_stable.values == 1))
        for k in inc:
            sel = ds.contact_packing.values == k
            x, xm = ds.xi.values[sel], ds.xi_measured.values[sel]
            rows["zp"].append(ds.z_pp_paper.values[k])
            rows["rfp"].append(ds.n_rattlers_paper.values[k] / n)
            rows["spp"].append(2 * ds.n_single.values[k] / ds.n_nonrattlers.values[k])
            rows["dpp"].append(2 * ds.n_double.values[k] / ds.n_nonrattlers.values[k])
            rows["plm"].append(np.mean(xm < 0.5))
            rows["top"].append(np.mean(x >= 0.9))
            rows["topm"].append(np.mean(xm >= 0.9))
            rows["next"].append(np.mean((x >= 0.8) & (x < 0.9)))
            xi_m.extend(xm)
    names = {"zp": "z_pp_paper", "rfp": "rattler_fraction_paper", "spp": "single_per_particle",
             "dpp": "double_per_particle", "plm": "p_low_measured", "top": "p_xi_top",
             "topm": "p_xi_top_measured", "next": "p_xi_next"}
    for key, name in names.items():
        v = np.array(rows[key])
        np.testing.assert_allclose(out[f"{name}_mean"].values[0], v.mean(), rtol=1e-12)
        np.testing.assert_allclose(out[f"{name}_sem"].values[0],
                                   v.std(ddof=1) / np.sqrt(len(v)), rtol=1e-12)
    np.testing.assert_allclose(out["A_xi_measured"].values[0],
                               cumulative_xi(np.array(xi_m), xi_bins))
    assert out["n_xi_measured_contacts"].values[0] == len(xi_m)


def test_files_without_the_newer_columns_give_nan_not_an_error(inputs):
    out = aggregate(inputs)
    for name in ("z_pp_paper", "p_low_measured", "rattler_fraction_constraints"):
        assert np.all(np.isnan(out[f"{name}_mean"].values)), name
    assert np.all(np.isnan(out["A_xi_measured"].values))
