"""What the verbs share: the one-line error, the parser class, option builders, checks of
output paths and readers of input datasets.

Checks of parameter values live with the parameters (``QuenchParameters.validate``,
``stages.pack.Point``, ``stages.validate.StabilityParameters``, ...); a verb calls them
before it reads or computes anything and reports a ``ValueError`` as one line naming the
option (``named``).
"""

from __future__ import annotations

import argparse
import contextlib
import inspect
import os
import shlex
import sys
import tempfile


class CLIError(Exception):
    """Bad input: reported as one line ``fricjam: error: ...`` with exit status 2."""


@contextlib.contextmanager
def blamed(label: str):
    """Turn a ``ValueError`` of the block (a stage refusing its inputs) into the one-line
    CLI error ``argument LABEL: message``."""
    try:
        yield
    except ValueError as err:
        raise CLIError(f"argument {label}: {err}") from None


class Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage block, no SystemExit from argparse
        raise CLIError(message)


def integer(text: str) -> int:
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


def at_least(minimum: int):
    """An argparse type: an ``integer`` no smaller than ``minimum``."""

    def parse(text: str) -> int:
        value = integer(text)
        if value < minimum:
            raise argparse.ArgumentTypeError(f"must be >= {minimum}, got {value}")
        return value

    return parse


def add_verb(verbs, name: str, summary: str, run):
    """The subparser of verb ``name``, which ``run(args, argv)`` carries out; its
    description in ``--help`` is ``run``'s docstring."""
    parser = verbs.add_parser(name, help=summary,
                              description=inspect.cleandoc(run.__doc__ or summary))
    parser.set_defaults(func=run)
    return parser


def add_actions(parser):
    """The sub-commands (``ACTION``) of a verb with several, such as ``speed-accuracy``."""
    return parser.add_subparsers(dest="action", metavar="ACTION", required=True,
                                 parser_class=Parser)


def option(name: str) -> str:
    """The option of a parameter name: ``eigen_tolerance`` -> ``--eigen-tolerance``."""
    return "--" + name.replace("_", "-")


def named(err: ValueError, names) -> CLIError:
    """A parameter check's ``ValueError`` as the ``CLIError`` ``argument --option: ...``
    when its message starts with one of ``names`` (parameter names, whose option is
    ``option(name)``, or a mapping of names to options); the bare message otherwise."""
    message = str(err)
    first = message.split(" ", 1)[0]
    options = names if isinstance(names, dict) else {name: option(name) for name in names}
    if first in options:
        return CLIError(f"argument {options[first]}: {message}")
    return CLIError(message)


def add_report_action(actions, summary: str, what: str, block: str, brief: str):
    """The ``report`` action of a side-study verb: prints ``what`` or, with ``--into``,
    puts it between the ``block`` markers of a Markdown file (``report_text``); also
    ``--brief`` (help ``brief``) and ``--source``."""
    parser = actions.add_parser(
        "report", help=summary,
        description=f"Print {what}; with --into, put it between the markers "
                    f"'<!-- {block}:begin -->' and '<!-- {block}:end -->' of a Markdown file.")
    parser.add_argument("--brief", action="store_true", help=brief)
    parser.add_argument("--into", metavar="MD", default=None,
                        help="Markdown file whose marked block is replaced")
    parser.add_argument("--source", default=None,
                        help="one line naming the run (date, commit, machine) written above "
                             "the summary")
    return parser


def report_text(text: str, source: str | None, into: str | None, block: str,
                verb: str) -> int:
    """A report action's end: ``text`` (under the ``source`` line, if any) printed, or
    put between the ``block`` markers of the Markdown file ``into``
    (``io.replace_block``)."""
    from ..io import replace_block

    if source:
        text = f"{source}\n\n{text}"
    if into is None:
        print(text)
        return 0
    try:
        replace_block(into, block, text)
    except (OSError, ValueError) as err:
        raise CLIError(f"argument --into: {err}") from None
    log(f"fricjam {verb}: updated {into}")
    return 0


def log(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def wrote(verb: str, outputs, summary: str = "") -> None:
    """Log ``fricjam VERB: wrote OUTPUTS: SUMMARY`` (``outputs``: a path or several)."""
    paths = outputs if isinstance(outputs, str) else " and ".join(outputs)
    log(f"fricjam {verb}: wrote {paths}" + (f": {summary}" if summary else ""))


def write_stage(verb: str, output, make, describe=None, blame: str | None = None,
                write=None):
    """Run a stage and write its result: ``make()`` (a ``ValueError`` it raises becomes the
    CLI error ``argument BLAME: ...`` when ``blame`` is given), written to ``output``
    (``io.write_dataset``; a side study's tables by ``write(output, result)``, ``output``
    then a path or several) and logged by ``wrote`` with ``describe(result)`` and the time
    taken. Returns the result."""
    import time

    from .. import io

    start = time.perf_counter()
    with blamed(blame) if blame else contextlib.nullcontext():
        ds = make()
    (write or io.write_dataset)(output, ds)
    text = describe(ds) if describe is not None else ""
    wrote(verb, output, ", ".join(t for t in (text, duration(time.perf_counter() - start))
                                  if t))
    return ds


def duration(seconds: float) -> str:
    from ..progress import format_duration  # light: no numpy

    return format_duration(seconds)


def command_line(argv) -> str:
    """The command as the ``history`` attribute records it."""
    return "fricjam " + shlex.join(argv)


# --------------------------------------------------------------------------- options


def add_output(parser, metavar: str = "FILE", what: str = "netCDF file to write") -> None:
    parser.add_argument("-o", "--output", required=True, metavar=metavar,
                        help=f"{what} (parent directories are created)")


def add_study_option(parser, config: str) -> None:
    """``--study JSON``: a side study's configuration ``config`` as the workflow completes
    and checks it."""
    parser.add_argument("--study", required=True, metavar="JSON",
                        help=f"the study as the workflow completes and checks it ({config} "
                             "with the schema's defaults), as JSON text")


def add_packings_and_stability(parser) -> None:
    parser.add_argument("packings", metavar="PACKINGS", help="a packing file (fricjam pack)")
    parser.add_argument("stability", metavar="STABILITY",
                        help="its stability file (fricjam validate PACKINGS)")


def add_rattler_rule(parser, help_text: str = "rattler rule: iterated constraint counting "
                     "or the paper's literal rule") -> None:
    # the choices of analysis.rattlers.RULES, spelt out so --help loads no numpy
    parser.add_argument("--rattler-rule", choices=("constraints", "paper"),
                        default="constraints", help=f"{help_text} (default: %(default)s)")


def add_eigen_tolerance(parser, help_text: str = "a mode is positive when its eigenvalue "
                        "exceeds this times the largest eigenvalue, in (0, 1)") -> None:
    parser.add_argument("--eigen-tolerance", type=float, default=1e-12,
                        help=f"{help_text} (default: %(default)g)")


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
    "capped_relaxations": "relaxations of one packing that may reach max_steps: each counts "
                          "as jammed (decompressed, never accepted, its forces unbalanced); "
                          "the next one ends the packing not_converged; 0 = the first one "
                          "does, the engine before it",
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
    "ga_core": "GA core met by the asperities of other disks: 'rim' = the disk through the "
               "asperity centres (radius R), 'inner' = the disk inside the ring of "
               "asperities (R - a), 'none' = no core",
    "large_asperity_size": "GA asperity size on large disks: 'common_rho' = the small "
                           "disks' a/R, 'own_rho' = a/R from mu_eff and their own count, "
                           "'common_radius' = the small disks' a",
    "asperity_skin": "GA asperity-level neighbour-list skin in units of R max(1, a/R)**0.4 "
                     "of the smallest disk (capped at the pair skin); 0 searches asperity "
                     "windows at every force evaluation (the engine before the list; the "
                     "same forces to rounding)",
    "near_skin": "GA: relaxations evaluate the listed interactions within this skin (same "
                 "units; at most asperity_skin), filtered again from the list as it "
                 "requires; any value > 0 gives the same packings bit for bit; 0 evaluates "
                 "the whole list (the engine before it)",
    "approach": "grid steps of dphi per compression before the first overshoot, which "
                "returns to the latest empty state and steps on by dphi; 1 = off; 0 = the "
                "model's default (10 for CS, 1 for GA and frictionless disks)",
    "expand": "dphi factor per compression from an empty state at or above the latest "
              "jammed density (the search's bracket broke: CS creep moved the onset), up "
              "to the first dphi; 1 = off",
    "projective": "damped dynamics: longest projective step along a steady drift, in time "
                  "steps; 0 integrates every step explicitly",
    "drift_budget": "damped dynamics: largest relative change of the drift over one "
                    "projective step, at its rate between the two halves of the window "
                    "before it",
    "fire_max_resets": "FIRE: velocity resets at the largest time step after which that "
                       "step shrinks by 0.8 for the rest of the relaxation (deep GA "
                       "grooves make it unstable); 0 = never, the engine before it",
    "rotation_residual": "how the stopping rule judges a GA rotation: 'coordinate' = the "
                         "generalized force tau / s, 'asperity' = tau / R, the force on the "
                         "asperities' arc length",
    "saddle_escapes": "GA and frictionless: kicks along a soft mode, each relaxed again at "
                      "the same size, while an onset state misses a positive mode of the "
                      "stability count; 0 = off, the engine before it",
}


def add_protocol_arguments(parser) -> None:
    """One option per ``protocol.QuenchParameters`` field (``pack``, ``twins``); this
    imports the protocol, so only the verbs that need it build these options."""
    import dataclasses

    from ..minimize import METHODS
    from ..protocol import ROTATION_RESIDUALS, SEARCHES, STARTS, QuenchParameters

    group = parser.add_argument_group("protocol parameters "
                                      "(fricjam.protocol.QuenchParameters)")
    choices = {"start": STARTS, "search": SEARCHES, "minimizer": ("",) + tuple(METHODS),
               "rotation_residual": ROTATION_RESIDUALS, **geometry_choices()}
    for field in dataclasses.fields(QuenchParameters):
        default = field.default
        text = PROTOCOL_HELP.get(field.name, f"QuenchParameters.{field.name}")
        kwargs = {"dest": field.name, "default": default,
                  "help": f"{text} (default: {default!r})".replace("%", "%%")}
        if isinstance(default, bool):
            kwargs["action"] = argparse.BooleanOptionalAction
        else:
            kwargs["type"] = {int: integer, float: float, str: str}.get(type(default), str)
            if field.name in choices:
                kwargs["choices"] = choices[field.name]
        group.add_argument(option(field.name), **kwargs)


def geometry_choices() -> dict:
    """The GA geometry readings among the protocol fields, with their choices
    (``particles.GAGeometry``, whose defaults are the defaults)."""
    from ..models import GA_CORES, LARGE_ASPERITY_CONVENTIONS, LARGE_ASPERITY_SIZES

    return {"large_asperities": LARGE_ASPERITY_CONVENTIONS, "ga_core": GA_CORES,
            "large_asperity_size": LARGE_ASPERITY_SIZES}


def add_geometry_arguments(parser) -> None:
    """The GA geometry reading options alone (``slide``, ``stability-study friction``),
    with the protocol's defaults (``particles.GAGeometry``)."""
    from ..models import GAGeometry

    for name, allowed in geometry_choices().items():
        parser.add_argument(option(name), dest=name, choices=allowed,
                            default=getattr(GAGeometry(), name),
                            help=f"{PROTOCOL_HELP[name]} (default: %(default)s)")


def geometry_of(args):
    """The ``particles.GAGeometry`` of the options ``add_geometry_arguments`` added."""
    from ..models import GAGeometry

    return GAGeometry(**{name: getattr(args, name) for name in geometry_choices()})


def protocol_parameters(args):
    """The checked ``QuenchParameters`` of the protocol options of ``args``."""
    import dataclasses

    from ..protocol import QuenchParameters

    fields = [f.name for f in dataclasses.fields(QuenchParameters)]
    params = QuenchParameters(**{name: getattr(args, name) for name in fields})
    try:
        params.validate()
    except ValueError as err:
        raise named(err, fields) from None
    return params


# --------------------------------------------------------------------------- files


def check_output(path: str, flag: str = "-o/--output") -> str:
    """Fail unless ``path`` can be written; create its parent directories."""
    if os.path.isdir(path):
        raise CLIError(f"argument {flag}: {path} is a directory")
    directory = os.path.dirname(os.path.abspath(path))
    probe = directory
    while not os.path.exists(probe):
        probe = os.path.dirname(probe)
    if not os.path.isdir(probe):
        raise CLIError(f"argument {flag}: cannot create directory {directory}: {probe} is "
                       "not a directory")
    try:
        os.makedirs(directory, exist_ok=True)
    except OSError as err:
        raise CLIError(f"argument {flag}: cannot create directory {directory}: "
                       f"{err.strerror or err}") from None
    try:
        with tempfile.NamedTemporaryFile(dir=directory, prefix=".fricjam-probe-"):
            pass
    except OSError as err:
        raise CLIError(f"argument {flag}: cannot write to directory {directory}: "
                       f"{err.strerror or err}") from None
    return path


def study_argument(text: str) -> dict:
    """The ``--study`` of a side-study verb: a study file as the workflow completes it, as
    JSON text."""
    import json

    try:
        study = json.loads(text)
    except json.JSONDecodeError as err:
        raise CLIError(f"argument --study: not JSON text ({err})") from None
    if not isinstance(study, dict):
        raise CLIError("argument --study: expected a JSON object")
    return study


def read_dataset(path: str, label: str):
    """Read a fricjam dataset or fail with a one-line reason naming the argument ``label``."""
    if not os.path.isfile(path):
        raise CLIError(f"argument {label}: no such file: {path}")
    from .. import io

    try:
        return io.read_packings(path)
    except io.SchemaError as err:
        raise CLIError(f"argument {label}: {err}") from None


def stage_of(ds) -> str:
    """``io.stage_of``, imported when first needed (``--help`` loads no numpy)."""
    from ..io import stage_of as read

    return read(ds)


def read_stage_file(path: str, label: str, stage: str):
    """Read a fricjam dataset of a given ``stage`` or fail naming the argument ``label``."""
    ds = read_dataset(path, label)
    found = stage_of(ds)
    if found != stage:
        raise CLIError(f"argument {label}: {path} is a {found} file, not a {stage} file")
    return ds


def read_packings_and_stability(args):
    """The PACKINGS and STABILITY datasets of ``args``, checked to belong together."""
    packings = read_stage_file(args.packings, "PACKINGS", "packing")
    stability = read_stage_file(args.stability, "STABILITY", "stability")
    from ..stages._common import stability_mismatch

    why = stability_mismatch(packings, stability)
    if why is not None:
        raise CLIError(f"argument STABILITY: {args.stability} does not belong to "
                       f"{args.packings}: {why}")
    return packings, stability


def pairs(items, label: str) -> list[tuple[str, str]]:
    """``NAME=VALUE`` arguments as pairs; ``CLIError`` naming ``label`` for a bad one."""
    out = []
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or not name or not value:
            raise CLIError(f"argument {label}: expected {label}, got {item!r}")
        out.append((name, value))
    return out
