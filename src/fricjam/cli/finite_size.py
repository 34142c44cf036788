"""``fricjam finite-size``: the finite-size study's tables, its claims at ``N -> inf`` and
its figure (``stages.finite_size``)."""

from __future__ import annotations

import math

from ._common import (CLIError, add_actions, add_output, add_report_action, add_verb,
                      at_least, blamed, check_output, log, read_stage_file, report_text,
                      write_stage, wrote)

#: Text columns of the study's tables.
TEXT = ("model", "observable", "fit", "lost_statuses", "status")


def add_parsers(verbs, verb) -> None:
    actions = add_actions(add_verb(verbs, "finite-size",
                                   "<phi_J>, <z_pp>, Nr/N against N and their limits",
                                   finite_size_verb))
    fit = actions.add_parser(
        "fit", help="per-point table and fits q_inf - A N^-w (CSV)",
        description="Group packing and contacts files by point (model, N, Na, mu), write "
                    "one row per point, one per packing and one per curve, observable and "
                    "fit (fricjam.stages.finite_size).")
    fit.add_argument("--packings", nargs="+", required=True, metavar="FILE",
                     help="packing files (fricjam pack)")
    fit.add_argument("--contacts", nargs="+", required=True, metavar="FILE",
                     help="their contacts files, in the same order (fricjam contacts)")
    fit.add_argument("--xi-bins", type=at_least(1), default=50,
                     help="bins of A(xi) (default: %(default)s)")
    fit.add_argument("--bootstrap", type=at_least(2), default=1000,
                     help="bootstrap replicates of the fits' standard errors "
                          "(default: %(default)s)")
    fit.add_argument("--seed", type=at_least(0), default=0,
                     help="seed of the bootstrap (default: %(default)s)")
    fit.add_argument("--points", required=True, metavar="CSV",
                     help="per-point table to write (means, lost packings, CPU time)")
    fit.add_argument("--table", required=True, metavar="CSV",
                     help="per-packing table to write (status, phi when it stopped)")
    fit.add_argument("--differences", required=True, metavar="CSV",
                     help="GA minus CS <phi_J> per N and at N -> inf, to write")
    add_output(fit, metavar="CSV", what="fits table to write")
    claims = actions.add_parser(
        "claims", help="the paper's value claims judged at N -> inf (CSV)",
        description="Companion rows of the claims table (fricjam claims) at N -> inf, "
                    "from the fits table, with the same verdict rules.")
    claims.add_argument("fits", metavar="FITS", help="fits table (finite-size fit)")
    claims.add_argument("--fit", choices=("fixed", "free"), default="fixed",
                        help="which fit gives the limit (default: %(default)s)")
    claims.add_argument("--study", default="", help="study label written in every row")
    add_output(claims, metavar="CSV", what="claims table to write")
    report = add_report_action(
        actions, "the Markdown summary of the study's tables",
        "the limits, the paper's values against N and at N -> inf, the lost packings, GA "
        "minus CS and the cost", "finite-size",
        "only the paper's values at --main-N and at N -> inf, one line each (for a README)")
    _add_tables(report, ("points", "fits", "differences"))
    report.add_argument("--main-N", type=at_least(2), default=48,
                        help="the size of the default study's claims (default: %(default)s)")
    draw = actions.add_parser("figure", help="draw figs/finite_size.pdf",
                              description="The observables against N^-w with the fits, the "
                                          "lost packings and GA minus CS against N.")
    _add_tables(draw, ("points", "table", "fits", "differences"))
    add_output(draw, metavar="PDF", what="figure file to write")


#: The tables of ``finite-size fit``: option name -> (what it is, a column it must have).
TABLES = {"points": ("per-point table", "kept"), "table": ("per-packing table", "phi_stopped"),
          "fits": ("fits table", "value_inf"), "differences": ("GA minus CS table", "difference")}


def _add_tables(parser, names) -> None:
    for name in names:
        parser.add_argument(f"--{name}", required=True, metavar="CSV",
                            help=f"{TABLES[name][0]} (finite-size fit)")


def _tables(args, names) -> dict:
    return {name: _read(getattr(args, name), f"--{name}", TABLES[name][1]) for name in names}


def _read(path: str, label: str, column: str) -> list[dict]:
    from .. import io

    try:
        return io.read_rows(path, TEXT, "a finite-size table", column)
    except (OSError, ValueError) as err:
        raise CLIError(f"argument {label}: {err}") from None


def finite_size_verb(args, argv) -> int:
    """fit: the per-point table, the per-packing table, the fits q_inf - A N^-w of <phi_J>,
    <z_pp> and Nr/N (w free, and w fixed at the frictionless curve's; bootstrap standard
    errors) and GA minus CS <phi_J> against N; claims: the paper's value claims at
    N -> inf; report: the Markdown summary; figure: all of it
    (fricjam.stages.finite_size)."""
    from .. import io
    from ..stages import finite_size as fs

    if args.action == "report":
        from ..stages import finite_size_report as report

        tables = _tables(args, ("points", "fits", "differences"))
        text = (report.brief_markdown(tables["points"], tables["fits"], args.main_N)
                if args.brief else report.report_markdown(tables["points"], tables["fits"],
                                                          tables["differences"], args.main_N))
        return report_text(text, args.source, args.into, "finite-size", "finite-size")
    if args.action == "figure":
        tables = _tables(args, ("points", "table", "fits", "differences"))
        output = check_output(args.output)
        from ..plots.finite_size import make_finite_size_figure

        with blamed("--fits"):
            make_finite_size_figure(tables["points"], tables["table"], tables["fits"],
                                    tables["differences"], output)
        wrote("finite-size", output)
        return 0
    if args.action == "claims":
        from ..stages.claims import limit_rows, to_csv

        fits = _read(args.fits, "FITS", "value_inf")
        output = check_output(args.output)
        rows = limit_rows(fits, args.fit, args.study)
        io.write_text(output, to_csv(rows))
        wrote("finite-size", output, f"{len(rows)} rows")
        return 0
    outputs = {name: check_output(path, label) for name, path, label in (
        ("fits", args.output, "-o"), ("points", args.points, "--points"),
        ("packings", args.table, "--table"), ("differences", args.differences,
                                              "--differences"))}

    def read(path, stage):
        return read_stage_file(path, "--packings" if stage == "packing" else "--contacts",
                               stage)

    def write(_, tables):
        for name, path in outputs.items():
            io.write_rows(path, getattr(tables, name), fs.TABLE_COLUMNS[name])

    # --contacts: a contacts file that does not belong to its packing file
    tables = write_stage("finite-size", list(outputs.values()), lambda: fs.study_tables(
        args.packings, args.contacts, args.xi_bins, args.bootstrap, args.seed, read=read,
        note=lambda text: log(f"fricjam finite-size: {text}")),
        fs.FiniteSizeTables.describe, blame="--contacts", write=write)
    if any(not math.isfinite(r["se"]) for r in tables.fits):
        log("fricjam finite-size: some fits have no standard error (too few replicates)")
    return 0
