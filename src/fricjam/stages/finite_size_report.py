"""The finite-size study's tables read as text (docs/finite_size.md, the README's brief):
the paper's value claims judged at every size and at ``N -> inf``, and the Markdown summary
of the limits, the claims against ``N``, the lost packings, GA minus CS and the cost.

Inputs are the rows of ``points.csv``, ``fits.csv`` and ``differences.csv``
(``finite_size.POINT_COLUMNS``, ``FIT_COLUMNS``, ``DIFFERENCE_COLUMNS``); every
``value ± error`` is ``statistics.value_error_text``, every table ``_markdown.table``.
"""

from __future__ import annotations

import math
from typing import Sequence

from ..models import MAIN_NA, MODELS
from ..statistics import value_error_text
from ._markdown import table as markdown_table
from .finite_size import OBSERVABLES

#: Largest share of lost packings the study aims at, up to ``LOST_TARGET_N_MAX``.
LOST_TARGET = 1 / 32
LOST_TARGET_N_MAX = 192
#: How the summary writes a claim's verdict in a cell.
SHORT_VERDICTS = {"agrees": "agrees", "disagrees": "**disagrees**", "not resolved": "n.r."}


def size_measures(points: Sequence[dict], n: int) -> dict:
    """``(model, observable, mu)`` -> ``claims.Measure`` of the point means at size ``n``
    (GA at ``models.MAIN_NA``), for ``claims.value_claims``."""
    from .claims import Measure

    out = {}
    for row in points:
        if int(row["N"]) != n or (row["model"] == "ga" and int(row["Na"]) != MAIN_NA):
            continue
        for q in OBSERVABLES:
            out[(str(row["model"]), q, float(row["mu"]))] = Measure(
                float(row[f"{q}_mean"]), float(row[f"{q}_se"]), int(row["kept"]),
                [f"{row['model']} N{n} mu={float(row['mu']):g}"])
    return out


def claims_by_size(points: Sequence[dict], fits: Sequence[dict], fit: str = "fixed"
                   ) -> dict[str, dict]:
    """The value claims (``claims.value_claims``) judged at every size of the study and at
    ``N -> inf``: claim id -> {``N`` or ``math.inf``: claims row}."""
    from . import claims

    table: dict[str, dict] = {}
    sizes = sorted({int(r["N"]) for r in points})
    judged = [(n, claims.value_claims(size_measures(points, n), f" at N = {n}", ""))
              for n in sizes]
    judged.append((math.inf, claims.value_claims(claims.limit_measures(fits, fit),
                                                 " at N -> inf", "")))
    for n, items in judged:
        for claim in items:
            row = claim.row()
            if row["note"].startswith("missing"):
                continue
            table.setdefault(claim.claim, {})[n] = row
    return table


def reading(at_main: str, at_limit: str, main_n: int) -> str:
    """What the verdicts at the main size ``main_n`` and at ``N -> inf`` say about a
    disagreement with the paper."""
    if at_main == "disagrees":
        return {"disagrees": "remains at N -> inf",
                "agrees": "finite-size effect"}.get(at_limit, "finite-size effect or "
                                                               "not resolved at N -> inf")
    if at_limit == "disagrees":
        return "appears at N -> inf"
    return f"{at_main} at N = {main_n}, {at_limit} at N -> inf"


def _measured(row: dict) -> str:
    """A claims row's measured value ``± sem``."""
    return value_error_text(row["measured"], row["sem"])


def brief_markdown(points: Sequence[dict], fits: Sequence[dict], main_n: int = 48,
                   fit: str = "fixed") -> str:
    """The value claims at ``N -> inf`` with, where the study has it, the value at
    ``main_n`` and the reading of the two verdicts; one line each (for a README)."""
    lines = []
    for claim, row in claims_by_size(points, fits, fit).items():
        main, limit = row.get(main_n), row.get(math.inf)
        if limit is None:
            continue
        at_limit = f"{_measured(limit)} at N -> inf ({limit['verdict']})"
        if main is None:
            lines.append(f"- `{claim}`: {at_limit}; no N = {main_n} point in this run.")
        else:
            lines.append(f"- `{claim}`: {_measured(main)} at N = {main_n} "
                         f"({main['verdict']}), {at_limit}: "
                         f"{reading(main['verdict'], limit['verdict'], main_n)}.")
    return "\n".join(lines)


def _curves(rows: Sequence[dict]) -> list[tuple[str, int, float]]:
    """The ``(model, Na, mu)`` of ``rows``, models in ``MODELS`` order."""
    return sorted({(r["model"], int(r["Na"]), float(r["mu"])) for r in rows},
                  key=lambda k: (MODELS.index(k[0]), k[1], k[2]))


def _estimate(row: dict | None, column: str = "value_inf", error: str = "se") -> str:
    """``value ± error`` of a fits row, ``-`` without one."""
    if row is None:
        return "-"
    return value_error_text(row[column], row[error])


def limits_markdown(fits: Sequence[dict], fit: str = "fixed") -> list[str]:
    """The limits ``N -> inf`` of every curve: ``<phi_J>`` by both fits, the free
    exponent, the fits' chi2, ``<z_pp>`` and ``<Nr/N>`` by ``fit`` (the frictionless
    curve, the exponents' reference, by its free fit)."""
    rows = []
    for model, na, mu in _curves(fits):
        get = {(r["observable"], r["fit"]): r for r in fits
               if (r["model"], int(r["Na"]), float(r["mu"])) == (model, na, mu)}
        own = "free" if model == "frictionless" else fit
        phi = get.get(("phi", own)) or get.get(("phi", "free"))
        if phi is None:
            continue
        free = get.get(("phi", "free"))
        free_chi2 = free["chi2_per_dof"] if free else math.nan
        rows.append([f"{model}" + (f" Na {na}" if na else "") + (f" mu {mu:g}" if mu else ""),
                     f"{int(phi['N_min'])}-{int(phi['N_max'])}",
                     f"{int(phi['packings'])} ({int(phi['lost'])})",
                     _estimate(phi), _estimate(free), _estimate(free, "w", "w_se"),
                     f"{phi['chi2_per_dof']:.2g}, {free_chi2:.2g}",
                     _estimate(get.get(("z_pp", own))),
                     _estimate(get.get(("rattler_fraction", own)))])
    return ["### Limits N -> inf", ""] + markdown_table(
        ["curve", "N", "packings (lost)", "<phi_J> w fixed", "<phi_J> w free", "w free",
         "chi2/dof fixed, free", "<z_pp> w fixed", "<Nr/N> w fixed"], rows)


def claims_markdown(points: Sequence[dict], fits: Sequence[dict], main_n: int,
                    fit: str = "fixed") -> list[str]:
    """The paper's value claims at every size and at ``N -> inf``, with their reading."""
    table = claims_by_size(points, fits, fit)
    sizes = sorted({n for row in table.values() for n in row if math.isfinite(n)})
    rows = []
    for claim, row in table.items():
        cells = [claim] + ["-" if (r := row.get(n)) is None else
                           f"{_measured(r)} {SHORT_VERDICTS[r['verdict']]}"
                           for n in sizes + [math.inf]]
        main, limit = row.get(main_n), row.get(math.inf)
        cells.append(reading(main["verdict"], limit["verdict"], main_n)
                     if main and limit else "-")
        rows.append(cells)
    return ["### The paper's values against N", ""] + markdown_table(
        ["claim"] + [f"N = {n}" for n in sizes] + ["N -> inf", "reading"], rows)


def lost_markdown(points: Sequence[dict]) -> list[str]:
    """How many packings were lost, and the points up to ``LOST_TARGET_N_MAX`` that lost
    more than ``LOST_TARGET`` of theirs."""
    missed = [r for r in points if int(r["N"]) <= LOST_TARGET_N_MAX
              and r["lost"] > LOST_TARGET * r["packings"]]
    lost = sum(int(r["lost"]) for r in points)
    total = sum(int(r["packings"]) for r in points)
    lines = ["### Lost packings", "",
             f"{lost} of {total} packings lost (status other than ok, or unstable). Points "
             f"up to N = {LOST_TARGET_N_MAX} losing more than 1 in {round(1 / LOST_TARGET)}: "
             f"{len(missed) or 'none'}" + ("." if not missed else ":")]
    if missed:
        lines += [""] + markdown_table(
            ["point", "lost", "statuses", "phi at stop (mean)", "kept <phi_J>"],
            [[f"{r['model']} N {int(r['N'])} mu {float(r['mu']):g}",
              f"{int(r['lost'])} of {int(r['packings'])}", r["lost_statuses"],
              f"{r['lost_phi_mean']:.4f}", f"{r['phi_mean']:.4f}"] for r in missed])
    return lines


def differences_markdown(differences: Sequence[dict]) -> list[str]:
    """GA minus CS ``<phi_J>`` per ``mu`` and ``N`` (``finite_size.difference_rows``)."""
    if not differences:
        return []
    return ["### GA minus CS <phi_J>", ""] + markdown_table(
        ["mu", "N", "GA", "CS", "GA - CS"],
        [[f"{r['mu']:g}", "inf" if not math.isfinite(r["N"]) else str(int(r["N"])),
          value_error_text(r["phi_ga"], r["phi_ga_se"]),
          value_error_text(r["phi_cs"], r["phi_cs_se"]),
          value_error_text(r["difference"], r["se"])] for r in differences])


def cost_markdown(points: Sequence[dict]) -> list[str]:
    """The CPU seconds and force evaluations per packing of every point."""
    sizes = sorted({int(r["N"]) for r in points})
    rows = []
    for model, na, mu in _curves(points):
        by_n = {int(r["N"]): r for r in points
                if (r["model"], int(r["Na"]), float(r["mu"])) == (model, na, mu)}
        rows.append([f"{model}{f' Na {na}' if na else ''}", f"{mu:g}"]
                    + [f"{r['cpu_s_mean']:.3g} s, {r['force_evaluations_mean']:.2g}"
                       if (r := by_n.get(n)) else "-" for n in sizes])
    cpu = sum(float(r["cpu_s_total"]) for r in points)
    total = sum(int(r["packings"]) for r in points)
    return ["### CPU seconds per packing (one thread)", "",
            f"{cpu:,.0f} CPU s of quenches over {total} packings ({len(points)} points); "
            "mean, and the mean force evaluations, per point:", ""] + markdown_table(
        ["model", "mu"] + [f"N = {n}" for n in sizes], rows)


def report_markdown(points: Sequence[dict], fits: Sequence[dict],
                    differences: Sequence[dict], main_n: int = 48,
                    fit: str = "fixed") -> str:
    """The Markdown summary of a finite-size study's tables (docs/finite_size.md): limits,
    the value claims against N, lost packings, GA minus CS and the cost per packing."""
    sections = [limits_markdown(fits, fit), claims_markdown(points, fits, main_n, fit),
                lost_markdown(points), differences_markdown(differences),
                cost_markdown(points)]
    return "\n\n".join("\n".join(lines) for lines in sections if lines)
