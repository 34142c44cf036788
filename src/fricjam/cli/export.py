"""``fricjam export``: one packing of a packing file for OVITO, ASE, freud or LAMMPS."""

from __future__ import annotations

import os

from ._common import (CLIError, add_output, add_verb, at_least, blamed, check_output,
                      read_stage_file, wrote)

# the names of stages.export.FORMATS, spelt out so --help loads no numpy
FORMATS = ("extxyz", "lammps")


def add_parsers(verbs, verb) -> None:
    export = add_verb(verbs, "export", "write one packing as extended XYZ or LAMMPS data",
                      export_verb)
    export.add_argument("file", metavar="FILE", help="a packing file (fricjam pack)")
    export.add_argument("--format", required=True, choices=FORMATS,
                        help="extxyz: extended XYZ (OVITO, ASE, freud), with orientations "
                             "and GA asperities; lammps: LAMMPS data file, atom_style sphere")
    export.add_argument("--packing", metavar="K", type=at_least(0), default=0,
                        help="index of the packing in FILE, >= 0 (default: %(default)s)")
    add_output(export, "OUT", "text file to write")


def export_verb(args, argv) -> int:
    """Write packing K of a packing file as one extended XYZ frame (box, sizes,
    orientations and, for GA, the asperity geometry as columns) or as a LAMMPS data file
    (atom_style sphere: positions and diameters only), in box units with every float
    exact and the packing's metadata in the header (docs/export.md,
    fricjam.stages.export)."""
    ds = read_stage_file(args.file, "FILE", "packing")
    count = ds.sizes["packing"]
    if args.packing >= count:
        raise CLIError(f"argument --packing: {args.file} holds packings 0 to {count - 1}, "
                       f"got {args.packing}")
    if os.path.realpath(args.output) == os.path.realpath(args.file):
        raise CLIError(f"argument -o/--output: {args.output} is FILE itself")

    from ..io import write_text
    from ..stages.export import FORMATS as WRITERS

    with blamed("--packing"):
        text = WRITERS[args.format](ds, args.packing)
    output = check_output(args.output)
    write_text(output, text)
    wrote("export", output, f"packing {args.packing} of {args.file}, {args.format}, "
          f"{ds.sizes['particle']} disks")
    return 0
