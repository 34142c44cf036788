"""``fricjam pack``, ``info`` and ``slide``."""

from __future__ import annotations

import math

from ._common import (CLIError, add_geometry_arguments, add_output, add_protocol_arguments,
                      add_verb, at_least, check_output, command_line, duration, geometry_of,
                      integer, named, protocol_parameters, read_dataset, write_stage)

PAIRS = ("small-small", "small-large", "large-large")
POINT_OPTIONS = {"N": "--N", "Na": "--Na", "mu": "--mu"}


def add_parsers(verbs, verb) -> None:
    pack = add_verb(verbs, "pack", "make packings by a compressive quench", pack_verb)
    if verb == "pack":  # the protocol options import the protocol (numba)
        _add_pack_arguments(pack)

    info = add_verb(verbs, "info", "print a dataset summary", info_verb)
    info.add_argument("file", metavar="FILE", help="a fricjam netCDF dataset")

    slide = add_verb(verbs, "slide", "two-disk sliding test: largest |f_t/f_n|", slide_verb)
    slide.add_argument("--model", required=True, choices=("ga", "cs"))
    slide.add_argument("--mu", required=True, type=float,
                       help="mu_eff (ga) or Coulomb coefficient (cs)")
    slide.add_argument("--Na", type=integer, default=None,
                       help="asperities on a small disk (ga; 0 or omitted for cs)")
    slide.add_argument("--pair", choices=PAIRS, default="small-small",
                       help="pair type (default: %(default)s)")
    slide.add_argument("--overlap", type=float, default=1e-6,
                       help="normal overlap relative to sigma_ij (default: %(default)g)")
    slide.add_argument("--n-points", type=at_least(2), default=400,
                       help="points on the sliding curve (default: %(default)s)")
    add_geometry_arguments(slide)
    slide.add_argument("-o", "--output", metavar="CSV", default=None,
                       help="also write the curve (u_t, ratio) as CSV")


def _add_pack_arguments(pack) -> None:
    from ..models import MODELS

    pack.add_argument("--model", required=True, choices=MODELS)
    pack.add_argument("--N", required=True, type=integer, help="number of disks (even, >= 2)")
    pack.add_argument("--Na", type=integer, default=None,
                      help="asperities on a small disk (ga, >= 3); 0 or omitted otherwise")
    pack.add_argument("--mu", type=float, default=None,
                      help="mu_eff (ga) or Coulomb coefficient (cs), > 0; 0 or omitted for "
                           "frictionless")
    pack.add_argument("--seed", type=at_least(0), default=0,
                      help="root seed, >= 0 (default: %(default)s)")
    pack.add_argument("--count", type=at_least(1), default=1,
                      help="packings to make, >= 1 (default: %(default)s)")
    add_output(pack)
    pack.add_argument("--threads", type=at_least(1), default=None,
                      help="numba threads (default: $FRICJAM_THREADS or numba's default)")
    add_protocol_arguments(pack)


def pack_verb(args, argv) -> int:
    """Make COUNT packings of one (model, N, Na, mu, seed) point and write them to one
    netCDF file."""
    from ..stages.pack import Point

    params = protocol_parameters(args)
    try:
        point = Point(args.model, args.N, args.mu, args.Na).resolved(params.ga_geometry)
    except ValueError as err:
        raise named(err, POINT_OPTIONS) from None
    output = check_output(args.output)

    from .. import io
    from .._numeric import set_threads
    from ..progress import Progress
    from ..stages.pack import pack_batch

    try:
        set_threads(args.threads)
    except ValueError as err:  # also a bad $FRICJAM_THREADS
        source = "--threads" if args.threads is not None else "$FRICJAM_THREADS"
        raise CLIError(f"argument {source}: {err}") from None
    def make():
        with Progress(args.count, "fricjam pack") as progress:
            return pack_batch(point.model, point.N, point.mu, point.Na, args.seed, args.count,
                              params, command=command_line(argv),
                              progress=lambda packing, seconds: progress.update(
                                  note=f"{packing.status} phi={packing.phi:.6f} "
                                       f"time={duration(seconds)}"))

    write_stage("pack", output, make, lambda ds: f"{ds.sizes['packing']} packings, "
                f"{int((io.status_names(ds) == 'ok').sum())} ok")
    return 0


def info_verb(args, argv) -> int:
    """Print the attributes, status counts and packing fraction statistics of a fricjam
    dataset."""
    from ..stages.info import describe

    print(describe(read_dataset(args.file, "FILE"), args.file))
    return 0


def slide_verb(args, argv) -> int:
    """Slide one disk over another at fixed normal overlap and report the largest
    |f_t/f_n|."""
    from ..stages.pack import friction_arguments

    try:
        mu, na = friction_arguments(args.model, args.mu, args.Na)
    except ValueError as err:
        raise named(err, POINT_OPTIONS) from None
    if not (math.isfinite(args.overlap) and args.overlap > 0):
        raise CLIError(f"argument --overlap: must be a positive finite number, got "
                       f"{args.overlap:g}")
    if args.output is not None:
        check_output(args.output)

    import numpy as np

    from ..io import write_text
    from ..models import get_model
    from ..slide import sliding_curve

    geometry = geometry_of(args)
    curve = sliding_curve(args.model, args.pair, mu, na, args.overlap,
                          n_points=args.n_points, geometry=geometry)
    u_t = np.asarray(curve["u_t"], dtype=float)
    ratio = np.asarray(curve["ratio"], dtype=float)
    largest = float(np.nanmax(np.abs(ratio))) if ratio.size else math.nan
    model = get_model(args.model)
    extra = (f", Na {na}, {geometry.large_asperities}, core {geometry.ga_core}, "
             f"{geometry.large_asperity_size}") if model.asperities else ""
    print(f"max |f_t/f_n| = {largest:.6g} ({args.model} {args.pair}, {model.friction} {mu:g}"
          f"{extra}, overlap {args.overlap:g}, {ratio.size} points)")
    if args.output is not None:
        rows = "".join(f"{float(u)!r},{float(r)!r}\n" for u, r in zip(u_t, ratio))
        write_text(args.output, "u_t,ratio\n" + rows)
    return 0
