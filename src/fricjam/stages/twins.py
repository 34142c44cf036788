"""Twin packings: a CS and a GA packing from one initial condition with one contact network
(Fig. 1 top).

Packing ``k`` of root seed ``S`` (``fricjam pack --seed S``) starts from the random points
and orientations that ``protocol.initial_state`` draws from the stream
``SeedSequence(S).spawn(count)[k]``. ``initial_state`` does not depend on the model and the
stream of packing ``k`` does not depend on ``count``, so the CS and the GA packing ``(S, k)``
grow from the same configuration. They are *twins* when

1. both have status ``ok``;
2. both are mechanically stable (``fricjam.stages.validate``: the GA dynamical matrix has
   ``3N' - 2`` positive modes, the CS forces and torques balance);
3. the sets of contacting pairs ``(i, j)`` between non-rattlers are equal and not empty (the
   flat contact tables of ``fricjam.stages.contacts``); under the iterated constraint rule
   every non-rattler has contacts among non-rattlers, so the non-rattlers agree too;
4. optionally, each has at most ``max_rattlers`` rattlers (the paper's Fig. 1 packing has
   none: ``Ncaa = 3N - 1 = 17``).

``find_twin(cs_contacts, ga_contacts)`` scans candidates in the order ``(S, k)`` (seeds
ascending, then packing index) over contacts datasets of both models and returns the first
twin with the tally of the candidates before it. ``search(seeds, ...)`` runs the whole
chain (quench, validate, contacts) in memory for a list of root seeds, one seed after the
other, and stops at the first seed holding a twin (``fricjam twins``); the workflow then
analyses the two packing files it writes with ``fricjam validate`` and ``contacts``, and
``fricjam figure fig1`` checks them again with ``find_twin`` before drawing.
"""

from __future__ import annotations

import collections
from dataclasses import dataclass, field
from typing import Iterator, Sequence

import numpy as np

from ..io import stage_of

#: Why a candidate is not a twin, in the order the conditions are tested.
REASONS = ("status", "unstable", "rattlers", "network")


@dataclass
class Candidate:
    """One ``(seed, packing)`` candidate; ``reason`` is None for a twin."""

    seed: int
    packing: int
    reason: str | None
    status: dict  # model -> status name
    pairs: dict  # model -> frozenset of (i, j), i < j, contacts between non-rattlers


@dataclass
class Twin:
    """The first twin of a scan and the tally of the candidates examined up to it."""

    seed: int
    packing: int
    pairs: tuple  # sorted (i, j), i < j
    searched: int  # candidates examined, this one included
    rejected: dict = field(default_factory=dict)  # reason -> count (REASONS)
    statuses: dict = field(default_factory=dict)  # model -> {status: count} over searched


def contact_pairs(contacts_ds, k: int) -> frozenset:
    """Contacting pairs ``(i, j)``, ``i < j``, between non-rattlers of packing ``k`` of a
    contacts dataset (its flat ``contact`` table)."""
    sel = np.asarray(contacts_ds["contact_packing"].values) == k
    ci = np.asarray(contacts_ds["contact_i"].values)[sel]
    cj = np.asarray(contacts_ds["contact_j"].values)[sel]
    return frozenset(zip(ci.tolist(), cj.tolist()))


def _by_seed(datasets: Sequence, model: str) -> dict:
    out = {}
    for ds in datasets:
        if stage_of(ds) != "contacts":
            raise ValueError(f"{model} input is a {ds.attrs.get('stage', 'packing')} dataset, "
                             "not a contacts dataset (fricjam contacts)")
        if str(ds.attrs.get("model")) != model:
            raise ValueError(f"expected {model} contacts datasets, got model "
                             f"{ds.attrs.get('model')!r}")
        seed = int(ds.attrs["seed"])
        if seed in out:
            raise ValueError(f"two {model} contacts datasets for seed {seed}")
        out[seed] = ds
    return out


def candidates(cs_contacts: Sequence, ga_contacts: Sequence,
               max_rattlers: int | None = None) -> Iterator[Candidate]:
    """Every ``(seed, packing)`` candidate of two lists of contacts datasets, in order.

    The lists hold one dataset per root seed and model (any order); both must cover the
    same seeds with the same number of packings and the same ``N``.
    """
    cs, ga = _by_seed(cs_contacts, "cs"), _by_seed(ga_contacts, "ga")
    if sorted(cs) != sorted(ga):
        raise ValueError(f"the cs and ga contacts datasets cover different seeds: cs "
                         f"{sorted(cs)}, ga {sorted(ga)}")
    if max_rattlers is not None and max_rattlers < 0:
        raise ValueError(f"max_rattlers must be >= 0 or None, got {max_rattlers}")
    from ..io import status_names

    for seed in sorted(cs):
        pair = {"cs": cs[seed], "ga": ga[seed]}
        if int(pair["cs"].attrs["N"]) != int(pair["ga"].attrs["N"]):
            raise ValueError(f"seed {seed}: cs has N = {pair['cs'].attrs['N']}, ga has "
                             f"N = {pair['ga'].attrs['N']}")
        counts = {m: ds.sizes["packing"] for m, ds in pair.items()}
        if counts["cs"] != counts["ga"]:
            raise ValueError(f"seed {seed}: cs has {counts['cs']} packings, ga has "
                             f"{counts['ga']}: make both with the same --count")
        names = {m: status_names(ds) for m, ds in pair.items()}
        for k in range(counts["cs"]):
            status = {m: str(names[m][k]) for m in pair}
            pairs = {m: contact_pairs(ds, k) for m, ds in pair.items()}
            if any(s != "ok" for s in status.values()):
                reason = "status"
            elif not all(int(ds["mechanically_stable"].values[k]) == 1
                         for ds in pair.values()):
                reason = "unstable"
            elif max_rattlers is not None and any(
                    int(ds["n_rattlers"].values[k]) > max_rattlers for ds in pair.values()):
                reason = "rattlers"
            elif pairs["cs"] != pairs["ga"] or not pairs["cs"]:
                reason = "network"
            else:
                reason = None
            yield Candidate(seed, k, reason, status, pairs)


class _Tally:
    """Counts of the candidates examined: rejections by reason and statuses by model."""

    def __init__(self):
        self.searched = 0
        self.rejected = dict.fromkeys(REASONS, 0)
        self.statuses = {"cs": collections.Counter(), "ga": collections.Counter()}

    def add(self, cand: Candidate) -> None:
        self.searched += 1
        if cand.reason is not None:
            self.rejected[cand.reason] += 1
        for model, status in cand.status.items():
            self.statuses[model][status] += 1

    def twin(self, cand: Candidate) -> Twin:
        return Twin(cand.seed, cand.packing, tuple(sorted(cand.pairs["cs"])), self.searched,
                    dict(self.rejected), {m: dict(c) for m, c in self.statuses.items()})

    def failure(self, where: str) -> LookupError:
        why = ", ".join(f"{r} {n}" for r, n in self.rejected.items())
        bad = "; ".join(f"{m} statuses " + ", ".join(f"{s} {n}" for s, n in sorted(c.items()))
                        for m, c in self.statuses.items())
        return LookupError(f"no twin among {self.searched} candidates {where}(rejected: "
                           f"{why}; {bad}): search more seeds or packings")


def find_twin(cs_contacts: Sequence, ga_contacts: Sequence,
              max_rattlers: int | None = None) -> Twin:
    """The first twin in ``(seed, packing)`` order (``candidates``).

    Raises ``LookupError`` with the tally of the candidates when there is none.
    """
    tally = _Tally()
    for cand in candidates(cs_contacts, ga_contacts, max_rattlers):
        tally.add(cand)
        if cand.reason is None:
            return tally.twin(cand)
    raise tally.failure("")


def search(seeds: Sequence[int], n_particles: int = 6, n_asperities: int = 16,
           mu: float = 0.3, mu_cs: float | None = None, count: int = 1, params=None,
           rattler_rule: str = "constraints", eigen_tolerance: float = 1e-12,
           max_rattlers: int | None = None, output: dict | None = None, progress=None,
           command: str | None = None):
    """Make CS and GA packings seed by seed and stop at the first twin.

    For each root seed in ``seeds`` (in the given order) and each model, the batch of
    ``count`` packings ``fricjam pack --seed S --count count`` makes (``pack.pack_batch``;
    GA at ``mu_eff = mu``, CS at ``mu_cs``, default ``mu``), then
    ``validate.validate_packings`` and ``contacts.contact_dataset``.
    ``output`` maps ``"cs"``/``"ga"`` to netCDF paths: the packing datasets of the seed
    holding the twin are written there (schema v1, ``fricjam.io.write_dataset``, atomic),
    with the attributes ``twin_packing``, ``twin_candidates`` (examined, the twin included),
    ``twin_rejected`` and ``twin_max_rattlers`` (-1: no limit). ``progress``, if given, is
    called with every ``Candidate`` examined; ``command`` goes into the ``history`` line.

    Returns ``(twin, packings, contacts)``: the ``Twin`` (``searched`` and ``rejected``
    count the candidates of all seeds up to it) and the packing and contacts datasets of its
    seed by model. Raises ``LookupError`` when no seed holds a twin.
    """
    from .. import io
    from ..protocol import QuenchParameters
    from .contacts import contact_dataset
    from .pack import pack_batch
    from .validate import validate_packings

    if count < 1:
        raise ValueError(f"count must be >= 1, got {count}")
    params = QuenchParameters() if params is None else params
    mus = {"cs": float(mu if mu_cs is None else mu_cs), "ga": float(mu)}
    nas = {"cs": 0, "ga": int(n_asperities)}
    tally = _Tally()
    for seed in seeds:
        packings, contacts = {}, {}
        for model in ("cs", "ga"):
            packings[model] = pack_batch(model, n_particles, mus[model], nas[model], int(seed),
                                         count, params,
                                         command=command or "fricjam.stages.twins.search")
            stability = validate_packings(packings[model], rattler_rule, eigen_tolerance)
            contacts[model] = contact_dataset(packings[model], stability)
        for cand in candidates([contacts["cs"]], [contacts["ga"]], max_rattlers):
            tally.add(cand)
            if progress is not None:
                progress(cand)
            if cand.reason is None:
                twin = tally.twin(cand)
                for ds in packings.values():
                    ds.attrs.update({
                        "twin_packing": twin.packing, "twin_candidates": twin.searched,
                        "twin_rejected": ", ".join(f"{r} {n}" for r, n in twin.rejected.items()),
                        "twin_max_rattlers": -1 if max_rattlers is None else int(max_rattlers)})
                for model, path in (output or {}).items():
                    io.write_dataset(path, packings[model])
                return twin, packings, contacts
    seeds = list(seeds)
    raise tally.failure(f"of {len(seeds)} seed(s) from {seeds[0]} " if seeds else "")


#: Per-packing variables of a contacts dataset that ``packing_numbers`` reports.
NUMBERS = ("phi", "n_pp", "z_pp", "n_rattlers", "n_nonrattlers", "n_caa", "nu", "n_single",
           "n_double", "n_triple", "n_sliding")


def packing_numbers(contacts_ds, k: int) -> dict:
    """``NUMBERS`` of packing ``k`` of a contacts dataset as Python ints and floats."""
    return {name: contacts_ds[name].values[k].item() for name in NUMBERS}
