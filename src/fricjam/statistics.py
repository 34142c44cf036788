"""Ensemble statistics: means with standard errors, differences of two independent
ensembles, and the one way fricjam compares two ensembles (``Comparison``).

A quench is chaotic, so two settings (or the same setting with two seeds) give two
different packings; a method is judged by the difference of ensemble averages, never by
one packing. Every question "do these two ensembles differ?" (the speed-accuracy study,
the equivalence gate of ``benchmarks/``, the finite-size differences) is answered the same
way: one ``Comparison`` per quantity (``compare_means``, ``compare_shares``,
``compare_distributions``), a family of them judged together by ``judge`` (Holm over the
family's p-values, then ``verdict``), and ``overall`` for the family's one word. The
verdicts are ``VERDICTS``: ``differs``, ``same`` (the whole 2-standard-error interval of
the difference inside the quantity's resolution), ``not resolved`` (the sample cannot tell).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np

#: The verdicts of an ensemble comparison (``verdict``, ``judge``, ``overall``).
VERDICTS = ("differs", "same", "not resolved")
#: Half-width of an error bar in standard errors: an interval ``value +- COVERAGE se``
#: decides ``same`` here and ``agrees`` / ``disagrees`` in the claims.
COVERAGE = 2.0


def mean_sem(values) -> tuple[float, float, int]:
    """``(mean, standard error, n)`` of the finite values: ``std(ddof=1) / sqrt(n)``.

    No finite value: ``(nan, nan, 0)``; one: ``(value, nan, 1)`` (a spread needs two).
    """
    values = np.asarray(values, dtype=np.float64).ravel()
    values = values[np.isfinite(values)]
    n = int(values.size)
    if n == 0:
        return math.nan, math.nan, 0
    mean = float(values.mean())
    sem = float(values.std(ddof=1) / math.sqrt(n)) if n >= 2 else math.nan
    return mean, sem, n


def _z_and_p(difference: float, se: float, dof: float = math.inf) -> tuple[float, float]:
    """``z = difference / se`` and its two-sided p-value: Student's t with ``dof``
    degrees of freedom (the normal distribution when infinite)."""
    if not (math.isfinite(difference) and math.isfinite(se)):
        return math.nan, math.nan
    if se == 0.0:  # two constant samples: equal (z = 0) or surely different
        return (0.0, 1.0) if difference == 0.0 else (math.copysign(math.inf, difference), 0.0)
    z = difference / se
    if math.isinf(dof):
        return z, math.erfc(abs(z) / math.sqrt(2.0))
    from scipy.stats import t

    return z, float(2.0 * t.sf(abs(z), dof))


def holm(p_values: Sequence[float]) -> np.ndarray:
    """Holm-adjusted p-values (step-down Bonferroni): the chance that *any* of the ``m``
    comparisons of equal ensembles is called different stays below ``alpha`` when the
    adjusted values are compared with ``alpha``. NaN p-values stay NaN and do not count
    in ``m``."""
    p = np.asarray(p_values, dtype=np.float64)
    adjusted = np.full(p.shape, np.nan)
    finite = np.flatnonzero(np.isfinite(p))
    m = finite.size
    order = finite[np.argsort(p[finite], kind="stable")]
    running = 0.0
    for rank, index in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p[index]))
        adjusted[index] = running
    return adjusted


def verdict(difference: float, se: float, p_adjusted: float, resolution: float,
            alpha: float = 0.05) -> str:
    """``differs`` when the corrected p-value is below ``alpha``; ``same`` when it is not
    and the whole interval ``difference +- 2 se`` lies within ``+-resolution``; else
    ``not resolved`` (the sample cannot tell)."""
    if math.isfinite(p_adjusted) and p_adjusted < alpha:
        return "differs"
    if (math.isfinite(difference) and math.isfinite(se)
            and abs(difference) + COVERAGE * se <= resolution):
        return "same"
    return "not resolved"


@dataclass(frozen=True)
class Comparison:
    """Arm ``b`` against arm ``a`` for one ``quantity``: the means (for a distribution, the
    medians) and sample sizes, ``difference = mean_b - mean_a`` (for a distribution the
    Kolmogorov-Smirnov statistic ``D``), its standard error ``se``, ``z`` and the two-sided
    ``p``, the ``resolution`` it is judged at (the difference called negligible; NaN for a
    distribution, which can only be found to differ), and, once a family is judged
    (``judge``), the Holm-adjusted ``p_adjusted`` and the ``verdict``."""

    quantity: str
    mean_a: float
    mean_b: float
    n_a: int
    n_b: int
    difference: float
    se: float
    z: float
    p: float
    resolution: float
    p_adjusted: float = math.nan
    verdict: str = ""

    @property
    def detectable(self) -> float:
        """The difference this comparison detects with 80% power (``detectable``)."""
        return detectable(self.se)


def compare_means(quantity: str, a, b, resolution: float) -> Comparison:
    """The means of two independent samples (finite values only): their difference with
    the combined standard error ``sqrt(sem_a**2 + sem_b**2)`` and Welch's two-sided p-value
    (t with the Welch-Satterthwaite degrees of freedom: the normal tail would call equal
    ensembles of 64 different too often at the small thresholds of a corrected table);
    NaN where a sample has fewer than two finite values."""
    mean_a, sem_a, n_a = mean_sem(a)
    mean_b, sem_b, n_b = mean_sem(b)
    difference = mean_b - mean_a
    se = math.hypot(sem_a, sem_b)
    dof = math.inf
    if se > 0:
        dof = se**4 / (sem_a**4 / max(n_a - 1, 1) + sem_b**4 / max(n_b - 1, 1))
    return Comparison(quantity, mean_a, mean_b, n_a, n_b, difference, se,
                      *_z_and_p(difference, se, dof), float(resolution))


def compare_shares(quantity: str, hits_a: int, n_a: int, hits_b: int, n_b: int,
                   resolution: float) -> Comparison:
    """Two proportions ``hits / n``, with the Agresti-Caffo standard error (one hit and one
    miss added to each sample), which stays honest when a sample has no hits at all: 0 of
    64 does not mean a rate known to be 0. ``z`` and ``p`` compare the adjusted
    proportions; ``difference`` is of the raw ones. NaN when a sample is empty."""
    if n_a <= 0 or n_b <= 0:
        nan = math.nan
        return Comparison(quantity, nan, nan, int(n_a), int(n_b), nan, nan, nan, nan,
                          float(resolution))
    pa, pb = hits_a / n_a, hits_b / n_b
    ta, tb = (hits_a + 1) / (n_a + 2), (hits_b + 1) / (n_b + 2)
    se = math.sqrt(ta * (1 - ta) / (n_a + 2) + tb * (1 - tb) / (n_b + 2))
    z, p = _z_and_p(tb - ta, se)
    return Comparison(quantity, pa, pb, int(n_a), int(n_b), pb - pa, se, z, p,
                      float(resolution))


def compare_estimates(quantity: str, a: tuple[float, float, int], b: tuple[float, float, int],
                      resolution: float = math.nan) -> Comparison:
    """Two independent estimates ``(value, standard error, packings)`` that are not sample
    means (fits, or means already reduced): the difference with the combined standard
    error and the normal two-sided p-value."""
    (value_a, se_a, n_a), (value_b, se_b, n_b) = a, b
    difference, se = value_b - value_a, math.hypot(se_a, se_b)
    return Comparison(quantity, value_a, value_b, int(n_a), int(n_b), difference, se,
                      *_z_and_p(difference, se), float(resolution))


def distribution_p(a, b) -> float:
    """The two-sample Kolmogorov-Smirnov p-value of the finite values; NaN when a sample has
    fewer than two."""
    return compare_distributions("", a, b).p


def compare_distributions(quantity: str, a, b) -> Comparison:
    """The distributions of two samples (finite values): the two-sample Kolmogorov-Smirnov
    statistic ``D`` as the difference and its p-value; the medians as the means. No
    resolution: the comparison can find a difference (``differs``), never sameness."""
    a = np.asarray(a, dtype=np.float64).ravel()
    b = np.asarray(b, dtype=np.float64).ravel()
    a, b = a[np.isfinite(a)], b[np.isfinite(b)]
    nan = math.nan
    if a.size < 2 or b.size < 2:
        return Comparison(quantity, nan, nan, int(a.size), int(b.size), nan, nan, nan, nan, nan)
    from scipy.stats import ks_2samp

    test = ks_2samp(a, b)
    return Comparison(quantity, float(np.median(a)), float(np.median(b)), int(a.size),
                      int(b.size), float(test.statistic), nan, nan, float(test.pvalue), nan)


def judge(comparisons: Sequence[Comparison], alpha: float = 0.05) -> list[Comparison]:
    """The comparisons of one family with ``p_adjusted`` (Holm over the family's finite
    p-values, so that a family of equal arms says ``differs`` anywhere with probability at
    most ``alpha``) and their ``verdict``."""
    adjusted = holm([c.p for c in comparisons])
    return [replace(c, p_adjusted=float(p),
                    verdict=verdict(c.difference, c.se, float(p), c.resolution, alpha))
            for c, p in zip(comparisons, adjusted)]


def overall(comparisons: Sequence[Comparison]) -> str:
    """One verdict for a judged family: ``differs`` when any comparison differs, ``same``
    when every comparison with a resolution is the same, ``not resolved`` otherwise."""
    verdicts = [c.verdict for c in comparisons]
    if "" in verdicts:
        raise ValueError("overall: judge the comparisons first")
    if "differs" in verdicts:
        return "differs"
    judged = [c.verdict for c in comparisons if math.isfinite(c.resolution)]
    return "same" if judged and all(v == "same" for v in judged) else "not resolved"


def detectable(se: float) -> float:
    """The difference a comparison with standard error ``se`` detects with 80% power in
    a two-sided 5% test: ``(1.96 + 0.84) se``. The Holm correction asks more of the
    table's most significant rows, so this is a lower bound of what the table resolves."""
    return 2.8 * se if math.isfinite(se) else math.nan


def wilson_interval(hits: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion ``hits / n`` (95% for the
    default ``z``); unlike ``p +- z sqrt(p(1-p)/n)`` it does not shrink to a point at 0
    of n. ``(nan, nan)`` when ``n = 0``."""
    if n <= 0:
        return math.nan, math.nan
    p = hits / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def value_error_text(value: float, error: float) -> str:
    """``value ± error`` with the error to 2 significant digits and the value to the same
    decimal place (``0.8293 ± 0.0010``, ``1234 ± 12``); a value alone, to 4 significant
    digits, when the error is 0 (an exact quantity) or not finite; ``-`` for no value."""
    if not math.isfinite(value):
        return "-"
    if not (math.isfinite(error) and error > 0):
        return f"{value:.4g}"
    decimals = max(0, 1 - math.floor(math.log10(error)))
    return f"{value:.{decimals}f} ± {error:.{decimals}f}"
