"""Readings of the GA model's geometry against the paper's statements
(``results/ga_geometry/table.csv``, ``statements.csv``, ``statements.md``,
``figs/ga_geometry.pdf``; study file ``config/ga_geometry.yaml``).

The paper leaves parts of the GA geometry open (which core the asperities sit on, how the
asperity size of a large disk follows from a small one's). Each *reading* is a named set
of protocol overrides in the study file (``readings``: name -> ``protocol``), so this
module names no protocol field: a reading is whatever ``fricjam pack`` options its
overrides give.

``plan_study(study)`` turns the study file into *arms*, one ensemble of packings each:
every reading at every point of a model with asperities, and one arm with the reading
``REFERENCE`` (no overrides) at every point of the other models, plus the CS arms at
the extra friction coefficients ``cs_reference_mu`` (at the ``N`` of the CS points), for
comparisons at the friction a GA arm measures. Each arm has its own root seed,
``speed_accuracy.arm_seed`` of the study seed and the arm key, and one packing file.

``arm_row(packings, contacts, reading)`` is one row of ``table.csv`` (``COLUMNS``): the
counts ``kept`` (status ok and mechanically stable), ``lost`` (status not ok) and
``unstable`` (ok, not mechanically stable), the shares ``lost / packings`` and
``unstable / (packings - lost)`` with the standard error ``(hi - lo) / (2 * 1.96)`` of
their 95% Wilson interval (``statistics.wilson_interval``, honest at 0 of n), means and
standard errors over the kept packings of ``OBSERVABLES`` (``aggregate.kept_values``,
``statistics.mean_sem``) and of ``PACKING_OBSERVABLES`` (from the packing file), the mean and median CPU seconds and the mean force evaluations
per packing, and the measured friction of each pair type (the packing file's
``measured_mu_eff_*`` attributes, ``contacts.pair_friction``; NaN without asperities).

``cells(rows)`` judges every statement of ``STATEMENTS`` (the paper's words, a measure,
the points it is judged at, a kind, a target and a tolerance) for every reading with the
claims verdict (``claims.rules.verdict``) at each of its points and keeps the *worst*
point: ``disagrees`` before ``not resolved`` before ``agrees``, then the farthest from the
target. ``statements(rows)`` is the table of one row per statement and one column per
reading, each cell ``value ± error: verdict (point)``.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import ClassVar, Mapping, NamedTuple, Sequence

import numpy as np

from .. import statistics
from ._markdown import table as markdown_table
from ..models import get_model
from .claims.rules import KINDS, Missing, verdict
from .contacts import PAIR_TYPES, pair_friction
from .speed_accuracy import StudyArm, arm_seed, scaled_count

#: The reading of the arms of models without asperities (the geometry does not apply).
REFERENCE = "reference"
#: The model of the reference arms the GA readings are compared with.
REFERENCE_MODEL = "cs"
#: Per-packing observables averaged over the kept packings (``aggregate.packing_values``).
OBSERVABLES = {
    "phi": "<phi_J>",
    "z_pp": "<z_pp>",
    "rattler_fraction": "<Nr/N>",
    "nu": "<nu>",
    "single_per_particle": "single asperity contacts per non-rattler, 2 n_single / N'",
    "double_per_particle": "double asperity contacts per non-rattler, 2 n_double / N'",
}
#: Per-packing observables of the packing file averaged over the kept packings: the
#: packing fraction of the outer disks, the same for every reading of the core.
PACKING_OBSERVABLES = {"phi_outer": "<phi_outer>, outer disks, sum pi s**2 / L**2"}
#: Packing counts of an arm, each with a share and its standard error but ``kept``.
SHARES = ("lost", "unstable")
#: Columns of ``table.csv``, in order.
COLUMNS = (("reading", "model", "N", "Na", "mu", "packings", "kept")
           + tuple(f"{name}{suffix}" for name in SHARES
                   for suffix in ("", "_share", "_share_sem"))
           + tuple(f"{name}_{stat}" for name in (*OBSERVABLES, *PACKING_OBSERVABLES)
                   for stat in ("mean", "sem"))
           + ("cpu_s_mean", "cpu_s_median", "force_evaluations_mean")
           + tuple(f"measured_mu_eff_{pair}" for pair in PAIR_TYPES))
#: Text columns of ``table.csv``.
TEXT_COLUMNS = ("reading", "model")
#: z of the 95% Wilson interval behind a share's standard error.
WILSON_Z = 1.96


@dataclass(frozen=True)
class Arm(StudyArm):
    """An arm of the GA-geometry study: its variant is a ``reading`` of the geometry."""

    STUDY: ClassVar[str] = "ga_geometry"

    @property
    def reading(self) -> str:
        return self.variant


def reading_protocol(study: Mapping, reading: str) -> dict:
    """The protocol overrides of ``reading``: the study's ``protocol`` (every arm's), then
    the reading's own (none for ``REFERENCE``)."""
    own = {} if reading == REFERENCE else study["readings"][reading]["protocol"]
    return {**study.get("protocol", {}), **own}


def plan_study(study: Mapping) -> tuple[Arm, ...]:
    """The arms of a validated study file (module docstring), sorted by key.

    A point's count is its ``packings``, else the study's; ``scale`` multiplies every
    count (at least 2 per arm); an arm listed twice gets the larger count. ``ValueError``
    for a reading named ``REFERENCE``, ``cs_reference_mu`` without a CS point, or two arms
    with one root seed.
    """
    readings = list(study["readings"])
    if REFERENCE in readings:
        raise ValueError(f"readings: {REFERENCE!r} names the arms without asperities; "
                         "give the reading another name")
    scale = float(study["scale"])
    counts: dict[tuple, int] = {}

    def want(reading, model, N, Na, mu, count):
        key = (reading, model, int(N), int(Na), float(mu))
        counts[key] = max(counts.get(key, 0), scaled_count(int(count), scale))

    for point in study["points"]:
        model = get_model(point["model"])
        nas = point["Na"] if model.asperities else [0]
        mus = point["mu"] if model.friction else [0.0]
        names = readings if model.asperities else [REFERENCE]
        count = point.get("packings", study["packings"])
        for reading, N, Na, mu in itertools.product(names, point["N"], nas, mus):
            want(reading, model.name, N, Na, mu, count)
    extra = study.get("cs_reference_mu", [])
    sizes = sorted({N for point in study["points"] if point["model"] == REFERENCE_MODEL
                    for N in point["N"]})
    if extra and not sizes:
        raise ValueError(f"cs_reference_mu: no {REFERENCE_MODEL} point gives the N of "
                         "its arms")
    for mu, N in itertools.product(extra, sizes):
        want(REFERENCE, REFERENCE_MODEL, N, 0, mu, study["packings"])
    arms = tuple(Arm(*key, seed=arm_seed(study["seed"], *key), packings=count)
                 for key, count in sorted(counts.items()))
    if len({arm.seed for arm in arms}) < len(arms):
        raise ValueError(f"seed: two arms get one root seed from seed {study['seed']}; "
                         "choose another study seed")
    return arms


def _share(hits: int, n: int) -> tuple[float, float]:
    """``hits / n`` and the standard error of its Wilson interval (module docstring)."""
    if n <= 0:
        return math.nan, math.nan
    lo, hi = statistics.wilson_interval(hits, n, WILSON_Z)
    return hits / n, (hi - lo) / (2 * WILSON_Z)


def arm_row(packings, contacts, reading: str) -> dict:
    """The ``table.csv`` row (``COLUMNS``) of one arm from its packing and contacts
    datasets (module docstring); ``ValueError`` when they do not belong together."""
    from .aggregate import kept_values

    values = kept_values(packings, contacts, list(OBSERVABLES))
    kept = values["kept"]
    ok = values["status"] == "ok"
    n = int(kept.size)
    lost, unstable = int(n - ok.sum()), int((ok & ~kept).sum())
    attrs = contacts.attrs
    row = {"reading": reading, "model": str(attrs["model"]), "N": int(attrs["N"]),
           "Na": int(attrs["Na"]), "mu": float(attrs["mu"]), "packings": n,
           "kept": int(kept.sum())}
    for name, hits, of in (("lost", lost, n), ("unstable", unstable, n - lost)):
        row[name] = hits
        row[f"{name}_share"], row[f"{name}_share_sem"] = _share(hits, of)
    for name in OBSERVABLES:
        row[f"{name}_mean"], row[f"{name}_sem"], _ = statistics.mean_sem(values[name])
    for name in PACKING_OBSERVABLES:
        kept_values_of = np.where(kept, np.asarray(packings[name].values, float), math.nan)
        row[f"{name}_mean"], row[f"{name}_sem"], _ = statistics.mean_sem(kept_values_of)
    cpu = values["cpu_time_s"]
    row["cpu_s_mean"] = float(np.mean(cpu)) if n else math.nan
    row["cpu_s_median"] = float(np.median(cpu)) if n else math.nan
    row["force_evaluations_mean"] = (float(np.mean(values["n_force_evaluations"])) if n
                                     else math.nan)
    friction = pair_friction(packings) or {}
    for pair in PAIR_TYPES:
        row[f"measured_mu_eff_{pair}"] = friction.get(pair, math.nan)
    return row


def read_table(path) -> list[dict]:
    """The rows of a ``table.csv`` with numbers as numbers."""
    from .. import io

    return io.read_rows(path, TEXT_COLUMNS, "a ga-geometry table", "reading")


# ------------------------------------------------------------------ statements


class Statement(NamedTuple):
    """One statement of the paper, judged per reading: ``measure`` (a key of
    ``MEASURES``) with ``arguments`` at the GA points of a reading whose columns take the
    values of ``where``; ``kind`` and ``target``, ``tolerance`` of ``claims.rules.verdict``
    (``kind`` None: reported, not judged); ``test`` says what is compared, in words."""

    id: str
    paper: str
    test: str
    measure: str
    arguments: dict
    where: dict
    kind: str | None
    target: float
    tolerance: float = 0.0


# Targets are the paper's words; the tolerances of S3 and S6 are ours (at 64 packings and
# no unstable one, 2 Wilson standard errors are 0.029, so 0.03 lets such an arm agree).
STATEMENTS = (
    Statement("S1", "mu_eff is the maximum tangential to normal force ratio in the "
              "zero-overlap limit", "small-small measured friction / mu_eff = 1 +- 0.05",
              "friction_ratio", {"pair": "small_small", "over": "mu"}, {}, "value", 1.0,
              0.05),
    Statement("S2a", "interspecies mu_eff approximately the same as the intraparticle one",
              "small-large / small-small measured friction = 1 +- 0.1", "friction_ratio",
              {"pair": "small_large", "over": "small_small"}, {}, "value", 1.0, 0.1),
    Statement("S2b", "interspecies mu_eff approximately the same as the intraparticle one",
              "large-large / small-small measured friction = 1 +- 0.1", "friction_ratio",
              {"pair": "large_large", "over": "small_small"}, {}, "value", 1.0, 0.1),
    Statement("S3", "all GA packings are mechanically stable",
              "unstable share of the converged packings at mu_eff = 10 is 0 +- 0.03",
              "share", {"name": "unstable"}, {"mu": [10.0]}, "value", 0.0, 0.03),
    Statement("S4", "<phi_J> is 1% larger at large mu_eff for the GA model",
              "<phi_J> GA / CS - 1 at mu = 10 is 0.01 +- 0.005", "relative_to_cs",
              {"name": "phi", "reference": "same_mu"}, {"mu": [10.0]}, "value", 0.01, 0.005),
    Statement("S4m", "<phi_J> is 1% larger at large mu_eff for the GA model",
              "<phi_J> GA at mu_eff = 10 / CS at the GA's measured small-small friction - 1 "
              "is 0.01 +- 0.005", "relative_to_cs",
              {"name": "phi", "reference": "measured_mu"}, {"mu": [10.0]}, "value", 0.01,
              0.005),
    Statement("S4o", "<phi_J> is 1% larger at large mu_eff for the GA model",
              "<phi_outer> GA (outer disks: the area the paper may count) / <phi_J> CS - 1 "
              "at mu = 10 is 0.01 +- 0.005", "relative_to_cs",
              {"name": "phi_outer", "reference": "same_mu"}, {"mu": [10.0]}, "value", 0.01,
              0.005),
    Statement("S5", "<z_pp> 5% larger at large mu_eff", "<z_pp> GA / CS - 1 at mu = 10 is "
              "0.05 +- 0.02", "relative_to_cs", {"name": "z_pp", "reference": "same_mu"},
              {"mu": [10.0]}, "value", 0.05, 0.02),
    Statement("S5m", "<z_pp> 5% larger at large mu_eff", "<z_pp> GA at mu_eff = 10 / CS at "
              "the GA's measured small-small friction - 1 is 0.05 +- 0.02", "relative_to_cs",
              {"name": "z_pp", "reference": "measured_mu"}, {"mu": [10.0]}, "value", 0.05,
              0.02),
    Statement("S6", "at high friction only double asperity contacts (Fig. 4)",
              "single asperity contacts per non-rattler 2 n_single / N' at mu_eff = 10 "
              "below 0.2", "mean", {"name": "single_per_particle"}, {"mu": [10.0]}, "below",
              0.2),
    Statement("S7", "isostatic within 2%", "<nu> = 1 +- 0.02 at every point", "mean",
              {"name": "nu"}, {}, "value", 1.0, 0.02),
    Statement("S8", "(none: reported, not judged)", "share of packings with status not "
              "ok, the largest over the points", "share", {"name": "lost"}, {}, None, 0.0),
)
#: Relative distance within which a CS arm's mu counts as a GA arm's measured friction.
MEASURED_MU_MATCH = 0.05


def _point(row) -> str:
    return f"N {int(row['N'])}, Na {int(row['Na'])}, mu {row['mu']:g}"


def _friction_ratio(row, rows, pair, over):
    """Measured friction of ``pair`` over ``over`` (a pair type, or ``mu``: the nominal
    mu_eff); the sliding test is deterministic, so the error is 0."""
    value = row[f"measured_mu_eff_{pair}"]
    divisor = row["mu"] if over == "mu" else row[f"measured_mu_eff_{over}"]
    return value / divisor, 0.0


def _share_of(row, rows, name):
    return row[f"{name}_share"], row[f"{name}_share_sem"]


def _mean(row, rows, name):
    return row[f"{name}_mean"], row[f"{name}_sem"]


def _reference(row, rows, reference):
    """The CS arm a GA row is compared with: at the same ``N`` and ``mu`` (``same_mu``), or
    at the ``mu`` closest to the row's measured small-small friction, within
    ``MEASURED_MU_MATCH`` of it (``measured_mu``); ``Missing`` when there is none."""
    candidates = [r for r in rows if r["model"] == REFERENCE_MODEL and r["N"] == row["N"]]
    if reference == "same_mu":
        target = row["mu"]
    else:
        target = row["measured_mu_eff_small_small"]
    close = [r for r in candidates if math.isfinite(target)
             and abs(r["mu"] - target) <= MEASURED_MU_MATCH * target]
    if not close:
        raise Missing(f"no {REFERENCE_MODEL} arm at N = {int(row['N'])}, mu = {target:.4g}")
    return min(close, key=lambda r: abs(r["mu"] - target))


def _relative_to_cs(row, rows, name, reference):
    """``a / b - 1`` of the GA mean ``a`` and the CS mean ``b``, with the error
    ``(a / b) sqrt((se_a / a)^2 + (se_b / b)^2)`` of independent samples."""
    cs = _reference(row, rows, reference)
    a, se_a = row[f"{name}_mean"], row[f"{name}_sem"]
    b, se_b = cs[f"{name}_mean"], cs[f"{name}_sem"]
    ratio = a / b
    return ratio - 1.0, abs(ratio) * math.hypot(se_a / a, se_b / b)


#: Measures of a statement: ``measure(row, rows, **arguments) -> (value, error)``.
MEASURES = {"friction_ratio": _friction_ratio, "share": _share_of, "mean": _mean,
            "relative_to_cs": _relative_to_cs}
#: Order of the verdicts from worst to best (``cells`` keeps a reading's worst point).
_RANK = {"disagrees": 0, "not resolved": 1, "agrees": 2, "": 3}


def _distance(kind, value, target) -> float:
    """How far ``value`` is on the wrong side of ``target`` (NaN: farthest)."""
    if not math.isfinite(value):
        return math.inf
    return {"value": abs(value - target), "above": target - value,
            "below": value - target, None: value}[kind]


class Cell(NamedTuple):
    """A statement judged for one reading at its worst point (module docstring)."""

    statement: str
    reading: str
    value: float
    error: float
    verdict: str  # claims.rules.VERDICTS, or "" for a statement that is not judged
    point: str
    points: int  # points judged
    note: str


def _judge(statement: Statement, reading: str, rows: Sequence[dict]) -> Cell:
    if statement.kind is not None and statement.kind not in KINDS:
        raise ValueError(f"statement {statement.id}: kind must be one of {KINDS}")
    chosen = [r for r in rows if r["reading"] == reading and get_model(r["model"]).asperities
              and all(r[column] in values for column, values in statement.where.items())]
    judged = []
    for row in chosen:
        note = ""
        try:
            value, error = MEASURES[statement.measure](row, rows, **statement.arguments)
        except Missing as err:
            value, error, note = math.nan, math.nan, f"missing: {err}"
        result = ("" if statement.kind is None else
                  verdict(statement.kind, value, error, statement.target, statement.tolerance))
        judged.append(Cell(statement.id, reading, float(value), float(error), result,
                           _point(row), len(chosen), note))
    if not judged:
        where = ", ".join(f"{k} in {v}" for k, v in statement.where.items()) or "any point"
        return Cell(statement.id, reading, math.nan, math.nan,
                    "" if statement.kind is None else "not resolved", "", 0,
                    f"missing: no GA arm with {where}")
    return min(judged, key=lambda c: (_RANK[c.verdict],
                                      -_distance(statement.kind, c.value, statement.target)))


def readings_of(rows: Sequence[dict]) -> list[str]:
    """The readings of the GA rows of a table, in the order of first appearance."""
    return list(dict.fromkeys(r["reading"] for r in rows if get_model(r["model"]).asperities))


def cells(rows: Sequence[dict], statements: Sequence[Statement] = STATEMENTS) -> list[Cell]:
    """Every statement judged for every reading of ``rows`` (``table.csv`` rows), statement
    by statement; ``ValueError`` for a table without a reading."""
    readings = readings_of(rows)
    if not readings:
        raise ValueError("the table has no arm with asperities, so no reading to judge")
    return [_judge(s, reading, rows) for s in statements for reading in readings]


def cell_text(cell: Cell) -> str:
    """``value ± error: verdict (point)`` of a cell (``statistics.value_error_text``; its
    note when nothing was measured)."""
    if not math.isfinite(cell.value):
        return f"- ({cell.note})" if cell.note else "-"
    text = statistics.value_error_text(cell.value, cell.error)
    if cell.verdict:
        text += f": {cell.verdict}"
    return text + f" ({cell.point})"


def statements(rows: Sequence[dict], statements: Sequence[Statement] = STATEMENTS
               ) -> list[dict]:
    """One row per statement: ``statement``, ``paper``, ``test``, then one column per
    reading holding ``cell_text`` of its cell."""
    by_key = {(c.statement, c.reading): c for c in cells(rows, statements)}
    return [{"statement": s.id, "paper": s.paper, "test": s.test,
             **{reading: cell_text(by_key[(s.id, reading)]) for reading in readings_of(rows)}}
            for s in statements]


def statements_markdown(table: Sequence[dict]) -> str:
    """The statements table as Markdown (its columns in order)."""
    if not table:
        return ""
    columns = list(table[0])
    return "\n".join(markdown_table(columns, [[str(row[c]).replace("|", "/") for c in columns]
                                             for row in table]))


#: Columns of ``arms_markdown``: heading, and the table column (with ``_mean``/``_sem``, a
#: mean; with ``_share``, a share; else a number).
ARM_COLUMNS = (("kept / packings", None), ("lost", "lost_share"),
               ("unstable", "unstable_share"), ("<phi_J>", "phi"), ("<z_pp>", "z_pp"),
               ("<phi_outer>", "phi_outer"), ("<Nr/N>", "rattler_fraction"), ("<nu>", "nu"),
               ("single / particle", "single_per_particle"),
               ("double / particle", "double_per_particle"), ("CPU s / packing", None),
               ("measured friction ss / sl / ll", None))


def arms_markdown(rows: Sequence[dict]) -> str:
    """One Markdown row per arm of a table (``table.csv`` rows): counts, shares and means
    as ``value ± error``, the mean CPU seconds per packing and the measured friction of
    each pair type."""
    arms = []
    for row in rows:
        cells = [f"{int(row['kept'])} / {int(row['packings'])}"]
        for _, column in ARM_COLUMNS[1:-2]:
            if column.endswith("_share"):
                cells.append(statistics.value_error_text(row[column], row[f"{column}_sem"]))
            else:
                cells.append(statistics.value_error_text(row[f"{column}_mean"],
                                                         row[f"{column}_sem"]))
        cells.append(statistics.value_error_text(row["cpu_s_mean"], math.nan))
        cells.append(" / ".join(statistics.value_error_text(row[f"measured_mu_eff_{pair}"],
                                                            math.nan)
                                for pair in PAIR_TYPES))
        arms.append([row["reading"], row["model"], int(row["N"]), int(row["Na"]),
                     f"{row['mu']:g}", *cells])
    header = ["reading", "model", "N", "Na", "mu"] + [heading for heading, _ in ARM_COLUMNS]
    return "\n".join(markdown_table(header, arms))


def report_markdown(rows: Sequence[dict]) -> str:
    """The study's summary for a document: the statements judged per reading at its worst
    point, then every arm."""
    return ("Statements (each reading's worst point; `value ± error: verdict (point)`):\n\n"
            + statements_markdown(statements(rows))
            + "\n\nArms (means over the kept packings: status `ok` and mechanically "
              "stable):\n\n" + arms_markdown(rows))
