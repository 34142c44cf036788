"""Vibrations aggregate: D(omega) normalization, the low-frequency peak, Otilde; Fig. 5."""

import math

import numpy as np
import pytest
import xarray as xr

from fricjam.stages import validate
from fricjam.stages.aggregate_modes import (FREQUENCY_BINS, aggregate_modes, frequency_edges,
                                            low_frequency_peak, peak_slope)
from fricjam.analysis.modes import density_of_states
from fricjam.stages.modes import mode_dataset
from fricjam.plots import make_figure
from fricjam.stages.response import ResponseParameters, response_dataset

from helpers import write_file

EDGES = frequency_edges(*FREQUENCY_BINS)


def _bimodal(rng, low, high, n_low, n_high):
    omega = np.concatenate([np.exp(rng.normal(np.log(low), 0.2, n_low)),
                            np.exp(rng.normal(np.log(high), 0.3, n_high))])
    return density_of_states(omega, EDGES)


def test_peak_of_a_bimodal_spectrum_and_none_of_a_single_band():
    rng = np.random.default_rng(0)
    dos = _bimodal(rng, 0.01, 10.0, 3000, 6000)
    peak = low_frequency_peak(dos, EDGES)
    assert peak["omega_max"] == pytest.approx(0.01, rel=0.3)
    assert peak["peak_fraction"] == pytest.approx(1 / 3, abs=0.01)
    assert 0.01 < peak["omega_dip"] < 10.0
    single = density_of_states(np.exp(rng.normal(np.log(10.0), 0.5, 9000)), EDGES)
    assert all(math.isnan(v) for v in low_frequency_peak(single, EDGES).values())
    # a handful of stray soft modes is not a peak
    stray = single + density_of_states(np.full(20, 1e-3), EDGES)
    assert math.isnan(low_frequency_peak(stray, EDGES)["omega_max"])
    # ... nor does it hide the peak above it: the gap between the strays and the peak
    # holds too few modes below it to be the split
    hidden = dos + density_of_states(np.full(20, 1e-3), EDGES)
    assert low_frequency_peak(hidden, EDGES)["omega_max"] == pytest.approx(0.01, rel=0.3)
    assert low_frequency_peak(hidden, EDGES)["omega_dip"] > 0.01


def peak_aggregate(mu, omega, sem):
    return xr.Dataset({"omega_max": ("mu", np.asarray(omega, float)),
                       "omega_max_log10_sem": ("mu", np.asarray(sem, float))},
                      coords={"mu": np.asarray(mu, float)})


@pytest.mark.parametrize("seed", range(4))
def test_peak_slope_is_the_weighted_line_of_numpy(seed):
    rng = np.random.default_rng(seed)
    mu = np.array([0.0, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 0.1, 1.0])
    sem = rng.uniform(0.01, 0.1, mu.size)
    omega = 10 * mu * 10 ** rng.normal(0, sem)
    omega[-1] = np.nan  # no peak at mu_eff = 1 (and it lies above SLOPE_MU_MAX anyway)
    fit = peak_slope(peak_aggregate(mu, omega, sem), "omega_max")
    x, y, s = np.log10(mu[1:7]), np.log10(omega[1:7]), sem[1:7]
    slope, intercept = np.polyfit(x, y, 1, w=1 / s)  # numpy weights multiply residuals
    assert (fit.slope, fit.intercept) == pytest.approx((slope, intercept), rel=1e-10)
    design = np.column_stack([x, np.ones_like(x)]) / s[:, None]
    assert fit.se == pytest.approx(math.sqrt(np.linalg.inv(design.T @ design)[0, 0]))
    np.testing.assert_allclose(fit.residuals, y - intercept - slope * x, atol=1e-12)
    assert fit.enough and list(fit.mu) == list(mu[1:7])


def test_peak_slope_needs_points_and_decades():
    few = peak_aggregate([1e-3, 1e-2, 0.1], [0.01, 0.1, 1.0], [0.03] * 3)
    fit = peak_slope(few, "omega_max")
    assert fit.slope == pytest.approx(1.0) and not fit.enough  # three points
    narrow = peak_aggregate([1e-3, 2e-3, 4e-3, 8e-3], [1, 2, 4, 8], [0.03] * 4)
    assert not peak_slope(narrow, "omega_max").enough  # under a decade
    assert peak_slope(peak_aggregate([1e-3, 1.0], [1.0, np.nan], [0.1, 0.1]),
                      "omega_max") is None
    unweighted = peak_slope(peak_aggregate([1e-4, 1e-3, 1e-2, 0.1], [1e-3, 1e-2, 0.1, 1],
                                           [np.nan] * 4), "omega_max")
    assert unweighted.slope == pytest.approx(1.0) and math.isnan(unweighted.se)


def test_frequency_edges_reject_bad_ranges():
    with pytest.raises(ValueError, match="omega_min and omega_max"):
        frequency_edges(1.0, 0.1, 10)
    with pytest.raises(ValueError, match="omega_bins"):
        frequency_edges(1e-3, 1.0, 1)


@pytest.fixture(scope="module")
def vibrations(tmp_path_factory):
    """Modes and response of GA at two mu, modes of frictionless and CS, aggregated."""
    d = tmp_path_factory.mktemp("vibrations")
    out = {}
    for model, mu, na in (("ga", 0.001, 16), ("ga", 1.0, 16), ("frictionless", 0.0, 0),
                          ("cs", 0.1, 0)):
        ds, _ = write_file(d / f"{model}{mu}.nc", model, 10, mu, na, seeds=(0, 1, 2))
        stab = validate.validate_packings(ds)
        response = (response_dataset(ds, stab, ResponseParameters(steps=2))
                    if model == "ga" else None)
        out.setdefault(model, []).append((mode_dataset(ds, stab), response))
    return {model: aggregate_modes([m for m, _ in items],
                                   [r for _, r in items if r is not None], EDGES)
            for model, items in out.items()}


def test_aggregate_area_counts_and_overlaps(vibrations):
    ga = vibrations["ga"]
    widths = ga.omega_upper.values - ga.omega_lower.values
    area = (ga.dos * widths).sum("omega").values
    assert np.allclose(area, ga.n_nonzero_modes.values)
    assert np.all(ga.n_out_of_range.values == 0)
    assert list(ga.n_response.values) == list(ga.n_analysed.values)
    for kind in ("compression", "shear"):
        curve = ga[f"otilde_{kind}"].values
        assert np.all(np.diff(curve, axis=1) >= -1e-12)  # cumulative
        assert np.allclose(curve[:, -1], 1.0)
    fl = vibrations["frictionless"]
    assert np.all(fl.rotational.values[np.isfinite(fl.rotational.values)] == 0)
    assert np.all(np.isnan(fl.otilde_shear.values))


def test_aggregate_rejects_mixed_keys(vibrations, tmp_path):
    ds, _ = write_file(tmp_path / "a.nc", "ga", 8, 0.1, 16, seeds=(0,))
    other, _ = write_file(tmp_path / "b.nc", "ga", 10, 0.1, 16, seeds=(0,))
    modes = [mode_dataset(x, validate.validate_packings(x)) for x in (ds, other)]
    with pytest.raises(ValueError, match="one \\(model, N, Na\\)"):
        aggregate_modes(modes, [], EDGES)
    with pytest.raises(ValueError, match="at least one modes dataset"):
        aggregate_modes([], [], EDGES)


@pytest.mark.parametrize("name", ["fig5", "fig5_cs"])
def test_fig5_figures_render(vibrations, tmp_path, name):
    datasets = [vibrations["ga"], vibrations["frictionless"]]
    if name == "fig5_cs":
        datasets.append(vibrations["cs"])
    out = tmp_path / f"{name}.pdf"
    summary = make_figure(name, datasets, out)
    assert out.read_bytes().startswith(b"%PDF")
    if name == "fig5":
        assert summary.startswith("slopes omega_max")
    with pytest.raises(ValueError, match="needs vibrations aggregates of model"):
        make_figure(name, [vibrations["frictionless"]], tmp_path / "x.pdf")


def test_band_and_peak_summaries_of_a_hand_built_packing():
    import xarray as xr

    from fricjam.stages.aggregate_modes import BAND_FRACTION, packing_summaries

    omega = np.array([0.0, 0.01, 0.02, 0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0,
                      9.0, 10.0, 11.0, 12.0, 13.0, 14.0, 15.0, 16.0, 17.0])
    m = len(omega)
    rot = np.linspace(1.0, 0.0, m)
    q = np.linspace(-0.5, 0.5, m)
    ds = xr.Dataset({"mode_packing": ("mode", np.zeros(m, int)),
                     "positive": ("mode", (omega > 0).astype(int)),
                     "omega": ("mode", omega), "rotational": ("mode", rot),
                     "translational": ("mode", 1 - rot),
                     "participation_t": ("mode", np.full(m, 0.3)),
                     "participation_r": ("mode", np.full(m, 0.1)), "q_opt": ("mode", q)})
    out = packing_summaries(ds, 0, omega_dip=0.1, readings=("q_opt",))
    assert BAND_FRACTION * (m - 1) == 2  # 20 positive modes: bands of 2
    assert out["peak_rotational"] == pytest.approx(np.mean(rot[1:3]))
    assert out["low_q_opt"] == pytest.approx(np.mean(q[1:3]))
    assert out["high_q_opt"] == pytest.approx(np.mean(q[-2:]))
    assert out["low_q_opt_rweighted"] == pytest.approx(np.sum(rot[1:3] * q[1:3])
                                                       / np.sum(rot[1:3]))
    assert out["high_participation_t"] == pytest.approx(0.3)


def test_peak_errors_are_at_least_the_bin_resolution(vibrations):
    ga = vibrations["ga"]
    resolution = np.log10(EDGES[1] / EDGES[0]) / np.sqrt(12)
    have = np.isfinite(ga["omega_max"].values)
    assert have.any()
    sem = ga["omega_max_log10_sem"].values[have]
    # NaN where leaving one packing out loses the peak (no error estimate then)
    assert np.all(np.isnan(sem) | (sem >= resolution * (1 - 1e-12)))
    assert np.all(np.isnan(ga["omega_max_log10_sem"].values[~have]))
    assert np.all(np.isfinite(ga["low_q_opt_mean"].values))
