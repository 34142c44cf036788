"""Ensemble statistics (fricjam.statistics) on constructed samples: a known shift is found,
large equal samples are 'same', a tiny sample is 'not resolved', and the Holm correction
holds the false-alarm rate of many equal arms near its nominal level."""

import math

import numpy as np
import pytest
from scipy.stats import ttest_ind

from fricjam import statistics


def holm_reference(p):
    """Naive Holm: the i-th smallest p-value is multiplied by m - i, then made monotone."""
    p = list(p)
    order = sorted(range(len(p)), key=lambda k: p[k])
    adjusted = [0.0] * len(p)
    best = 0.0
    for rank, k in enumerate(order):
        best = max(best, min(1.0, (len(p) - rank) * p[k]))
        adjusted[k] = best
    return adjusted


def test_mean_sem_on_zero_one_and_many_values():
    assert all(math.isnan(v) for v in statistics.mean_sem([])[:2])
    assert statistics.mean_sem([])[2] == 0
    mean, sem, n = statistics.mean_sem([3.0, math.nan])
    assert (mean, n) == (3.0, 1) and math.isnan(sem)
    values = np.arange(10.0)
    mean, sem, n = statistics.mean_sem(values)
    assert mean == 4.5 and n == 10
    assert sem == pytest.approx(np.std(values, ddof=1) / math.sqrt(10), rel=1e-15)


def test_compare_means_has_the_combined_standard_error():
    rng = np.random.default_rng(1)
    a, b = rng.normal(0.0, 1.0, 50), rng.normal(0.5, 2.0, 80)
    d = statistics.compare_means("x", a, b, math.nan)
    se = math.sqrt(np.var(a, ddof=1) / 50 + np.var(b, ddof=1) / 80)
    assert d.difference == pytest.approx(b.mean() - a.mean(), rel=1e-14)
    assert d.se == pytest.approx(se, rel=1e-14)
    assert d.z == pytest.approx(d.difference / se, rel=1e-14)
    welch = ttest_ind(b, a, equal_var=False)
    assert d.z == pytest.approx(welch.statistic, rel=1e-12)
    assert d.p == pytest.approx(welch.pvalue, rel=1e-10)


def test_constant_samples_are_equal_or_surely_different():
    same = statistics.compare_means("x", [1.0] * 5, [1.0] * 7, math.nan)
    assert (same.difference, same.se, same.z, same.p) == (0.0, 0.0, 0.0, 1.0)
    other = statistics.compare_means("x", [1.0] * 5, [2.0] * 7, math.nan)
    assert other.p == 0.0 and other.z == math.inf


def test_holm_matches_the_naive_procedure_and_skips_nan():
    rng = np.random.default_rng(2)
    for _ in range(20):
        p = rng.uniform(0, 0.2, rng.integers(1, 30))
        assert np.allclose(statistics.holm(p), holm_reference(p), rtol=0, atol=1e-15)
    adjusted = statistics.holm([0.01, math.nan, 0.04])
    assert math.isnan(adjusted[1])
    assert adjusted[0] == pytest.approx(0.02) and adjusted[2] == pytest.approx(0.04)


def _verdict(a, b, resolution, m=1):
    d = statistics.compare_means("x", a, b, math.nan)
    p = statistics.holm([d.p] + [1.0] * (m - 1))[0]
    return statistics.verdict(d.difference, d.se, p, resolution)


def test_a_known_shift_is_found():
    rng = np.random.default_rng(3)
    a = rng.normal(0.80, 0.01, 128)
    b = rng.normal(0.81, 0.01, 128)  # 0.01 = 8 combined standard errors
    assert _verdict(a, b, resolution=0.005, m=500) == "differs"


def test_large_equal_samples_are_same():
    rng = np.random.default_rng(4)
    a, b = rng.normal(0.80, 0.01, 2000), rng.normal(0.80, 0.01, 2000)
    assert _verdict(a, b, resolution=0.005, m=500) == "same"


def test_a_tiny_sample_is_not_resolved():
    rng = np.random.default_rng(5)
    a, b = rng.normal(0.80, 0.01, 4), rng.normal(0.80, 0.01, 4)
    assert _verdict(a, b, resolution=0.005) == "not resolved"
    assert _verdict([0.8], [0.8, 0.81], resolution=0.005) == "not resolved"  # no spread


def test_holm_holds_the_false_alarm_rate_of_many_equal_arms():
    """2000 tables of 100 comparisons of equal ensembles (64 packings per arm, Welch
    p-values as compare_means makes them): the share of tables with any 'differs' row
    stays near alpha = 0.05 (Holm's bound is 0.05, about 0.049 for independent rows; the
    band is 3 binomial sigmas, 0.0146, around it), where an uncorrected |z| > 2 would flag
    about 5 rows of every table."""
    rng = np.random.default_rng(6)
    tables, rows = 2000, 100
    a = rng.normal(0.0, 1.0, (tables, rows, 64))
    b = rng.normal(0.0, 1.0, (tables, rows, 64))
    se = np.sqrt(a.var(axis=2, ddof=1) / 64 + b.var(axis=2, ddof=1) / 64)
    z = (b.mean(axis=2) - a.mean(axis=2)) / se
    p = ttest_ind(b, a, axis=2, equal_var=False).pvalue
    one = statistics.compare_means("x", a[0, 0], b[0, 0], math.nan).p
    assert one == pytest.approx(p[0, 0], rel=1e-10)
    alarms = np.array([np.any(statistics.holm(row) < 0.05) for row in p])
    assert 0.035 <= alarms.mean() <= 0.065, alarms.mean()
    assert np.mean(np.sum(np.abs(z) > 2, axis=1)) > 3.5


def test_proportions_without_hits_keep_an_honest_error():
    none = statistics.compare_shares("x", 0, 64, 0, 64, math.nan)
    assert none.difference == 0.0 and none.se > 0.02 and none.p == 1.0
    assert statistics.verdict(none.difference, none.se, none.p, 0.05) == "same"
    assert statistics.verdict(none.difference, none.se, none.p, 0.02) == "not resolved"
    many = statistics.compare_shares("x", 0, 128, 20, 128, math.nan)
    assert many.difference == pytest.approx(20 / 128) and many.p < 1e-4
    empty = statistics.compare_shares("x", 0, 0, 1, 4, math.nan)
    assert math.isnan(empty.difference) and math.isnan(empty.p)


def test_detectable_difference():
    assert statistics.detectable(0.001) == pytest.approx(0.0028)
    assert math.isnan(statistics.detectable(math.nan))


def test_wilson_interval():
    low, high = statistics.wilson_interval(0, 64)
    assert low == 0.0 and 0.05 < high < 0.06  # 0 of 64: the rate may still be 5%
    low, high = statistics.wilson_interval(32, 64)
    assert low == pytest.approx(1 - high) and 0.38 < low < 0.39
    rng = np.random.default_rng(7)  # coverage of the 95% interval at p = 0.1, n = 100
    hits = rng.binomial(100, 0.1, 4000)
    covered = [lo <= 0.1 <= hi for lo, hi in (statistics.wilson_interval(h, 100) for h in hits)]
    assert 0.93 <= np.mean(covered) <= 0.97
    assert all(math.isnan(v) for v in statistics.wilson_interval(0, 0))


@pytest.mark.parametrize("value, error, text", [
    (0.82931, 0.00104, "0.8293 ± 0.0010"), (3.0, 0.0039, "3.0000 ± 0.0039"),
    (1234.4, 12.3, "1234 ± 12"), (0.5, 0.25, "0.50 ± 0.25"), (1.4434, 0.0, "1.443"),
    (2.0, math.nan, "2"), (math.nan, 0.1, "-")])
def test_value_error_text_keeps_the_digits_the_error_justifies(value, error, text):
    assert statistics.value_error_text(value, error) == text


def test_compare_means_carries_the_difference_and_its_resolution():
    rng = np.random.default_rng(8)
    a, b = rng.normal(0.80, 0.01, 64), rng.normal(0.80, 0.01, 80)
    c = statistics.compare_means("phi", a, b, 0.005)
    se = math.hypot(a.std(ddof=1) / 8, b.std(ddof=1) / math.sqrt(80))
    assert (c.quantity, c.n_a, c.n_b) == ("phi", 64, 80)
    assert c.difference == pytest.approx(b.mean() - a.mean(), rel=1e-12)
    assert c.se == pytest.approx(se, rel=1e-12)
    assert c.resolution == 0.005 and c.verdict == "" and math.isnan(c.p_adjusted)
    assert c.detectable == pytest.approx(2.8 * se)


def test_judge_is_holm_over_the_family_then_the_verdict():
    """A family of one shifted quantity and 19 equal ones: the adjusted p-values are Holm's,
    the shift differs, and each verdict is ``verdict`` at its own adjusted p-value."""
    rng = np.random.default_rng(9)
    family = [statistics.compare_means("shift", rng.normal(0, 1, 400),
                                       rng.normal(0.5, 1, 400), 0.1)]
    family += [statistics.compare_means(f"equal {k}", rng.normal(0, 1, 400),
                                        rng.normal(0, 1, 400), 1.0) for k in range(19)]
    judged = statistics.judge(family)
    assert [c.p_adjusted for c in judged] == pytest.approx(
        holm_reference([c.p for c in family]), abs=1e-15)
    assert judged[0].verdict == "differs"
    for c in judged:
        assert c.verdict == statistics.verdict(c.difference, c.se, c.p_adjusted,
                                               c.resolution)
    assert statistics.overall(judged) == "differs"
    assert statistics.overall(judged[1:]) == "same"
    with pytest.raises(ValueError, match="judge"):
        statistics.overall(family)


def test_a_distribution_comparison_can_only_differ():
    """Equal means, different spreads: the means cannot tell, the KS test can; equal
    samples give p = 1 and a family that is ``same`` by its means alone."""
    rng = np.random.default_rng(10)
    narrow, wide = rng.normal(0, 0.1, 500), rng.normal(0, 1.0, 500)
    ks = statistics.compare_distributions("phi distribution", narrow, wide)
    assert ks.p < 1e-10 and ks.difference > 0.3 and math.isnan(ks.resolution)
    family = statistics.judge([statistics.compare_means("phi", narrow, wide, 1.0), ks])
    assert [c.verdict for c in family] == ["same", "differs"]
    equal = statistics.judge([statistics.compare_means("phi", narrow, narrow, 1.0),
                              statistics.compare_distributions("d", narrow, narrow)])
    assert [c.verdict for c in equal] == ["same", "not resolved"]
    assert equal[1].p == 1.0 and statistics.overall(equal) == "same"
    assert statistics.distribution_p(narrow, wide) == ks.p
    assert math.isnan(statistics.distribution_p([1.0], [1.0, 2.0, math.nan]))


def test_shares_are_compared_with_an_honest_error():
    c = statistics.compare_shares("lost", 0, 128, 7, 128, 0.05)
    adjusted = 1 / 130, 8 / 130  # one hit and one miss added to each
    se = math.sqrt(sum(q * (1 - q) / 130 for q in adjusted))
    assert c.difference == 7 / 128 and c.se == pytest.approx(se, rel=1e-12)
    assert 0.01 < c.p < 0.05  # 7 of 128 lost against none: alone, it differs ...
    assert statistics.judge([c])[0].verdict == "differs"
    # ... in a family of five it is not resolved: Holm asks p < 0.01 of it, and
    # 0.055 + 2 se exceeds the resolution
    equal = statistics.compare_shares("equal", 3, 128, 3, 128, 0.05)
    assert [x.verdict for x in statistics.judge([c] + [equal] * 4)][0] == "not resolved"


def test_estimates_are_compared_with_the_combined_error_and_a_normal_p():
    c = statistics.compare_estimates("phi", (0.75, 0.003, 64), (0.76, 0.004, 32))
    assert c.difference == pytest.approx(0.01) and c.se == pytest.approx(0.005)
    assert c.z == pytest.approx(2.0) and c.p == pytest.approx(math.erfc(2 / math.sqrt(2)))
    assert (c.n_a, c.n_b) == (64, 32) and math.isnan(c.resolution)
    assert statistics.judge([c])[0].verdict == "differs"
