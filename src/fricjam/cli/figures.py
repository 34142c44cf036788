"""``fricjam figure``, ``speed-accuracy`` and ``stability-study``: the figures and the
side studies behind them."""

from __future__ import annotations

import math
import os

from ._common import (CLIError, add_actions, add_geometry_arguments, add_output,
                      add_report_action, add_study_option, add_verb, at_least, blamed,
                      check_output, geometry_of, log, read_dataset, read_stage_file,
                      report_text, stage_of, study_argument, write_stage, wrote)

FIGURES = ("fig1", "fig2", "fig3", "fig4", "fig5", "fig5_cs", "fig3_measured")


def add_parsers(verbs, verb) -> None:
    figure = add_verb(verbs, "figure", "draw one of the paper's figures", figure_verb)
    figure.add_argument("name", metavar="FIGURE", choices=FIGURES,
                        help="one of " + ", ".join(FIGURES))
    figure.add_argument("inputs", metavar="INPUT", nargs="+",
                        help="aggregate files (fricjam aggregate); fig1: packing files "
                             "(fricjam pack) and their contacts files (fricjam contacts)")
    figure.add_argument("--slide", metavar="MODEL=CSV", action="append", default=[],
                        help="fig1: sliding curve of model cs or ga (fricjam slide -o CSV); "
                             "repeat for both")
    figure.add_argument("--max-rattlers", type=at_least(0), default=None,
                        help="fig1: a twin has at most this many rattlers in each model, "
                             ">= 0 (default: no limit)")
    add_output(figure, metavar="PDF", what="figure file to write")
    _add_speed_accuracy_parser(verbs)
    _add_stability_study_parser(verbs)


def _add_speed_accuracy_parser(verbs) -> None:
    actions = add_actions(add_verb(verbs, "speed-accuracy",
                                   "speed against accuracy of settings and models, on "
                                   "ensembles", speed_accuracy_verb))
    ensemble = actions.add_parser(
        "ensemble", help="compare every arm's ensemble with the default's (CSV)",
        description="Read every arm of a speed-accuracy study (its packing and contacts "
                    "files under results/speed_accuracy/) and write one row per comparison "
                    "and observable (fricjam.stages.speed_accuracy).")
    add_study_option(ensemble, "config/speed_accuracy.yaml")
    ensemble.add_argument("--xi-bins", type=at_least(1), default=50,
                          help="bins of A(xi); the last one is the xi = 1 peak "
                               "(default: %(default)s)")
    ensemble.add_argument("--summary", metavar="MD", default=None,
                          help="also write the Markdown summary and every row")
    ensemble.add_argument("--available", action="store_true",
                          help="compare only the arms whose files exist (a study still "
                               "running); the summary says how many were left out")
    add_output(ensemble, metavar="CSV", what="ensemble table to write")
    report = add_report_action(
        actions, "the Markdown summary of an ensemble table",
        "the summary of an ensemble table (which settings and models are 'same' for which "
        "observable, and what they save)", "speed-accuracy",
        "only the verdicts of the null controls and the strict arm and one line per "
        "observable (for a README)")
    report.add_argument("table", metavar="CSV", help="ensemble table (speed-accuracy ensemble)")
    draw = actions.add_parser("figure", help="draw the speed-accuracy figure",
                              description="Draw every ensemble difference with 2-SE bars "
                                          "against CPU seconds per packing: one column per "
                                          "observable, a row of protocol settings per "
                                          "model, then a row of simpler models.")
    draw.add_argument("table", metavar="CSV", help="ensemble table (speed-accuracy ensemble)")
    add_output(draw, metavar="PDF", what="figure file to write")


def _add_stability_study_parser(verbs) -> None:
    actions = add_actions(add_verb(verbs, "stability-study",
                                   "where the methods fail, against friction",
                                   stability_study_verb))
    friction = actions.add_parser("friction", help="measured effective friction table (CSV)")
    friction.add_argument("--Na", type=at_least(3), required=True,
                          help="asperities on a small disk, >= 3")
    friction.add_argument("--mu", type=float, nargs="+", required=True,
                          help="nominal mu_eff values, > 0")
    friction.add_argument("--overlap", type=float, default=1e-6,
                          help="normal overlap relative to sigma_ij (default: %(default)g)")
    add_geometry_arguments(friction)
    add_output(friction, metavar="CSV", what="friction table to write")
    soft = actions.add_parser("soft-modes", help="the disks that carry the soft modes of "
                                                 "unstable GA packings (CSV)")
    soft.add_argument("--packings", nargs="+", required=True, metavar="FILE",
                      help="GA packing files (fricjam pack)")
    soft.add_argument("--stability", nargs="+", required=True, metavar="FILE",
                      help="their stability files, in the same order (fricjam validate)")
    soft.add_argument("--share", type=float, default=0.05,
                      help="list a disk carrying at least this share of the soft modes' "
                           "weight (default: %(default)g)")
    add_output(soft, metavar="CSV", what="soft-mode table to write")
    draw = actions.add_parser("figure", help="draw figs/stability.pdf")
    draw.add_argument("--packings", nargs="+", required=True, metavar="FILE",
                      help="packing files (fricjam pack)")
    draw.add_argument("--stability", nargs="+", required=True, metavar="FILE",
                      help="their stability files, in the same order (fricjam validate)")
    draw.add_argument("--friction", nargs="*", default=[], metavar="CSV",
                      help="friction tables (stability-study friction)")
    draw.add_argument("--table", default=None, metavar="CSV",
                      help="also write the per-packing table it plots")
    draw.add_argument("--ensemble", default=None, metavar="CSV",
                      help="the speed-accuracy study's ensemble table: adds the lost share "
                           "of each of its arms")
    add_output(draw, metavar="PDF", what="figure file to write")


def _read_aggregate(path: str):
    ds = read_dataset(path, "AGGREGATE")
    if stage_of(ds) != "aggregate" or "mu" not in ds.dims:
        raise CLIError(f"argument AGGREGATE: {path} is not a fricjam aggregate file "
                       "(fricjam aggregate)")
    return ds


def _figure_options(args) -> dict:
    """The figure-specific options of ``args`` as keywords of ``make_figure``."""
    if args.name != "fig1":
        for flag, value in (("--slide", args.slide), ("--max-rattlers", args.max_rattlers)):
            if value not in (None, []):
                raise CLIError(f"argument {flag}: only fig1 takes it")
        return {}
    from ..plots.fig1 import read_curve

    curves = {}
    for item in args.slide:
        model, sep, path = item.partition("=")
        if not sep or model not in ("cs", "ga") or not path:
            raise CLIError(f"argument --slide: expected cs=CSV or ga=CSV, got {item!r}")
        if model in curves:
            raise CLIError(f"argument --slide: {model} given twice")
        if not os.path.isfile(path):
            raise CLIError(f"argument --slide: no such file: {path}")
        try:
            curves[model] = read_curve(path)
        except (OSError, ValueError) as err:
            raise CLIError(f"argument --slide: {err}") from None
    return {"curves": curves, "max_rattlers": args.max_rattlers}


def figure_verb(args, argv) -> int:
    """Draw one of the paper's figures: fig2, fig3, fig4 from aggregate files; fig1 from
    the packing and contacts files of cs and ga made from the same seeds (it draws the
    first twin, fricjam.stages.twins)."""
    from .. import plots

    stages = plots.INPUT_STAGES[args.name]
    options = _figure_options(args)
    if stages == ("aggregate",):
        label = "AGGREGATE"
        datasets = [_read_aggregate(path) for path in args.inputs]
    else:
        label = "INPUT"
        datasets = [read_dataset(path, label) for path in args.inputs]
        for path, ds in zip(args.inputs, datasets):
            if stage_of(ds) not in stages:
                raise CLIError(f"argument INPUT: {path} is a {stage_of(ds)} file; "
                               f"{args.name} reads {' and '.join(stages)} files")
    output = check_output(args.output)
    try:
        summary = plots.make_figure(args.name, datasets, output, **options)
    except (ValueError, LookupError) as err:  # inputs that cannot make this figure
        raise CLIError(f"argument {label}: {err}") from None
    wrote("figure", output, f"from {len(datasets)} files" + (f", {summary}" if summary else ""))
    return 0


def _read_ensemble(path: str, label: str = "CSV") -> list[dict]:
    from ..stages.speed_accuracy import read_ensemble

    if not os.path.isfile(path):
        raise CLIError(f"argument {label}: no such file: {path}")
    try:
        return read_ensemble(path)
    except (OSError, KeyError, ValueError, UnicodeDecodeError) as err:
        raise CLIError(f"argument {label}: {err}") from None


def speed_accuracy_verb(args, argv) -> int:
    """ensemble: compare every arm of a speed-accuracy study with the default setting's
    ensemble (differences of means with standard errors, KS on phi_J, lost packings,
    CPU time; Holm-corrected verdicts); report: the Markdown summary of such a table;
    figure: the differences against CPU time (fricjam.stages.speed_accuracy)."""
    from .. import io
    from ..stages import speed_accuracy as sa

    if args.action == "figure":
        rows = _read_ensemble(args.table)
        output = check_output(args.output)
        from ..plots.speed_accuracy import make_speed_accuracy_figure

        with blamed("CSV"):
            make_speed_accuracy_figure(rows, output)
        wrote("speed-accuracy", output)
        return 0
    if args.action == "report":
        rows = _read_ensemble(args.table)
        text = sa.brief_markdown(rows) if args.brief else sa.summary_markdown(rows)
        return report_text(text, args.source, args.into, "speed-accuracy", "speed-accuracy")
    study = study_argument(args.study)
    output = check_output(args.output)
    summary = check_output(args.summary, "--summary") if args.summary else None

    def write(path, table):
        io.write_rows(path, table.rows, sa.COLUMNS)
        if summary:
            io.write_text(summary, sa.summary_document(study, table))

    write_stage("speed-accuracy", output, lambda: sa.ensemble(
        study, args.xi_bins, args.available,
        read=lambda path, stage: read_stage_file(path, "--study", stage),
        note=lambda text: log(f"fricjam speed-accuracy: {text}")),
        sa.Ensemble.describe, blame="--study", write=write)
    return 0


def _soft_modes(args, study) -> int:
    from .. import io

    with blamed("--share"):
        study.check_share(args.share)
    output = check_output(args.output)
    packings = [read_stage_file(p, "--packings", "packing") for p in args.packings]
    stability = [read_stage_file(p, "--stability", "stability") for p in args.stability]

    def describe(rows):
        unstable = len({(r["N"], r["mu"], r["seed"], r["packing"]) for r in rows})
        return f"{len(rows)} disks of {unstable} unstable packings"

    write_stage("stability-study", output,
                lambda: study.soft_modes(packings, stability, args.share), describe,
                blame="--stability",
                write=lambda path, rows: io.write_rows(path, rows, study.SOFT_MODE_COLUMNS))
    return 0


def stability_study_verb(args, argv) -> int:
    """friction: the two-disk sliding test's measured effective friction of the GA pair
    types at every nominal mu_eff (CSV); soft-modes: the disks that carry the soft modes of
    the unstable GA packings of packing and stability files (CSV); figure: status
    fractions, iterations and condition numbers of those files with the friction tables
    (fricjam.stages.stability_study)."""
    from .. import io
    from ..stages import stability_study as study

    if args.action == "friction":
        bad = [m for m in args.mu if not (math.isfinite(m) and m > 0)]
        if bad:
            raise CLIError(f"argument --mu: must be positive finite numbers, got {bad[0]:g}")
        if not (math.isfinite(args.overlap) and args.overlap > 0):
            raise CLIError(f"argument --overlap: must be a positive finite number, got "
                           f"{args.overlap:g}")
        output = check_output(args.output)
        write_stage("stability-study", output, lambda: study.friction_rows(
            args.Na, args.mu, args.overlap, geometry_of(args)), lambda rows: f"{len(rows)} rows",
            write=lambda path, rows: io.write_rows(path, rows, study.FRICTION_COLUMNS))
        return 0
    if len(args.packings) != len(args.stability):
        raise CLIError(f"argument --stability: {len(args.stability)} files for "
                       f"{len(args.packings)} packing files")
    if args.action == "soft-modes":
        return _soft_modes(args, study)
    output = check_output(args.output)
    table = check_output(args.table, "--table") if args.table else None
    packings = [read_stage_file(p, "--packings", "packing") for p in args.packings]
    stability = [read_stage_file(p, "--stability", "stability") for p in args.stability]
    friction = []
    for path in args.friction:
        if not os.path.isfile(path):
            raise CLIError(f"argument --friction: no such file: {path}")
        with blamed("--friction"):
            friction += study.read_friction(path)
    lost = []
    if args.ensemble:
        from ..stages.speed_accuracy import lost_shares

        lost = lost_shares(_read_ensemble(args.ensemble, "--ensemble"))
    with blamed("--stability"):
        rows = study.packing_table(packings, stability)
    if table:
        io.write_rows(table, rows, study.TABLE_COLUMNS)
    from ..plots.stability import draw
    from ..plots.style import style_context

    suffix = os.path.splitext(output)[1].lstrip(".").lower() or "pdf"
    with style_context():
        fig = draw(rows, friction, lost)
        io.atomic_write(output, lambda tmp: fig.savefig(tmp, format=suffix))
    wrote("stability-study", output, f"from {len(packings)} packing files")
    return 0
