"""The two-disk sliding test against the mu_eff formula and the Coulomb law."""

import numpy as np
import pytest

from fricjam import particles, slide


@pytest.mark.parametrize("na", [8, 16, 32])
@pytest.mark.parametrize("mu", [1e-3, 1e-2, 0.1, 1.0])
def test_small_small_groove_friction_matches_mu_eff(mu, na):
    """As the overlap goes to zero the largest |f_t/f_n| of small disks is mu_eff (1%)."""
    ratio = slide.largest_ratio("small-small", mu, na, overlap=1e-7)
    assert ratio == pytest.approx(mu, rel=0.01)


def test_overlap_lowers_the_ratio_towards_mu_eff_from_below():
    """Finite overlap flattens the groove: the ratio rises towards mu_eff as overlap falls."""
    ratios = [slide.largest_ratio("small-small", 0.3, 16, overlap=o) for o in (1e-3, 1e-5, 1e-7)]
    assert ratios[0] < ratios[1] < ratios[2] <= 0.3 * 1.0001


def test_core_caps_friction_above_sqrt3():
    """Na = 16: above mu_eff ~ sqrt(3) an asperity in the groove reaches the core; the ratio
    saturates near 1.4 instead of following mu_eff."""
    capped = [slide.largest_ratio("small-small", mu, 16) for mu in (2.0, 3.0, 10.0)]
    assert all(1.35 < c < 1.5 for c in capped)
    assert max(capped) - min(capped) < 0.05
    assert slide.largest_ratio("small-small", 1.5, 16) == pytest.approx(1.5, rel=0.1)


def test_same_count_large_disks_keep_mu_eff():
    """With Na asperities on large disks too, large-large pairs are scaled copies: same mu."""
    m = slide.measured_effective_friction(
        0.1, 16, geometry=particles.GAGeometry(large_asperities="same_count"))
    assert m["large-large"] == pytest.approx(0.1, rel=0.01)
    assert m["small-small"] == pytest.approx(0.1, rel=0.01)


def test_similar_large_disks_have_shallower_grooves():
    """round(1.4 Na) asperities at the same a/R (``common_rho``): large-large friction
    ~ sin(pi/22)/sin(pi/16)."""
    m = slide.measured_effective_friction(
        0.01, 16, geometry=particles.GAGeometry(large_asperity_size="common_rho"))
    expected = 0.01 * np.sin(np.pi / 22) / np.sin(np.pi / 16)
    assert m["large-large"] == pytest.approx(expected, rel=0.02)
    assert m["large-large"] < m["small-large"] < m["small-small"]


@pytest.mark.parametrize("mu", [0.05, 0.3, 2.0])
def test_cs_curve_is_linear_then_coulomb(mu):
    """CS: f_t/f_n grows linearly with slope k_t/f_n up to mu, then stays at mu exactly."""
    overlap = 1e-6
    curve = slide.sliding_curve("cs", "small-large", mu, 0, overlap, n_points=101)
    u, r = curve["u_t"], curve["ratio"]
    sticking = r < mu * (1 - 1e-12)
    slope = (1 / 3) / overlap  # k_t u / (k_n overlap sigma) with u in units of sigma
    np.testing.assert_allclose(r[sticking], slope * u[sticking], rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(r[~sticking], mu, rtol=1e-12)
    assert sticking.sum() > 10 and (~sticking).sum() > 10


def test_ga_curve_is_odd_and_bounded_by_the_groove_value():
    """GA f_t/f_n is odd in the displacement about an aligned pair and stays below mu_eff."""
    curve = slide.sliding_curve("ga", "small-small", 0.3, 16, 1e-6, n_points=101)
    np.testing.assert_allclose(curve["ratio"], -curve["ratio"][::-1], atol=1e-9)
    assert 0.25 < np.abs(curve["ratio"]).max() <= 0.3
