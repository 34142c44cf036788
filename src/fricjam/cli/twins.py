"""``fricjam twins``: the first seed whose CS and GA packings share one contact network."""

from __future__ import annotations

import os
import sys
import time

from ._common import (CLIError, add_eigen_tolerance, add_protocol_arguments, add_rattler_rule,
                      add_verb, at_least, check_output, command_line, duration, integer, log,
                      named, protocol_parameters, wrote)
from ..models import MAIN_NA
from .packing import POINT_OPTIONS


def add_parsers(verbs, verb) -> None:
    twins = add_verb(verbs, "twins",
                     "first CS and GA packings of one seed with one contact network", twins_verb)
    twins.add_argument("--N", type=integer, default=6, help="number of disks (default: 6)")
    twins.add_argument("--Na", type=integer, default=MAIN_NA,
                       help=f"asperities on a small GA disk, >= 3 (default: {MAIN_NA})")
    twins.add_argument("--mu", type=float, default=0.3,
                       help="GA mu_eff and CS mu, > 0 (default: 0.3)")
    twins.add_argument("--seed", type=at_least(0), default=0,
                       help="first root seed (default: 0)")
    twins.add_argument("--max-seeds", type=at_least(1), default=100,
                       help="root seeds to try at most, >= 1 (default: 100)")
    twins.add_argument("--max-rattlers", type=at_least(0), default=None,
                       help="a twin has at most this many rattlers in each model, >= 0 "
                            "(default: no limit)")
    add_rattler_rule(twins, "as fricjam validate")
    add_eigen_tolerance(twins, "as fricjam validate")
    twins.add_argument("--cs-output", required=True, metavar="FILE",
                       help="CS packing file of the twin's seed")
    twins.add_argument("--ga-output", required=True, metavar="FILE",
                       help="GA packing file of the twin's seed")
    if verb == "twins":  # the protocol options import the protocol (numba)
        add_protocol_arguments(twins)


def twins_verb(args, argv) -> int:
    """For root seeds SEED, SEED+1, ... make one CS and one GA packing each (as fricjam
    pack --seed S --count 1: the same initial configuration), validate them and compare
    their contacts; stop at the first twin: both ok, mechanically stable, with the same
    contacting pairs among non-rattlers (fricjam.stages.twins). Writes the two packing
    files of that seed; exit status 1 when no seed holds a twin."""
    from ..stages.pack import Point
    from ..stages.validate import StabilityParameters

    try:
        StabilityParameters(args.rattler_rule, args.eigen_tolerance).validate()
    except ValueError as err:
        raise named(err, ("rattler_rule", "eigen_tolerance")) from None
    params = protocol_parameters(args)
    try:
        Point("ga", args.N, args.mu, args.Na).resolved(params.ga_geometry)
    except ValueError as err:
        raise named(err, POINT_OPTIONS) from None
    outputs = {"cs": check_output(args.cs_output, "--cs-output"),
               "ga": check_output(args.ga_output, "--ga-output")}
    if os.path.abspath(outputs["cs"]) == os.path.abspath(outputs["ga"]):
        raise CLIError("argument --ga-output: must differ from --cs-output")

    from ..stages import twins

    start = time.perf_counter()

    def progress(cand):
        log(f"fricjam twins: seed {cand.seed}: {cand.reason or 'twin'} (cs "
            f"{cand.status['cs']}, ga {cand.status['ga']}, "
            f"{duration(time.perf_counter() - start)})")

    seeds = range(args.seed, args.seed + args.max_seeds)
    try:
        twin, _, contacts = twins.search(
            seeds, args.N, args.Na, args.mu, params=params, rattler_rule=args.rattler_rule,
            eigen_tolerance=args.eigen_tolerance, max_rattlers=args.max_rattlers,
            output=outputs, progress=progress, command=command_line(argv))
    except LookupError as err:
        print(f"fricjam: error: {' '.join(str(err).split())}", file=sys.stderr)
        return 1
    cs, ga = (twins.packing_numbers(contacts[m], twin.packing) for m in ("cs", "ga"))
    wrote("twins", [outputs["cs"], outputs["ga"]],
          f"seed {twin.seed} after {twin.searched} seeds in "
          f"{duration(time.perf_counter() - start)}; Npp {cs['n_pp']}, Nr cs "
          f"{cs['n_rattlers']} ga {ga['n_rattlers']}; phi_J cs {cs['phi']:.4f}, ga "
          f"{ga['phi']:.4f}; ga Ncaa {ga['n_caa']} (single {ga['n_single']}, double "
          f"{ga['n_double']}, triple {ga['n_triple']})")
    return 0
