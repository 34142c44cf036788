"""The catalogue of claims, ``catalogue.tsv`` (the paper's words by key: ``paper.tsv``), and
the claims it makes on a study (``fricjam.stages.claims``)."""

from __future__ import annotations

import csv
import functools
import inspect
import pathlib
from typing import NamedTuple, Sequence

from ...models import MAIN_NA
from .measures import MEASURES, NAMED, TARGETS, VALUE_MEASURES, Study, Values
from .rules import KINDS, Claim, Measure

_HERE = pathlib.Path(__file__).parent
#: Repeats of a block of catalogue rows (its ``over`` column): fields of each repeat.
#: ``q_readings``: every ``Q_opt`` reading of ``analysis.modes``, plain and R-weighted; the
#: first repeat (``q_opt``, plain: docs/model.md#conventions) is the claim, the others
#: further readings of it.
READING_WEIGHTS = (("", "mean"), ("_rweighted", "R-weighted mean"))


def _repeats(over: str, claim: str) -> list[dict]:
    if over == "q_readings":
        from ...analysis.modes import Q_READINGS

        return [{"reading": r, "weight": w, "how": how}
                for r in Q_READINGS for w, how in READING_WEIGHTS]
    raise ValueError(f"catalogue.tsv: {claim}: unknown over {over!r} (known: q_readings)")


def _template_fields() -> dict:
    from ..aggregate_modes import BAND_FRACTION, SLOPE_MU_MAX

    return {"band": BAND_FRACTION, "slope_mu_max": SLOPE_MU_MAX}


class Entry(NamedTuple):
    """One row of the catalogue, its repeats expanded: ``statement`` is a template of
    ``fields``, the ``arguments``, ``target`` and ``tolerance``."""

    claim: str
    paper: str
    kind: str
    target: str
    tolerance: float
    resolution: str
    limit: bool
    measure: str
    arguments: dict
    statement: str
    fields: dict
    #: False for the further readings of a claim (the repeats after the first)
    primary: bool


def _number(text: str):
    if text in NAMED:
        return NAMED[text]
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def _arguments(text: str, claim: str) -> dict:
    out = {}
    for item in text.split():
        key, sep, value = item.partition("=")
        if not sep:
            raise ValueError(f"catalogue.tsv: {claim}: argument {item!r} is not KEY=VALUE")
        out[key] = _number(value)
    return out


def _read_tsv(directory: pathlib.Path, name: str) -> list[dict]:
    with open(pathlib.Path(directory) / name, newline="") as handle:
        lines = [line for line in handle if not line.startswith("#")]
    return list(csv.DictReader(lines, delimiter="\t", quoting=csv.QUOTE_NONE))


@functools.cache
def paper_words(directory: pathlib.Path = _HERE) -> dict[str, str]:
    """The paper's words by key (``paper.tsv`` of ``directory``)."""
    return {row["key"]: row["words"] for row in _read_tsv(directory, "paper.tsv")}


def _check(row: dict, words: dict) -> None:
    claim = row["claim"]
    if row["kind"] not in KINDS:
        raise ValueError(f"catalogue.tsv: {claim}: kind {row['kind']!r} not in {KINDS}")
    if row["measure"] not in MEASURES:
        raise ValueError(f"catalogue.tsv: {claim}: unknown measure {row['measure']!r}")
    if row["paper"] not in words:
        raise ValueError(f"catalogue.tsv: {claim}: no paper.tsv key {row['paper']!r}")
    if isinstance(_number(row["target"]), str) and row["target"] not in TARGETS:
        raise ValueError(f"catalogue.tsv: {claim}: target {row['target']!r} is not a number, "
                         f"a named one ({', '.join(NAMED)}) or one of {', '.join(TARGETS)}")
    if not isinstance(_number(row["tolerance"] or "0"), (int, float)):
        raise ValueError(f"catalogue.tsv: {claim}: tolerance {row['tolerance']!r} is not a "
                         "number")
    if row["limit"] not in ("", "yes"):
        raise ValueError(f"catalogue.tsv: {claim}: limit is 'yes' or empty")
    if row["limit"] and row["measure"] not in VALUE_MEASURES:
        raise ValueError(f"catalogue.tsv: {claim}: a limit claim measures one of "
                         f"{VALUE_MEASURES}")


#: Arguments that are frictions or counts: numbers (or ``NAMED`` ones), never text.
NUMERIC_ARGUMENTS = ("mu", "low", "mid", "high", "below", "na")


def _check_arguments(claim: str, measure: str, arguments: dict) -> None:
    try:
        inspect.signature(MEASURES[measure]).bind(None, **arguments)
    except TypeError as err:
        raise ValueError(f"catalogue.tsv: {claim}: arguments of {measure}: {err}") from None
    for key in NUMERIC_ARGUMENTS:
        if isinstance(arguments.get(key, 0), str):
            raise ValueError(f"catalogue.tsv: {claim}: {key}={arguments[key]} is not a number "
                             f"or one of {', '.join(NAMED)}")


@functools.cache
def entries(directory: pathlib.Path = _HERE) -> tuple[Entry, ...]:
    """The rows of ``catalogue.tsv`` (of ``directory``; default the package's) in order,
    each block of rows with the same ``over`` repeated for each of its repeats
    (``_repeats``); ``ValueError`` naming the claim of a malformed row."""
    words = paper_words(directory)
    rows = _read_tsv(directory, "catalogue.tsv")
    out: list[Entry] = []
    k = 0
    while k < len(rows):
        over = rows[k]["over"]
        end = k + 1
        while over and end < len(rows) and rows[end]["over"] == over:
            end += 1
        block = rows[k:end]
        for row in block:  # once per row, not per repeat
            _check(row, words)
        for number, fields in enumerate(_repeats(over, rows[k]["claim"]) if over else [{}]):
            for row in block:
                claim = row["claim"].format(**fields)
                arguments = _arguments(row["arguments"].format(**fields), claim)
                _check_arguments(claim, row["measure"], arguments)
                out.append(Entry(
                    claim, words[row["paper"]], row["kind"], row["target"],
                    float(row["tolerance"] or 0.0), row["resolution"], bool(row["limit"]),
                    row["measure"], arguments, row["statement"], fields, number == 0))
        k = end
    ids = [e.claim for e in out]
    repeated = sorted({c for c in ids if ids.count(c) > 1})
    if repeated:
        raise ValueError(f"catalogue.tsv: claim ids used twice: {', '.join(repeated)}")
    for number, entry in enumerate(out):
        if entry.resolution:
            _split_resolution(entry, ids[:number])
    return tuple(out)


def _split_resolution(entry: Entry, earlier: Sequence[str]) -> tuple[float, str]:
    """``F * CLAIM`` -> ``(F, CLAIM)``, ``CLAIM`` one of the ``earlier`` ids."""
    factor, sep, other = (part.strip() for part in entry.resolution.partition("*"))
    try:
        scale = float(factor)
    except ValueError:
        scale = None
    if not sep or scale is None or other not in earlier:
        raise ValueError(f"catalogue.tsv: {entry.claim}: resolution {entry.resolution!r} is "
                         "not 'FACTOR * CLAIM' of an earlier claim")
    return scale, other


def reading_ids() -> frozenset[str]:
    """The ids of the further readings of a claim (not counted as claims)."""
    return frozenset(e.claim for e in entries() if not e.primary)


def target_of(entry: Entry, study: Study | None = None) -> float:
    """The entry's target: a number, a ``NAMED`` one or one of the study (``TARGETS``)."""
    value = _number(entry.target)
    return TARGETS[value](study) if isinstance(value, str) else float(value)


def statement_of(entry: Entry, study: Study | None = None) -> str:
    """The entry's statement, its template filled."""
    return entry.statement.format(**_template_fields(), **entry.fields, **entry.arguments,
                                  target=target_of(entry, study), tolerance=entry.tolerance)


def _claim(entry: Entry, source, study: Study | None, where: str = "",
           suffix: str = "") -> Claim:
    return Claim(entry.claim + suffix, entry.paper, statement_of(entry, study) + where,
                 entry.kind, target_of(entry, study),
                 lambda: MEASURES[entry.measure](source, **entry.arguments), entry.tolerance)


def _resolution(entry: Entry, claims: dict):
    """``F * CLAIM``: ``F`` times the measured value of ``CLAIM`` (0 when negative)."""
    scale, other = _split_resolution(entry, list(claims))
    measure = claims[other].measure
    return lambda: scale * max(measure().value, 0.0)


def claims(study: Study) -> list[Claim]:
    """Every checkable statement of the headline results (docs/model.md#headline-claims),
    in the catalogue's order."""
    out: dict[str, Claim] = {}
    for entry in entries():
        claim = _claim(entry, study, study)
        if entry.resolution:
            claim.resolution = _resolution(entry, out)
        out[entry.claim] = claim
    return list(out.values())


def value_claims(measures: dict[tuple, Measure], where: str, suffix: str) -> list[Claim]:
    """The catalogue's ``limit`` claims (values at the ends of the friction range, GA against
    CS) measured on ``measures`` (``(model, observable, mu)`` -> ``Measure``, e.g.
    ``limit_measures``; ``measures.Values``): ids end in ``suffix``, statements in ``where``.
    The other claims need points over the whole friction range."""
    source = Values(measures, where)
    return [_claim(e, source, None, where, suffix) for e in entries() if e.limit]


def claim_rows(datasets: Sequence, main_n: int | None = None, study: str = "") -> list[dict]:
    """One row per claim (``COLUMNS``) from aggregate, vibrations aggregate and Fig. 1
    contacts datasets."""
    return [c.row(study) for c in claims(Study(datasets, main_n))]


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


def limit_rows(fits: Sequence[dict], fit: str = "fixed", study: str = "") -> list[dict]:
    """One row (``COLUMNS``) per ``value_claims`` claim at ``N -> inf``: the ``fit`` rows of
    a finite-size fits table; ids end in ``_N_inf``."""
    where = f" at N -> inf (fit q_inf - A N^-w, w {fit})"
    return [c.row(study) for c in value_claims(limit_measures(fits, fit), where, "_N_inf")]

