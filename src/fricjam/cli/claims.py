"""``fricjam claims``: the paper's headline claims measured on a study's aggregates."""

from __future__ import annotations

import os

from ._common import (CLIError, add_verb, at_least, blamed, check_output, read_dataset,
                      report_text, wrote)


def add_parsers(verbs, verb) -> None:
    claims = add_verb(verbs, "claims", "the paper's claims measured on aggregate files",
                      claims_verb)
    claims.add_argument("inputs", metavar="INPUT", nargs="*",
                        help="aggregate files (fricjam aggregate, contacts and modes) and "
                             "optionally the two Fig. 1 twin contacts files")
    claims.add_argument("--main-N", type=at_least(2), default=None,
                        help="size of the main curves (figures.main_N; default: the largest "
                             "N of the inputs)")
    claims.add_argument("--study", default="",
                        help="description of the study, written in every row")
    claims.add_argument("-o", "--output", metavar="CSV", help="claims CSV file to write")
    claims.add_argument("--html-output", metavar="HTML", help="also write the table as HTML")
    claims.add_argument("--markdown", metavar="CSV",
                        help="print this claims CSV as a Markdown table (no INPUT)")
    claims.add_argument("--select", metavar="TEXT", action="append", default=[],
                        help="with --markdown: only the claims whose name contains TEXT "
                             "(repeat for several)")
    claims.add_argument("--catalogue", action="store_true",
                        help="print the catalogue of claims (what is tested, not the "
                             "verdicts) as a Markdown table (no INPUT)")
    claims.add_argument("--into", metavar="MD",
                        help="with --catalogue: put it between the markers "
                             "'<!-- claims:begin -->' and '<!-- claims:end -->' of a "
                             "Markdown file (docs/model.md)")
    add_results_parser(verbs)


def add_results_parser(verbs) -> None:
    results = add_verb(verbs, "results", "docs/results.md from a claims table and aggregates",
                       results_verb)
    results.add_argument("claims", metavar="CLAIMS", help="claims CSV (fricjam claims)")
    results.add_argument("aggregates", metavar="AGGREGATE", nargs="*",
                         help="aggregate files (fricjam aggregate) of the same run")
    results.add_argument("--source", default="",
                         help="one line naming the run (date, commit, machine)")
    results.add_argument("-o", "--output", required=True, metavar="MD",
                         help="Markdown file to write")


def results_verb(args, argv) -> int:
    """The results document (docs/results.md) of a run: its claims table and the main
    curves of its aggregate files, every number read from them (fricjam.stages.claims)."""
    from ..io import write_text
    from ..stages import claims

    rows = _read_claims(args.claims, "CLAIMS")
    datasets = [read_dataset(path, "AGGREGATE") for path in args.aggregates]
    output = check_output(args.output)
    write_text(output, claims.results_markdown(rows, datasets, args.source))
    wrote("results", output, f"{claims.summary(rows)}; {len(datasets)} aggregates")
    return 0


def _read_claims(path: str, label: str) -> list[dict]:
    """The rows of a claims CSV, or a ``CLIError`` naming the argument ``label``."""
    from ..stages import claims

    if not os.path.isfile(path):
        raise CLIError(f"argument {label}: no such file: {path}")
    with blamed(label):
        return claims.read_csv(path)


def _no_study(args, option: str) -> None:
    if args.inputs or args.output or args.html_output:
        raise CLIError(f"argument {option}: takes no INPUT, -o or --html-output")


def _markdown(args) -> int:
    from ..stages import claims

    _no_study(args, "--markdown")
    rows = _read_claims(args.markdown, "--markdown")
    if args.select:
        rows = [r for r in rows if any(text in r["claim"] for text in args.select)]
        if not rows:
            raise CLIError(f"argument --select: no claim contains {' or '.join(args.select)}")
    print(claims.to_markdown(rows), end="")
    return 0


def claims_verb(args, argv) -> int:
    """One row per checkable statement of the paper's headline results
    (docs/model.md#headline-claims): the measured value, its standard error, the
    packings and points used and a verdict (agrees, disagrees, not resolved;
    fricjam.stages.claims). Or, with --markdown, print a claims CSV as a Markdown table; with
    --catalogue, the catalogue of claims."""
    if args.catalogue:
        from ..stages.claims import catalogue_markdown

        _no_study(args, "--catalogue")
        if args.markdown is not None or args.select:
            raise CLIError("argument --catalogue: not with --markdown or --select")
        return report_text(catalogue_markdown(), None, args.into, "claims", "claims")
    if args.into is not None:
        raise CLIError("argument --into: only with --catalogue")
    if args.markdown is not None:
        return _markdown(args)
    if args.select:
        raise CLIError("argument --select: only with --markdown")
    if not args.inputs:
        raise CLIError("argument INPUT: give aggregate files (or --markdown CSV)")
    if args.output is None:
        raise CLIError("argument -o/--output: required with INPUT")
    datasets = [read_dataset(path, "INPUT") for path in args.inputs]
    outputs = [check_output(args.output)]
    if args.html_output:
        outputs.append(check_output(args.html_output, "--html-output"))
    from ..io import write_text
    from ..stages import claims

    with blamed("INPUT"):
        rows = claims.claim_rows(datasets, main_n=args.main_N, study=args.study)
    for path, text in zip(outputs, (claims.to_csv(rows), claims.to_html(rows))):
        write_text(path, text)
    wrote("claims", outputs, claims.summary(rows))
    return 0
