"""``fricjam finite-size``: the finite-size study's tables, its claims at ``N -> inf`` and
its figure (``stages.finite_size``)."""

from __future__ import annotations

import math

from ._common import (CLIError, add_actions, add_output, add_report_action, add_verb,
                      at_least, blamed, check_output, log, read_stage_file, report_text,
                      wrote)

#: Text columns of the study's tables.
TEXT = ("model", "observable", "fit", "lost_statuses", "status")
PACKING_COLUMNS = ("model", "N", "Na", "mu", "kept", "status", "phi_stopped")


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


def _point_values(args) -> dict:
    """``(model, N, Na, mu)`` -> ``point_values`` of all its files, sorted by point."""
    import numpy as np

    from .. import io
    from ..stages.finite_size import point_values

    if len(args.packings) != len(args.contacts):
        raise CLIError(f"argument --contacts: {len(args.contacts)} files for "
                       f"{len(args.packings)} packing files")
    parts: dict[tuple, list] = {}
    for number, (p_path, c_path) in enumerate(zip(args.packings, args.contacts), 1):
        packings = read_stage_file(p_path, "--packings", "packing")
        contacts = read_stage_file(c_path, "--contacts", "contacts")
        why = io.mismatch(packings, contacts)
        if why is not None:
            raise CLIError(f"argument --contacts: {c_path} does not belong to {p_path}: {why}")
        key = tuple(io.point_of(packings))
        try:
            parts.setdefault(key, []).append(point_values(packings, contacts, args.xi_bins))
        except ValueError as err:
            raise CLIError(f"argument --contacts: {c_path}: {err}") from None
        if number % 20 == 0 or number == len(args.packings):
            log(f"fricjam finite-size: {number}/{len(args.packings)} files read")
    return {key: {name: np.concatenate([p[name] for p in values]) for name in values[0]}
            for key, values in sorted(parts.items())}


def finite_size_verb(args, argv) -> int:
    """fit: the per-point table, the per-packing table, the fits q_inf - A N^-w of <phi_J>,
    <z_pp> and Nr/N (w free, and w fixed at the frictionless curve's; bootstrap standard
    errors) and GA minus CS <phi_J> against N; claims: the paper's value claims at
    N -> inf; report: the Markdown summary; figure: all of it
    (fricjam.stages.finite_size)."""
    from .. import io
    from ..stages import finite_size as fs

    if args.action == "report":
        tables = _tables(args, ("points", "fits", "differences"))
        text = (fs.brief_markdown(tables["points"], tables["fits"], args.main_N) if args.brief
                else fs.report_markdown(tables["points"], tables["fits"],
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
    outputs = [check_output(path, label) for path, label in (
        (args.output, "-o"), (args.points, "--points"), (args.table, "--table"),
        (args.differences, "--differences"))]
    values = _point_values(args)
    points = fs.point_rows(values)
    table = [{"model": key[0], "N": key[1], "Na": key[2], "mu": key[3], "kept": int(k),
              "status": str(s), "phi_stopped": float(p)}
             for key, v in values.items()
             for k, s, p in zip(v["kept"], v["status"], v["phi_stopped"])]
    fits = fs.fit_rows(values, args.bootstrap, args.seed)
    differences = fs.difference_rows(points, fits)
    for path, rows, columns in zip(outputs, (fits, points, table, differences),
                                   (fs.FIT_COLUMNS, fs.POINT_COLUMNS, PACKING_COLUMNS,
                                    fs.DIFFERENCE_COLUMNS)):
        io.write_rows(path, rows, columns)
    lost = sum(r["lost"] for r in points)
    wrote("finite-size", outputs, f"{len(points)} points, {len(table)} packings ({lost} "
          f"lost), {len(fits)} fits")
    if any(not math.isfinite(r["se"]) for r in fits):
        log("fricjam finite-size: some fits have no standard error (too few replicates)")
    return 0
