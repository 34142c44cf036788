"""What a claim measures: the study's aggregate files (``Study``) or a table of values per
point (``Values``), the statistics of derived values, and ``MEASURES``, the registry the
catalogue's ``measure`` column names (``fricjam.stages.claims``)."""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from ...io import curve_of, stage_of
from ...models import MAIN_NA, get_model
from ..aggregate_modes import SLOPE_MU_MAX
from .rules import Measure, Missing

LOW_MU, HIGH_MU = 1e-3, 10.0
MODES_HIGH_MU = 1.0
#: The paper's crossover friction, as log10 mu*.
LOG_MU_STAR = -1.0
#: Names the catalogue may give for a number (its ``target`` and ``arguments`` columns).
NAMED = {"low": LOW_MU, "high": HIGH_MU, "high_modes": MODES_HIGH_MU,
         "log_mu_star": LOG_MU_STAR}
#: Bootstrap draws of a crossover's standard error.
BOOTSTRAP = 2000


class Study:
    """The aggregate files of a study, by ``(model, N, Na)``: ``aggregate`` (contacts) and
    ``aggregate_modes`` (vibrations) files, and the Fig. 1 twin contacts files by model."""

    def __init__(self, datasets: Sequence, main_n: int | None = None):
        self.contacts, self.modes, self.fig1 = {}, {}, {}
        for ds in datasets:
            stage = stage_of(ds)
            store = {"aggregate": self.contacts, "aggregate_modes": self.modes,
                     "contacts": self.fig1}.get(stage)
            if store is None:
                raise ValueError(f"claims read aggregate, vibrations aggregate and Fig. 1 "
                                 f"contacts files, not a {stage or 'packing'} file")
            key = str(ds.attrs["model"]) if store is self.fig1 else curve_of(ds)
            if key in store:
                raise ValueError(f"two {stage} files for {key}")
            store[key] = ds
        if not self.contacts and not self.modes:
            raise ValueError("claims need at least one aggregate file")
        sizes = [k[1] for k in list(self.contacts) + list(self.modes)
                 if get_model(k[0]).friction is not None]
        self.main_n = int(main_n) if main_n is not None else (max(sizes) if sizes else 0)

    def group(self, model: str, modes: bool = False, na: int = MAIN_NA):
        """The ``model`` file at ``main_n`` (GA: ``Na = na`` if present, else the smallest)."""
        store = self.modes if modes else self.contacts
        keys = sorted(k for k in store if k[0] == model and k[1] == self.main_n)
        if not keys:
            kind = "vibrations aggregate" if modes else "aggregate"
            raise Missing(f"{kind} of {model} at N = {self.main_n}")
        chosen = [k for k in keys if k[2] == na] or keys[:1]
        return store[chosen[0]]

    def value(self, model: str, name: str, mu: float) -> Measure:
        """``name`` on the main curve of ``model`` at ``mu`` (``at``)."""
        return at(self.group(model), name, mu)

    def largest_common_mu(self, name: str) -> float:
        """The largest ``mu >= 1`` of both the GA and the CS main curves (which carry every
        observable ``name``)."""
        return largest_common_mu(self.group("ga"), self.group("cs"))


def point_label(ds, mu=None) -> str:
    model, n, na = curve_of(ds)
    text = f"{model} N{n}" + (f" Na{na}" if na else "")
    return text if mu is None else f"{text} mu={mu:g}"


def _mu_index(ds, mu: float) -> int:
    mus = np.asarray(ds["mu"].values, dtype=float)
    hits = np.flatnonzero(np.isclose(mus, mu, rtol=1e-4, atol=0))
    if len(hits) == 0:
        raise Missing(point_label(ds, mu))
    return int(hits[0])


def packing_count(ds, index: int) -> int:
    """The packings a point of an aggregate dataset averages (included, else analysed)."""
    name = "n_included" if "n_included" in ds else "n_analysed"
    return int(ds[name].values[index])


def at(ds, name: str, mu: float) -> Measure:
    """``<name>_mean``, ``<name>_sem`` of ``ds`` at ``mu`` (or ``name`` itself)."""
    k = _mu_index(ds, mu)
    if f"{name}_mean" in ds:
        value, sem = float(ds[f"{name}_mean"].values[k]), float(ds[f"{name}_sem"].values[k])
    elif name in ds:
        value = float(ds[name].values[k])
        sem = float(ds[f"{name}_sem"].values[k]) if f"{name}_sem" in ds else math.nan
    else:
        raise Missing(f"variable {name} in the {point_label(ds)} aggregate (an older file?)")
    if not math.isfinite(value):
        raise Missing(f"a finite {name} at {point_label(ds, mu)}")
    return Measure(value, sem, packing_count(ds, k), [point_label(ds, mu)])


def difference(a: Measure, b: Measure) -> Measure:
    """``a - b`` with independent errors."""
    return Measure(a.value - b.value, math.hypot(a.sem, b.sem), a.n_packings + b.n_packings,
                   _merge(a.points, b.points))


def quotient(a: Measure, b: Measure) -> Measure:
    """``a / b`` with independent errors; packings of both (of the larger when the two rest
    on the same points, as the shares of one curve's rise do)."""
    ratio = a.value / b.value
    sem = abs(ratio) * math.hypot(a.sem / a.value, b.sem / b.value)
    shared = set(a.points) & set(b.points)
    n = max(a.n_packings, b.n_packings) if shared else a.n_packings + b.n_packings
    return Measure(ratio, sem, n, _merge(a.points, b.points))


def relative_excess(a: Measure, b: Measure) -> Measure:
    """``a / b - 1`` with independent errors."""
    q = quotient(a, b)
    return Measure(q.value - 1.0, q.sem, q.n_packings, q.points)


def _merge(*lists) -> list[str]:
    out = []
    for items in lists:
        out += [p for p in items if p not in out]
    return out


def _curve(ds, name: str, minimum: int = 3):
    mus = np.asarray(ds["mu"].values, dtype=float)
    if f"{name}_mean" not in ds:
        raise Missing(f"variable {name} in the {point_label(ds)} aggregate (an older file?)")
    mean = np.asarray(ds[f"{name}_mean"].values, dtype=float)
    sem = np.asarray(ds[f"{name}_sem"].values, dtype=float)
    keep = (mus > 0) & np.isfinite(mean)
    if keep.sum() < minimum:
        raise Missing(f"at least {minimum} mu of {name} at {point_label(ds)}")
    return mus[keep], mean[keep], np.nan_to_num(sem[keep], nan=0.0), keep


def crossing_log10(mus, values) -> float:
    """``log10 mu`` where ``values`` first passes half-way between its first and last
    entries, linear in ``log10 mu`` between neighbours; NaN when it never does."""
    x = np.log10(mus)
    level = 0.5 * (values[0] + values[-1])
    side = np.sign(values - level)
    for k in range(len(x) - 1):
        if side[k] == 0:
            return float(x[k])
        if side[k] * side[k + 1] < 0:
            t = (level - values[k]) / (values[k + 1] - values[k])
            return float(x[k] + t * (x[k + 1] - x[k]))
    return math.nan


def crossover(ds, name: str, other: str | None = None) -> Measure:
    """``log10`` of the crossover ``mu`` of ``name`` (of ``name - other`` through 0 when
    ``other`` is given), with a bootstrap standard error."""
    mus, mean, sem, keep = _curve(ds, name)
    if other is not None:
        mus2, mean2, sem2, keep2 = _curve(ds, other)
        if not np.array_equal(keep, keep2):
            raise Missing(f"{name} and {other} at the same mu of {point_label(ds)}")
        mean, sem = mean - mean2, np.hypot(sem, sem2)

    def cross(values):
        if other is None:
            return crossing_log10(mus, values)
        side = np.sign(values)  # first sign change of the difference
        for k in range(len(values) - 1):
            if side[k] * side[k + 1] < 0:
                t = values[k] / (values[k] - values[k + 1])
                x = np.log10(mus)
                return float(x[k] + t * (x[k + 1] - x[k]))
        return math.inf  # no sign change: the crossover lies outside the studied range

    value = cross(mean)
    draws = np.random.default_rng(0).normal(mean, sem, size=(BOOTSTRAP, len(mean)))
    boot = np.array([cross(d) for d in draws])
    sem_boot = float(np.nanstd(boot, ddof=1)) if np.isfinite(boot).sum() > 1 else math.nan
    if np.isnan(boot).mean() > 0.5:  # most draws never cross: no error estimate
        sem_boot = math.nan
    n = sum(packing_count(ds, k) for k in np.flatnonzero(keep))
    return Measure(value, sem_boot, n, [point_label(ds) + " mu=" + ",".join(
        f"{m:g}" for m in mus)])


def largest_common_mu(a, b, minimum: float = 1.0) -> float:
    common = [float(m) for m in a["mu"].values
              if m >= minimum and np.any(np.isclose(b["mu"].values, m, rtol=1e-4))]
    if not common:
        raise Missing(f"a mu >= {minimum:g} shared by {point_label(a)} and {point_label(b)}")
    return max(common)


def slope(ds, name: str) -> Measure:
    """The power-law slope of ``name`` against ``mu`` (``aggregate_modes.peak_slope``);
    ``Missing`` unless it rests on ``SLOPE_MIN_POINTS`` points over ``SLOPE_MIN_DECADES``."""
    from ..aggregate_modes import SLOPE_MIN_DECADES, SLOPE_MIN_POINTS, peak_slope

    fit = peak_slope(ds, name)
    if fit is None or not fit.enough:
        found = "" if fit is None else f" (found {fit.mu.size}: " + ", ".join(
            f"{m:g}" for m in fit.mu) + ")"
        raise Missing(f"a low-frequency peak at {SLOPE_MIN_POINTS} mu_eff <= {SLOPE_MU_MAX:g} "
                      f"over {SLOPE_MIN_DECADES:g} decades of {point_label(ds)}{found}")
    points = [point_label(ds) + " mu=" + ",".join(f"{m:g}" for m in fit.mu)]
    mus = np.asarray(ds["mu"].values, dtype=float)
    n = sum(packing_count(ds, int(np.flatnonzero(np.isclose(mus, m))[0])) for m in fit.mu)
    return Measure(fit.slope, fit.se, n, points)


def peak_disappears(ds) -> Measure:
    """``log10`` of the friction where the low-frequency peak disappears: the geometric
    midpoint between the largest ``mu`` with a peak below the smallest without one, with
    the bracket's width over ``sqrt(12)`` as standard error; ``inf`` when there is still a
    peak at a largest ``mu`` more than half a decade above ``mu*``."""
    mus = np.asarray(ds["mu"].values, dtype=float)
    has = np.isfinite(np.asarray(ds["omega_max"].values, dtype=float))
    keep = mus > 0
    mus, has = mus[keep], has[keep]
    points = [point_label(ds) + " mu=" + ",".join(f"{m:g}" for m in mus)]
    n = int(np.sum(np.asarray(ds["n_analysed"].values)[keep]))
    if not has.any():
        raise Missing(f"a low-frequency peak at some mu_eff of {point_label(ds)}")
    if has.all():  # still a peak at the largest mu: beyond the tolerance, or undecided
        if math.log10(mus[-1]) > LOG_MU_STAR + 0.5:
            return Measure(math.inf, math.nan, n, points)
        raise Missing(f"a mu_eff without a low-frequency peak at {point_label(ds)}")
    last = int(np.flatnonzero(has)[-1])
    if not has[:last + 1].all():
        raise Missing(f"peaks at every mu_eff up to the last one with a peak at "
                      f"{point_label(ds)}")
    lo, hi = math.log10(mus[last]), math.log10(mus[last + 1])
    return Measure(0.5 * (lo + hi), (hi - lo) / math.sqrt(12.0), n, points)


def isostaticity_bound(study: Study, low: float = 0.0, high: float = math.inf,
                       below: float | None = None) -> Measure:
    """The largest ``|<nu> - 1|`` over the GA ``(N, Na, mu_eff)`` with ``low <= mu_eff <=
    high`` (``below``: those with ``mu_eff < below`` instead), and its standard error."""
    def kept(mu):
        if below is not None:
            return mu < below * (1 - 1e-9)
        return low * (1 - 1e-9) <= mu <= high * (1 + 1e-9)

    worst, points, n = None, [], 0
    for key in sorted(k for k in study.contacts if k[0] == "ga"):
        ds = study.contacts[key]
        for k, mu in enumerate(np.asarray(ds["mu"].values, dtype=float)):
            mean, sem = float(ds["nu_mean"].values[k]), float(ds["nu_sem"].values[k])
            if not (math.isfinite(mean) and kept(mu)):
                continue
            n += packing_count(ds, k)
            points.append(point_label(ds, mu))
            if worst is None or abs(mean - 1) > worst[0]:
                worst = (abs(mean - 1), sem, point_label(ds, mu))
    if worst is None:
        raise Missing("GA aggregates with nu" + ("" if below is None else
                                                 f" below mu_eff = {below:g}"))
    summary = [f"{len(points)} GA points (N, Na, mu_eff), the largest at {worst[2]}"]
    return Measure(worst[0], worst[1], n, summary)


def smallest(ds, name: str) -> Measure:
    """``name`` at the ``mu`` where its mean is smallest."""
    mus, mean, _, _ = _curve(ds, name, minimum=1)
    return at(ds, name, float(mus[int(np.argmin(mean))]))


def fig1_value(study: Study, model: str, name: str) -> Measure:
    ds = study.fig1.get(model)
    if ds is None:
        raise Missing(f"the Fig. 1 {model} contacts file")
    value = float(np.asarray(ds[name].values, dtype=float)[0])
    return Measure(value, math.nan, 1, [f"Fig. 1 twin, {model} N{int(ds.attrs['N'])} "
                                        f"seed {ds.attrs.get('seed', '?')}"])


class Values:
    """Values per point, ``(model, observable, mu)`` -> ``Measure`` (e.g. the limits
    ``N -> inf`` of a finite-size study), read as ``Study`` reads its main curves; ``where``
    ends the messages of missing points."""

    def __init__(self, measures: dict[tuple, Measure], where: str = ""):
        self.measures, self.where = measures, where

    def value(self, model: str, name: str, mu: float) -> Measure:
        for (m, q, value), measure in self.measures.items():
            if m == model and q == name and math.isclose(value, mu, rel_tol=1e-4):
                return measure
        raise Missing(f"{model} {name} at mu = {mu:g}{self.where}")

    def largest_common_mu(self, name: str) -> float:
        mus = [{mu for m, q, mu in self.measures if m == model and q == name}
               for model in ("ga", "cs")]
        large = sorted(mu for mu in mus[0] & mus[1] if mu >= 1.0)
        if not large:
            raise Missing(f"GA and CS {name} at a common mu >= 1{self.where}")
        return large[-1]


# --------------------------------------------------------------------------- the registry
# Each measure is called with the source (``Study``; ``at``, ``ga_over_cs`` and
# ``cs_minus_ga`` also ``Values``) and the row's arguments.


def _ga_over_cs(source, name: str) -> Measure:
    mu = source.largest_common_mu(name)
    return relative_excess(source.value("ga", name, mu), source.value("cs", name, mu))


def _cs_minus_ga(source, name: str) -> Measure:
    mu = source.largest_common_mu(name)
    return difference(source.value("cs", name, mu), source.value("ga", name, mu))


def _difference(study: Study, model: str, name: str, minus: str, mu: float,
                modes: bool = False) -> Measure:
    ds = study.group(model, modes=modes)
    return difference(at(ds, name, mu), at(ds, minus, mu))


def _last_decade_share(study: Study, model: str, name: str, low: float, mid: float,
                       high: float) -> Measure:
    ds = study.group(model)
    top, middle, bottom = at(ds, name, high), at(ds, name, mid), at(ds, name, low)
    return quotient(difference(top, middle), difference(top, bottom))


MEASURES = {
    "at": lambda source, model, name, mu: source.value(model, name, mu),
    "modes_at": lambda study, name, mu: at(study.group("ga", modes=True), name, mu),
    "difference": _difference,
    "modes_difference": lambda study, name, minus, mu: _difference(study, "ga", name, minus,
                                                                   mu, modes=True),
    "rise": lambda study, model, name, low, high: difference(
        at(study.group(model), name, high), at(study.group(model), name, low)),
    "last_decade_share": _last_decade_share,
    "crossover": lambda study, model, name, other=None: crossover(study.group(model), name,
                                                                  other),
    "ga_over_cs": _ga_over_cs,
    "cs_minus_ga": _cs_minus_ga,
    "isostaticity_bound": isostaticity_bound,
    "smallest": lambda study, model, name: smallest(study.group(model), name),
    "slope": lambda study, name, na: slope(study.group("ga", modes=True, na=na), name),
    "peak_disappears": lambda study: peak_disappears(study.group("ga", modes=True)),
    "fig1": fig1_value,
}
#: The measures that also read ``Values`` (the claims judged per size and at N -> inf).
VALUE_MEASURES = ("at", "ga_over_cs", "cs_minus_ga")


def fig1_isostatic_count(study: Study | None) -> float:
    """``3N - 1`` of the GA twin (the paper's ``N = 6`` without its file)."""
    ds = study.fig1.get("ga") if study is not None else None
    return float(3 * (int(ds.attrs["N"]) if ds is not None else 6) - 1)


#: Targets that depend on the study (the catalogue's ``target`` column).
TARGETS = {"fig1_isostatic_count": fig1_isostatic_count}
