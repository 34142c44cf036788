"""``fricjam ga-geometry``: the GA-geometry study's table of arms, its statements judged per
reading and its figure (``stages.ga_geometry``)."""

from __future__ import annotations

import os

from ._common import (CLIError, add_actions, add_output, add_report_action, add_study_option,
                      add_verb, blamed, check_output, read_stage_file, report_text,
                      study_argument, wrote)


def add_parsers(verbs, verb) -> None:
    actions = add_actions(add_verb(verbs, "ga-geometry",
                                   "readings of the GA geometry against the paper's "
                                   "statements", ga_geometry_verb))
    table = actions.add_parser(
        "table", help="one row per arm: counts, means, CPU time, measured friction (CSV)",
        description="Read every arm of a GA-geometry study (its packing and contacts files "
                    "under results/ga_geometry/) and write one row per arm "
                    "(fricjam.stages.ga_geometry).")
    add_study_option(table, "config/ga_geometry.yaml")
    add_output(table, metavar="CSV", what="table to write")
    statements = actions.add_parser(
        "statements", help="the paper's statements judged per reading (CSV, Markdown)",
        description="Judge every statement of fricjam.stages.ga_geometry.STATEMENTS for "
                    "every reading of a table at its worst point: one row per statement, "
                    "one column per reading, each cell 'value ± error: verdict (point)'.")
    statements.add_argument("table", metavar="CSV", help="table (ga-geometry table)")
    statements.add_argument("--markdown", metavar="MD", default=None,
                            help="also write the statements as a Markdown table")
    add_output(statements, metavar="CSV", what="statements table to write")
    report = add_report_action(actions, "the statements and the arms as Markdown",
                               "the statements judged per reading and every arm",
                               "ga-geometry", "the statements only")
    report.add_argument("table", metavar="CSV", help="table (ga-geometry table)")
    draw = actions.add_parser(
        "figure", help="draw the GA-geometry figure",
        description="Draw one panel per observable against mu_eff: one line per reading "
                    "and Na, the CS arms as the reference line.")
    draw.add_argument("table", metavar="CSV", help="table (ga-geometry table)")
    add_output(draw, metavar="PDF", what="figure file to write")


def _read_table(path: str) -> list[dict]:
    from ..stages.ga_geometry import read_table

    if not os.path.isfile(path):
        raise CLIError(f"argument CSV: no such file: {path}")
    try:
        rows = read_table(path)
    except (OSError, KeyError, ValueError, UnicodeDecodeError) as err:
        raise CLIError(f"argument CSV: {err}") from None
    if not rows:
        raise CLIError(f"argument CSV: {path} has no rows")
    return rows


def _arm_rows(study: dict) -> list[dict]:
    """The table rows of every arm of ``study``; every file is checked before any is read."""
    from ..stages import ga_geometry as gg

    try:
        arms = gg.plan_study(study)
    except (KeyError, TypeError, ValueError) as err:
        raise CLIError(f"argument --study: {err!r}") from None
    for arm in arms:
        for path in (arm.path("packings"), arm.path("contacts")):
            if not os.path.isfile(path):
                raise CLIError(f"argument --study: arm {arm.reading} {arm.model} N={arm.N} "
                               f"Na={arm.Na} mu={arm.mu:g}: no such file: {path}")
    rows = []
    for arm in arms:
        packings = read_stage_file(arm.path("packings"), "--study", "packing")
        contacts = read_stage_file(arm.path("contacts"), "--study", "contacts")
        with blamed(f"--study: {arm.path('contacts')}"):
            rows.append(gg.arm_row(packings, contacts, arm.reading))
    return rows


def ga_geometry_verb(args, argv) -> int:
    """table: one row per arm of a GA-geometry study (kept, lost and unstable packings,
    means and standard errors over the kept ones, CPU time, the measured friction of each
    pair type); statements: the paper's statements judged for every reading at its worst
    point; figure: the observables against mu_eff per reading (fricjam.stages.ga_geometry)."""
    from .. import io
    from ..stages import ga_geometry as gg

    if args.action == "table":
        study = study_argument(args.study)
        output = check_output(args.output)
        rows = _arm_rows(study)
        io.write_rows(output, rows, gg.COLUMNS)
        wrote("ga-geometry", output, f"{len(rows)} arms")
        return 0
    rows = _read_table(args.table)
    if args.action == "report":
        with blamed("CSV"):
            text = (gg.statements_markdown(gg.statements(rows)) if args.brief
                    else gg.report_markdown(rows))
        return report_text(text, args.source, args.into, "ga-geometry", "ga-geometry")
    output = check_output(args.output)
    if args.action == "figure":
        from ..plots.ga_geometry import make_ga_geometry_figure

        with blamed("CSV"):
            make_ga_geometry_figure(rows, output)
        wrote("ga-geometry", output)
        return 0
    markdown = check_output(args.markdown, "--markdown") if args.markdown else None
    with blamed("CSV"):
        table = gg.statements(rows)
    io.write_rows(output, table, list(table[0]))
    outputs = [output]
    if markdown:
        io.write_text(markdown, gg.statements_markdown(table) + "\n")
        outputs.append(markdown)
    wrote("ga-geometry", outputs, f"{len(table)} statements, {len(table[0]) - 3} readings")
    return 0
