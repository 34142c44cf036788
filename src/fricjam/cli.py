"""The ``fricjam`` command line (also ``python -m fricjam``).

Verbs:

- ``pack``: make a batch of packings by the compressive quench and write them to one
  schema-v1 netCDF file (``fricjam.io``). Packing ``k`` of seed ``s`` uses the random stream
  ``numpy.random.default_rng(numpy.random.SeedSequence(s).spawn(count)[k])``, which does not
  depend on ``count``: ``--count 1`` reproduces the first packing of ``--count 3``.
- ``info``: print a summary of a dataset.
- ``slide``: the two-disk sliding test (``fricjam.slide``).
- ``validate``: rattlers and mechanical stability of a packing file (``fricjam.stability``).
- ``contacts``: contact statistics of a packing file and its stability file
  (``fricjam.contacts_stage``); the stability file must belong to the packing file.
- ``aggregate``: per-(model, N, Na) averages over contacts files (``fricjam.aggregate``).
- ``figure``: one of the paper's figures from aggregate files (``fricjam.plots``).

Bad input (an invalid argument, an output directory that cannot be written, a file that is
not a fricjam dataset) prints one line ``fricjam: error: <reason>`` to stderr and exits with
status 2, before anything is computed or written. Heavy modules (numba kernels, xarray) are
imported only inside the verb that needs them, so ``fricjam --help`` is fast; the options of
``pack`` mirror ``protocol.QuenchParameters``, so ``fricjam pack ...`` imports the protocol
to build its parser.
"""

from __future__ import annotations

import argparse
import math
import os
import shlex
import sys
import tempfile
import time

VERBS = ("pack", "info", "slide", "validate", "contacts", "aggregate", "figure")
FIGURES = ("fig2", "fig3", "fig4")
SMOOTH_MODELS = ("frictionless", "cs")
PAIRS = ("small-small", "small-large", "large-large")

# Help for the QuenchParameters fields; a field missing here still gets an option.
PROTOCOL_HELP = {
    "dphi": "initial step in packing fraction",
    "vtol": "energy-per-particle threshold V/N separating empty from jammed states",
    "window": "stop when vtol < V/N < window * vtol",
    "max_overlap": "and the mean overlap (box units) is below this",
    "start": "'contact': jump to just below the first touching density; 'zero': step from "
             "phi = dphi (identical packings)",
    "minimizer": "relaxation method; '' = model default (FIRE for ga/frictionless, damped "
                 "dynamics for cs)",
    "ftol": "relaxation converges when max |F| < ftol times the mean-energy force scale",
    "max_steps": "cap on the steps of one relaxation",
    "max_minimizations": "cap on the relaxations of one packing",
    "max_force_evaluations": "cap on the force evaluations of one packing",
    "dt_max": "FIRE largest time step (in units of the smallest contact distance)",
    "dt_start": "FIRE initial time step (same units)",
    "damping": "damped-dynamics damping coefficient",
    "dt_damped": "damped-dynamics time step (same units)",
    "skin": "neighbour-list skin in units of the smallest outer radius",
    "kt_ratio": "CS tangential to normal stiffness ratio k_t/k_n",
    "large_asperities": "GA asperities on large disks: 'similar' = round(1.4 Na), "
                        "'same_count' = Na",
}


class CLIError(Exception):
    """Bad input: reported as one line ``fricjam: error: ...`` with exit status 2."""


class Unavailable(Exception):
    """A verb whose module is missing from this installation: one line, exit status 1."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage block, no SystemExit from argparse
        raise CLIError(message)


def _version() -> str:
    from . import __version__

    return __version__


def _int(text: str) -> int:
    """An integer, also written as an integral float (``1e6``)."""
    try:
        return int(text)
    except ValueError:
        pass
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid int value: {text!r}") from None
    if not value.is_integer():
        raise argparse.ArgumentTypeError(f"invalid int value: {text!r}")
    return int(value)


def _option(name: str) -> str:
    return "--" + name.replace("_", "-")


# --------------------------------------------------------------------------- parser


def build_parser(verb: str | None = None) -> argparse.ArgumentParser:
    """The argument parser. The ``pack`` options are built only when ``verb == 'pack'``
    (they need the protocol module, which loads numba)."""
    parser = _Parser(prog="fricjam",
                     description="Static packings of frictional disks (GA asperity model, "
                                 "Cundall-Strack, frictionless) at jamming onset.")
    parser.add_argument("--version", action="version", version=f"fricjam {_version()}")
    verbs = parser.add_subparsers(dest="verb", metavar="VERB", required=True,
                                  parser_class=_Parser)

    pack = verbs.add_parser("pack", help="make packings by a compressive quench",
                            description="Make COUNT packings of one (model, N, Na, mu, seed) "
                                        "point and write them to one netCDF file.")
    if verb == "pack":
        _add_pack_arguments(pack)
    pack.set_defaults(func=_pack)

    info = verbs.add_parser("info", help="print a dataset summary",
                            description="Print the attributes, status counts and packing "
                                        "fraction statistics of a fricjam dataset.")
    info.add_argument("file", metavar="FILE", help="a fricjam netCDF dataset")
    info.set_defaults(func=_info)

    slide = verbs.add_parser("slide", help="two-disk sliding test: largest |f_t/f_n|",
                             description="Slide one disk over another at fixed normal "
                                         "overlap and report the largest |f_t/f_n|.")
    slide.add_argument("--model", required=True, choices=("ga", "cs"))
    slide.add_argument("--mu", required=True, type=float,
                       help="mu_eff (ga) or Coulomb coefficient (cs)")
    slide.add_argument("--Na", type=_int, default=None,
                       help="asperities on a small disk (ga; 0 or omitted for cs)")
    slide.add_argument("--pair", choices=PAIRS, default="small-small",
                       help="pair type (default: %(default)s)")
    slide.add_argument("--overlap", type=float, default=1e-6,
                       help="normal overlap relative to sigma_ij (default: %(default)g)")
    slide.add_argument("--n-points", type=_int, default=400,
                       help="points on the sliding curve (default: %(default)s)")
    slide.add_argument("--large-asperities", choices=("similar", "same_count"),
                       default="similar", help="GA asperity convention (default: %(default)s)")
    slide.add_argument("-o", "--output", metavar="CSV", default=None,
                       help="also write the curve (u_t, ratio) as CSV")
    slide.set_defaults(func=_slide)

    validate = verbs.add_parser(
        "validate", help="rattlers and mechanical stability of packings",
        description="Find the rattlers of every packing and test mechanical stability: "
                    "dynamical-matrix eigenvalues (ga, frictionless; stable with exactly "
                    "3N'-2 or 2N'-2 positive modes) or force and torque balance (cs).")
    validate.add_argument("packings", metavar="PACKINGS", help="a packing file (fricjam pack)")
    validate.add_argument("--rattler-rule", choices=("constraints", "paper"),
                          default="constraints",
                          help="rattler rule: iterated constraint counting or the paper's "
                               "literal rule (default: %(default)s)")
    validate.add_argument("--eigen-tolerance", type=float, default=1e-12,
                          help="a mode is positive when its eigenvalue exceeds this times the "
                               "largest eigenvalue, in (0, 1) (default: %(default)g)")
    validate.add_argument("-o", "--output", required=True, metavar="FILE",
                          help="stability netCDF file to write (parent directories are "
                               "created)")
    validate.set_defaults(func=_validate)

    contacts = verbs.add_parser(
        "contacts", help="contact statistics and mobilization of packings",
        description="Per-packing contact numbers, contact classes and mobilization, and the "
                    "flat table of contacts between non-rattlers.")
    contacts.add_argument("packings", metavar="PACKINGS", help="a packing file (fricjam pack)")
    contacts.add_argument("stability", metavar="STABILITY",
                          help="its stability file (fricjam validate PACKINGS)")
    contacts.add_argument("--xi-split", type=float, default=0.5,
                          help="mobilization separating low (xi < split) from high contacts "
                               "(default: %(default)g)")
    contacts.add_argument("-o", "--output", required=True, metavar="FILE",
                          help="contacts netCDF file to write (parent directories are created)")
    contacts.set_defaults(func=_contacts)

    aggregate = verbs.add_parser(
        "aggregate", help="averages over contacts files of one (model, N, Na)",
        description="Average the contacts files of one (model, N, Na) over packings, by mu.")
    aggregate.add_argument("contacts", metavar="CONTACTS", nargs="+",
                           help="contacts files (fricjam contacts)")
    aggregate.add_argument("--xi-bins", type=_int, default=50,
                           help="bins of the mobilization distribution A(xi) in (0, 1], >= 1 "
                                "(default: %(default)s)")
    aggregate.add_argument("-o", "--output", required=True, metavar="FILE",
                           help="aggregate netCDF file to write (parent directories are "
                                "created)")
    aggregate.set_defaults(func=_aggregate)

    figure = verbs.add_parser("figure", help="draw one of the paper's figures",
                              description="Draw fig2, fig3 or fig4 from aggregate files.")
    figure.add_argument("name", metavar="FIGURE", choices=FIGURES,
                        help="one of " + ", ".join(FIGURES))
    figure.add_argument("aggregates", metavar="AGGREGATE", nargs="+",
                        help="aggregate files (fricjam aggregate)")
    figure.add_argument("-o", "--output", required=True, metavar="PDF",
                        help="figure file to write (parent directories are created)")
    figure.set_defaults(func=_figure)
    return parser


def _add_pack_arguments(pack: argparse.ArgumentParser) -> None:
    import dataclasses

    from .minimize import METHODS
    from .models import MODELS
    from .particles import LARGE_ASPERITY_CONVENTIONS
    from .protocol import STARTS, QuenchParameters

    pack.add_argument("--model", required=True, choices=MODELS)
    pack.add_argument("--N", required=True, type=_int, help="number of disks (even, >= 2)")
    pack.add_argument("--Na", type=_int, default=None,
                      help="asperities on a small disk (ga, >= 3); 0 or omitted otherwise")
    pack.add_argument("--mu", type=float, default=None,
                      help="mu_eff (ga) or Coulomb coefficient (cs), > 0; 0 or omitted for "
                           "frictionless")
    pack.add_argument("--seed", type=_int, default=0,
                      help="root seed, >= 0 (default: %(default)s)")
    pack.add_argument("--count", type=_int, default=1,
                      help="packings to make, >= 1 (default: %(default)s)")
    pack.add_argument("-o", "--output", required=True, metavar="FILE",
                      help="netCDF file to write (parent directories are created)")
    pack.add_argument("--threads", type=_int, default=None,
                      help="numba threads (default: $FRICJAM_THREADS or numba's default)")
    group = pack.add_argument_group("protocol parameters (fricjam.protocol.QuenchParameters)")
    choices = {"start": STARTS, "minimizer": ("",) + tuple(METHODS),
               "large_asperities": LARGE_ASPERITY_CONVENTIONS}
    for field in dataclasses.fields(QuenchParameters):
        default = field.default
        text = PROTOCOL_HELP.get(field.name, f"QuenchParameters.{field.name}")
        kwargs = {"dest": field.name, "default": default,
                  "help": f"{text} (default: {default!r})".replace("%", "%%")}
        if isinstance(default, bool):
            kwargs["action"] = argparse.BooleanOptionalAction
        else:
            kwargs["type"] = {int: _int, float: float, str: str}.get(type(default), str)
            if field.name in choices:
                kwargs["choices"] = choices[field.name]
        group.add_argument(_option(field.name), **kwargs)


# --------------------------------------------------------------------------- helpers


def _named(message: str, names: dict[str, str]) -> str:
    """Prefix ``argument --X:`` when a validation message starts with a parameter name."""
    first = message.split(" ", 1)[0]
    return f"argument {names[first]}: {message}" if first in names else message


def _check_output(path: str, option: str) -> str:
    """Fail unless ``path`` can be written; create its parent directories."""
    if os.path.isdir(path):
        raise CLIError(f"argument {option}: {path} is a directory")
    directory = os.path.dirname(os.path.abspath(path))
    probe = directory
    while not os.path.exists(probe):
        probe = os.path.dirname(probe)
    if not os.path.isdir(probe):
        raise CLIError(f"argument {option}: cannot create directory {directory}: {probe} is "
                       "not a directory")
    try:
        os.makedirs(directory, exist_ok=True)
    except OSError as err:
        raise CLIError(f"argument {option}: cannot create directory {directory}: "
                       f"{err.strerror or err}") from None
    try:
        with tempfile.NamedTemporaryFile(dir=directory, prefix=".fricjam-probe-"):
            pass
    except OSError as err:
        raise CLIError(f"argument {option}: cannot write to directory {directory}: "
                       f"{err.strerror or err}") from None
    return path


def _model_arguments(model: str, mu, na) -> tuple[float, int]:
    """Resolve ``mu`` and ``Na`` for a model (the smooth models have ``Na = 0``)."""
    if model in SMOOTH_MODELS and na not in (None, 0):
        raise CLIError(f"argument --Na: model {model} has no asperities: give 0 or omit it, "
                       f"got {na}")
    if model == "frictionless":
        if mu not in (None, 0.0):
            raise CLIError(f"argument --mu: model frictionless has no friction: give 0 or omit "
                           f"it, got {mu:g}")
        return 0.0, 0
    if mu is None:
        raise CLIError(f"argument --mu: required for model {model}")
    if not (math.isfinite(mu) and mu > 0):
        raise CLIError(f"argument --mu: must be a positive finite number, got {mu:g}")
    if model == "ga":
        if na is None:
            raise CLIError("argument --Na: required for model ga")
        if na < 3:
            raise CLIError(f"argument --Na: must be an integer >= 3, got {na}")
        return float(mu), int(na)
    return float(mu), 0


def _log(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def _duration(seconds: float) -> str:
    if seconds < 60:
        return f"{seconds:.2f}s"
    if seconds < 3600:
        return f"{seconds / 60:.1f}min"
    return f"{seconds / 3600:.2f}h"


# --------------------------------------------------------------------------- verbs


def _pack(args, argv) -> int:
    import dataclasses

    from .protocol import QuenchParameters, make_particles

    fields = [f.name for f in dataclasses.fields(QuenchParameters)]
    names = {"N": "--N", "Na": "--Na", "mu": "--mu", "model": "--model",
             "threads": "--threads", **{name: _option(name) for name in fields}}
    if args.count < 1:
        raise CLIError(f"argument --count: must be >= 1, got {args.count}")
    if args.seed < 0:
        raise CLIError(f"argument --seed: must be >= 0, got {args.seed}")
    if args.threads is not None and args.threads < 1:
        raise CLIError(f"argument --threads: must be >= 1, got {args.threads}")
    mu, na = _model_arguments(args.model, args.mu, args.Na)
    params = QuenchParameters(**{name: getattr(args, name) for name in fields})
    try:
        params.validate()
        make_particles(args.model, args.N, mu, na, params.large_asperities)
    except ValueError as err:
        raise CLIError(_named(str(err), names)) from None
    output = _check_output(args.output, "-o/--output")

    import numpy as np

    from . import io
    from ._numeric import set_threads
    from .protocol import quench

    try:
        set_threads(args.threads)
    except ValueError as err:  # also a bad $FRICJAM_THREADS
        source = "--threads" if args.threads is not None else "$FRICJAM_THREADS"
        raise CLIError(f"argument {source}: {err}") from None
    attrs = {"model": args.model, "N": args.N, "Na": na, "mu": mu, "seed": args.seed}
    if args.model == "ga":
        attrs.update(_measured_friction(mu, na, params.large_asperities))
    attrs["config_hash"] = io.config_hash({
        "model": args.model, "N": args.N, "Na": na, "mu": mu, "seed": args.seed,
        "count": args.count, "protocol": dataclasses.asdict(params)})

    streams = np.random.SeedSequence(args.seed).spawn(args.count)
    packings = []
    start = time.perf_counter()
    for k, stream in enumerate(streams):
        t0 = time.perf_counter()
        packing = quench(args.model, args.N, mu, na, np.random.default_rng(stream), params)
        packings.append(packing)
        now = time.perf_counter()
        eta = (now - start) / (k + 1) * (args.count - k - 1)
        _log(f"fricjam pack: {k + 1}/{args.count} {packing.status} phi={packing.phi:.6f} "
             f"time={_duration(now - t0)} ETA {_duration(eta)}")
    command = "fricjam " + shlex.join(argv)
    io.write_packings(output, packings, attrs, params=params, command=command)
    ok = sum(p.status == "ok" for p in packings)
    _log(f"fricjam pack: wrote {output}: {len(packings)} packings, {ok} ok, "
         f"{_duration(time.perf_counter() - start)}")
    return 0


def _import_slide():
    import importlib

    return importlib.import_module("fricjam.slide")


def _measured_friction(mu: float, na: int, large_asperities: str) -> dict:
    """Per-pair-type effective friction from the two-disk sliding test, as attributes."""
    overlap = 1e-6
    try:
        slide = _import_slide()
    except ModuleNotFoundError as err:
        if err.name != "fricjam.slide":
            raise
        _log("fricjam pack: fricjam.slide is not available: measured effective friction "
             "not stored")
        return {}
    measured = slide.measured_effective_friction(mu, na, overlap=overlap,
                                                 large_asperities=large_asperities)
    return {"measured_mu_eff": {pair: float(value) for pair, value in measured.items()},
            "measured_mu_eff_overlap": overlap}


def _read_dataset(path: str, label: str):
    """Read a fricjam dataset or fail with a one-line reason naming the argument ``label``."""
    if not os.path.isfile(path):
        raise CLIError(f"argument {label}: no such file: {path}")
    from . import io

    try:
        return io.read_packings(path)
    except io.SchemaError as err:
        raise CLIError(f"argument {label}: {err}") from None


def _info(args, argv) -> int:
    path = args.file
    import numpy as np

    from . import io

    ds = _read_dataset(path, "FILE")
    a = ds.attrs
    mu = a.get("mu")
    lines = [f"{path}: fricjam schema {a.get('fricjam_schema')}, written by fricjam "
             f"{a.get('fricjam_version', '?')}, stage {a.get('stage', 'packings')}",
             f"model {a.get('model')}, N {a.get('N')}, Na {a.get('Na')}"
             + (f", mu {mu:g}" if isinstance(mu, (int, float, np.number)) else "")
             + f", seed {a.get('seed', '-')}, " + ", ".join(f"{k} {v}" for k, v in ds.sizes.items()),
             "attributes:"]
    for key, value in a.items():
        text = str(value).replace("\n", "\n    ")
        lines.append(f"  {key} = {text}")
    if "status" in ds:
        lines.append("status counts:")
        names = io.status_names(ds)
        meanings = str(ds["status"].attrs["flag_meanings"]).split()
        for name in meanings + sorted(set(names) - set(meanings)):
            lines.append(f"  {name:<24}{int(np.sum(names == name))}")
    if "phi" in ds and "status" in ds and ds["phi"].dims == ("packing",):
        def stats(label, values):
            if values.size == 0:
                return f"{label}: no packings"
            std = f"{np.std(values, ddof=1):.6g}" if values.size > 1 else "n/a"
            return f"{label}: mean {np.mean(values):.6g}, std {std} ({values.size} packings)"

        phi = ds["phi"].values.astype(float)
        lines.append(stats("phi (all)", phi))
        lines.append(stats("phi (status ok)", phi[io.status_names(ds) == "ok"]))
    dim = "packing" if "packing" in ds.sizes else "mu"
    lines.append(f"variables along {dim} (finite values):")
    for name, var in ds.data_vars.items():
        if var.dims != (dim,) or var.dtype.kind not in "biuf" or name == "status":
            continue
        values = np.asarray(var.values, dtype=float)
        finite = values[np.isfinite(values)]
        if finite.size == 0:
            lines.append(f"  {name:<32} no finite values")
            continue
        std = f"{np.std(finite, ddof=1):.6g}" if finite.size > 1 else "n/a"
        lines.append(f"  {name:<32} mean {np.mean(finite):.6g}, std {std}, "
                     f"min {np.min(finite):.6g}, max {np.max(finite):.6g} ({finite.size})")
    if "wall_time_s" in ds:
        lines.append(f"wall time: total {_duration(float(np.sum(ds['wall_time_s'].values)))}")
    print("\n".join(lines))
    return 0


def _slide(args, argv) -> int:
    if not (math.isfinite(args.mu) and args.mu > 0):
        raise CLIError(f"argument --mu: must be a positive finite number, got {args.mu:g}")
    if args.model == "ga":
        if args.Na is None:
            raise CLIError("argument --Na: required for model ga")
        if args.Na < 3:
            raise CLIError(f"argument --Na: must be an integer >= 3, got {args.Na}")
        na = args.Na
    else:
        if args.Na not in (None, 0):
            raise CLIError(f"argument --Na: model cs has no asperities: give 0 or omit it, "
                           f"got {args.Na}")
        na = 0
    if not (math.isfinite(args.overlap) and args.overlap > 0):
        raise CLIError(f"argument --overlap: must be a positive finite number, got "
                       f"{args.overlap:g}")
    if args.n_points < 2:
        raise CLIError(f"argument --n-points: must be >= 2, got {args.n_points}")
    if args.output is not None:
        _check_output(args.output, "-o/--output")

    import numpy as np

    try:
        slide = _import_slide()
    except ModuleNotFoundError as err:
        if err.name != "fricjam.slide":
            raise
        raise Unavailable("the slide verb needs the module fricjam.slide, which this "
                           "installation lacks") from None
    curve = slide.sliding_curve(args.model, args.pair, args.mu, na, args.overlap,
                                n_points=args.n_points, large_asperities=args.large_asperities)
    u_t = np.asarray(curve["u_t"], dtype=float)
    ratio = np.asarray(curve["ratio"], dtype=float)
    largest = float(np.nanmax(np.abs(ratio))) if ratio.size else math.nan
    name = "mu_eff" if args.model == "ga" else "mu"
    extra = f", Na {na}, {args.large_asperities}" if args.model == "ga" else ""
    print(f"max |f_t/f_n| = {largest:.6g} ({args.model} {args.pair}, {name} {args.mu:g}"
          f"{extra}, overlap {args.overlap:g}, {ratio.size} points)")
    if args.output is not None:
        _write_csv(args.output, u_t, ratio)
    return 0


def _write_csv(path: str, u_t, ratio) -> None:
    """Write ``u_t,ratio`` rows atomically."""
    from .io import atomic_write

    def write(tmp):
        with open(tmp, "w") as handle:
            handle.write("u_t,ratio\n")
            for u, r in zip(u_t, ratio):
                handle.write(f"{float(u)!r},{float(r)!r}\n")

    atomic_write(path, write)


def _stage_of(ds) -> str:
    return str(ds.attrs.get("stage", "packing") or "packing")


def _read_stage_file(path: str, label: str, stage: str):
    """Read a fricjam dataset of a given ``stage`` or fail naming the argument ``label``."""
    ds = _read_dataset(path, label)
    found = _stage_of(ds)
    if found != stage:
        raise CLIError(f"argument {label}: {path} is a {found} file, not a {stage} file")
    return ds


def _validate(args, argv) -> int:
    tol = args.eigen_tolerance
    if not (math.isfinite(tol) and 0 < tol < 1):
        raise CLIError(f"argument --eigen-tolerance: must lie in (0, 1), got {tol:g}")
    packings = _read_stage_file(args.packings, "PACKINGS", "packing")
    output = _check_output(args.output, "-o/--output")

    from . import io
    from .stability import validate_packings

    start = time.perf_counter()
    ds = validate_packings(packings, rattler_rule=args.rattler_rule, eigen_tolerance=tol,
                           command="fricjam " + shlex.join(argv))
    io.write_dataset(output, ds)
    names = io.status_names(ds)
    ok = int((names == "ok").sum())
    stable = int(ds["mechanically_stable"].values.sum())
    _log(f"fricjam validate: wrote {output}: {ds.sizes['packing']} packings, {ok} ok, "
         f"{stable} mechanically stable, {_duration(time.perf_counter() - start)}")
    return 0


def _contacts(args, argv) -> int:
    xi_split = args.xi_split
    if not (math.isfinite(xi_split) and xi_split > 0):
        raise CLIError(f"argument --xi-split: must be a positive finite number, got "
                       f"{xi_split:g}")
    packings = _read_stage_file(args.packings, "PACKINGS", "packing")
    stability = _read_stage_file(args.stability, "STABILITY", "stability")

    from . import io
    from .contacts_stage import contact_dataset, stability_mismatch

    why = stability_mismatch(packings, stability)
    if why is not None:
        raise CLIError(f"argument STABILITY: {args.stability} does not belong to "
                       f"{args.packings}: {why}")
    output = _check_output(args.output, "-o/--output")
    start = time.perf_counter()
    try:
        ds = contact_dataset(packings, stability, xi_split=xi_split,
                             command="fricjam " + shlex.join(argv))
    except ValueError as err:  # rattlers disagree: a stale or foreign stability file
        raise CLIError(f"argument STABILITY: {err}") from None
    io.write_dataset(output, ds)
    _log(f"fricjam contacts: wrote {output}: {ds.sizes['packing']} packings, "
         f"{ds.sizes['contact']} contacts, {_duration(time.perf_counter() - start)}")
    return 0


def _import_stage(module: str, verb: str):
    import importlib

    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as err:
        if err.name != module:
            raise
        raise Unavailable(f"the {verb} verb needs the module {module}, which this "
                          "installation lacks") from None


def _aggregate(args, argv) -> int:
    if args.xi_bins < 1:
        raise CLIError(f"argument --xi-bins: must be >= 1, got {args.xi_bins}")
    datasets = [_read_stage_file(path, "CONTACTS", "contacts") for path in args.contacts]
    output = _check_output(args.output, "-o/--output")
    module = _import_stage("fricjam.aggregate", "aggregate")
    from . import io

    try:
        ds = module.aggregate(datasets, xi_bins=args.xi_bins)
    except ValueError as err:  # inputs that do not go together (model, N, Na, ...)
        raise CLIError(f"argument CONTACTS: {err}") from None
    io.write_dataset(output, ds)
    _log(f"fricjam aggregate: wrote {output} from {len(datasets)} contacts files")
    return 0


def _read_aggregate(path: str):
    ds = _read_dataset(path, "AGGREGATE")
    if _stage_of(ds) != "aggregate" or "mu" not in ds.dims:
        raise CLIError(f"argument AGGREGATE: {path} is not a fricjam aggregate file "
                       "(fricjam aggregate)")
    return ds


def _figure(args, argv) -> int:
    datasets = [_read_aggregate(path) for path in args.aggregates]
    output = _check_output(args.output, "-o/--output")
    module = _import_stage("fricjam.plots", "figure")
    try:
        module.make_figure(args.name, datasets, output)
    except ValueError as err:  # aggregates that cannot make this figure
        raise CLIError(f"argument AGGREGATE: {err}") from None
    _log(f"fricjam figure: wrote {output} from {len(datasets)} aggregate files")
    return 0


# --------------------------------------------------------------------------- entry


def _verb(argv) -> str | None:
    for arg in argv:
        if not arg.startswith("-"):
            return arg
    return None


def main(argv=None) -> int:
    """Run the command line; returns the exit status."""
    argv = sys.argv[1:] if argv is None else [str(a) for a in argv]
    try:
        parser = build_parser(_verb(argv))
        args = parser.parse_args(argv)
        return int(args.func(args, argv) or 0)
    except CLIError as err:
        message = " ".join(str(err).split())
        print(f"fricjam: error: {message}", file=sys.stderr)
        return 2
    except Unavailable as err:
        print(f"fricjam: error: {' '.join(str(err).split())}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("fricjam: error: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
