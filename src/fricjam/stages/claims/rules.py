"""The verdict rules of a claims row and the records they read (``fricjam.stages.claims``).

A claim compares a measured value with a paper's value, not two ensembles, so its words are
its own (``agrees``, ``disagrees``, ``not resolved``); its arithmetic is the ensemble
comparison's (``fricjam.statistics``): an error bar is ``COVERAGE`` standard errors wide."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

from ...statistics import COVERAGE

VERDICTS = ("agrees", "disagrees", "not resolved")
KINDS = ("value", "above", "below", "exact")
COLUMNS = ("claim", "paper", "statement", "target", "tolerance", "measured", "sem",
           "n_packings", "points", "verdict", "note", "study")


class Missing(LookupError):
    """A point or variable a claim needs is not in the study."""


def verdict(kind: str, measured: float, sem: float, target: float, tolerance: float = 0.0,
            resolution: float | None = None) -> str:
    """The verdict of one row (``fricjam.stages.claims``)."""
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
        if distance > tolerance + COVERAGE * sem:
            return "disagrees"
        limit = tolerance if resolution is None else resolution
        return "agrees" if COVERAGE * sem <= limit else "not resolved"
    if not has_sem:
        return "not resolved"
    sign = 1.0 if kind == "above" else -1.0
    if sign * (measured - target) > COVERAGE * sem:
        return "agrees"
    if sign * (target - measured) > COVERAGE * sem:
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
        """The claims row (``COLUMNS``): measured, judged, and a note on a missing point or
        an unresolved verdict."""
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
