"""``fricjam figure``, ``speed-accuracy`` and ``stability-study``: the figures and the
side studies behind them."""

from __future__ import annotations

import math
import os

from ._common import (CLIError, add_actions, add_output, add_rattler_rule, add_verb, at_least,
                      check_output, command_line, log, pairs, read_dataset, read_stage_file,
                      stage_of)

FIGURES = ("fig1", "fig2", "fig3", "fig4", "fig5", "fig5_cs", "fig3_measured")


def add_parsers(verbs, verb) -> None:
    figure = add_verb(verbs, "figure", "draw one of the paper's figures", figure_verb)
    figure.add_argument("name", metavar="FIGURE", choices=FIGURES,
                        help="one of " + ", ".join(FIGURES))
    figure.add_argument("aggregates", metavar="INPUT", nargs="+",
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
                                   "speed against accuracy of protocol settings",
                                   speed_accuracy_verb))
    compare = actions.add_parser("compare", help="per-packing errors against the reference",
                                 description="Pair packings with the reference packings of "
                                             "the same (model, N, Na, mu, seed) and measure "
                                             "time and errors; prints a summary.")
    compare.add_argument("packings", metavar="SETTING=FILE", nargs="+",
                         help="a packing file (fricjam pack) and the setting that made it")
    compare.add_argument("--reference", default="reference",
                         help="the reference setting (default: %(default)s)")
    add_rattler_rule(compare)
    compare.add_argument("-o", "--output", required=True, metavar="FILE",
                         help="comparison netCDF file to write")
    draw = actions.add_parser("figure", help="draw the speed-accuracy figure",
                              description="Draw CPU time against each error from a "
                                          "comparison file.")
    draw.add_argument("table", metavar="TABLE", help="comparison file (speed-accuracy compare)")
    draw.add_argument("--default", default="default",
                      help="the setting of the defaults, marked (default: %(default)s)")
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
    friction.add_argument("--large-asperities", default="similar",
                          choices=("similar", "same_count"),
                          help="GA asperity convention (default: %(default)s)")
    add_output(friction, metavar="CSV", what="friction table to write")
    draw = actions.add_parser("figure", help="draw figs/stability.pdf")
    draw.add_argument("--packings", nargs="+", required=True, metavar="FILE",
                      help="packing files (fricjam pack)")
    draw.add_argument("--stability", nargs="+", required=True, metavar="FILE",
                      help="their stability files, in the same order (fricjam validate)")
    draw.add_argument("--friction", nargs="*", default=[], metavar="CSV",
                      help="friction tables (stability-study friction)")
    draw.add_argument("--table", default=None, metavar="CSV",
                      help="also write the per-packing table it plots")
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
        datasets = [_read_aggregate(path) for path in args.aggregates]
    else:
        label = "INPUT"
        datasets = [read_dataset(path, label) for path in args.aggregates]
        for path, ds in zip(args.aggregates, datasets):
            if stage_of(ds) not in stages:
                raise CLIError(f"argument INPUT: {path} is a {stage_of(ds)} file; "
                               f"{args.name} reads {' and '.join(stages)} files")
    output = check_output(args.output)
    try:
        summary = plots.make_figure(args.name, datasets, output, **options)
    except (ValueError, LookupError) as err:  # inputs that cannot make this figure
        raise CLIError(f"argument {label}: {err}") from None
    log(f"fricjam figure: wrote {output} from {len(datasets)} files"
        + (f": {summary}" if summary else ""))
    return 0


def speed_accuracy_verb(args, argv) -> int:
    """compare: errors of packings made with several protocol settings against a
    reference setting of the same seeds (fricjam.stages.speed_accuracy); figure: CPU
    time against each error, Pareto front and defaults marked."""
    from .. import io

    if args.action == "figure":
        table = read_stage_file(args.table, "TABLE", "speed_accuracy")
        output = check_output(args.output)
        from ..plots.speed_accuracy import make_speed_accuracy_figure

        try:
            make_speed_accuracy_figure(table, output, default=args.default)
        except ValueError as err:
            raise CLIError(f"argument TABLE: {err}") from None
        log(f"fricjam speed-accuracy: wrote {output}")
        return 0
    by_setting = {}
    for setting, path in pairs(args.packings, "SETTING=FILE"):
        by_setting.setdefault(setting, []).append(
            read_stage_file(path, "SETTING=FILE", "packing"))
    output = check_output(args.output)
    from .. import __version__
    from ..stages.speed_accuracy import compare_settings, format_summary, summarize

    try:
        table = compare_settings(by_setting, reference=args.reference,
                                 rattler_rule=args.rattler_rule)
    except ValueError as err:
        raise CLIError(f"argument SETTING=FILE: {err}") from None
    table.attrs.update({"fricjam_schema": io.SCHEMA_VERSION, "fricjam_version": __version__,
                        "history": io.history_line(command_line(argv))})
    io.write_dataset(output, table)
    print(format_summary(summarize(table, by=("model", "setting")), by=("model", "setting")))
    log(f"fricjam speed-accuracy: wrote {output}: {table.sizes['record']} packings")
    return 0


def stability_study_verb(args, argv) -> int:
    """friction: the two-disk sliding test's measured effective friction of the GA pair
    types at every nominal mu_eff (CSV); figure: status fractions, iterations and
    condition numbers of packing and stability files with those tables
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
        rows = study.friction_rows(args.Na, args.mu, args.overlap, args.large_asperities)
        io.write_rows(output, rows, study.FRICTION_COLUMNS)
        log(f"fricjam stability-study: wrote {output}: {len(rows)} rows")
        return 0
    if len(args.packings) != len(args.stability):
        raise CLIError(f"argument --stability: {len(args.stability)} files for "
                       f"{len(args.packings)} packing files")
    output = check_output(args.output)
    table = check_output(args.table, "--table") if args.table else None
    packings = [read_stage_file(p, "--packings", "packing") for p in args.packings]
    stability = [read_stage_file(p, "--stability", "stability") for p in args.stability]
    friction = []
    for path in args.friction:
        if not os.path.isfile(path):
            raise CLIError(f"argument --friction: no such file: {path}")
        try:
            friction += study.read_friction(path)
        except ValueError as err:
            raise CLIError(f"argument --friction: {err}") from None
    try:
        rows = study.packing_table(packings, stability)
    except ValueError as err:
        raise CLIError(f"argument --stability: {err}") from None
    if table:
        io.write_rows(table, rows, study.TABLE_COLUMNS)
    from ..plots.stability import draw
    from ..plots.style import style_context

    suffix = os.path.splitext(output)[1].lstrip(".").lower() or "pdf"
    with style_context():
        fig = draw(rows, friction)
        io.atomic_write(output, lambda tmp: fig.savefig(tmp, format=suffix))
    log(f"fricjam stability-study: wrote {output} from {len(packings)} packing files")
    return 0
