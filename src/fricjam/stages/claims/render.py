"""The claims table as CSV, Markdown and HTML, the results document, and the catalogue
as a Markdown table for docs/model.md (``fricjam.stages.claims``)."""

from __future__ import annotations

import csv
import io
import math
from typing import Sequence

import numpy as np

from ...io import stage_of
from ...statistics import value_error_text
from .catalogue import entries, reading_ids, statement_of
from .measures import packing_count, point_label
from .rules import COLUMNS, VERDICTS


def summary(rows: Sequence[dict]) -> str:
    """The verdict counts of claims rows: of the claims, then of the further ``Q_opt``
    readings (``catalogue.reading_ids``), if any."""
    readings = reading_ids()

    def counts(items):
        return ", ".join(f"{sum(r['verdict'] == v for r in items)} {v}" for v in VERDICTS)

    main = [r for r in rows if r["claim"] not in readings]
    extra = [r for r in rows if r["claim"] in readings]
    text = f"{len(main)} claims: {counts(main)}"
    return text + (f"; {len(extra)} further Q_opt readings: {counts(extra)}" if extra else "")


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
    """The measured value of a claims row with its standard error (``value_error_text``)."""
    value, sem = row["measured"], row["sem"]
    return value_error_text(float(value) if value != "" else math.nan,
                            float(sem) if sem != "" else math.nan)


def to_markdown(rows: Sequence[dict]) -> str:
    """A Markdown table of claims rows (as read by ``read_csv``) for the README."""
    study = rows[0]["study"] if rows else ""
    lines = [f"Study: {study}. {summary(rows)}.", "",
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
            f"</head><body><p>Study: {study}. {escape(summary(rows))}.</p><table><tr>{head}</tr>"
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
        cells = [f"{mu:g}", f"{packing_count(ds, k)} / {int(ds['n_packings'].values[k])}"]
        for q in names:
            cells.append(value_error_text(float(ds[f"{q}_mean"].values[k]),
                                          float(ds[f"{q}_sem"].values[k])))
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def results_markdown(rows: Sequence[dict], aggregates: Sequence, source: str = "") -> str:
    """docs/results.md: the claims table ``rows`` (``read_csv``) and the main curves of the
    aggregate datasets, every number read from them; ``source`` names the run."""
    study = rows[0]["study"] if rows else ""
    lines = ["# Results of the default study", "",
             "Written by `fricjam results` from `results/claims.csv` and the aggregate files "
             "of one run; nothing here is typed by hand. Verdict rules: "
             "[headline claims](model.md#headline-claims); the paper's values judged at "
             "N -> infinity: [finite_size.md](finite_size.md).", ""]
    if source:
        lines += [source, ""]
    lines += [f"Study: {study}. {summary(rows)}.", "", "## Main curves", ""]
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


def catalogue_markdown() -> str:
    """The catalogue (``catalogue.entries``) as a Markdown table for docs/model.md: the
    paper's words, the claim id, the statement tested, its kind and whether the finite-size
    study judges it at ``N -> inf`` too; a claim read several ways once, marked."""
    readings = reading_ids()
    lines = ["| the paper | claim | statement tested | kind | at N -> inf |",
             "|---|---|---|---|---|"]
    last, marked = None, 0
    for e in entries():
        if e.claim in readings:
            continue
        marked += bool(e.fields)
        words = _cell(e.paper) if e.paper != last else ""
        lines.append(f"| {words} | `{e.claim}`{' (*)' if e.fields else ''} | "
                     f"{_cell(statement_of(e))} | {e.kind} | {'yes' if e.limit else ''} |")
        last = e.paper
    if marked:
        ways = len(readings) // marked + 1
        lines += ["", f"(*) Read {ways} ways, each a row of `results/claims.csv`: every "
                  "`Q_opt` reading, plain and R-weighted "
                  "([readings](#optical-order-parameter-readings)). The claim is the first "
                  f"(`q_opt`, plain); the other {len(readings)} rows are further readings, "
                  "counted apart."]
    return "\n".join([f"{len(entries()) - len(readings)} claims:", ""] + lines) + "\n"
