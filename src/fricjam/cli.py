"""The ``fricjam`` command line (also ``python -m fricjam``).

Verbs:

- ``pack``: make a batch of packings by the compressive quench and write them to one
  schema-v1 netCDF file (``fricjam.io``). Packing ``k`` of seed ``s`` uses the random stream
  ``numpy.random.default_rng(numpy.random.SeedSequence(s).spawn(count)[k])``, which does not
  depend on ``count``: ``--count 1`` reproduces the first packing of ``--count 3``.
- ``info``: print a summary of a dataset.
- ``slide``: the two-disk sliding test (``fricjam.slide``).
- ``validate``: rattlers and mechanical stability of a packing file (``fricjam.stages.validate``).
- ``contacts``: contact statistics of a packing file and its stability file
  (``fricjam.stages.contacts``); the stability file must belong to the packing file.
- ``modes``: vibrational modes of a packing file's stable packings
  (``fricjam.stages.modes``).
- ``response``: quasistatic response to compression and shear (``fricjam.stages.response``).
- ``aggregate``: per-(model, N, Na) averages over contacts files (``fricjam.stages.aggregate``), or
  over modes and response files (``fricjam.stages.aggregate_modes``).
- ``twins``: the first seed whose CS and GA packings share one contact network
  (``fricjam.stages.twins``, Fig. 1).
- ``figure``: one of the paper's figures (``fricjam.plots``): fig2-4 from aggregate files,
  fig5 and fig5_cs from vibrations aggregates, fig1 from packing and contacts files of cs
  and ga and the CSV curves of ``slide``.
- ``speed-accuracy``: errors of protocol settings against a reference setting, and their
  chart (``fricjam.stages.speed_accuracy``).
- ``claims``: the paper's headline claims measured on a study's aggregate files, as a CSV
  table (and an HTML one for the report), or a claims CSV as Markdown (``fricjam.stages.claims``).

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

VERBS = ("pack", "info", "slide", "validate", "contacts", "modes", "response", "aggregate",
         "twins", "figure", "speed-accuracy", "claims")
RESPONSE_OPTIONS = (
    ("dphi0", float, "compression of the reference state"),
    ("total", float, "total compression (in phi) and shear strain"),
    ("steps", int, "relaxed increments of each perturbation"),
    ("ftol", float, "relaxation tolerance, relative to the mean-energy force scale"),
    ("max_steps", int, "cap on the steps of one relaxation"),
)
FIGURES = ("fig1", "fig2", "fig3", "fig4", "fig5", "fig5_cs", "fig3_measured")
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
    "search": "after the first overshoot: 'bisection' (halve dphi at each change of "
              "direction) or 'secant' (root of sqrt(V/N) linear in phi, bisection safeguard)",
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
    "asperity_skin": "GA asperity-level neighbour-list skin in units of R max(1, a/R)**0.4 "
                     "of the smallest disk (capped at the pair skin); 0 searches asperity "
                     "windows at every force evaluation (the engine before the list; the "
                     "same forces to rounding)",
    "projective": "damped dynamics: longest projective step along a steady drift, in time "
                  "steps; 0 integrates every step explicitly",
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
    _add_packings_and_stability(contacts)
    contacts.add_argument("--xi-split", type=float, default=0.5,
                          help="mobilization separating low (xi < split) from high contacts "
                               "(default: %(default)g)")
    contacts.add_argument("-o", "--output", required=True, metavar="FILE",
                          help="contacts netCDF file to write (parent directories are created)")
    contacts.set_defaults(func=_contacts)

    modes = verbs.add_parser(
        "modes", help="vibrational modes of packings",
        description="Eigenmodes of the dynamical matrix (ga, frictionless) or of the "
                    "symmetric stiffness matrix (cs) of every stable packing's non-rattlers: "
                    "frequencies, eigenvectors, translational and rotational content, "
                    "participation ratios, Q_opt.")
    _add_packings_and_stability(modes)
    modes.add_argument("-o", "--output", required=True, metavar="FILE",
                       help="modes netCDF file to write (parent directories are created)")
    modes.set_defaults(func=_modes)

    response = verbs.add_parser(
        "response", help="quasistatic response to compression and shear",
        description="From each stable packing compressed by DPHI0 and relaxed, compress "
                    "isotropically and shear (Lees-Edwards) by TOTAL in STEPS relaxed "
                    "increments; overlaps of the deformation with the reference modes "
                    "(ga, frictionless).")
    _add_packings_and_stability(response)
    for name, kind, text in RESPONSE_OPTIONS:
        response.add_argument(_option(name), type=kind, default=None,
                              help=f"{text} (default: fricjam.stages.response.ResponseParameters)")
    response.add_argument("-o", "--output", required=True, metavar="FILE",
                          help="response netCDF file to write (parent directories are "
                               "created)")
    response.set_defaults(func=_response)

    aggregate = verbs.add_parser(
        "aggregate", help="averages over the files of one (model, N, Na)",
        description="Average the contacts files of one (model, N, Na) over packings, by mu; "
                    "or its modes files, with response files where there are some "
                    "(D(omega), mode character, Otilde, the low-frequency peak).")
    aggregate.add_argument("contacts", metavar="INPUT", nargs="+",
                           help="contacts files (fricjam contacts), or modes files (fricjam "
                                "modes) and response files (fricjam response)")
    aggregate.add_argument("--xi-bins", type=_int, default=50,
                           help="contacts: bins of the mobilization distribution A(xi) in "
                                "(0, 1], >= 1 (default: %(default)s)")
    aggregate.add_argument("--omega-min", type=float, default=1e-4,
                           help="modes: lowest frequency bin edge (default: %(default)g)")
    aggregate.add_argument("--omega-max", type=float, default=1e2,
                           help="modes: highest frequency bin edge (default: %(default)g)")
    aggregate.add_argument("--omega-bins", type=_int, default=60,
                           help="modes: logarithmic frequency bins (default: %(default)s)")
    aggregate.add_argument("-o", "--output", required=True, metavar="FILE",
                           help="aggregate netCDF file to write (parent directories are "
                                "created)")
    aggregate.set_defaults(func=_aggregate)

    figure = verbs.add_parser("figure", help="draw one of the paper's figures",
                              description="Draw one of the paper's figures: fig2, fig3, fig4 "
                                          "from aggregate files; fig1 from the packing and "
                                          "contacts files of cs and ga made from the same "
                                          "seeds (it draws the first twin, fricjam.stages.twins).")
    figure.add_argument("name", metavar="FIGURE", choices=FIGURES,
                        help="one of " + ", ".join(FIGURES))
    figure.add_argument("aggregates", metavar="INPUT", nargs="+",
                        help="aggregate files (fricjam aggregate); fig1: packing files "
                             "(fricjam pack) and their contacts files (fricjam contacts)")
    figure.add_argument("--slide", metavar="MODEL=CSV", action="append", default=[],
                        help="fig1: sliding curve of model cs or ga (fricjam slide -o CSV); "
                             "repeat for both")
    figure.add_argument("--max-rattlers", type=_int, default=None,
                        help="fig1: a twin has at most this many rattlers in each model, "
                             ">= 0 (default: no limit)")
    figure.add_argument("-o", "--output", required=True, metavar="PDF",
                        help="figure file to write (parent directories are created)")
    figure.set_defaults(func=_figure)
    _add_speed_accuracy_parser(verbs)
    _add_twins_parser(verbs, verb)
    _add_claims_parser(verbs)
    return parser


def _add_claims_parser(verbs) -> None:
    claims = verbs.add_parser(
        "claims", help="the paper's claims measured on aggregate files",
        description="One row per checkable statement of the paper's headline results "
                    "(docs/model.md#headline-claims): the measured value, its standard error, the packings and "
                    "points used and a verdict (agrees, disagrees, not resolved; "
                    "fricjam.stages.claims). Or, with --markdown, print a claims CSV as a Markdown "
                    "table.")
    claims.add_argument("inputs", metavar="INPUT", nargs="*",
                        help="aggregate files (fricjam aggregate, contacts and modes) and "
                             "optionally the two Fig. 1 twin contacts files")
    claims.add_argument("--main-N", type=_int, default=None,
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
    claims.set_defaults(func=_claims)


def _claims(args, argv) -> int:
    from .stages import claims

    if args.markdown is not None:
        if args.inputs or args.output or args.html_output:
            raise CLIError("argument --markdown: takes no INPUT, -o or --html-output")
        if not os.path.isfile(args.markdown):
            raise CLIError(f"argument --markdown: no such file: {args.markdown}")
        try:
            rows = claims.read_csv(args.markdown)
        except ValueError as err:
            raise CLIError(f"argument --markdown: {err}") from None
        if args.select:
            rows = [r for r in rows if any(text in r["claim"] for text in args.select)]
            if not rows:
                raise CLIError(f"argument --select: no claim contains {' or '.join(args.select)}")
        print(claims.to_markdown(rows), end="")
        return 0
    if args.select:
        raise CLIError("argument --select: only with --markdown")
    if not args.inputs:
        raise CLIError("argument INPUT: give aggregate files (or --markdown CSV)")
    if args.output is None:
        raise CLIError("argument -o/--output: required with INPUT")
    if args.main_N is not None and args.main_N < 2:
        raise CLIError(f"argument --main-N: must be >= 2, got {args.main_N}")
    datasets = [_read_dataset(path, "INPUT") for path in args.inputs]
    outputs = [_check_output(args.output, "-o/--output")]
    if args.html_output:
        outputs.append(_check_output(args.html_output, "--html-output"))
    from .io import write_text

    try:
        rows = claims.claim_rows(datasets, main_n=args.main_N, study=args.study)
    except ValueError as err:
        raise CLIError(f"argument INPUT: {err}") from None
    for path, text in zip(outputs, (claims.to_csv(rows), claims.to_html(rows))):
        write_text(path, text)
    counts = ", ".join(f"{sum(r['verdict'] == v for r in rows)} {v}" for v in claims.VERDICTS)
    _log(f"fricjam claims: wrote {' and '.join(outputs)}: {len(rows)} claims, {counts}")
    return 0


def _add_packings_and_stability(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("packings", metavar="PACKINGS", help="a packing file (fricjam pack)")
    parser.add_argument("stability", metavar="STABILITY",
                        help="its stability file (fricjam validate PACKINGS)")


def _add_pack_arguments(pack: argparse.ArgumentParser) -> None:
    from .models import MODELS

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
    _add_protocol_arguments(pack)


def _add_protocol_arguments(parser: argparse.ArgumentParser) -> None:
    """One option per ``protocol.QuenchParameters`` field (``pack``, ``twins``)."""
    import dataclasses

    from .minimize import METHODS
    from .particles import LARGE_ASPERITY_CONVENTIONS
    from .protocol import SEARCHES, STARTS, QuenchParameters

    group = parser.add_argument_group("protocol parameters "
                                      "(fricjam.protocol.QuenchParameters)")
    choices = {"start": STARTS, "search": SEARCHES, "minimizer": ("",) + tuple(METHODS),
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

    from . import io
    from ._numeric import set_threads
    from .progress import Progress
    from .stages.pack import pack_batch

    try:
        set_threads(args.threads)
    except ValueError as err:  # also a bad $FRICJAM_THREADS
        source = "--threads" if args.threads is not None else "$FRICJAM_THREADS"
        raise CLIError(f"argument {source}: {err}") from None
    start = time.perf_counter()
    with Progress(args.count, "fricjam pack") as progress:
        ds = pack_batch(args.model, args.N, mu, na, args.seed, args.count, params,
                        command="fricjam " + shlex.join(argv),
                        progress=lambda packing, seconds: progress.update(
                            note=f"{packing.status} phi={packing.phi:.6f} "
                                 f"time={_duration(seconds)}"))
    io.write_dataset(output, ds)
    ok = int((io.status_names(ds) == "ok").sum())
    _log(f"fricjam pack: wrote {output}: {ds.sizes['packing']} packings, {ok} ok, "
         f"{_duration(time.perf_counter() - start)}")
    return 0


def _import_slide():
    import importlib

    return importlib.import_module("fricjam.slide")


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
    from .stages.validate import validate_packings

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


def _read_packings_and_stability(args):
    """The PACKINGS and STABILITY datasets of ``args``, checked to belong together."""
    packings = _read_stage_file(args.packings, "PACKINGS", "packing")
    stability = _read_stage_file(args.stability, "STABILITY", "stability")
    from .stages._common import stability_mismatch

    why = stability_mismatch(packings, stability)
    if why is not None:
        raise CLIError(f"argument STABILITY: {args.stability} does not belong to "
                       f"{args.packings}: {why}")
    return packings, stability


def _contacts(args, argv) -> int:
    xi_split = args.xi_split
    if not (math.isfinite(xi_split) and xi_split > 0):
        raise CLIError(f"argument --xi-split: must be a positive finite number, got "
                       f"{xi_split:g}")
    packings, stability = _read_packings_and_stability(args)

    from . import io
    from .stages.contacts import contact_dataset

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


def _modes(args, argv) -> int:
    packings, stability = _read_packings_and_stability(args)
    output = _check_output(args.output, "-o/--output")
    module = _import_stage("fricjam.stages.modes", "modes")
    from . import io
    from .progress import Progress

    count = packings.sizes["packing"]
    try:
        with Progress(count, "fricjam modes") as progress:
            ds = module.mode_dataset(packings, stability, command="fricjam " + shlex.join(argv),
                                     progress=lambda k: progress.update())
    except ValueError as err:
        raise CLIError(f"argument STABILITY: {err}") from None
    io.write_dataset(output, ds)
    _log(f"fricjam modes: wrote {output}: {int(ds['analysed'].sum())} of {count} packings "
         f"analysed, {ds.sizes['mode']} modes")
    return 0


def _response(args, argv) -> int:
    import dataclasses

    packings, stability = _read_packings_and_stability(args)
    output = _check_output(args.output, "-o/--output")
    module = _import_stage("fricjam.stages.response", "response")
    from . import io
    from .progress import Progress

    given = {name: getattr(args, name) for name, _, _ in RESPONSE_OPTIONS
             if getattr(args, name) is not None}
    params = dataclasses.replace(module.ResponseParameters(), **given)
    try:
        params.validate()
    except ValueError as err:
        raise CLIError(f"argument {_option(str(err).split()[0])}: {err}") from None
    if str(packings.attrs.get("model")) == "cs":
        raise CLIError("argument PACKINGS: the response stage supports ga and frictionless "
                       "packings, not cs")
    count = packings.sizes["packing"]
    try:
        with Progress(count, "fricjam response") as progress:
            ds = module.response_dataset(packings, stability, params,
                                         command="fricjam " + shlex.join(argv),
                                         progress=lambda k: progress.update())
    except ValueError as err:
        raise CLIError(f"argument STABILITY: {err}") from None
    io.write_dataset(output, ds)
    names = module.RESPONSE_STATUSES
    counts = ", ".join(f"{int((ds['response_status'].values == v).sum())} {name}"
                       for v, name in enumerate(names))
    _log(f"fricjam response: wrote {output}: {counts}")
    return 0


def _aggregate(args, argv) -> int:
    if args.xi_bins < 1:
        raise CLIError(f"argument --xi-bins: must be >= 1, got {args.xi_bins}")
    datasets = [_read_dataset(path, "INPUT") for path in args.contacts]
    stages = {_stage_of(ds) for ds in datasets}
    if stages <= {"modes", "response"}:
        return _aggregate_modes(args, datasets)
    datasets = [_read_stage_file(path, "INPUT", "contacts") for path in args.contacts]
    output = _check_output(args.output, "-o/--output")
    module = _import_stage("fricjam.stages.aggregate", "aggregate")
    from . import io

    try:
        ds = module.aggregate(datasets, xi_bins=args.xi_bins)
    except ValueError as err:  # inputs that do not go together (model, N, Na, ...)
        raise CLIError(f"argument INPUT: {err}") from None
    io.write_dataset(output, ds)
    _log(f"fricjam aggregate: wrote {output} from {len(datasets)} contacts files")
    return 0


def _aggregate_modes(args, datasets) -> int:
    output = _check_output(args.output, "-o/--output")
    module = _import_stage("fricjam.stages.aggregate_modes", "aggregate")
    from . import io

    try:
        edges = module.frequency_edges(args.omega_min, args.omega_max, args.omega_bins)
    except ValueError as err:
        raise CLIError(f"argument --omega-min/--omega-max/--omega-bins: {err}") from None
    modes = [ds for ds in datasets if _stage_of(ds) == "modes"]
    responses = [ds for ds in datasets if _stage_of(ds) == "response"]
    try:
        ds = module.aggregate_modes(modes, responses, edges)
    except ValueError as err:
        raise CLIError(f"argument INPUT: {err}") from None
    io.write_dataset(output, ds)
    _log(f"fricjam aggregate: wrote {output} from {len(modes)} modes and {len(responses)} "
         "response files")
    return 0


def _read_aggregate(path: str):
    ds = _read_dataset(path, "AGGREGATE")
    if _stage_of(ds) != "aggregate" or "mu" not in ds.dims:
        raise CLIError(f"argument AGGREGATE: {path} is not a fricjam aggregate file "
                       "(fricjam aggregate)")
    return ds


def _figure_options(args) -> dict:
    """The figure-specific options of ``args`` as keywords of ``make_figure``."""
    if args.name != "fig1":
        for option, value in (("--slide", args.slide), ("--max-rattlers", args.max_rattlers)):
            if value not in (None, []):
                raise CLIError(f"argument {option}: only fig1 takes it")
        return {}
    if args.max_rattlers is not None and args.max_rattlers < 0:
        raise CLIError(f"argument --max-rattlers: must be >= 0, got {args.max_rattlers}")
    from .plots.fig1 import read_curve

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


def _figure(args, argv) -> int:
    module = _import_stage("fricjam.plots", "figure")
    stages = module.INPUT_STAGES[args.name]
    options = _figure_options(args)
    if stages == ("aggregate",):
        label = "AGGREGATE"
        datasets = [_read_aggregate(path) for path in args.aggregates]
    else:
        label = "INPUT"
        datasets = [_read_dataset(path, label) for path in args.aggregates]
        for path, ds in zip(args.aggregates, datasets):
            if _stage_of(ds) not in stages:
                raise CLIError(f"argument INPUT: {path} is a {_stage_of(ds)} file; "
                               f"{args.name} reads {' and '.join(stages)} files")
    output = _check_output(args.output, "-o/--output")
    try:
        summary = module.make_figure(args.name, datasets, output, **options)
    except (ValueError, LookupError) as err:  # inputs that cannot make this figure
        raise CLIError(f"argument {label}: {err}") from None
    _log(f"fricjam figure: wrote {output} from {len(datasets)} files"
         + (f": {summary}" if summary else ""))
    return 0


def _add_speed_accuracy_parser(verbs) -> None:
    sa = verbs.add_parser(
        "speed-accuracy", help="speed against accuracy of protocol settings",
        description="compare: errors of packings made with several protocol settings "
                    "against a reference setting of the same seeds (fricjam.stages.speed_accuracy); "
                    "figure: CPU time against each error, Pareto front and defaults marked.")
    actions = sa.add_subparsers(dest="action", metavar="ACTION", required=True,
                                parser_class=_Parser)
    compare = actions.add_parser("compare", help="per-packing errors against the reference",
                                 description="Pair packings with the reference packings of "
                                             "the same (model, N, Na, mu, seed) and measure "
                                             "time and errors; prints a summary.")
    compare.add_argument("packings", metavar="SETTING=FILE", nargs="+",
                         help="a packing file (fricjam pack) and the setting that made it")
    compare.add_argument("--reference", default="reference",
                         help="the reference setting (default: %(default)s)")
    compare.add_argument("--rattler-rule", choices=("constraints", "paper"),
                         default="constraints", help="rattler rule (default: %(default)s)")
    compare.add_argument("-o", "--output", required=True, metavar="FILE",
                         help="comparison netCDF file to write")
    draw = actions.add_parser("figure", help="draw the speed-accuracy figure",
                              description="Draw CPU time against each error from a "
                                          "comparison file.")
    draw.add_argument("table", metavar="TABLE", help="comparison file (speed-accuracy compare)")
    draw.add_argument("--default", default="default",
                      help="the setting of the defaults, marked (default: %(default)s)")
    draw.add_argument("-o", "--output", required=True, metavar="PDF",
                      help="figure file to write (parent directories are created)")
    sa.set_defaults(func=_speed_accuracy)


def _speed_accuracy(args, argv) -> int:
    if args.action == "figure":
        if not os.path.isfile(args.table):
            raise CLIError(f"argument TABLE: no such file: {args.table}")
        from . import io

        table = io.read_packings(args.table)  # any fricjam dataset
        if _stage_of(table) != "speed_accuracy":
            raise CLIError(f"argument TABLE: {args.table} is a {_stage_of(table)} file, not a "
                           "speed-accuracy comparison file")
        output = _check_output(args.output, "-o/--output")
        from .plots.speed_accuracy import make_speed_accuracy_figure

        try:
            make_speed_accuracy_figure(table, output, default=args.default)
        except ValueError as err:
            raise CLIError(f"argument TABLE: {err}") from None
        _log(f"fricjam speed-accuracy: wrote {output}")
        return 0
    by_setting = {}
    for item in args.packings:
        setting, sep, path = item.partition("=")
        if not sep or not setting or not path:
            raise CLIError(f"argument SETTING=FILE: expected SETTING=FILE, got {item!r}")
        by_setting.setdefault(setting, []).append(
            _read_stage_file(path, "SETTING=FILE", "packing"))
    output = _check_output(args.output, "-o/--output")
    from . import io
    from .stages.speed_accuracy import compare_settings, format_summary, summarize

    try:
        table = compare_settings(by_setting, reference=args.reference,
                                 rattler_rule=args.rattler_rule)
    except ValueError as err:
        raise CLIError(f"argument SETTING=FILE: {err}") from None
    table.attrs.update({"fricjam_schema": io.SCHEMA_VERSION, "fricjam_version": _version(),
                        "history": io._history_line("fricjam " + shlex.join(argv))})
    io.write_dataset(output, table)
    print(format_summary(summarize(table, by=("model", "setting")), by=("model", "setting")))
    _log(f"fricjam speed-accuracy: wrote {output}: {table.sizes['record']} packings")
    return 0


# --------------------------------------------------------------------------- twins


def _add_twins_parser(verbs, verb) -> None:
    twins = verbs.add_parser(
        "twins", help="first CS and GA packings of one seed with one contact network",
        description="For root seeds SEED, SEED+1, ... make one CS and one GA packing each "
                    "(as fricjam pack --seed S --count 1: the same initial configuration), "
                    "validate them and compare their contacts; stop at the first twin: both "
                    "ok, mechanically stable, with the same contacting pairs among "
                    "non-rattlers (fricjam.stages.twins). Writes the two packing files of that "
                    "seed; exit status 1 when no seed holds a twin.")
    twins.add_argument("--N", type=_int, default=6, help="number of disks (default: 6)")
    twins.add_argument("--Na", type=_int, default=16,
                       help="asperities on a small GA disk, >= 3 (default: 16)")
    twins.add_argument("--mu", type=float, default=0.3,
                       help="GA mu_eff and CS mu, > 0 (default: 0.3)")
    twins.add_argument("--seed", type=_int, default=0, help="first root seed (default: 0)")
    twins.add_argument("--max-seeds", type=_int, default=100,
                       help="root seeds to try at most, >= 1 (default: 100)")
    twins.add_argument("--max-rattlers", type=_int, default=None,
                       help="a twin has at most this many rattlers in each model, >= 0 "
                            "(default: no limit)")
    twins.add_argument("--rattler-rule", choices=("constraints", "paper"),
                       default="constraints", help="as fricjam validate (default: "
                                                   "%(default)s)")
    twins.add_argument("--eigen-tolerance", type=float, default=1e-12,
                       help="as fricjam validate (default: %(default)g)")
    twins.add_argument("--cs-output", required=True, metavar="FILE",
                       help="CS packing file of the twin's seed")
    twins.add_argument("--ga-output", required=True, metavar="FILE",
                       help="GA packing file of the twin's seed")
    if verb == "twins":
        _add_protocol_arguments(twins)
    twins.set_defaults(func=_twins)


def _twins(args, argv) -> int:
    import dataclasses

    from .protocol import QuenchParameters, make_particles

    if args.seed < 0:
        raise CLIError(f"argument --seed: must be >= 0, got {args.seed}")
    if args.max_seeds < 1:
        raise CLIError(f"argument --max-seeds: must be >= 1, got {args.max_seeds}")
    if args.max_rattlers is not None and args.max_rattlers < 0:
        raise CLIError(f"argument --max-rattlers: must be >= 0, got {args.max_rattlers}")
    tol = args.eigen_tolerance
    if not (math.isfinite(tol) and 0 < tol < 1):
        raise CLIError(f"argument --eigen-tolerance: must lie in (0, 1), got {tol:g}")
    fields = [f.name for f in dataclasses.fields(QuenchParameters)]
    names = {"N": "--N", "Na": "--Na", "mu": "--mu", **{name: _option(name) for name in fields}}
    params = QuenchParameters(**{name: getattr(args, name) for name in fields})
    try:
        params.validate()
        make_particles("ga", args.N, args.mu, args.Na, params.large_asperities)
    except ValueError as err:
        raise CLIError(_named(str(err), names)) from None
    outputs = {"cs": _check_output(args.cs_output, "--cs-output"),
               "ga": _check_output(args.ga_output, "--ga-output")}
    if os.path.abspath(outputs["cs"]) == os.path.abspath(outputs["ga"]):
        raise CLIError("argument --ga-output: must differ from --cs-output")

    from .stages import twins

    start = time.perf_counter()

    def progress(cand):
        _log(f"fricjam twins: seed {cand.seed}: {cand.reason or 'twin'} (cs {cand.status['cs']}, "
             f"ga {cand.status['ga']}, {_duration(time.perf_counter() - start)})")

    seeds = range(args.seed, args.seed + args.max_seeds)
    try:
        twin, _, contacts = twins.search(
            seeds, args.N, args.Na, args.mu, params=params, rattler_rule=args.rattler_rule,
            eigen_tolerance=tol, max_rattlers=args.max_rattlers, output=outputs,
            progress=progress, command="fricjam " + shlex.join(argv))
    except LookupError as err:
        print(f"fricjam: error: {' '.join(str(err).split())}", file=sys.stderr)
        return 1
    cs, ga = (twins.packing_numbers(contacts[m], twin.packing) for m in ("cs", "ga"))
    _log(f"fricjam twins: wrote {outputs['cs']}, {outputs['ga']}: seed {twin.seed} after "
         f"{twin.searched} seeds in {_duration(time.perf_counter() - start)}; Npp {cs['n_pp']}, "
         f"Nr cs {cs['n_rattlers']} ga {ga['n_rattlers']}; phi_J cs {cs['phi']:.4f}, ga "
         f"{ga['phi']:.4f}; ga Ncaa {ga['n_caa']} (single {ga['n_single']}, double "
         f"{ga['n_double']}, triple {ga['n_triple']})")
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
