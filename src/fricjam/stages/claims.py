"""The paper's headline claims (docs/model.md#headline-claims) measured on the
aggregate files of a study (``fricjam claims``; ``results/claims.csv``).

Every claim is split into checkable statements, one row each: the paper's words, the
statement as tested, the measured value ``m`` with its standard error ``se``, the packings
and parameter points it rests on, and a verdict from ``verdict``:

- ``value`` (the paper gives a number ``t``): with the paper's precision ``tol`` (half a
  unit of the last digit it quotes: ``0.84`` -> 0.005, ``4`` -> 0.5, ``1%`` -> 0.5%; an
  order of magnitude such as ``mu* ~ 0.1`` -> half a decade), ``m`` is *consistent* when
  ``|m - t| <= tol + 2 se``, else the row ``disagrees``. A consistent row ``agrees`` when
  ``2 se <= resolution`` (the claim's ``tol`` unless it says otherwise: error bars no wider
  than the paper's precision) and is ``not resolved`` when the error bars are wider. Without
  a standard error (one packing) a value inside the tolerance agrees and any other is not
  resolved.
- ``above`` / ``below`` a bound ``b`` (``z_pp > 3``, "grows", "at least half"): ``agrees``
  when ``m - 2 se > b`` (``m + 2 se < b``), ``disagrees`` when ``m + 2 se < b``
  (``m - 2 se > b``), else ``not resolved`` (also without a standard error).
- ``exact`` (counts of one packing, Fig. 1): ``agrees`` when ``m == t``.

A row whose points or variables the study lacks is ``not resolved`` and its note names
them. Standard errors of derived values: differences and ratios by first-order
propagation of independent errors; crossovers (the ``mu`` where a curve passes half-way
between its values at the lowest and the highest ``mu``, interpolated in ``log10 mu``) by a
parametric bootstrap of the means (``BOOTSTRAP`` draws, fixed seed, so reruns agree);
power-law slopes by weighted least squares on ``log10`` values.

Friction points: "low friction" is ``mu = LOW_MU`` and "high friction" ``mu = HIGH_MU``, the
ends of the paper's range; "large friction" for GA against CS is the largest ``mu >= 1``
both models have; the mode claims at "high friction" use ``MODES_HIGH_MU``. The main
curves are at ``main_N`` (``figures.main_N``; default the largest ``N``), GA with
``Na = 16`` (the slopes of Fig. 5: ``Na = 32``, the paper's inset) when present.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from ..io import stage_of
from ..models import get_model
from .aggregate_modes import SLOPE_MU_MAX

VERDICTS = ("agrees", "disagrees", "not resolved")
KINDS = ("value", "above", "below", "exact")
COLUMNS = ("claim", "paper", "statement", "target", "tolerance", "measured", "sem",
           "n_packings", "points", "verdict", "note", "study")
LOW_MU, HIGH_MU = 1e-3, 10.0
MODES_HIGH_MU = 1.0
#: Bootstrap draws of a crossover's standard error.
BOOTSTRAP = 2000
#: The paper's crossover friction, as log10 mu*.
LOG_MU_STAR = -1.0
MAIN_NA = 16
SLOPE_NA = 32


PHI_RANGE = ("<phi_J> falls from about 0.84 to 0.75 and <z_pp> from about 4 to 3 as "
             "friction grows, for both models")
#: The ends of the friction range: (observable, paper's value, its precision, mu, end).
RANGE_TARGETS = (("phi", 0.84, 0.005, LOW_MU, "low"), ("phi", 0.75, 0.005, HIGH_MU, "high"),
                 ("z_pp", 4.0, 0.5, LOW_MU, "low"), ("z_pp", 3.0, 0.5, HIGH_MU, "high"))
#: GA against CS at large friction: observable -> (paper's words, GA / CS - 1, precision).
GA_ABOVE_CS = {
    "phi": ("GA <phi_J> is about 1% larger at large mu_eff, as expected for finite Na",
            0.01, 0.005),
    "z_pp": ("GA <z_pp> is about 5% larger at large mu_eff (fewer rattlers detected)",
             0.05, 0.005),
}


class Missing(LookupError):
    """A point or variable a claim needs is not in the study."""


def verdict(kind: str, measured: float, sem: float, target: float, tolerance: float = 0.0,
            resolution: float | None = None) -> str:
    """The verdict of one row (module docstring)."""
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
    if math.isnan(measured):
        return "not resolved"
    if math.isinf(measured):  # e.g. a crossover outside the studied range
        if kind == "value":
            return "disagrees"
        if kind in ("above", "below"):
            return "agrees" if (measured > target) == (kind == "above") else "disagrees"
    if kind == "exact":
        return "agrees" if measured == target else "disagrees"
    has_sem = sem is not None and math.isfinite(sem)
    if kind == "value":
        distance = abs(measured - target)
        if not has_sem:
            return "agrees" if distance <= tolerance else "not resolved"
        if distance > tolerance + 2 * sem:
            return "disagrees"
        limit = tolerance if resolution is None else resolution
        return "agrees" if 2 * sem <= limit else "not resolved"
    if not has_sem:
        return "not resolved"
    sign = 1.0 if kind == "above" else -1.0
    if sign * (measured - target) > 2 * sem:
        return "agrees"
    if sign * (target - measured) > 2 * sem:
        return "disagrees"
    return "not resolved"


@dataclass
class Measure:
    """A measured value, its standard error, the packings and points it used."""

    value: float
    sem: float
    n_packings: int
    points: list[str] = field(default_factory=list)


@dataclass
class Claim:
    """One checkable statement and how to measure it (``measure() -> Measure``)."""

    claim: str
    paper: str
    statement: str
    kind: str
    target: float
    measure: Callable[[], Measure]
    tolerance: float = 0.0
    #: the widest 2-standard-error bar that still decides a ``value`` row (default
    #: ``tolerance``); a callable is evaluated with the data
    resolution: float | Callable[[], float] | None = None

    def row(self, study: str = "") -> dict:
        note, resolution = "", self.resolution
        try:
            m = self.measure()
            if callable(resolution):
                resolution = resolution()
        except Missing as err:
            m, note = Measure(math.nan, math.nan, 0), f"missing: {err}"
        result = verdict(self.kind, m.value, m.sem, self.target, self.tolerance, resolution)
        if not note and result == "not resolved":
            note = ("no standard error (fewer than two packings)"
                    if not math.isfinite(m.sem) else "2 standard errors exceed the "
                    "resolution" if self.kind == "value" else "bound inside the error bars")
        return {"claim": self.claim, "paper": self.paper, "statement": self.statement,
                "target": self.target, "tolerance": self.tolerance, "measured": m.value,
                "sem": m.sem, "n_packings": m.n_packings, "points": "; ".join(m.points),
                "verdict": result, "note": note, "study": study}


# --------------------------------------------------------------------------- data access


def _key(ds) -> tuple[str, int, int]:
    return str(ds.attrs["model"]), int(ds.attrs["N"]), int(ds.attrs["Na"])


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
            key = str(ds.attrs["model"]) if store is self.fig1 else _key(ds)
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


def point_label(ds, mu=None) -> str:
    model, n, na = _key(ds)
    text = f"{model} N{n}" + (f" Na{na}" if na else "")
    return text if mu is None else f"{text} mu={mu:g}"


def _mu_index(ds, mu: float) -> int:
    mus = np.asarray(ds["mu"].values, dtype=float)
    hits = np.flatnonzero(np.isclose(mus, mu, rtol=1e-4, atol=0))
    if len(hits) == 0:
        raise Missing(point_label(ds, mu))
    return int(hits[0])


def _count(ds, index: int) -> int:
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
    return Measure(value, sem, _count(ds, k), [point_label(ds, mu)])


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
    n = sum(_count(ds, k) for k in np.flatnonzero(keep))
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
    from .aggregate_modes import SLOPE_MIN_DECADES, SLOPE_MIN_POINTS, peak_slope

    fit = peak_slope(ds, name)
    if fit is None or not fit.enough:
        found = "" if fit is None else f" (found {fit.mu.size}: " + ", ".join(
            f"{m:g}" for m in fit.mu) + ")"
        raise Missing(f"a low-frequency peak at {SLOPE_MIN_POINTS} mu_eff <= {SLOPE_MU_MAX:g} "
                      f"over {SLOPE_MIN_DECADES:g} decades of {point_label(ds)}{found}")
    points = [point_label(ds) + " mu=" + ",".join(f"{m:g}" for m in fit.mu)]
    mus = np.asarray(ds["mu"].values, dtype=float)
    n = sum(_count(ds, int(np.flatnonzero(np.isclose(mus, m))[0])) for m in fit.mu)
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


def isostaticity_bound(study: Study) -> Measure:
    """The largest ``|<nu> - 1|`` over every GA ``(N, Na, mu_eff)`` and its standard error."""
    worst, points, n = None, [], 0
    for key in sorted(k for k in study.contacts if k[0] == "ga"):
        ds = study.contacts[key]
        for k, mu in enumerate(np.asarray(ds["mu"].values, dtype=float)):
            mean, sem = float(ds["nu_mean"].values[k]), float(ds["nu_sem"].values[k])
            if not math.isfinite(mean):
                continue
            n += _count(ds, k)
            points.append(point_label(ds, mu))
            if worst is None or abs(mean - 1) > worst[0]:
                worst = (abs(mean - 1), sem)
    if worst is None:
        raise Missing("GA aggregates with nu")
    summary = [f"{len(points)} GA points (N, Na, mu_eff)"]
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


# --------------------------------------------------------------------------- the claims


def _ga_above_cs_statement(q: str, target: float, tol: float) -> str:
    symbol = "phi_J" if q == "phi" else q
    return (f"GA <{symbol}> / CS <{symbol}> - 1 at the largest common mu >= 1 is "
            f"{target:g} +- {tol:g}")


def claims(study: Study) -> list[Claim]:
    """Every checkable statement of the headline results (docs/model.md#headline-claims),
    in their order."""
    out: list[Claim] = []
    add = out.append
    main = study.group
    models = (("ga", "GA"), ("cs", "CS"))

    for model, name in models:
        for q, target, tol, mu, end in RANGE_TARGETS:
            add(Claim(f"{q}_{end}_friction_{model}", PHI_RANGE,
                      f"{name} <{q}> at mu = {mu:g} is {target:g} +- {tol:g}", "value",
                      target, lambda m=model, q=q, mu=mu: at(main(m), q, mu), tol))
    crossover_text = "the crossover from frictionless to frictional behaviour is near mu* ~ 0.1"
    for model, name in models:
        for q in ("phi", "z_pp"):
            add(Claim(f"crossover_{q}_{model}", crossover_text,
                      f"{name} <{q}> passes half-way between its values at the lowest and "
                      "highest mu at log10 mu = -1 +- 0.5", "value", LOG_MU_STAR,
                      lambda m=model, q=q: crossover(main(m), q), 0.5))

    def ga_cs(q, rel=True):
        def measure():
            ga, cs = main("ga"), main("cs")
            mu = largest_common_mu(ga, cs)
            a, b = at(ga, q, mu), at(cs, q, mu)
            return relative_excess(a, b) if rel else difference(b, a)
        return measure

    for q, (paper, target, tol) in GA_ABOVE_CS.items():
        add(Claim(f"{q}_ga_above_cs", paper, _ga_above_cs_statement(q, target, tol), "value",
                  target, ga_cs(q), tol))
    add(Claim("rattlers_ga_below_cs", "fewer rattlers are detected for GA at large mu_eff",
              "CS Nr/N - GA Nr/N at the largest common mu >= 1 is above 0", "above", 0.0,
              ga_cs("rattler_fraction", rel=False)))

    plateau = "Nr/N grows with friction, then plateaus"
    for model, name in models:
        add(Claim(f"rattlers_grow_{model}", plateau,
                  f"{name} Nr/N(mu = {HIGH_MU:g}) - Nr/N(mu = {LOW_MU:g}) is above 0", "above",
                  0.0, lambda m=model: difference(at(main(m), "rattler_fraction", HIGH_MU),
                                                  at(main(m), "rattler_fraction", LOW_MU))))

        def last_decade_share(m=model):
            ds = main(m)
            top, mid = at(ds, "rattler_fraction", HIGH_MU), at(ds, "rattler_fraction", 1.0)
            low = at(ds, "rattler_fraction", LOW_MU)
            return quotient(difference(top, mid), difference(top, low))

        add(Claim(f"rattlers_plateau_{model}", plateau,
                  f"{name}: the share of the rise of Nr/N from mu = {LOW_MU:g} to "
                  f"{HIGH_MU:g} that happens in the last decade (1 to {HIGH_MU:g}) is below "
                  "0.25, its share under steady growth in log mu", "below", 0.25,
                  last_decade_share))

    peak = "A(xi) has a strong peak at xi = 1 at low friction that disappears as friction grows"
    for model, name in models:
        excess = (lambda mu, m=model: difference(at(main(m), "p_xi_top", mu),
                                                 at(main(m), "p_xi_next", mu)))
        add(Claim(f"xi_peak_low_friction_{model}", peak,
                  f"{name} at mu = {LOW_MU:g}: the last A(xi) bin (xi >= 1 - 1/xi_bins) holds "
                  "a larger share of the contacts than the bin below it", "above", 0.0,
                  lambda e=excess: e(LOW_MU)))
        add(Claim(f"xi_peak_high_friction_{model}", peak,
                  f"{name} at mu = {HIGH_MU:g}: that excess is 0, decided when 2 standard "
                  "errors are below a quarter of the low-friction excess", "value", 0.0,
                  lambda e=excess: e(HIGH_MU), 0.0,
                  lambda e=excess: max(e(LOW_MU).value, 0.0) / 4.0))

    add(Claim("isostatic_ga", "GA packings are isostatic in asperity contacts, Ncaa = 3N' - 1, "
              "within 2% for all N, Na, mu_eff", "the largest |<nu> - 1| over every GA "
              "(N, Na, mu_eff) of the study is below 0.02", "below", 0.02,
              lambda: isostaticity_bound(study)))
    for model, name in models:
        for rule in ("constraints", "paper"):
            add(Claim(f"hyperstatic_{model}_{rule}", "both models are hyperstatic in "
                      "interparticle contacts (z_pp > 3)",
                      f"{name} <z_pp> under the {rule} rattler rule, at the mu where it is "
                      "smallest, is above 3", "above", 3.0,
                      lambda m=model, r=rule: smallest(main(m), f"z_pp_{r}")))

    counts = ("single and double asperity contacts are about equally likely at low friction "
              "(two of each per particle), only double ones at high friction (three per "
              "particle)")
    for q, mu, target in (("single", LOW_MU, 2.0), ("double", LOW_MU, 2.0),
                          ("single", HIGH_MU, 0.0), ("double", HIGH_MU, 3.0)):
        end = "low" if mu == LOW_MU else "high"
        add(Claim(f"{q}_per_particle_{end}_friction", counts,
                  f"GA {q} asperity contacts per non-rattler 2 n_{q} / N' at mu_eff = {mu:g} "
                  f"is {target:g} +- 0.5", "value", target,
                  lambda q=q, mu=mu: at(main("ga"), f"{q}_per_particle", mu), 0.5))
    add(Claim("single_double_crossover", "single asperity contacts become less probable than "
              "double ones near mu* (~0.1)", "GA p_single - p_double changes sign at log10 "
              "mu_eff = -1 +- 0.5", "value", LOG_MU_STAR,
              lambda: crossover(main("ga"), "p_single", "p_double"), 0.5))
    mobilization = ("at low friction most contacts have high mobilization, at high friction "
                    "low; the crossover is near mu*")
    for model, name in models:
        add(Claim(f"mobilization_crossover_{model}", mobilization,
                  f"{name} p_low - p_high changes sign at log10 mu = -1 +- 0.5", "value",
                  LOG_MU_STAR, lambda m=model: crossover(main(m), "p_low", "p_high"), 0.5))
        add(Claim(f"high_mobilization_low_friction_{model}", mobilization,
                  f"{name} p_high at mu = {LOW_MU:g} is above 0.5", "above", 0.5,
                  lambda m=model: at(main(m), "p_high", LOW_MU)))
        add(Claim(f"low_mobilization_high_friction_{model}", mobilization,
                  f"{name} p_low at mu = {HIGH_MU:g} is above 0.5", "above", 0.5,
                  lambda m=model: at(main(m), "p_low", HIGH_MU)))
    add(Claim("low_mobilization_high_friction_ga_measured", mobilization,
              f"GA p_low of xi against the measured pair friction (xi_measured) at mu_eff = "
              f"{HIGH_MU:g} is above 0.5", "above", 0.5,
              lambda: at(main("ga"), "p_low_measured", HIGH_MU)))
    out += _mode_claims(study)
    out += _fig1_claims(study)
    return out


def _mode_claims(study: Study) -> list[Claim]:
    from . import aggregate_modes

    out: list[Claim] = []
    add = out.append
    ga = lambda na=MAIN_NA: study.group("ga", modes=True, na=na)  # noqa: E731
    for name, target in (("omega_max", 1.0), ("dos_max", -1.0)):
        add(Claim(f"{name}_slope", "omega_max ~ mu_eff and D(omega_max) ~ 1/mu_eff as "
                  "mu_eff -> 0 (Fig. 5 inset, Na = 32)",
                  f"slope of log10 {name} against log10 mu_eff over mu_eff <= "
                  f"{SLOPE_MU_MAX:g} is {target:g} +- 0.5", "value", target,
                  lambda n=name: slope(ga(SLOPE_NA), n), 0.5))
    content = ("the low-frequency peak (mu_eff < mu*) is mostly rotational (R ~ 1), "
               "incoherent (Q_opt ~ 0) and quasi-localized (P <~ 0.1)")
    for q, kind, target, tol, text in (
            ("peak_rotational", "above", 0.5, 0.0, "mean R of the peak modes is above 0.5"),
            ("peak_q_opt", "value", 0.0, 0.05, "mean Q_opt of the peak modes is 0 +- 0.05"),
            ("peak_participation_r", "below", 0.15, 0.0,
             "mean rotational participation ratio of the peak modes is below 0.15")):
        add(Claim(f"{q}_low_friction", content, f"GA at mu_eff = {LOW_MU:g}: {text}", kind,
                  target, lambda q=q: at(ga(), q, LOW_MU), tol))
    add(Claim("peak_disappears", "the peak disappears above mu* ~ 0.1",
              "log10 of the mu_eff between the last with a low-frequency peak and the first "
              "without is -1 +- 0.5 (standard error: the bracket over sqrt(12))", "value",
              LOG_MU_STAR, lambda: peak_disappears(ga()), 0.5))
    band = f"{aggregate_modes.BAND_FRACTION:g}"
    high = ("above mu*: R ~ T at all frequencies; low-frequency modes gear-like (Q_opt ~ -0.5) "
            "and collective (P ~ 0.3), high-frequency modes localized and co-rotating "
            "(Q_opt ~ 0.5)")
    mu = MODES_HIGH_MU
    for b in ("low", "high"):
        add(Claim(f"mixed_content_{b}_frequency", high,
                  f"GA at mu_eff = {mu:g}: mean R of the {b}est {band} of the modes is "
                  "0.5 +- 0.25 (neither R nor T over 3/4)", "value", 0.5,
                  lambda b=b: at(ga(), f"{b}_rotational", mu), 0.25))
    add(Claim("collective_low_frequency", high, f"GA at mu_eff = {mu:g}: translational "
              f"participation P_t of the lowest {band} of the modes is 0.3 +- 0.05", "value",
              0.3, lambda: at(ga(), "low_participation_t", mu), 0.05))
    add(Claim("localized_high_frequency", high, f"GA at mu_eff = {mu:g}: P_t of the highest "
              f"{band} minus that of the lowest {band} is below 0", "below", 0.0,
              lambda: difference(at(ga(), "high_participation_t", mu),
                                 at(ga(), "low_participation_t", mu))))
    from ..analysis.modes import Q_READINGS

    for reading in Q_READINGS:  # the readings are defined in analysis.modes
        for weight, how in (("", "mean"), ("_rweighted", "R-weighted mean")):
            for b, target in (("low", -0.5), ("high", 0.5)):
                add(Claim(f"{reading}{weight}_{b}_frequency", high,
                          f"GA at mu_eff = {mu:g}: {how} of {reading} over the "
                          f"{b}est {band} of the modes is {target:+g} +- 0.05", "value",
                          target, lambda r=reading, w=weight, b=b:
                          at(ga(), f"{b}_{r}{w}", mu), 0.05))
    overlap = ("low-frequency rotational modes carry at least half of Otilde for compression "
               "and shear")
    for kind in ("compression", "shear"):
        add(Claim(f"otilde_peak_{kind}", overlap, f"GA at mu_eff = {LOW_MU:g}: Otilde after "
                  f"{kind} at the upper edge of the low-frequency peak is above 0.5", "above",
                  0.5, lambda k=kind: at(ga(), f"otilde_peak_{k}", LOW_MU)))
        add(Claim(f"rotational_overlap_{kind}", overlap, f"GA at mu_eff = {mu:g}: the share "
                  f"of the {kind} overlap on modes with R > 1/2 is above 0.5", "above", 0.5,
                  lambda k=kind: at(ga(), f"rotational_overlap_{k}", mu)))
    return out


def _fig1_claims(study: Study) -> list[Claim]:
    paper = ("Fig. 1: an N = 6 packing with the same nine contacts in CS and GA at mu ~ 0.3 "
             "(phi_J ~ 0.78 and 0.76); the GA one has Ncaa = 3N - 1 = 17")
    out = [Claim(f"fig1_phi_{model}", paper, f"phi_J of the {model.upper()} twin is "
                 f"{target:g} +- 0.005", "value", target,
                 lambda m=model: fig1_value(study, m, "phi"), 0.005)
           for model, target in (("cs", 0.78), ("ga", 0.76))]
    out += [Claim(f"fig1_contacts_{model}", paper, f"the {model.upper()} twin has 9 "
                  "contacting pairs among non-rattlers", "exact", 9.0,
                  lambda m=model: fig1_value(study, m, "n_pp")) for model in ("cs", "ga")]
    n = int(study.fig1["ga"].attrs["N"]) if "ga" in study.fig1 else 6
    out.append(Claim("fig1_isostatic_ga", paper, f"the GA twin has Ncaa = 3N - 1 = {3 * n - 1}",
                     "exact", float(3 * n - 1), lambda: fig1_value(study, "ga", "n_caa")))
    return out


# --------------------------------------------------------------------------- N -> inf


def limit_measures(fits: Sequence[dict], fit: str = "fixed") -> dict[tuple, Measure]:
    """``(model, observable, mu)`` -> the ``Measure`` of the ``fit`` rows' ``value_inf``
    of a finite-size fits table (``stages.finite_size.fit_rows``; GA at ``Na = MAIN_NA``)."""
    out = {}
    for row in fits:
        model = str(row["model"])
        if row["fit"] != fit or (model == "ga" and int(row["Na"]) != MAIN_NA):
            continue
        mu = float(row["mu"])
        label = (f"{model}{f' Na{MAIN_NA}' if model == 'ga' else ''} mu={mu:g} "
                 f"N{int(row['N_min'])}-{int(row['N_max'])} -> inf (w = {row['w']:.3g})")
        out[(model, str(row["observable"]), mu)] = Measure(
            float(row["value_inf"]), float(row["se"]), int(row["packings"]), [label])
    return out


def value_claims(measures: dict[tuple, Measure], where: str, suffix: str) -> list[Claim]:
    """The claims that compare a value with the paper (``RANGE_TARGETS``, ``GA_ABOVE_CS``)
    measured on ``measures`` (``(model, observable, mu)`` -> ``Measure``, e.g.
    ``limit_measures``): ids end in ``suffix``, statements in ``where``. The other value
    claims (crossovers, contact and mode counts) need points over the whole friction
    range."""
    def get(model, q, mu):
        for (m, name, value), measure in measures.items():
            if m == model and name == q and math.isclose(value, mu, rel_tol=1e-4):
                return measure
        raise Missing(f"{model} {q} at mu = {mu:g}{where}")

    out: list[Claim] = []
    for model, name in (("ga", "GA"), ("cs", "CS")):
        for q, target, tol, mu, end in RANGE_TARGETS:
            out.append(Claim(f"{q}_{end}_friction_{model}{suffix}", PHI_RANGE,
                             f"{name} <{q}> at mu = {mu:g} is {target:g} +- {tol:g}{where}",
                             "value", target, lambda m=model, q=q, mu=mu: get(m, q, mu), tol))

    def ga_cs(q):
        def measure():
            mus = [{mu for m, name, mu in measures if m == model and name == q}
                   for model in ("ga", "cs")]
            large = sorted(mu for mu in mus[0] & mus[1] if mu >= 1.0)
            if not large:
                raise Missing(f"GA and CS {q} at a common mu >= 1{where}")
            return relative_excess(get("ga", q, large[-1]), get("cs", q, large[-1]))
        return measure

    for q, (paper, target, tol) in GA_ABOVE_CS.items():
        out.append(Claim(f"{q}_ga_above_cs{suffix}", paper,
                         _ga_above_cs_statement(q, target, tol) + where, "value", target,
                         ga_cs(q), tol))
    return out


def limit_rows(fits: Sequence[dict], fit: str = "fixed", study: str = "") -> list[dict]:
    """One row (``COLUMNS``) per ``value_claims`` claim at ``N -> inf``: the ``fit`` rows of
    a finite-size fits table; ids end in ``_N_inf``."""
    where = f" at N -> inf (fit q_inf - A N^-w, w {fit})"
    return [c.row(study) for c in value_claims(limit_measures(fits, fit), where, "_N_inf")]


# --------------------------------------------------------------------------- output


def claim_rows(datasets: Sequence, main_n: int | None = None, study: str = "") -> list[dict]:
    """One row per claim (``COLUMNS``) from aggregate, vibrations aggregate and Fig. 1
    contacts datasets."""
    return [c.row(study) for c in claims(Study(datasets, main_n))]


def _text(value) -> str:
    if isinstance(value, float):
        return "" if math.isnan(value) else f"{value:.6g}"
    return str(value)


def to_csv(rows: Sequence[dict]) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=COLUMNS, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: _text(row[k]) for k in COLUMNS})
    return buffer.getvalue()


def read_csv(path) -> list[dict]:
    """Rows of a claims CSV; ``ValueError`` when its header is not ``COLUMNS``."""
    with open(path, newline="") as handle:
        reader = csv.DictReader(handle)
        if tuple(reader.fieldnames or ()) != COLUMNS:
            raise ValueError(f"{path} is not a claims table (columns {', '.join(COLUMNS)})")
        return list(reader)


def _measured(row) -> str:
    value, sem = row["measured"], row["sem"]
    if value == "":
        return "-"
    return f"{float(value):.4g} +- {float(sem):.2g}" if sem != "" else f"{float(value):.4g}"


def to_markdown(rows: Sequence[dict]) -> str:
    """A Markdown table of claims rows (as read by ``read_csv``) for the README."""
    study = rows[0]["study"] if rows else ""
    counts = {v: sum(r["verdict"] == v for r in rows) for v in VERDICTS}
    lines = [f"Study: {study}. " + ", ".join(f"{n} {v}" for v, n in counts.items()) + ".", "",
             "| claim | statement tested | measured | packings | verdict | note |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| `{r['claim']}` | {_cell(r['statement'])} | {_measured(r)} | "
                     f"{r['n_packings']} | {r['verdict']} | {_cell(r['note'])} |")
    return "\n".join(lines) + "\n"


def _cell(text: str) -> str:
    """``text`` safe in a Markdown table cell: no column breaks, no HTML tags."""
    return text.replace("|", "\\|").replace("<", "&lt;").replace(">", "&gt;")


def to_html(rows: Sequence[dict]) -> str:
    """A self-contained HTML table of claims rows, verdicts coloured (report entry)."""
    from html import escape

    colours = {"agrees": "#d8f0d8", "disagrees": "#f6d0d0", "not resolved": "#eeeeee"}
    study = escape(rows[0]["study"]) if rows else ""
    counts = ", ".join(f"{sum(r['verdict'] == v for r in rows)} {v}" for v in VERDICTS)
    head = "".join(f"<th>{escape(c)}</th>" for c in ("claim", "paper", "statement tested",
                                                     "measured", "packings", "points",
                                                     "verdict", "note"))
    body = []
    for r in rows:
        cells = (f"<code>{escape(r['claim'])}</code>", escape(r["paper"]),
                 escape(r["statement"]), escape(_measured(r)), escape(str(r["n_packings"])),
                 escape(r["points"]), escape(r["verdict"]), escape(r["note"]))
        body.append(f'<tr style="background:{colours.get(r["verdict"], "white")}">'
                    + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
    return ("<!doctype html><html><head><meta charset='utf-8'><title>fricjam claims</title>"
            "<style>body{font-family:sans-serif;font-size:12px}table{border-collapse:"
            "collapse}td,th{border:1px solid #999;padding:3px;vertical-align:top}</style>"
            f"</head><body><p>Study: {study}. {counts}.</p><table><tr>{head}</tr>"
            + "".join(body) + "</table></body></html>\n")


# --------------------------------------------------------------------------- results document

#: Observables of the main-curve tables of ``results_markdown``: name -> column heading.
CURVE_COLUMNS = {"phi": "<phi_J>", "z_pp": "<z_pp>", "rattler_fraction": "Nr/N",
                 "nu": "<nu>", "p_high": "p_high"}


def _curve_table(ds) -> list[str]:
    """One Markdown row per ``mu`` of an aggregate dataset: kept of read packings and the
    ``CURVE_COLUMNS`` it has, as ``mean ± sem``."""
    names = [q for q in CURVE_COLUMNS if f"{q}_mean" in ds]
    lines = ["| mu | kept / packings | " + " | ".join(CURVE_COLUMNS[q] for q in names) + " |",
             "|---" * (len(names) + 2) + "|"]
    for k, mu in enumerate(np.asarray(ds["mu"].values, dtype=float)):
        cells = [f"{mu:g}", f"{_count(ds, k)} / {int(ds['n_packings'].values[k])}"]
        for q in names:
            m, s = float(ds[f"{q}_mean"].values[k]), float(ds[f"{q}_sem"].values[k])
            cells.append("-" if not math.isfinite(m) else
                         f"{m:.4g} ± {s:.2g}" if math.isfinite(s) else f"{m:.4g}")
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def results_markdown(rows: Sequence[dict], aggregates: Sequence, source: str = "") -> str:
    """docs/results.md: the claims table ``rows`` (``read_csv``) and the main curves of the
    aggregate datasets, every number read from them; ``source`` names the run."""
    study = rows[0]["study"] if rows else ""
    counts = ", ".join(f"{sum(r['verdict'] == v for r in rows)} {v}" for v in VERDICTS)
    lines = ["# Results of the default study", "",
             "Written by `fricjam results` from `results/claims.csv` and the aggregate files "
             "of one run; nothing here is typed by hand. Verdict rules: "
             "[headline claims](model.md#headline-claims); the paper's values judged at "
             "N -> infinity: [finite_size.md](finite_size.md).", ""]
    if source:
        lines += [source, ""]
    lines += [f"Study: {study}. Verdicts: {counts}.", "", "## Main curves", ""]
    order = {"ga": 0, "cs": 1, "frictionless": 2}
    main = [ds for ds in aggregates if stage_of(ds) == "aggregate"]
    sizes = [int(ds.attrs["N"]) for ds in main if str(ds.attrs["model"]) != "frictionless"]
    main_n = max(sizes) if sizes else None
    for ds in sorted(main, key=lambda d: (order.get(str(d.attrs["model"]), 3),
                                          int(d.attrs["Na"]))):
        if int(ds.attrs["N"]) != main_n:
            continue
        lines += [f"### {point_label(ds)}", ""] + _curve_table(ds) + [""]
    lines += ["## Every claim", "", to_markdown(rows)]
    return "\n".join(lines)
