"""``fricjam validate``, ``contacts``, ``modes``, ``response`` and ``aggregate``: the
per-packing stages and their averages (``fricjam.stages``)."""

from __future__ import annotations

import dataclasses

from ._common import (add_eigen_tolerance, add_output, add_packings_and_stability,
                      add_rattler_rule, add_verb, at_least, blamed, check_output, command_line,
                      integer, named, option, read_dataset, read_packings_and_stability,
                      read_stage_file, stage_of, write_stage)

RESPONSE_OPTIONS = (
    ("dphi0", float, "compression of the reference state"),
    ("total", float, "total compression (in phi) and shear strain"),
    ("steps", integer, "relaxed increments of each perturbation"),
    ("ftol", float, "relaxation tolerance, relative to the mean-energy force scale"),
    ("max_steps", integer, "cap on the steps of one relaxation"),
)


def add_parsers(verbs, verb) -> None:
    validate = add_verb(verbs, "validate", "rattlers and mechanical stability of packings",
                        validate_verb)
    validate.add_argument("packings", metavar="PACKINGS", help="a packing file (fricjam pack)")
    add_rattler_rule(validate)
    add_eigen_tolerance(validate)
    validate.add_argument("--free-rotations", choices=("exempt", "unstable"), default="exempt",
                          help="a GA disk touched only by other disks' asperities on its "
                               "core has a free rotation (an exact zero mode): 'exempt' "
                               "expects its zero mode (3N'-2-F positive modes), 'unstable' "
                               "makes its packing unstable (the rule before)")
    add_output(validate, what="stability netCDF file to write")

    contacts = add_verb(verbs, "contacts", "contact statistics and mobilization of packings",
                        contacts_verb)
    add_packings_and_stability(contacts)
    contacts.add_argument("--xi-split", type=float, default=0.5,
                          help="mobilization separating low (xi < split) from high contacts "
                               "(default: %(default)g)")
    add_output(contacts, what="contacts netCDF file to write")

    modes = add_verb(verbs, "modes", "vibrational modes of packings", modes_verb)
    add_packings_and_stability(modes)
    add_output(modes, what="modes netCDF file to write")

    response = add_verb(verbs, "response", "quasistatic response to compression and shear",
                        response_verb)
    add_packings_and_stability(response)
    for name, kind, text in RESPONSE_OPTIONS:
        response.add_argument(option(name), type=kind, default=None,
                              help=f"{text} (default: fricjam.stages.response."
                                   "ResponseParameters)")
    add_output(response, what="response netCDF file to write")

    aggregate = add_verb(verbs, "aggregate", "averages over the files of one (model, N, Na)",
                         aggregate_verb)
    aggregate.add_argument("inputs", metavar="INPUT", nargs="+",
                           help="contacts files (fricjam contacts), or modes files (fricjam "
                                "modes) and response files (fricjam response)")
    aggregate.add_argument("--xi-bins", type=at_least(1), default=50,
                           help="contacts: bins of the mobilization distribution A(xi) in "
                                "(0, 1], >= 1 (default: %(default)s)")
    # defaults: stages.aggregate_modes.FREQUENCY_BINS (read in the verb: no numpy here)
    aggregate.add_argument("--omega-min", type=float, default=None,
                           help="modes: lowest frequency bin edge (default: the stage's, 1e-4)")
    aggregate.add_argument("--omega-max", type=float, default=None,
                           help="modes: highest frequency bin edge (default: the stage's, 1e2)")
    aggregate.add_argument("--omega-bins", type=integer, default=None,
                           help="modes: logarithmic frequency bins (default: the stage's, 60)")
    add_output(aggregate, what="aggregate netCDF file to write")


def validate_verb(args, argv) -> int:
    """Find the rattlers of every packing and test mechanical stability: dynamical-
    matrix eigenvalues (ga, frictionless; stable with exactly 3N'-2-F or 2N'-2 positive
    modes, F the free rotations) or force and torque balance (cs)."""
    from ..stages.validate import StabilityParameters

    try:
        StabilityParameters(args.rattler_rule, args.eigen_tolerance,
                            args.free_rotations).validate()
    except ValueError as err:
        raise named(err, ("rattler_rule", "eigen_tolerance", "free_rotations")) from None
    packings = read_stage_file(args.packings, "PACKINGS", "packing")
    output = check_output(args.output)

    from .. import io
    from ..stages.validate import validate_packings

    def describe(ds):
        ok = int((io.status_names(ds) == "ok").sum())
        return (f"{ds.sizes['packing']} packings, {ok} ok, "
                f"{int(ds['mechanically_stable'].values.sum())} mechanically stable")

    write_stage("validate", output, lambda: validate_packings(
        packings, rattler_rule=args.rattler_rule, eigen_tolerance=args.eigen_tolerance,
        free_rotations=args.free_rotations, command=command_line(argv)), describe)
    return 0


def contacts_verb(args, argv) -> int:
    """Per-packing contact numbers, contact classes and mobilization, and the flat table
    of contacts between non-rattlers."""
    from ..stages.contacts import check_xi_split

    try:
        check_xi_split(args.xi_split)
    except ValueError as err:
        raise named(err, ("xi_split",)) from None
    packings, stability = read_packings_and_stability(args)
    output = check_output(args.output)

    from ..stages.contacts import contact_dataset

    # STABILITY: rattlers disagree, a stale or foreign stability file
    write_stage("contacts", output, lambda: contact_dataset(
        packings, stability, xi_split=args.xi_split, command=command_line(argv)),
        lambda ds: f"{ds.sizes['packing']} packings, {ds.sizes['contact']} contacts",
        blame="STABILITY")
    return 0


def _per_packing(verb: str, packings, make):
    """``make(progress)`` with a progress bar over the packings of ``verb``; a
    ``ValueError`` of the stage (inputs that do not fit) names STABILITY."""
    from ..progress import Progress

    with blamed("STABILITY"):
        with Progress(packings.sizes["packing"], f"fricjam {verb}") as progress:
            return make(lambda k: progress.update())


def modes_verb(args, argv) -> int:
    """Eigenmodes of the dynamical matrix (ga, frictionless) or of the symmetric
    stiffness matrix (cs) of every stable packing's non-rattlers: frequencies,
    eigenvectors, translational and rotational content, participation ratios, Q_opt."""
    packings, stability = read_packings_and_stability(args)
    output = check_output(args.output)
    from ..stages.modes import mode_dataset

    write_stage("modes", output, lambda: _per_packing("modes", packings, lambda progress:
                mode_dataset(packings, stability, command=command_line(argv),
                             progress=progress)),
                lambda ds: f"{int(ds['analysed'].sum())} of {packings.sizes['packing']} "
                           f"packings analysed, {ds.sizes['mode']} modes")
    return 0


def response_verb(args, argv) -> int:
    """From each stable packing compressed by DPHI0 and relaxed, compress isotropically
    and shear (Lees-Edwards) by TOTAL in STEPS relaxed increments; overlaps of the
    deformation with the reference modes (ga, frictionless)."""
    from ..stages.response import RESPONSE_STATUSES, ResponseParameters, check_model

    given = {name: getattr(args, name) for name, _, _ in RESPONSE_OPTIONS
             if getattr(args, name) is not None}
    params = dataclasses.replace(ResponseParameters(), **given)
    try:
        params.validate()
    except ValueError as err:
        raise named(err, [name for name, _, _ in RESPONSE_OPTIONS]) from None
    packings, stability = read_packings_and_stability(args)
    with blamed("PACKINGS"):
        check_model(packings)
    output = check_output(args.output)
    from ..stages.response import response_dataset

    write_stage("response", output, lambda: _per_packing("response", packings, lambda progress:
                response_dataset(packings, stability, params, command=command_line(argv),
                                 progress=progress)),
                lambda ds: ", ".join(f"{int((ds['response_status'].values == v).sum())} "
                                     f"{name}" for v, name in enumerate(RESPONSE_STATUSES)))
    return 0


def aggregate_verb(args, argv) -> int:
    """Average the contacts files of one (model, N, Na) over packings, by mu; or its
    modes files, with response files where there are some (D(omega), mode character,
    Otilde, the low-frequency peak)."""
    datasets = [read_dataset(path, "INPUT") for path in args.inputs]
    if {stage_of(ds) for ds in datasets} <= {"modes", "response"}:
        return _aggregate_modes(args, datasets)
    datasets = [read_stage_file(path, "INPUT", "contacts") for path in args.inputs]
    output = check_output(args.output)
    from ..stages.aggregate import aggregate

    # INPUT: files that do not go together (model, N, Na, ...)
    write_stage("aggregate", output, lambda: aggregate(datasets, xi_bins=args.xi_bins),
                lambda ds: f"from {len(datasets)} contacts files", blame="INPUT")
    return 0


def _aggregate_modes(args, datasets) -> int:
    output = check_output(args.output)
    from ..stages.aggregate_modes import FREQUENCY_BINS, aggregate_modes, frequency_edges

    given = (args.omega_min, args.omega_max, args.omega_bins)
    with blamed("--omega-min/--omega-max/--omega-bins"):
        edges = frequency_edges(*(default if value is None else value
                                  for value, default in zip(given, FREQUENCY_BINS)))
    modes = [ds for ds in datasets if stage_of(ds) == "modes"]
    responses = [ds for ds in datasets if stage_of(ds) == "response"]
    write_stage("aggregate", output, lambda: aggregate_modes(modes, responses, edges),
                lambda ds: f"from {len(modes)} modes and {len(responses)} response files",
                blame="INPUT")
    return 0
