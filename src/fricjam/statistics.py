"""Ensemble statistics: means with standard errors, differences of two independent
ensembles, the Holm correction for many comparisons and the verdict of one comparison.

A quench is chaotic, so two settings (or the same setting with two seeds) give two
different packings; a method is judged by the difference of ensemble averages, never by
one packing.
"""

from __future__ import annotations

import math
from typing import NamedTuple, Sequence

import numpy as np

#: Verdicts of ``verdict``.
VERDICTS = ("differs", "same", "not resolved")


class Difference(NamedTuple):
    """``mean_b - mean_a`` of two independent samples: ``difference``, its standard error
    ``se``, ``z = difference / se`` and the two-sided ``p``; the means and sizes."""

    mean_a: float
    mean_b: float
    n_a: int
    n_b: int
    difference: float
    se: float
    z: float
    p: float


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


def mean_difference(a, b) -> Difference:
    """Difference of the means of two independent samples (finite values only), with the
    combined standard error ``sqrt(sem_a**2 + sem_b**2)`` and Welch's two-sided p-value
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
    return Difference(mean_a, mean_b, n_a, n_b, difference, se,
                      *_z_and_p(difference, se, dof))


def proportion_difference(hits_a: int, n_a: int, hits_b: int, n_b: int) -> Difference:
    """Difference of two proportions ``hits / n``, with the Agresti-Caffo standard error
    (one hit and one miss added to each sample), which stays honest when a sample has no
    hits at all: 0 of 64 does not mean a rate known to be 0. ``z`` and ``p`` compare the
    adjusted proportions; ``difference`` is of the raw ones. NaN when a sample is empty."""
    if n_a <= 0 or n_b <= 0:
        nan = math.nan
        return Difference(nan, nan, int(n_a), int(n_b), nan, nan, nan, nan)
    pa, pb = hits_a / n_a, hits_b / n_b
    ta, tb = (hits_a + 1) / (n_a + 2), (hits_b + 1) / (n_b + 2)
    se = math.sqrt(ta * (1 - ta) / (n_a + 2) + tb * (1 - tb) / (n_b + 2))
    z, p = _z_and_p(tb - ta, se)
    return Difference(pa, pb, int(n_a), int(n_b), pb - pa, se, z, p)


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
            and abs(difference) + 2.0 * se <= resolution):
        return "same"
    return "not resolved"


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
