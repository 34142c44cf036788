"""Finite-size study (``results/finite_size/``, ``figs/finite_size.pdf``; study file
``config/finite_size.yaml``; docs/finite_size.md).

Every *point* ``(model, N, Na, mu)`` is the ensemble of its standard packing and contacts
files. ``point_values`` reads one point into per-packing values: a packing is *kept* when
its status is ``ok`` and it is mechanically stable, and *lost* otherwise (its ``phi`` when
it stopped is kept, to show whether the lost packings differ). ``point_rows`` gives one
row per point (``POINT_COLUMNS``).

A *curve* is one ``(model, Na, mu)`` over ``N``. ``fit_rows`` fits every curve and
observable (``OBSERVABLES``) with

    <q>(N) = q_inf - A N^(-w)

by weighted least squares (weights ``1 / se^2`` of the point means):

- ``free``: ``w`` free (the profile of ``chi^2`` over ``w`` on ``W_GRID``, refined by a
  bounded scalar minimisation; ``q_inf`` and ``A`` are linear given ``w``);
- ``fixed``: ``w`` fixed at the frictionless curve's free-fit ``w`` of the same observable
  (the best-measured curve, reaching the largest ``N``); the frictional curves' free fits
  test that choice.

Standard errors of ``q_inf``, ``A`` and ``w`` come from a bootstrap over packings: each
replicate resamples the kept packings of every point with replacement and refits with the
original weights; a ``fixed`` fit takes, in each replicate, the frictionless replicate's
``w``, so the uncertainty of the exponent is carried into ``q_inf``.

``difference_rows``: GA minus CS ``<phi_J>`` at the friction values both have (``mu >=
1``), per ``N`` and at ``N -> inf`` (the ``fixed`` fits).

``study_tables`` is the whole study from its files (``fricjam finite-size fit``,
``fricjam.finite_size``): ``study_values`` groups the files by point, then the tables
above and ``packing_rows``, one row per packing. ``finite_size_report`` reads the tables
as text.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import numpy as np

from .. import io, statistics
from ..models import MAIN_NA
from ._common import read_source

#: Observables against N, with their long names.
OBSERVABLES = {"phi": "<phi_J>", "z_pp": "<z_pp>", "rattler_fraction": "<Nr/N>"}
FITS = ("free", "fixed")
#: Exponents the free fit may take: the profile grid (log-spaced), then refined.
W_GRID = np.geomspace(0.05, 4.0, 400)
#: Friction at which GA is compared with CS: the values both curves have, from this one up.
DIFFERENCE_MU_MIN = 1.0
POINT_COLUMNS = (("model", "N", "Na", "mu", "packings", "kept", "lost", "lost_statuses",
                  "lost_phi_mean", "kept_phi_min", "kept_phi_max")
                 + tuple(f"{q}_{s}" for q in OBSERVABLES for s in ("mean", "se"))
                 + ("cpu_s_mean", "cpu_s_total", "force_evaluations_mean"))
FIT_COLUMNS = ("model", "mu", "Na", "observable", "fit", "value_inf", "se", "w", "w_se", "A",
               "A_se", "chi2_per_dof", "points", "N_min", "N_max", "packings", "lost")
DIFFERENCE_COLUMNS = ("mu", "N", "phi_ga", "phi_ga_se", "phi_cs", "phi_cs_se", "difference",
                      "se", "packings")
PACKING_COLUMNS = ("model", "N", "Na", "mu", "kept", "status", "phi_stopped")
#: The tables of a study (``FiniteSizeTables``, ``results/finite_size/{name}.csv``) and
#: their columns.
TABLE_COLUMNS = {"fits": FIT_COLUMNS, "points": POINT_COLUMNS, "packings": PACKING_COLUMNS,
                 "differences": DIFFERENCE_COLUMNS}


def point_values(packings, contacts, xi_bins: int = 50) -> dict[str, np.ndarray]:
    """Per-packing values of one point from its packing and contacts datasets (several
    files concatenated along ``packing``): ``aggregate.kept_values`` of the
    ``OBSERVABLES``."""
    from .aggregate import kept_values

    return kept_values(packings, contacts, OBSERVABLES, xi_bins)


def _lost_statuses(values) -> str:
    """``status:count`` of the lost packings (``unstable`` for ok but not stable ones)."""
    names = np.where(values["status"] == "ok", "unstable", values["status"])[~values["kept"]]
    kinds, counts = np.unique(names.astype(str), return_counts=True)
    return " ".join(f"{k}:{c}" for k, c in zip(kinds, counts))


def point_rows(values: Mapping[tuple, dict]) -> list[dict]:
    """One row (``POINT_COLUMNS``) per point; ``values``: ``(model, N, Na, mu)`` ->
    ``point_values``, in the order given."""
    rows = []
    for (model, n, na, mu), v in values.items():
        kept = v["kept"]
        lost_phi = v["phi_stopped"][~kept]
        kept_phi = v["phi_stopped"][kept]
        row = {"model": model, "N": int(n), "Na": int(na), "mu": float(mu),
               "packings": int(kept.size), "kept": int(kept.sum()),
               "lost": int(kept.size - kept.sum()), "lost_statuses": _lost_statuses(v),
               "lost_phi_mean": float(lost_phi.mean()) if lost_phi.size else math.nan,
               "kept_phi_min": float(kept_phi.min()) if kept_phi.size else math.nan,
               "kept_phi_max": float(kept_phi.max()) if kept_phi.size else math.nan,
               "cpu_s_mean": float(np.mean(v["cpu_time_s"])),
               "cpu_s_total": float(np.sum(v["cpu_time_s"])),
               "force_evaluations_mean": float(np.mean(v["n_force_evaluations"]))}
        for q in OBSERVABLES:
            mean, se, _ = statistics.mean_sem(np.where(kept, v[q], np.nan))
            row[f"{q}_mean"], row[f"{q}_se"] = mean, se
        rows.append(row)
    return rows


# --------------------------------------------------------------------------- fits


class PowerFit:
    """Weighted least squares of ``y = q_inf - A N^(-w)`` on the points ``N`` (shape
    ``(P,)``) with standard errors ``se`` (shape ``(P,)``); ``fit(y, w)`` takes means of
    shape ``(P,)`` or ``(B, P)`` (bootstrap replicates) and a fixed ``w`` (scalar or shape
    ``(B,)``), or ``w=None`` for the free exponent."""

    def __init__(self, n, se):
        self.log_n = np.log(np.asarray(n, dtype=float))
        self.weight = 1.0 / np.asarray(se, dtype=float) ** 2

    def _solve(self, y, w):
        """``(q_inf, A, chi2)`` for means ``y`` (shape ``(..., P)``) and exponents ``w``
        broadcast against ``y``'s leading shape."""
        x = -np.exp(-np.asarray(w, dtype=float)[..., None] * self.log_n)  # y = q + A x
        wt = self.weight
        s, sx, sxx = wt.sum(), (wt * x).sum(-1), (wt * x * x).sum(-1)
        sy, sxy = (wt * y).sum(-1), (wt * x * y).sum(-1)
        det = s * sxx - sx * sx
        a = (s * sxy - sx * sy) / det
        q = (sy - a * sx) / s
        chi2 = (wt * (y - q[..., None] - a[..., None] * x) ** 2).sum(-1)
        return q, a, chi2

    def fit(self, y, w=None):
        """``(q_inf, A, w, chi2)``, each of ``y``'s leading shape."""
        y = np.asarray(y, dtype=float)
        if w is not None:
            w = np.broadcast_to(np.asarray(w, dtype=float), y.shape[:-1])
            q, a, chi2 = self._solve(y, w)
            return q, a, w, chi2
        grid = np.broadcast_to(W_GRID, y.shape[:-1] + W_GRID.shape)
        chi2 = self._solve(y[..., None, :], grid)[2]
        best = W_GRID[np.argmin(chi2, axis=-1)]
        if y.ndim == 1:
            best = self._refine(y, float(best))
        q, a, c = self._solve(y, best)
        return q, a, np.asarray(best), c

    def _refine(self, y, start: float) -> float:
        from scipy.optimize import minimize_scalar

        k = int(np.searchsorted(W_GRID, start))
        low, high = W_GRID[max(k - 1, 0)], W_GRID[min(k + 1, W_GRID.size - 1)]
        if low == high:
            return start
        result = minimize_scalar(lambda w: float(self._solve(y, w)[2]), bounds=(low, high),
                                 method="bounded", options={"xatol": 1e-6})
        return float(result.x) if result.fun <= self._solve(y, start)[2] else start


@dataclass
class _Curve:
    model: str
    Na: int
    mu: float
    n: np.ndarray  # (P,)
    samples: list  # P arrays of the kept finite values
    packings: int
    lost: int


def _curves(values: Mapping[tuple, dict], observable: str) -> list[_Curve]:
    """The curves of ``observable``: points with at least two finite values, sorted by N."""
    groups: dict[tuple, list] = {}
    for (model, n, na, mu), v in values.items():
        groups.setdefault((model, int(na), float(mu)), []).append((int(n), v))
    out = []
    for (model, na, mu), items in sorted(groups.items()):
        items.sort(key=lambda item: item[0])
        usable = [(n, v[observable][np.isfinite(v[observable])], v) for n, v in items]
        usable = [(n, s, v) for n, s, v in usable if s.size >= 2 and np.std(s) > 0]
        out.append(_Curve(model, na, mu, np.array([n for n, _, _ in usable]),
                          [s for _, s, _ in usable],
                          sum(int(v["kept"].size) for _, _, v in usable),
                          sum(int((~v["kept"]).sum()) for _, _, v in usable)))
    return out


def _replicates(samples, bootstrap: int, rng) -> np.ndarray:
    """Bootstrap means, shape ``(bootstrap, P)``."""
    out = np.empty((bootstrap, len(samples)))
    for p, s in enumerate(samples):
        draws = rng.integers(0, s.size, size=(bootstrap, s.size))
        out[:, p] = s[draws].mean(axis=1)
    return out


def _std(values) -> float:
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    return float(values.std(ddof=1)) if values.size >= 2 else math.nan


def fit_rows(values: Mapping[tuple, dict], bootstrap: int = 1000, seed: int = 0,
             reference: str = "frictionless") -> list[dict]:
    """One row (``FIT_COLUMNS``) per curve, observable and fit (``FITS``; module
    docstring). ``values``: ``(model, N, Na, mu)`` -> ``point_values``; ``reference``: the
    model whose free-fit exponent the ``fixed`` fits take. A free fit needs four points,
    a fixed one three; a curve with fewer gets no row. Reruns give the same numbers
    (``seed``)."""
    if int(bootstrap) != bootstrap or bootstrap < 2:
        raise ValueError(f"bootstrap must be an integer >= 2, got {bootstrap!r}")
    rows = []
    for index, observable in enumerate(OBSERVABLES):
        curves = _curves(values, observable)
        fitted = []  # (PowerFit, means, bootstrap means) of each curve, in order
        for number, curve in enumerate(curves):
            rng = np.random.default_rng([seed, index, number])
            means = np.array([s.mean() for s in curve.samples])
            se = np.array([statistics.mean_sem(s)[1] for s in curve.samples])
            fitted.append((PowerFit(curve.n, se), means,
                           _replicates(curve.samples, bootstrap, rng)))
        ref = [k for k, c in enumerate(curves) if c.model == reference and c.n.size >= 4]
        ref_w = ref_w_boot = None
        if ref:
            power, means, boot = fitted[ref[0]]
            ref_w = float(power.fit(means)[2])
            ref_w_boot = power.fit(boot)[2]
        for curve, (power, means, boot) in zip(curves, fitted):
            for kind in FITS:
                if kind == "free":
                    if curve.n.size < 4:
                        continue
                    w, w_boot = None, None
                else:
                    if ref_w is None or curve.model == reference or curve.n.size < 3:
                        continue
                    w, w_boot = ref_w, ref_w_boot
                q, a, w_fit, chi2 = power.fit(means, w)
                q_b, a_b, w_b, _ = power.fit(boot, w_boot)
                dof = curve.n.size - (3 if kind == "free" else 2)
                rows.append({
                    "model": curve.model, "mu": curve.mu, "Na": curve.Na,
                    "observable": observable, "fit": kind, "value_inf": float(q),
                    "se": _std(q_b), "w": float(w_fit), "w_se": _std(w_b), "A": float(a),
                    "A_se": _std(a_b), "chi2_per_dof": float(chi2) / dof if dof else math.nan,
                    "points": int(curve.n.size), "N_min": int(curve.n.min()),
                    "N_max": int(curve.n.max()), "packings": curve.packings,
                    "lost": curve.lost})
    return rows


def _difference_row(mu: float, n: float, ga: tuple, cs: tuple) -> dict:
    """One ``DIFFERENCE_COLUMNS`` row from the GA and CS ``(phi, se, packings)``."""
    c = statistics.compare_estimates("phi", cs, ga)
    return {"mu": mu, "N": n, "phi_ga": c.mean_b, "phi_ga_se": ga[1], "phi_cs": c.mean_a,
            "phi_cs_se": cs[1], "difference": c.difference, "se": c.se,
            "packings": c.n_a + c.n_b}


def difference_rows(point_table: Sequence[dict], fits: Sequence[dict],
                    fit: str = "fixed") -> list[dict]:
    """GA (``Na = MAIN_NA`` if present) minus CS ``<phi_J>`` at every ``mu >= DIFFERENCE_MU_MIN``
    both have: one row (``DIFFERENCE_COLUMNS``) per ``N`` both have, then ``N = inf`` from
    the ``fit`` rows (independent bootstrap errors added in quadrature)."""
    def by(model):
        rows = [r for r in point_table if r["model"] == model]
        nas = sorted({r["Na"] for r in rows})
        na = MAIN_NA if MAIN_NA in nas else (nas[0] if nas else 0)
        return {(r["mu"], r["N"]): r for r in rows if r["Na"] == na}, na

    ga, na = by("ga")
    cs, _ = by("cs")
    out = []
    for mu in sorted({mu for mu, _ in ga} & {mu for mu, _ in cs}):
        if mu < DIFFERENCE_MU_MIN:
            continue
        sizes = sorted({n for m, n in ga if m == mu} & {n for m, n in cs if m == mu})
        for n in sizes:
            a, b = ga[(mu, n)], cs[(mu, n)]
            out.append(_difference_row(mu, n, (a["phi_mean"], a["phi_se"], a["kept"]),
                                       (b["phi_mean"], b["phi_se"], b["kept"])))
        limit = {r["model"]: r for r in fits if r["observable"] == "phi" and r["fit"] == fit
                 and r["mu"] == mu and r["model"] in ("ga", "cs")
                 and (r["model"] == "cs" or r["Na"] == na)}
        if len(limit) == 2:
            a, b = limit["ga"], limit["cs"]
            out.append(_difference_row(mu, math.inf, (a["value_inf"], a["se"], a["packings"]),
                                       (b["value_inf"], b["se"], b["packings"])))
    return out


# --------------------------------------------------------------------------- the study


def _source_name(source, stage: str, number: int) -> str:
    """A source in an error message: its path, or which dataset of the list it is."""
    if isinstance(source, (str, os.PathLike)):
        return os.fspath(source)
    return f"{stage} dataset {number}"


def study_values(packings: Sequence, contacts: Sequence, xi_bins: int = 50,
                 read: Callable = read_source,
                 note: Callable[[str], None] | None = None) -> dict[tuple, dict]:
    """``(model, N, Na, mu)`` -> ``point_values`` of all its files, sorted by point.

    ``packings`` and ``contacts`` are paired sources (datasets or paths), read one pair at
    a time by ``read(source, stage)`` so that only the values stay in memory; ``note(text)``
    hears how many were read, every 20 pairs and at the end. Raises ``ValueError`` when the
    lists differ in length or a contacts source does not belong to its packing source
    (``io.mismatch``, ``aggregate.kept_values``).
    """
    if len(packings) != len(contacts):
        raise ValueError(f"{len(contacts)} files for {len(packings)} packing files")
    parts: dict[tuple, list] = {}
    for number, (p_source, c_source) in enumerate(zip(packings, contacts), 1):
        packing_ds, contacts_ds = read(p_source, "packing"), read(c_source, "contacts")
        c_name = _source_name(c_source, "contacts", number)
        why = io.mismatch(packing_ds, contacts_ds)
        if why is not None:
            raise ValueError(f"{c_name} does not belong to "
                             f"{_source_name(p_source, 'packing', number)}: {why}")
        key = tuple(io.point_of(packing_ds))
        try:
            parts.setdefault(key, []).append(point_values(packing_ds, contacts_ds, xi_bins))
        except ValueError as err:
            raise ValueError(f"{c_name}: {err}") from None
        if note is not None and (number % 20 == 0 or number == len(packings)):
            note(f"{number}/{len(packings)} files read")
    return {key: {name: np.concatenate([p[name] for p in values]) for name in values[0]}
            for key, values in sorted(parts.items())}


def packing_rows(values: Mapping[tuple, dict]) -> list[dict]:
    """One row (``PACKING_COLUMNS``) per packing of every point (``study_values``): kept or
    lost, its status and its ``phi`` when it stopped."""
    return [{"model": key[0], "N": key[1], "Na": key[2], "mu": key[3], "kept": int(k),
             "status": str(s), "phi_stopped": float(p)}
            for key, v in values.items()
            for k, s, p in zip(v["kept"], v["status"], v["phi_stopped"])]


@dataclass
class FiniteSizeTables:
    """The tables of a finite-size study (``TABLE_COLUMNS``): rows of ``fits``, ``points``,
    ``packings`` and ``differences``."""

    fits: list[dict]
    points: list[dict]
    packings: list[dict]
    differences: list[dict]

    def describe(self) -> str:
        lost = sum(r["lost"] for r in self.points)
        return (f"{len(self.points)} points, {len(self.packings)} packings ({lost} lost), "
                f"{len(self.fits)} fits")


def study_tables(packings: Sequence, contacts: Sequence, xi_bins: int = 50,
                 bootstrap: int = 1000, seed: int = 0, read: Callable = read_source,
                 note: Callable[[str], None] | None = None) -> FiniteSizeTables:
    """Every table of the study whose packing and contacts sources are paired in
    ``packings`` and ``contacts`` (``study_values``, which says what ``read`` and ``note``
    are and what is refused); ``bootstrap`` and ``seed`` as in ``fit_rows``."""
    values = study_values(packings, contacts, xi_bins, read, note)
    points = point_rows(values)
    fits = fit_rows(values, bootstrap, seed)
    return FiniteSizeTables(fits, points, packing_rows(values), difference_rows(points, fits))
