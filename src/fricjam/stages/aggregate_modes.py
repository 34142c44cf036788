"""Aggregation of the modes and response stages of one ``(model, N, Na)`` over ``mu`` and
seeds (``fricjam aggregate MODES... [RESPONSE...]``; Figure 5).

``aggregate_modes(mode_datasets, response_datasets, edges)`` pools, per ``mu``, the
analysed packings of every seed (modes stage ``analysed == 1``; response stage
``response_status == ok``) on logarithmic frequency bins ``edges`` (coordinate ``omega``: the
geometric bin centres; ``omega_lower``, ``omega_upper``):

- ``dos(mu, omega)``: ``D(omega)``, mode counts of the positive modes over bin widths,
  averaged over packings, so that its area is the mean number of non-zero modes
  (``n_nonzero_modes``; ``3N' - 2`` GA, ``2N' - 2`` frictionless);
- ``rotational``, ``translational``, ``participation_t``, ``participation_r``, ``q_opt``
  ``(mu, omega)``: means over the positive modes of each bin (NaN in empty bins);
- ``otilde_compression``, ``otilde_shear`` ``(mu, omega)``: ``Otilde`` at each upper bin edge
  averaged over packings (NaN for ``mu`` without response files);
- the low-frequency peak, found on ``g = omega D(omega)`` (modes per unit ``ln omega``)
  smoothed by a 3-bin running mean: among the split bins ``b`` with at least
  ``PEAK_MIN_FRACTION`` of the modes below them, the one minimizing
  ``g[b] / min(max g[:b], max g[b+1:])``; there is a peak when that ratio is below
  ``PEAK_DIP``.
  Then ``omega_max``, ``dos_max`` (``D`` at its largest bin below the split),
  ``omega_dip`` (the split bin's upper edge) and ``peak_fraction`` (modes below the split);
  ``otilde_peak_compression``, ``otilde_peak_shear`` (``Otilde`` at ``omega_dip``). NaN
  where there is no peak;
- ``rotational_overlap_compression``, ``rotational_overlap_shear``: mean over packings of
  ``sum O_j`` over modes with ``R_j > 1/2``;
- counts ``n_packings``, ``n_analysed``, ``n_response``.

Per-packing summaries, as ``<name>_mean`` and ``<name>_sem`` (standard error over the
analysed packings, ``std(ddof=1) / sqrt(n)``) per ``mu``:

- ``peak_<c>`` for ``c`` in ``rotational``, ``participation_t``, ``participation_r``,
  ``q_opt``: the mean of ``c`` over a packing's positive modes below ``omega_dip`` (NaN
  without a peak);
- ``low_<c>``, ``high_<c>`` for the mode character and every ``Q_opt`` reading
  (``analysis.modes.Q_READINGS``): the mean over the lowest and the highest
  ``BAND_FRACTION`` of a packing's positive modes; ``low_<q>_rweighted``,
  ``high_<q>_rweighted``: the ``Q_opt`` readings averaged with weights ``R_j`` (modes with
  little rotation, whose ``Q_opt`` rests on tiny components, count less);
- ``otilde_peak_<kind>_sem``, ``rotational_overlap_<kind>_sem`` beside the means above.

``omega_max_log10_sem``, ``dos_max_log10_sem``: standard errors of ``log10 omega_max`` and
``log10 D(omega_max)``: the jackknife over analysed packings (the peak found on the mean
``D`` without packing ``k``, ``sqrt((n-1)/n sum (x_k - mean x)**2)``) combined in quadrature
with the bin width in ``log10`` over ``sqrt(12)`` (a peak located to one bin); NaN when
some packing left out loses the peak.
"""

from __future__ import annotations

import datetime
import math
from typing import NamedTuple, Sequence

import numpy as np

from ..io import canonical_mu, curve_of, stage_of
from ..statistics import mean_sem

#: The power laws of the low-frequency peak (Fig. 5(d)): fitted over mu_eff <= SLOPE_MU_MAX
#: (the mu_eff -> 0 regime), on at least SLOPE_MIN_POINTS points spanning SLOPE_MIN_DECADES.
SLOPE_MU_MAX = 0.1
SLOPE_MIN_POINTS = 4
SLOPE_MIN_DECADES = 2.0
#: Default logarithmic frequency bins of D(omega): lowest edge, highest edge, bins.
FREQUENCY_BINS = (1e-4, 1e2, 60)
#: Largest dip-to-peak ratio of ``omega D(omega)`` that separates a low-frequency peak.
PEAK_DIP = 0.5
#: Smallest share of the modes a low-frequency peak holds.
PEAK_MIN_FRACTION = 0.02
CONTENT = ("translational", "rotational", "participation_t", "participation_r")
KINDS = ("compression", "shear")
#: Share of a packing's positive modes in its low- and high-frequency bands.
BAND_FRACTION = 0.1


def frequency_edges(omega_min: float, omega_max: float, bins: int) -> np.ndarray:
    """``bins + 1`` logarithmically spaced edges from ``omega_min`` to ``omega_max``."""
    if not (0 < omega_min < omega_max and math.isfinite(omega_max)):
        raise ValueError(f"omega_min and omega_max must satisfy 0 < omega_min < omega_max, "
                         f"got {omega_min!r}, {omega_max!r}")
    if int(bins) != bins or bins < 2:
        raise ValueError(f"omega_bins must be an integer >= 2, got {bins!r}")
    return np.logspace(math.log10(omega_min), math.log10(omega_max), int(bins) + 1)


def low_frequency_peak(dos: np.ndarray, edges: np.ndarray) -> dict:
    """The low-frequency peak of a mean ``D(omega)`` (module docstring); NaN values if none."""
    none = {"omega_max": math.nan, "dos_max": math.nan, "omega_dip": math.nan,
            "peak_fraction": math.nan}
    widths = np.diff(edges)
    counts = dos * widths
    centres = np.sqrt(edges[:-1] * edges[1:])
    g = dos * centres
    if not np.all(np.isfinite(g)) or counts.sum() <= 0:
        return none
    smooth = np.convolve(np.pad(g, 1, mode="edge"), np.ones(3) / 3, mode="valid")
    below = np.cumsum(counts) / counts.sum()  # below[b - 1]: share of the modes under bin b
    best, split = math.inf, -1
    for b in range(1, len(g) - 1):
        # a few stray modes far below the peak are no peak, and their gap no split
        if below[b - 1] < PEAK_MIN_FRACTION:
            continue
        low, high = smooth[:b].max(), smooth[b + 1:].max()
        if low > 0 and high > 0:
            ratio = smooth[b] / min(low, high)
            if ratio < best:
                best, split = ratio, b
    if split < 0 or best >= PEAK_DIP:
        return none
    fraction = float(below[split - 1])
    top = int(np.argmax(dos[:split]))
    return {"omega_max": float(centres[top]), "dos_max": float(dos[top]),
            "omega_dip": float(edges[split + 1]), "peak_fraction": float(fraction)}


def _by_mu(datasets, stage):
    groups: dict[float, list] = {}
    seen = set()
    for ds in datasets:
        if stage_of(ds) != stage:
            raise ValueError(f"expected {stage} datasets, got a {ds.attrs.get('stage')} file")
        key = (canonical_mu(ds.attrs["mu"]), int(ds.attrs.get("seed", -1)))
        if key in seen:
            raise ValueError(f"two {stage} datasets are mu={key[0]:g}, seed={key[1]}: an "
                             "input given twice?")
        seen.add(key)
        groups.setdefault(key[0], []).append(ds)
    return groups


def _weighted_mean(values, weights) -> float:
    keep = np.isfinite(values) & np.isfinite(weights)
    total = weights[keep].sum()
    return float((values[keep] * weights[keep]).sum() / total) if total > 0 else math.nan


def packing_summaries(ds, k: int, omega_dip: float, readings) -> dict[str, float]:
    """Peak and band means of packing ``k`` of a modes dataset (module docstring)."""
    sel = (np.asarray(ds["mode_packing"].values) == k) & (np.asarray(ds["positive"].values) == 1)
    omega = np.asarray(ds["omega"].values)[sel]
    order = np.argsort(omega, kind="stable")
    values = {name: np.asarray(ds[name].values, float)[sel][order]
              for name in CONTENT + tuple(readings) if name in ds.variables}
    out = {}
    peak = omega[order] < omega_dip
    for name in ("rotational", "participation_t", "participation_r", "q_opt"):
        out[f"peak_{name}"] = (float(np.nanmean(values[name][peak]))
                               if peak.any() and np.isfinite(values[name][peak]).any()
                               else math.nan)
    size = max(1, int(round(BAND_FRACTION * len(omega))))
    for band, part in (("low", slice(0, size)), ("high", slice(len(omega) - size, None))):
        for name, v in values.items():
            chunk = v[part]
            out[f"{band}_{name}"] = (float(np.nanmean(chunk)) if np.isfinite(chunk).any()
                                     else math.nan)
            if name in readings:
                out[f"{band}_{name}_rweighted"] = _weighted_mean(chunk,
                                                                 values["rotational"][part])
    return out


def _peak_log10_sem(per_packing_dos, edges) -> dict[str, float]:
    """Jackknife standard errors of ``log10 omega_max`` and ``log10 D(omega_max)`` combined
    with the bin resolution (module docstring)."""
    n = len(per_packing_dos)
    resolution = float(np.mean(np.diff(np.log10(edges)))) / math.sqrt(12.0)
    out = {"omega_max": math.nan, "dos_max": math.nan}
    if n < 2:
        return out
    total = np.sum(per_packing_dos, axis=0)
    peaks = [low_frequency_peak((total - d) / (n - 1), edges) for d in per_packing_dos]
    for name in out:
        x = np.log10([p[name] for p in peaks])
        if np.all(np.isfinite(x)):
            jackknife = math.sqrt((n - 1) / n * float(np.sum((x - x.mean()) ** 2)))
            out[name] = math.hypot(jackknife, resolution)
    return out


def _mode_means(sums, counts):
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(counts > 0, sums / np.maximum(counts, 1), np.nan)


def aggregate_modes(mode_datasets: Sequence, response_datasets: Sequence = (),
                    edges: np.ndarray | None = None):
    """The vibrations aggregate dataset (module docstring)."""
    import xarray as xr

    modes = list(mode_datasets)
    responses = list(response_datasets)
    if not modes:
        raise ValueError("aggregate needs at least one modes dataset")
    edges = frequency_edges(*FREQUENCY_BINS) if edges is None else np.asarray(edges, float)
    keys = {curve_of(ds) for ds in modes + responses}
    if len(keys) > 1:
        raise ValueError("aggregate takes datasets of one (model, N, Na); got "
                         + ", ".join(f"(model={m}, N={n}, Na={a})" for m, n, a in sorted(keys)))
    model, n_particles, na = keys.pop()
    mode_groups = _by_mu(modes, "modes")
    response_groups = _by_mu(responses, "response")
    extra = set(response_groups) - set(mode_groups)
    if extra:
        raise ValueError(f"response datasets at mu={sorted(extra)} have no modes dataset")
    mus = sorted(mode_groups)
    spectra = _spectra(mode_groups, mus, edges)
    overlaps = _overlaps(response_groups, mus, edges, spectra["peak"]["omega_dip"])
    data_vars = {**_spectrum_variables(spectra), **_overlap_variables(overlaps),
                 **_summary_variables(spectra), **_peak_variables(spectra["peak"])}
    data_vars.update(_count_variables({**spectra["counts"],
                                       "n_response": overlaps["n_response"]}))
    coords = {
        "mu": ("mu", np.asarray(mus), {"long_name": "friction coefficient mu (CS), mu_eff "
                                                    "(GA), 0 (frictionless)", **_UNIT}),
        "omega": ("omega", np.sqrt(edges[:-1] * edges[1:]), {
            "long_name": "geometric centre of the frequency bin", "units": "1",
            "reduced_units": "eps^1/2 L-1"}),
        "omega_lower": ("omega", edges[:-1], {"long_name": "lower bin edge", "units": "1"}),
        "omega_upper": ("omega", edges[1:], {"long_name": "upper bin edge", "units": "1"}),
    }
    out = xr.Dataset(data_vars, coords=coords)
    out.attrs.update(_attributes(modes, responses, model, n_particles, na))
    return out


def _character_names() -> tuple:
    from ..analysis.modes import Q_READINGS

    return CONTENT + tuple(Q_READINGS)


def _spectra(mode_groups, mus, edges) -> dict:
    """Per ``mu`` from the modes files: the mean ``D(omega)``, the mean mode character per
    bin, the low-frequency peak and its ``log10`` errors, the packing summaries (mean and
    standard error, shape ``(n_mu, 2)``) and the counts."""
    from ..analysis.modes import Q_READINGS, density_of_states

    character_names = _character_names()
    n_mu, n_bins = len(mus), len(edges) - 1
    dos = np.full((n_mu, n_bins), math.nan)
    character = {name: np.full((n_mu, n_bins), math.nan) for name in character_names}
    peak = {name: np.full(n_mu, math.nan) for name in
            ("omega_max", "dos_max", "omega_dip", "peak_fraction")}
    counts = {name: np.zeros(n_mu, np.int64) for name in
              ("n_packings", "n_analysed", "n_out_of_range")}
    nonzero = np.full(n_mu, math.nan)
    summaries: dict[str, np.ndarray] = {}  # name -> (n_mu, 2): mean, sem
    log10_sem = {name: np.full(n_mu, math.nan) for name in ("omega_max", "dos_max")}
    for m, mu in enumerate(mus):
        per_packing_dos, n_modes = [], []
        sums = {name: np.zeros(n_bins) for name in character_names}
        hits = {name: np.zeros(n_bins) for name in character_names}
        for ds in mode_groups[mu]:
            counts["n_packings"][m] += ds.sizes["packing"]
            owner = np.asarray(ds["mode_packing"].values)
            positive = np.asarray(ds["positive"].values) == 1
            omega = np.asarray(ds["omega"].values)
            bin_of = np.searchsorted(edges, omega, side="right") - 1
            inside = positive & (bin_of >= 0) & (bin_of < n_bins)
            for k in np.flatnonzero(np.asarray(ds["analysed"].values) == 1):
                sel = (owner == k) & positive
                per_packing_dos.append(density_of_states(omega[sel], edges))
                n_modes.append(int(sel.sum()))
                counts["n_out_of_range"][m] += int((sel & ~inside).sum())
            for name in character_names:
                if name not in ds.variables:  # a modes file without this reading
                    continue
                values = np.asarray(ds[name].values)
                use = inside & np.isfinite(values)
                sums[name] += np.bincount(bin_of[use], values[use], minlength=n_bins)
                hits[name] += np.bincount(bin_of[use], minlength=n_bins)
        counts["n_analysed"][m] = len(per_packing_dos)
        if per_packing_dos:
            dos[m] = np.mean(per_packing_dos, axis=0)
            nonzero[m] = float(np.mean(n_modes))
            for name, value in low_frequency_peak(dos[m], edges).items():
                peak[name][m] = value
            if math.isfinite(peak["omega_max"][m]):
                for name, value in _peak_log10_sem(per_packing_dos, edges).items():
                    log10_sem[name][m] = value
        rows = [packing_summaries(ds, k, peak["omega_dip"][m], Q_READINGS)
                for ds in mode_groups[mu]
                for k in np.flatnonzero(np.asarray(ds["analysed"].values) == 1)]
        for name in sorted({key for row in rows for key in row}):
            summaries.setdefault(name, np.full((n_mu, 2), math.nan))[m] = mean_sem(
                [row.get(name, math.nan) for row in rows])[:2]
        for name in character_names:
            character[name][m] = _mode_means(sums[name], hits[name])
    return {"dos": dos, "nonzero": nonzero, "character": character, "peak": peak,
            "log10_sem": log10_sem, "summaries": summaries, "counts": counts}


def _overlaps(response_groups, mus, edges, omega_dip) -> dict:
    """Per ``mu`` from the response files: the mean cumulative overlap ``Otilde`` per bin,
    its value at ``omega_dip`` and the share on rotational modes (means and standard
    errors over packings), and the packings with a converged response."""
    from ..analysis.modes import cumulative_overlap

    n_mu, n_bins = len(mus), len(edges) - 1
    otilde = {kind: np.full((n_mu, n_bins), math.nan) for kind in KINDS}
    rot_overlap = {kind: np.full(n_mu, math.nan) for kind in KINDS}
    otilde_peak = {kind: np.full(n_mu, math.nan) for kind in KINDS}
    otilde_peak_sem = {kind: np.full(n_mu, math.nan) for kind in KINDS}
    rot_overlap_sem = {kind: np.full(n_mu, math.nan) for kind in KINDS}
    n_response = np.zeros(n_mu, np.int64)
    for m, mu in enumerate(mus):
        curves = {kind: [] for kind in KINDS}
        rotational = {kind: [] for kind in KINDS}
        dip_bin = (int(np.argmin(np.abs(edges[1:] - omega_dip[m])))
                   if math.isfinite(omega_dip[m]) else None)
        for ds in response_groups.get(mu, []):
            owner = np.asarray(ds["mode_packing"].values)
            omega = np.asarray(ds["omega"].values)
            rot = np.asarray(ds["rotational"].values)
            for k in np.flatnonzero(np.asarray(ds["response_status"].values) == 0):
                sel = owner == k
                for kind in KINDS:
                    o = np.asarray(ds[f"overlap_{kind}"].values)[sel]
                    curves[kind].append(cumulative_overlap(omega[sel], o, edges))
                    rotational[kind].append(float(o[rot[sel] > 0.5].sum() / o.sum()))
        n_response[m] = len(curves["shear"])
        for kind in KINDS:
            if curves[kind]:
                otilde[kind][m] = np.nanmean(curves[kind], axis=0)
                rot_overlap[kind][m], rot_overlap_sem[kind][m], _ = mean_sem(rotational[kind])
                if dip_bin is not None:
                    otilde_peak[kind][m], otilde_peak_sem[kind][m], _ = mean_sem(
                        [curve[dip_bin] for curve in curves[kind]])
    return {"otilde": otilde, "otilde_peak": otilde_peak, "otilde_peak_sem": otilde_peak_sem,
            "rot_overlap": rot_overlap, "rot_overlap_sem": rot_overlap_sem,
            "n_response": n_response}


_MO = ("mu", "omega")
_UNIT = {"units": "1"}


def _spectrum_variables(spectra) -> dict:
    data_vars = {
        "dos": (_MO, spectra["dos"], {"long_name": "density of vibrational states D(omega), "
                                                   "mean over analysed packings (area: "
                                                   "non-zero modes)",
                                      "units": "1", "reduced_units": "L eps^-1/2"}),
        "n_nonzero_modes": (("mu",), spectra["nonzero"], {
            "long_name": "mean number of positive modes per packing", **_UNIT}),
    }
    for name in _character_names():
        data_vars[name] = (_MO, spectra["character"][name], {
            "long_name": f"mean {name} of the positive modes in the bin", **_UNIT})
    return data_vars


def _overlap_variables(overlaps) -> dict:
    data_vars = {}
    for kind in KINDS:
        data_vars[f"otilde_{kind}"] = (_MO, overlaps["otilde"][kind], {
            "long_name": f"cumulative overlap Otilde after {kind} at the bin's upper edge, "
                         "mean over packings", **_UNIT})
        data_vars[f"otilde_peak_{kind}"] = (("mu",), overlaps["otilde_peak"][kind], {
            "long_name": f"Otilde after {kind} at omega_dip: share of the low-frequency "
                         "peak", **_UNIT})
        data_vars[f"rotational_overlap_{kind}"] = (("mu",), overlaps["rot_overlap"][kind], {
            "long_name": f"share of the {kind} overlap on modes with R > 1/2, mean over "
                         "packings", **_UNIT})
        data_vars[f"otilde_peak_{kind}_sem"] = (("mu",), overlaps["otilde_peak_sem"][kind], {
            "long_name": f"standard error over packings of otilde_peak_{kind}", **_UNIT})
        data_vars[f"rotational_overlap_{kind}_sem"] = (
            ("mu",), overlaps["rot_overlap_sem"][kind], {
                "long_name": f"standard error over packings of rotational_overlap_{kind}",
                **_UNIT})
    return data_vars


def _summary_variables(spectra) -> dict:
    data_vars = {}
    for name, values in spectra["summaries"].items():
        band, _, what = name.partition("_")
        where = {"peak": "below omega_dip (the low-frequency peak)",
                 "low": f"in the lowest {BAND_FRACTION:g} of the positive modes",
                 "high": f"in the highest {BAND_FRACTION:g} of the positive modes"}[band]
        weighting = ", weighted by R" if what.endswith("_rweighted") else ""
        text = f"{what.removesuffix('_rweighted')} of a packing's positive modes {where}{weighting}"
        data_vars[f"{name}_mean"] = (("mu",), values[:, 0], {
            "long_name": f"mean over packings of the mean {text}", **_UNIT})
        data_vars[f"{name}_sem"] = (("mu",), values[:, 1], {
            "long_name": f"standard error over packings of the mean {text}", **_UNIT})
    for name, values in spectra["log10_sem"].items():
        data_vars[f"{name}_log10_sem"] = (("mu",), values, {
            "long_name": f"standard error of log10 {name}: jackknife over packings and bin "
                         "resolution in quadrature", **_UNIT})
    return data_vars


def _peak_variables(peak) -> dict:
    return {
        "omega_max": (("mu",), peak["omega_max"], {
            "long_name": "frequency of the low-frequency peak of D(omega) (NaN: no peak)",
            "units": "1", "reduced_units": "eps^1/2 L-1"}),
        "dos_max": (("mu",), peak["dos_max"], {
            "long_name": "D(omega_max)", "units": "1", "reduced_units": "L eps^-1/2"}),
        "omega_dip": (("mu",), peak["omega_dip"], {
            "long_name": "upper frequency of the low-frequency peak (dip of omega D(omega))",
            "units": "1", "reduced_units": "eps^1/2 L-1"}),
        "peak_fraction": (("mu",), peak["peak_fraction"], {
            "long_name": "share of the positive modes in the low-frequency peak", **_UNIT}),
    }


_COUNT_NAMES = {
    "n_packings": "packings read from the modes files",
    "n_analysed": "packings with modes (status ok, mechanically stable)",
    "n_response": "packings with a converged response",
    "n_out_of_range": "positive modes outside the frequency bins",
}


def _count_variables(counts) -> dict:
    """The count variables, in the order of ``_COUNT_NAMES``."""
    return {name: (("mu",), counts[name], {"long_name": text, **_UNIT})
            for name, text in _COUNT_NAMES.items()}


def _attributes(modes, responses, model, n_particles, na) -> dict:
    from .. import __version__

    everything = modes + responses
    stamp = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
    return {
        "title": f"fricjam vibrations aggregate: {model} N={n_particles} Na={na}",
        "Conventions": "CF-1.10",
        "fricjam_schema": 1,
        "stage": "aggregate_modes",
        "model": model,
        "N": n_particles,
        "Na": na,
        "fricjam_version": __version__,
        "config_hash": " ".join(str(ds.attrs.get("config_hash", "")) for ds in everything),
        "inputs": " ".join(f"{ds.attrs['stage']}:mu={float(ds.attrs['mu']):g},"
                           f"seed={ds.attrs.get('seed', '')}" for ds in everything),
        "peak_dip": PEAK_DIP,
        "peak_min_fraction": PEAK_MIN_FRACTION,
        "band_fraction": BAND_FRACTION,
        "history": f"{stamp}: fricjam.stages.aggregate_modes.aggregate_modes "
                   f"({len(modes)} modes, {len(responses)} response inputs)",
    }


class PeakSlope(NamedTuple):
    """Weighted least-squares line ``log10 q = intercept + slope log10 mu`` of a peak
    quantity over the points ``mu`` (shape ``(P,)``) with their ``residuals`` (``log10``,
    shape ``(P,)``); ``se`` is NaN when a point has no standard error (then unweighted);
    ``enough``: at least ``SLOPE_MIN_POINTS`` points over ``SLOPE_MIN_DECADES``."""

    slope: float
    se: float
    intercept: float
    mu: np.ndarray
    residuals: np.ndarray
    enough: bool


def peak_slope(ds, name: str) -> PeakSlope | None:
    """The power law of ``name`` (``omega_max`` or ``dos_max``) of a vibrations aggregate
    against ``mu`` over its finite points with ``0 < mu <= SLOPE_MU_MAX``, weighted by
    ``1 / <name>_log10_sem**2``; None with fewer than two points."""
    mus = np.asarray(ds["mu"].values, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        y = np.log10(np.asarray(ds[name].values, dtype=float))
    s = np.asarray(ds[f"{name}_log10_sem"].values, dtype=float)
    keep = (mus > 0) & (mus <= SLOPE_MU_MAX * (1 + 1e-9)) & np.isfinite(y)
    if keep.sum() < 2:
        return None
    mu, x, y, s = mus[keep], np.log10(mus[keep]), y[keep], s[keep]
    weighted = bool(np.all(np.isfinite(s)) and np.all(s > 0))
    w = 1.0 / s**2 if weighted else np.ones_like(x)
    xm, ym = np.sum(w * x) / np.sum(w), np.sum(w * y) / np.sum(w)
    sxx = float(np.sum(w * (x - xm) ** 2))
    slope = float(np.sum(w * (x - xm) * y) / sxx)
    intercept = float(ym - slope * xm)
    enough = bool(mu.size >= SLOPE_MIN_POINTS and x.max() - x.min() >= SLOPE_MIN_DECADES - 1e-9)
    return PeakSlope(slope, 1.0 / math.sqrt(sxx) if weighted else math.nan, intercept, mu,
                     y - intercept - slope * x, enough)
