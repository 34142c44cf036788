"""Contact statistics of packings (docs/model.md#contacts-and-mobilization;
``fricjam contacts``).

``contact_dataset(packing_ds, stability_ds)`` analyses every packing with
``analysis.ContactSummary`` under the rattler rule recorded in the stability file and checks
that its rattlers are exactly the file's ``rattler`` mask, so both stages agree on ``N'``.
Only contacts between two non-rattlers are kept.

Output dataset: every attribute of the packing file, ``stage = 'contacts'``, ``xi_split``,
``rattler_rule`` and a new ``history`` line followed by the stability file's history
(which ends with the packing file's). Per packing: ``status``,
``mechanically_stable`` (from the stability file), ``phi``, ``n_pp``, ``z_pp``,
``n_rattlers``, ``n_nonrattlers``, ``n_caa``, ``nu``, ``n_single``, ``n_double``,
``n_triple``, ``n_low`` (``xi < xi_split``), ``n_high`` (``xi >= xi_split``), ``n_sliding``;
the same counts under each rattler rule whatever the configured one (the stability file
stores both rattler sets): ``n_rattlers_<rule>``, ``n_pp_<rule>`` (contacting pairs of two
non-rattlers of that rule) and ``z_pp_<rule> = 2 n_pp_<rule> / (N - n_rattlers_<rule>)``
for ``rule`` in ``constraints``, ``paper``; and ``n_low_measured``, ``n_high_measured``
(below).
A packing whose coordinates are not finite gets ``-1`` counts, NaN ``z_pp`` and ``nu`` and
no contacts. Flat ``contact`` dimension, ordered by packing then bond (``i < j``):
``contact_packing``, ``contact_i``, ``contact_j``, ``f_n``, ``f_t``, ``xi`` (NaN for
frictionless disks), ``xi_measured``, ``n_asperity_contacts`` and ``sliding`` (int8; CS
only can be 1).

``xi_measured = |f_t| / (mu_pair f_n)`` divides by the friction the pair type really has:
for GA the two-disk sliding test's largest ``|f_t/f_n|`` of that pair type (small-small,
small-large, large-large; the packing file's ``measured_mu_eff_*`` attributes), which the
core caps near 1.45 however large the nominal ``mu_eff``
(docs/model.md#effective-friction); for CS the Coulomb ``mu`` itself (so
``xi_measured = xi``); NaN for frictionless disks and for GA files without the measured
attributes.
"""

from __future__ import annotations

import math

import numpy as np

from ..models import get_model
from ._common import (check_inputs, flat_variables, packing_states, stage_attributes,
                      status_variable)

STAGE = "contacts"
COUNTS = ("n_pp", "n_rattlers", "n_nonrattlers", "n_caa", "n_single", "n_double", "n_triple",
          "n_low", "n_high", "n_sliding")
#: Rattler rules whose counts every contacts file carries (``analysis.rattlers.RULES``).
RULE_COUNTS = {"constraints": "iterated constraint counting", "paper": "the paper's literal "
               "rule, fewer than 3 interparticle contacts, applied once"}
#: Pair types of the GA sliding test, as in the ``measured_mu_eff_<pair>`` attributes.
PAIR_TYPES = ("small_small", "small_large", "large_large")

PER_PACKING = {
    "phi": {"long_name": "packing fraction (exact particle areas)", "units": "1"},
    "n_pp": {"long_name": "contacting pairs among non-rattlers Npp", "units": "1"},
    "z_pp": {"long_name": "interparticle contact number z_pp = 2 Npp / N'", "units": "1"},
    "n_rattlers": {"long_name": "number of rattlers Nr", "units": "1"},
    "n_nonrattlers": {"long_name": "number of non-rattlers N'", "units": "1"},
    "n_caa": {"long_name": "asperity-level contacts among non-rattlers Ncaa (ga; Npp for "
                           "smooth disks)", "units": "1"},
    "nu": {"long_name": "isostaticity parameter: ga ((Ncaa + 1)/3 + Nr)/N, frictionless "
                        "((Npp + 1)/2 + Nr)/N, NaN for cs", "units": "1"},
    "n_single": {"long_name": "pairs with 1 asperity-level contact", "units": "1"},
    "n_double": {"long_name": "pairs with 2 asperity-level contacts", "units": "1"},
    "n_triple": {"long_name": "pairs with 3 or more asperity-level contacts", "units": "1"},
    "n_low": {"long_name": "contacts with xi < xi_split", "units": "1"},
    "n_high": {"long_name": "contacts with xi >= xi_split", "units": "1"},
    "n_sliding": {"long_name": "cs contacts at the Coulomb limit", "units": "1"},
    "n_low_measured": {"long_name": "contacts with xi_measured < xi_split", "units": "1"},
    "n_high_measured": {"long_name": "contacts with xi_measured >= xi_split", "units": "1"},
}
for _rule, _text in RULE_COUNTS.items():
    PER_PACKING[f"n_rattlers_{_rule}"] = {"long_name": f"rattlers under {_text}",
                                          "units": "1"}
    PER_PACKING[f"n_pp_{_rule}"] = {"long_name": f"contacting pairs among non-rattlers under "
                                                 f"{_text}", "units": "1"}
    PER_PACKING[f"z_pp_{_rule}"] = {"long_name": f"z_pp = 2 Npp / N' under {_text}",
                                    "units": "1"}

PER_CONTACT = {
    "contact_packing": {"long_name": "packing index of the contact", "units": "1"},
    "contact_i": {"long_name": "first disk of the contact (i < j)", "units": "1"},
    "contact_j": {"long_name": "second disk of the contact", "units": "1"},
    "f_n": {"long_name": "normal force F.n on j from i, n the unit vector from i to j "
                         "(positive: repulsion)", "units": "1", "reduced_units": "eps L-1"},
    "f_t": {"long_name": "tangential force F.t on j from i, t = (-n_y, n_x)", "units": "1",
            "reduced_units": "eps L-1"},
    "xi": {"long_name": "mobilization |f_t| / (mu f_n) (mu_eff for ga); NaN for frictionless",
           "units": "1"},
    "xi_measured": {"long_name": "mobilization |f_t| / (mu_pair f_n) against the measured "
                                 "friction of the pair type (ga: sliding test; cs: mu)",
                    "units": "1"},
    "n_asperity_contacts": {"long_name": "asperity-level interactions of the pair (1 for "
                                         "smooth disks)", "units": "1"},
    "sliding": {"long_name": "cs contact at the Coulomb limit (1) or not (0)", "units": "1"},
}


def pair_friction(packing_ds) -> dict[str, float] | None:
    """The measured friction of each GA pair type (``measured_mu_eff_<pair>`` attributes of
    the packing file), or None when the file lacks one."""
    try:
        return {pair: float(packing_ds.attrs[f"measured_mu_eff_{pair}"]) for pair in PAIR_TYPES}
    except KeyError:
        return None


def measured_mobilization(model: str, bonds, outer_radius, friction) -> np.ndarray:
    """``xi_measured`` of every bond (module docstring): ``|f_t| / (mu_pair f_n)``.

    ``friction``: ``pair_friction`` of the packing file (GA). A disk is large when its
    outer radius exceeds the smallest one by more than 10% (the size ratio is 1.4).
    """
    descriptor = get_model(model)
    if descriptor.friction is None or (descriptor.asperities and friction is None):
        return np.full(len(bonds), math.nan)
    if not descriptor.asperities:  # Coulomb friction: mu is the friction the pair has
        return np.asarray(bonds.xi, dtype=float).copy()
    s = np.asarray(outer_radius, dtype=float)
    large = s > 1.1 * s.min()
    n_large = large[bonds.i].astype(int) + large[bonds.j].astype(int)
    mu_pair = np.array([friction[pair] for pair in PAIR_TYPES])[n_large]
    return np.abs(bonds.f_t) / (mu_pair * bonds.f_n)


def check_xi_split(xi_split) -> float:
    """``xi_split`` as a float; ``ValueError`` unless it is positive and finite."""
    value = float(xi_split)
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"xi_split must be a positive finite number, got {xi_split!r}")
    return value


def contact_dataset(packing_ds, stability_ds, xi_split: float = 0.5, *,
                    command: str | None = None):
    """The contacts dataset of a packing file and its stability file (module docstring)."""
    import xarray as xr

    from .. import io
    from ..analysis import ContactSummary

    xi_split = check_xi_split(xi_split)
    model = check_inputs(packing_ds, stability_ds)
    rule = str(stability_ds.attrs.get("rattler_rule", "constraints"))
    count = packing_ds.sizes["packing"]
    stored = np.asarray(stability_ds["rattler"].values).astype(bool)

    extra_counts = ["n_low_measured", "n_high_measured"]
    extra_counts += [f"n_{kind}_{r}" for r in RULE_COUNTS for kind in ("rattlers", "pp")]
    counts = {name: np.full(count, -1, np.int32) for name in COUNTS + tuple(extra_counts)}
    floats = {name: np.full(count, math.nan) for name in
              ["z_pp", "nu"] + [f"z_pp_{r}" for r in RULE_COUNTS]}
    friction = pair_friction(packing_ds)
    columns = {name: [] for name in PER_CONTACT}
    for k, state, offset in packing_states(packing_ds):
        summary = ContactSummary().compute(model, state, rule=rule, offset=offset)
        if not np.array_equal(summary.rattlers, stored[k]):
            raise ValueError(f"packing {k}: the rattlers of the stability dataset differ from "
                             f"those found now under rule {rule!r}")
        bonds = summary.bonds.select(summary.nonrattler_bonds)
        xi_measured = measured_mobilization(model, bonds, state.outer_radius, friction)
        for name in COUNTS:
            if name not in ("n_low", "n_high"):
                counts[name][k] = getattr(summary, name)
        for suffix, xi in (("", bonds.xi), ("_measured", xi_measured)):
            counts[f"n_low{suffix}"][k] = int(np.sum(xi < xi_split))
            counts[f"n_high{suffix}"][k] = int(np.sum(xi >= xi_split))
        for r in RULE_COUNTS:
            mask = getattr(summary, f"rattlers_{r}")
            n_pp = int(np.sum(~(mask[summary.bonds.i] | mask[summary.bonds.j])))
            n_kept = len(mask) - int(mask.sum())
            counts[f"n_rattlers_{r}"][k] = int(mask.sum())
            counts[f"n_pp_{r}"][k] = n_pp
            floats[f"z_pp_{r}"][k] = 2.0 * n_pp / n_kept if n_kept else math.nan
        floats["z_pp"][k] = summary.z_pp
        floats["nu"][k] = summary.nu
        columns["contact_packing"].append(np.full(len(bonds), k, np.int32))
        columns["contact_i"].append(bonds.i.astype(np.int32))
        columns["contact_j"].append(bonds.j.astype(np.int32))
        columns["f_n"].append(bonds.f_n)
        columns["f_t"].append(bonds.f_t)
        columns["xi"].append(bonds.xi)
        columns["xi_measured"].append(xi_measured)
        columns["n_asperity_contacts"].append(bonds.n_asperity_contacts.astype(np.int32))
        columns["sliding"].append(bonds.sliding.astype(np.int8))

    dtypes = {"contact_packing": np.int32, "contact_i": np.int32, "contact_j": np.int32,
              "n_asperity_contacts": np.int32, "sliding": np.int8}
    stable = stability_ds["mechanically_stable"]
    data_vars = {
        **status_variable(packing_ds),
        "mechanically_stable": (("packing",), np.asarray(stable.values, np.int8),
                                dict(stable.attrs)),
        "phi": (("packing",), np.asarray(packing_ds["phi"].values, float), PER_PACKING["phi"]),
    }
    for name in PER_PACKING:
        if name != "phi":
            values = floats[name] if name in floats else counts[name]
            data_vars[name] = (("packing",), values, PER_PACKING[name])
    data_vars.update(flat_variables(columns, PER_CONTACT, "contact", dtypes))
    ds = xr.Dataset(data_vars, coords={"packing": packing_ds["packing"]})
    line = io.history_line(command or f"fricjam.stages.contacts.contact_dataset("
                                       f"xi_split={xi_split!r})")
    ds.attrs.update(stage_attributes(
        packing_ds, stability_ds, line,
        title=f"fricjam {model} packings: contacts and mobilization", stage=STAGE,
        xi_split=xi_split, rattler_rule=rule,
        contact_layout="flat: entry c is the contact of packing contact_packing[c] between "
                       "non-rattlers contact_i[c] < contact_j[c]"))
    return ds
