"""``fricjam draw``: one packing drawn to scale, with its rattlers and contact network
(``fricjam.plots.packing``)."""

from __future__ import annotations

from ._common import (CLIError, add_output, add_verb, at_least, blamed, check_output, named,
                      read_stage_file, wrote)

#: The first word of a ``plots.packing.packing_inputs`` error and the option it names.
INPUT_OPTIONS = {"packing": "--packing", "stability": "--stability", "contacts": "--contacts"}


def add_parsers(verbs, verb) -> None:
    draw = add_verb(verbs, "draw", "draw one packing: disks, rattlers, contact network",
                    draw_verb)
    draw.add_argument("file", metavar="FILE", help="a packing file (fricjam pack)")
    draw.add_argument("--packing", type=at_least(0), default=0, metavar="K",
                      help="the packing of FILE to draw, >= 0 (default: %(default)s)")
    draw.add_argument("--stability", metavar="S", default=None,
                      help="the stability file of FILE (fricjam validate FILE); default: "
                           "computed for packing K")
    draw.add_argument("--contacts", metavar="C", default=None,
                      help="the contacts file of FILE (fricjam contacts FILE S); default: "
                           "computed for packing K")
    add_output(draw, metavar="OUT", what="figure to write, .pdf, .png or .svg")


def draw_verb(args, argv) -> int:
    """Draw packing K of a packing file to scale in its periodic box: the disks (GA disks
    with their asperities), their periodic images where they cross a side, rattlers
    hollow, the contact network between the centres (minimum image) with line widths
    proportional to f_n and sliding contacts (xi >= 0.98) in green, and a title with the
    model, N, Na, mu, phi and K. The stability and contacts files, when given, must belong
    to FILE; without them the rattlers and contacts of packing K are computed in memory,
    as fricjam validate and fricjam contacts would find them. The format follows the
    suffix of OUT: pdf, png (150 dpi) or svg."""
    from ..plots.packing import (contacts_mismatch, figure_format, make_packing_figure,
                                 packing_inputs)
    from ..stages._common import stability_mismatch

    with blamed("-o/--output"):
        figure_format(args.output)
    packings = read_stage_file(args.file, "FILE", "packing")
    count = packings.sizes["packing"]
    if args.packing >= count:
        raise CLIError(f"argument --packing: {args.file} holds packings 0 to {count - 1}, "
                       f"got {args.packing}")
    given = {}
    for stage, path, mismatch in (("stability", args.stability, stability_mismatch),
                                  ("contacts", args.contacts, contacts_mismatch)):
        if path is None:
            continue
        flag = INPUT_OPTIONS[stage]
        given[stage] = read_stage_file(path, flag, stage)
        why = mismatch(packings, given[stage])
        if why is not None:
            raise CLIError(f"argument {flag}: {path} does not belong to {args.file}: {why}")
    try:  # all in memory: an error leaves nothing behind
        inputs = packing_inputs(packings, args.packing, **given)
    except ValueError as err:
        raise named(err, INPUT_OPTIONS) from None
    output = check_output(args.output)
    make_packing_figure(inputs.packing, output, 0, inputs.stability, inputs.contacts)
    n_rattlers = int(inputs.stability["rattler"].values.sum())
    computed = [stage for stage in ("stability", "contacts") if stage not in given]
    wrote("draw", output, f"packing {args.packing} of {args.file}, "
          f"{inputs.contacts.sizes['contact']} contacts, {n_rattlers} rattlers"
          + (f"; {' and '.join(computed)} computed in memory" if computed else ""))
    return 0
