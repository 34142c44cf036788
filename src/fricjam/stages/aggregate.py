"""Aggregation stage: contacts-stage datasets of one ``(model, N, Na)`` -> one aggregate
dataset over every ``mu`` and seed (workflow/INTERFACES.md, 'Aggregate dataset').

``aggregate(contact_datasets, xi_bins=50)`` groups the inputs by ``mu`` (the file attribute;
``mu_eff`` for GA, 0 for frictionless) and, per ``mu``, pools every packing of every seed.

Included packings: status ``ok`` (flag 0) and ``mechanically_stable == 1``. Excluded ones are
counted per status name (``n_excluded_<status>``, names from the ``flag_meanings`` attribute
of ``status``, every status other than ``ok``) and, for status-ok packings that are not
mechanically stable, ``n_excluded_unstable``. Always
``n_packings = n_included + sum(n_excluded_*)``.

Per-packing quantities, averaged over included packings (``<q>_mean``) with the standard error
``<q>_sem = std(ddof=1) / sqrt(n)`` (NaN when fewer than two finite values); non-finite
per-packing values (e.g. ``z_pp`` of a packing without non-rattlers, ``nu`` of CS) are left
out of that quantity's mean:

- ``phi``, ``z_pp``, ``nu`` (copied), ``rattler_fraction = n_rattlers / N``;
- ``p_single, p_double, p_triple = n_single, n_double, n_triple / n_pp`` (fractions of the
  interparticle contacts between non-rattlers);
- ``p_low, p_high = n_low, n_high / (n_low + n_high)``: fractions of the contacts with a
  defined mobilization ``xi`` that have ``xi < xi_split`` / ``xi >= xi_split``. This equals
  ``n_low / n_pp`` whenever every contact has a finite ``xi`` (CS, GA) and is NaN for
  frictionless disks, whose ``xi`` is NaN.

Also, from the contacts files' per-rule counts and measured mobilization (NaN when a file
predates them):

- ``z_pp_constraints``, ``z_pp_paper``, ``rattler_fraction_constraints``,
  ``rattler_fraction_paper``: ``z_pp`` and ``Nr/N`` under each rattler rule (``z_pp`` and
  ``rattler_fraction`` follow the configured one);
- ``single_per_particle``, ``double_per_particle = 2 n_single / N'``, ``2 n_double / N'``
  (a contact touches two disks);
- ``p_low_measured``, ``p_high_measured``: ``p_low``, ``p_high`` of ``xi_measured``
  (``fricjam.stages.contacts``: ``xi`` against the pair type's measured friction);
- ``p_xi_top``, ``p_xi_top_measured``: the per-packing share of contacts in the last
  ``A(xi)`` bin, ``xi >= 1 - 1/xi_bins`` (the weight of the peak at ``xi = 1``), and
  ``p_xi_next``, ``p_xi_next_measured``: the share in the bin below it.

``A_xi(mu, xi)``: cumulative distribution of ``xi`` pooled over all contacts (finite ``xi``)
of the included packings, on ``xi_bins`` bins ``[0, e_0), [e_0, e_1), ..., [e_{n-2}, inf)``
with upper edges ``e = linspace(1/xi_bins, 1, xi_bins)`` (the coordinate ``xi``): the value at
edge ``e_k < 1`` is the fraction of contacts with ``xi < e_k``, the last bin (``xi = 1``)
holds every ``xi >= 1`` so ``A_xi = 1`` there. NaN when there is no finite ``xi`` (frictionless
disks, or no included packing). ``n_xi_contacts(mu)`` counts the contacts used.
``A_xi_measured``, ``n_xi_measured_contacts``: the same for ``xi_measured``.

Attributes: ``model``, ``N``, ``Na``, ``fricjam_version``, ``config_hash`` (the space-separated
list of the inputs' ``config_hash``, in input order), ``inputs`` (one ``mu=..,seed=..`` per
input, same order), ``xi_bins``, ``xi_split`` and, when every input agrees, ``rattler_rule``
and ``eigen_tolerance``.
"""

from __future__ import annotations

import datetime
from typing import TYPE_CHECKING, Sequence

import numpy as np

from .. import io
from ..statistics import mean_sem

if TYPE_CHECKING:  # pragma: no cover
    import xarray

#: Per-packing quantities whose mean and standard error the aggregate holds.
QUANTITIES = ("phi", "z_pp", "rattler_fraction", "nu", "p_single", "p_double", "p_triple",
              "p_low", "p_high", "z_pp_constraints", "z_pp_paper",
              "rattler_fraction_constraints", "rattler_fraction_paper", "single_per_particle",
              "double_per_particle", "p_low_measured", "p_high_measured", "p_xi_top",
              "p_xi_top_measured", "p_xi_next", "p_xi_next_measured")
#: Mobilization columns of the contacts files: suffix of the aggregate names -> column.
XI_COLUMNS = {"": "xi", "_measured": "xi_measured"}

_LONG_NAMES = {
    "phi": "packing fraction at jamming onset phi_J",
    "z_pp": "interparticle contact number z_pp = 2 Npp / N'",
    "rattler_fraction": "rattler fraction Nr / N",
    "nu": "isostaticity parameter nu = [(Ncaa + 1)/3 + Nr] / N",
    "p_single": "fraction of interparticle contacts that are single asperity contacts",
    "p_double": "fraction of interparticle contacts that are double asperity contacts",
    "p_triple": "fraction of interparticle contacts with three or more asperity contacts",
    "p_low": "fraction of contacts with low mobilization xi < xi_split",
    "p_high": "fraction of contacts with high mobilization xi >= xi_split",
    "single_per_particle": "single asperity contacts per non-rattler 2 n_single / N'",
    "double_per_particle": "double asperity contacts per non-rattler 2 n_double / N'",
}
for _rule in ("constraints", "paper"):
    _LONG_NAMES[f"z_pp_{_rule}"] = f"{_LONG_NAMES['z_pp']} under the {_rule} rattler rule"
    _LONG_NAMES[f"rattler_fraction_{_rule}"] = (f"{_LONG_NAMES['rattler_fraction']} under the "
                                                f"{_rule} rattler rule")
for _suffix in XI_COLUMNS:
    _what = " of xi_measured (against the measured pair friction)" if _suffix else " of xi"
    _LONG_NAMES[f"p_low{_suffix}"] = _LONG_NAMES["p_low"] + _what
    _LONG_NAMES[f"p_high{_suffix}"] = _LONG_NAMES["p_high"] + _what
    _LONG_NAMES[f"p_xi_top{_suffix}"] = ("fraction of contacts in the last A(xi) bin, "
                                          "xi >= 1 - 1/xi_bins" + _what)
    _LONG_NAMES[f"p_xi_next{_suffix}"] = ("fraction of contacts in the bin below the last, "
                                           "1 - 2/xi_bins <= xi < 1 - 1/xi_bins" + _what)

_REQUIRED = ("status", "mechanically_stable", "phi", "n_pp", "z_pp", "n_rattlers", "nu",
             "n_single", "n_double", "n_triple", "n_low", "n_high")


def _ratio(num, den) -> np.ndarray:
    num = np.asarray(num, dtype=np.float64)
    den = np.asarray(den, dtype=np.float64)
    out = np.full(num.shape, np.nan)
    ok = den > 0
    out[ok] = num[ok] / den[ok]
    return out


def xi_edges(xi_bins: int) -> np.ndarray:
    """Upper bin edges ``linspace(1/xi_bins, 1, xi_bins)`` of ``A_xi``."""
    return np.linspace(1.0 / xi_bins, 1.0, xi_bins)


def cumulative_xi(xi, xi_bins: int = 50) -> np.ndarray:
    """``A(xi)`` at the upper edges ``xi_edges(xi_bins)`` of the finite values in ``xi``
    (fraction with ``xi < e_k``; the last bin holds every ``xi >= 1``). NaN when none."""
    edges = xi_edges(xi_bins)
    xi = np.asarray(xi, dtype=np.float64).ravel()
    xi = xi[np.isfinite(xi)]
    if len(xi) == 0:
        return np.full(xi_bins, np.nan)
    index = np.clip(np.searchsorted(edges, xi, side="right"), 0, xi_bins - 1)
    counts = np.bincount(index, minlength=xi_bins)
    return np.cumsum(counts) / len(xi)


def _top_bin_shares(ds, column: str, xi_bins: int) -> tuple[np.ndarray, np.ndarray]:
    """Per packing: shares of its finite ``column`` values in the last ``A(xi)`` bin and in
    the bin below it (NaN without contacts or without the column)."""
    count = ds.sizes["packing"]
    top, below = np.full(count, np.nan), np.full(count, np.nan)
    if column not in ds.variables or "contact" not in ds.dims:
        return top, below
    owner = np.asarray(ds["contact_packing"].values)
    xi = np.asarray(ds[column].values, dtype=np.float64)
    finite = np.isfinite(xi)
    edge = xi_edges(xi_bins)[-2] if xi_bins > 1 else 0.0
    lower = edge - 1.0 / xi_bins
    n = np.bincount(owner[finite], minlength=count).astype(float)
    n_top = np.bincount(owner[finite & (xi >= edge)], minlength=count)
    n_below = np.bincount(owner[finite & (xi >= lower) & (xi < edge)], minlength=count)
    return _ratio(n_top, n), _ratio(n_below, n)


def packing_values(ds, n_particles: int, xi_bins: int) -> dict[str, np.ndarray]:
    """The per-packing quantities of one contacts dataset that ``aggregate`` averages
    (module docstring), each an array of shape ``(packing,)``."""

    def get(name):  # negative counts (-1: packing not analysable) become NaN; absent: NaN
        if name not in ds.variables:
            return np.full(ds.sizes["packing"], np.nan)
        values = np.asarray(ds[name].values, dtype=np.float64)
        return np.where(values < 0, np.nan, values) if name.startswith("n_") else values

    n_pp = get("n_pp")
    n_nonrattlers = n_particles - get("n_rattlers")
    out = {
        "phi": get("phi"),
        "z_pp": get("z_pp"),
        "rattler_fraction": get("n_rattlers") / n_particles,
        "nu": get("nu"),
        "p_single": _ratio(get("n_single"), n_pp),
        "p_double": _ratio(get("n_double"), n_pp),
        "p_triple": _ratio(get("n_triple"), n_pp),
        "single_per_particle": _ratio(2 * get("n_single"), n_nonrattlers),
        "double_per_particle": _ratio(2 * get("n_double"), n_nonrattlers),
    }
    for rule in ("constraints", "paper"):
        out[f"z_pp_{rule}"] = get(f"z_pp_{rule}")
        out[f"rattler_fraction_{rule}"] = get(f"n_rattlers_{rule}") / n_particles
    for suffix, column in XI_COLUMNS.items():
        n_low, n_high = get(f"n_low{suffix}"), get(f"n_high{suffix}")
        out[f"p_low{suffix}"] = _ratio(n_low, n_low + n_high)
        out[f"p_high{suffix}"] = _ratio(n_high, n_low + n_high)
        out[f"p_xi_top{suffix}"], out[f"p_xi_next{suffix}"] = _top_bin_shares(ds, column,
                                                                             xi_bins)
    return out


def kept_values(packings, contacts, names, xi_bins: int = 50) -> dict[str, np.ndarray]:
    """Per-packing values of an ensemble from its packing and contacts datasets (one file,
    or several concatenated along ``packing``): ``kept`` (status ok and mechanically
    stable), ``status``, ``phi_stopped`` (the packing's ``phi`` whatever its status),
    ``cpu_time_s``, ``n_force_evaluations`` and the ``packing_values`` ``names``, NaN
    where a packing is not kept or the model lacks the quantity."""

    if packings.sizes["packing"] != contacts.sizes["packing"]:
        raise ValueError("packing and contacts datasets differ in their number of packings")
    if "phi" in contacts and not np.array_equal(contacts["phi"].values, packings["phi"].values,
                                                equal_nan=True):
        raise ValueError("the contacts dataset does not belong to the packing dataset "
                         "(their phi differ)")
    status = io.status_names(contacts)
    kept = (status == "ok") & (np.asarray(contacts["mechanically_stable"].values) == 1)
    values = packing_values(contacts, int(contacts.attrs["N"]), xi_bins)
    times = packings["cpu_time_s"] if "cpu_time_s" in packings else packings["wall_time_s"]
    out = {"kept": kept, "status": status,
           "phi_stopped": np.asarray(packings["phi"].values, dtype=float),
           "cpu_time_s": np.asarray(times.values, dtype=float),
           "n_force_evaluations": np.asarray(packings["n_force_evaluations"].values, float)}
    for name in names:
        out[name] = np.where(kept, values[name], np.nan)
    return out


def aggregate(contact_datasets: Sequence["xarray.Dataset"], xi_bins: int = 50
              ) -> "xarray.Dataset":
    """The aggregate dataset of contacts-stage datasets of one ``(model, N, Na)`` (module
    docstring). Raises ``ValueError`` for an empty list, inputs of several ``(model, N,
    Na)``, a repeated ``(mu, seed)``, inconsistent ``xi_split`` or missing variables."""
    import xarray as xr

    datasets = list(contact_datasets)
    if int(xi_bins) != xi_bins or xi_bins < 1:
        raise ValueError(f"xi_bins must be a positive integer, got {xi_bins!r}")
    xi_bins = int(xi_bins)
    (model, n_particles, na), groups, xi_split = _checked_inputs(datasets)
    mus = sorted(groups)
    pooled = _pooled(groups, mus, _status_order(datasets), n_particles, xi_bins)
    coords = {
        "mu": ("mu", np.asarray(mus, dtype=np.float64), {
            "long_name": "friction coefficient mu (CS), mu_eff (GA), 0 (frictionless)",
            "units": "1"}),
        "xi": ("xi", xi_edges(xi_bins), {"long_name": "upper edge of the mobilization bin "
                                                     "(the last bin holds every xi >= 1)",
                                        "units": "1"}),
    }
    ds_out = xr.Dataset(_data_variables(*pooled), coords=coords)
    ds_out.attrs.update(_attributes(datasets, model, n_particles, na, xi_bins, xi_split))
    return ds_out


def _checked_inputs(datasets):
    """``((model, N, Na), {mu: [datasets]}, xi_split or None)`` of inputs that go together:
    one ``(model, N, Na)``, every required variable, no ``(mu, seed)`` twice, one
    ``xi_split``."""
    if not datasets:
        raise ValueError("aggregate needs at least one contacts dataset")
    keys = [io.curve_of(ds) for ds in datasets]
    if len(set(keys)) > 1:
        listing = ", ".join(sorted({f"(model={m}, N={n}, Na={a})" for m, n, a in keys}))
        raise ValueError("aggregate takes contacts datasets of one (model, N, Na); got a mix "
                         f"of {listing}")
    seen: dict[tuple[float, int], int] = {}
    groups: dict[float, list] = {}
    split_values = set()
    for k, ds in enumerate(datasets):
        missing = [name for name in _REQUIRED if name not in ds.variables]
        if missing:
            raise ValueError(f"contacts dataset {k} (mu={ds.attrs.get('mu')}, "
                             f"seed={ds.attrs.get('seed')}) lacks {', '.join(missing)}")
        if "mu" not in ds.attrs:
            raise ValueError(f"contacts dataset {k} lacks the attribute 'mu'")
        mu = io.canonical_mu(ds.attrs["mu"])
        seed = int(ds.attrs.get("seed", -1))
        if (mu, seed) in seen and seed >= 0:
            raise ValueError(f"contacts datasets {seen[(mu, seed)]} and {k} are both "
                             f"mu={mu:g}, seed={seed}: an input given twice?")
        seen[(mu, seed)] = k
        groups.setdefault(mu, []).append(ds)
        if "xi_split" in ds.attrs:
            split_values.add(float(ds.attrs["xi_split"]))
    if len(split_values) > 1:
        raise ValueError(f"contacts datasets disagree on xi_split: {sorted(split_values)}")
    return keys[0], groups, split_values.pop() if split_values else None


def _status_order(datasets) -> list[str]:
    """The statuses other than ok that the inputs' flags define, in order of appearance."""
    order: list[str] = []
    for ds in datasets:
        for name in str(ds["status"].attrs.get("flag_meanings", "")).split():
            if name != "ok" and name not in order:
                order.append(name)
    return order


def _pooled(groups, mus, status_order, n_particles, xi_bins):
    """Per ``mu`` (arrays of shape ``(n_mu,)``, ``A(xi)`` ``(n_mu, xi_bins)``): packing
    counts (read, included, unstable, excluded per status), mean and standard error of
    every quantity over the included packings, and ``A(xi)`` with its contact counts."""
    n_mu = len(mus)
    out = {q: (np.full(n_mu, np.nan), np.full(n_mu, np.nan)) for q in QUANTITIES}
    counts = {name: np.zeros(n_mu, np.int64) for name in ("read", "included", "unstable")}
    n_excluded = {name: np.zeros(n_mu, np.int64) for name in status_order}
    a_xi = {suffix: np.full((n_mu, xi_bins), np.nan) for suffix in XI_COLUMNS}
    n_xi = {suffix: np.zeros(n_mu, np.int64) for suffix in XI_COLUMNS}
    for m, mu in enumerate(mus):
        pooled = {q: [] for q in QUANTITIES}
        xi_values = {suffix: [] for suffix in XI_COLUMNS}
        for ds in groups[mu]:
            names = io.status_names(ds)
            ok = names == "ok"
            stable = np.asarray(ds["mechanically_stable"].values) == 1
            include = ok & stable
            counts["read"][m] += len(names)
            counts["included"][m] += int(include.sum())
            counts["unstable"][m] += int((ok & ~stable).sum())
            for name in np.unique(names[~ok]):
                n_excluded.setdefault(str(name), np.zeros(n_mu, np.int64))[m] += int(
                    np.sum(names == name))
            values = packing_values(ds, n_particles, xi_bins)
            for q in QUANTITIES:
                pooled[q].append(values[q][include])
            for suffix, column in XI_COLUMNS.items():
                if "contact" in ds.dims and ds.sizes["contact"] > 0 and column in ds.variables:
                    # contact_packing is the positional packing index k of the file
                    cp = np.asarray(ds["contact_packing"].values)
                    keep = np.isin(cp, np.flatnonzero(include))
                    xi_values[suffix].append(
                        np.asarray(ds[column].values, dtype=np.float64)[keep])
        for q in QUANTITIES:
            out[q][0][m], out[q][1][m], _ = mean_sem(np.concatenate(pooled[q]))
        for suffix, parts in xi_values.items():
            xi_all = np.concatenate(parts) if parts else np.zeros(0)
            n_xi[suffix][m] = int(np.isfinite(xi_all).sum())
            a_xi[suffix][m] = cumulative_xi(xi_all, xi_bins)
    return counts, n_excluded, out, a_xi, n_xi


def _data_variables(counts, n_excluded, out, a_xi, n_xi) -> dict:
    """The output variables of ``_pooled``'s arrays, with their CF attributes."""
    count = {"units": "1"}
    data_vars = {
        "n_packings": (("mu",), counts["read"], {"long_name": "packings read", **count}),
        "n_included": (("mu",), counts["included"], {
            "long_name": "packings included: status ok and mechanically stable", **count}),
    }
    for name, values in n_excluded.items():
        data_vars[f"n_excluded_{name}"] = (("mu",), values, {
            "long_name": f"packings excluded for protocol status {name}", **count})
    data_vars["n_excluded_unstable"] = (("mu",), counts["unstable"], {
        "long_name": "packings excluded as not mechanically stable (status ok)", **count})
    for q in QUANTITIES:
        mean, sem = out[q]
        data_vars[f"{q}_mean"] = (("mu",), mean, {
            "long_name": f"mean over included packings of the {_LONG_NAMES[q]}", "units": "1"})
        data_vars[f"{q}_sem"] = (("mu",), sem, {
            "long_name": f"standard error (std ddof=1 / sqrt n) of the {_LONG_NAMES[q]}",
            "units": "1", "comment": "NaN when fewer than two included packings"})
    for suffix in XI_COLUMNS:
        what = " of xi_measured (against the measured pair friction)" if suffix else ""
        data_vars[f"A_xi{suffix}"] = (("mu", "xi"), a_xi[suffix], {
            "long_name": "cumulative mobilization distribution A(xi) = fraction of contacts "
                         "with mobilization below the bin's upper edge (last bin: every "
                         "xi >= 1)" + what, "units": "1"})
        data_vars[f"n_xi{suffix}_contacts"] = (("mu",), n_xi[suffix], {
            "long_name": f"contacts of included packings with a finite xi{suffix} (used in "
                         f"A_xi{suffix})", **count})
    return data_vars


def _attributes(datasets, model, n_particles, na, xi_bins, xi_split) -> dict:
    """Global attributes: the key, provenance of every input, the analysis options."""
    from .. import __version__

    hashes = [str(ds.attrs.get("config_hash", "")) for ds in datasets]
    inputs = [f"mu={float(ds.attrs['mu']):g},seed={ds.attrs.get('seed', '')}"
              for ds in datasets]
    stamp = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
    attrs = {
        "title": f"fricjam aggregate: {model} N={n_particles} Na={na}",
        "Conventions": "CF-1.10",
        "fricjam_schema": 1,
        "stage": "aggregate",
        "model": model,
        "N": n_particles,
        "Na": na,
        "fricjam_version": __version__,
        "config_hash": " ".join(hashes),
        "inputs": " ".join(inputs),
        "n_inputs": len(datasets),
        "xi_bins": xi_bins,
        "xi_split": 0.5 if xi_split is None else xi_split,
        "inclusion": "status ok (flag 0) and mechanically_stable == 1",
        "history": f"{stamp}: fricjam.stages.aggregate.aggregate ({len(datasets)} inputs)",
    }
    for name in ("rattler_rule", "eigen_tolerance"):
        values = {str(ds.attrs[name]) for ds in datasets if name in ds.attrs}
        if len(values) == 1:
            attrs[name] = datasets[0].attrs[name]
    return attrs
