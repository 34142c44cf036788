"""The ``fricjam`` command line (also ``python -m fricjam``).

Verbs, each a thin layer over one module of ``fricjam.stages``:

- ``pack``: make a batch of packings by the compressive quench and write them to one
  schema-v1 netCDF file (``stages.pack``). Packing ``k`` of seed ``s`` uses the random
  stream ``numpy.random.default_rng(numpy.random.SeedSequence(s).spawn(count)[k])``, which
  does not depend on ``count``: ``--count 1`` reproduces the first packing of ``--count 3``.
- ``info``: print a summary of a dataset (``stages.info``).
- ``slide``: the two-disk sliding test (``fricjam.slide``).
- ``validate``: rattlers and mechanical stability of a packing file (``stages.validate``).
- ``contacts``: contact statistics of a packing file and its stability file
  (``stages.contacts``); the stability file must belong to the packing file.
- ``modes``: vibrational modes of a packing file's stable packings (``stages.modes``).
- ``response``: quasistatic response to compression and shear (``stages.response``).
- ``aggregate``: per-(model, N, Na) averages over contacts files (``stages.aggregate``), or
  over modes and response files (``stages.aggregate_modes``).
- ``twins``: the first seed whose CS and GA packings share one contact network
  (``stages.twins``, Fig. 1).
- ``figure``: one of the paper's figures (``fricjam.plots``): fig2-4 from aggregate files,
  fig5 and fig5_cs from vibrations aggregates, fig1 from packing and contacts files of cs
  and ga and the CSV curves of ``slide``.
- ``speed-accuracy``: ensembles of protocol settings and simpler models against the
  default setting's: the table, its summary and its chart (``stages.speed_accuracy``).
- ``stability-study``: the sliding-test friction tables and the figure of where the
  methods fail (``stages.stability_study``).
- ``finite-size``: ``<phi_J>``, ``<z_pp>`` and ``Nr/N`` against ``N``, their fits
  ``q_inf - A N^-w``, the claims at ``N -> inf`` and the figure (``stages.finite_size``).
- ``ga-geometry``: readings of the GA geometry, each an ensemble per point: the table of
  arms, the paper's statements judged per reading and the figure (``stages.ga_geometry``).
- ``claims``: the paper's headline claims measured on a study's aggregate files, as a CSV
  table (and an HTML one for the report), or a claims CSV as Markdown (``stages.claims``).
- ``results``: the results document of a run (docs/results.md) from its claims table and
  aggregate files (``stages.claims``).
- ``export``: one packing as extended XYZ (OVITO, ASE, freud) or a LAMMPS data file
  (``stages.export``).
- ``draw``: a picture of one packing: disks (GA with asperities), rattlers hollow, the
  contact network with widths proportional to ``f_n``, sliding contacts marked
  (``plots.packing``).

This package only parses arguments, checks them (through the parameters' own checks),
calls the stage and reports. Bad input (an invalid argument, an output directory that
cannot be written, a file that is not a fricjam dataset) prints one line
``fricjam: error: <reason>`` to stderr and exits with status 2, before anything is computed
or written. Heavy modules (numba kernels, xarray) are imported only inside the verb that
needs them, so ``fricjam --help`` is fast; the options of ``pack`` and ``twins`` mirror
``protocol.QuenchParameters``, so those verbs import the protocol to build their parsers.
"""

from __future__ import annotations

import os
import signal
import sys

from . import (analysis, claims, draw, export, figures, finite_size, ga_geometry, packing,
               twins)
from ._common import CLIError, Parser


def _version() -> str:
    from .. import __version__

    return __version__


def build_parser(verb: str | None = None) -> Parser:
    """The argument parser. The protocol options of ``pack`` and ``twins`` are built only
    when ``verb`` is that verb (they need the protocol module, which loads numba)."""
    parser = Parser(prog="fricjam",
                    description="Static packings of frictional disks (GA asperity model, "
                                "Cundall-Strack, frictionless) at jamming onset.")
    parser.add_argument("--version", action="version", version=f"fricjam {_version()}")
    verbs = parser.add_subparsers(dest="verb", metavar="VERB", required=True,
                                  parser_class=Parser)
    for module in (packing, analysis, twins, figures, finite_size, ga_geometry, claims,
                   export, draw):
        module.add_parsers(verbs, verb)
    return parser


def _verb(argv) -> str | None:
    for arg in argv:
        if not arg.startswith("-"):
            return arg
    return None


def main(argv=None) -> int:
    """Run the command line; returns the exit status."""
    argv = sys.argv[1:] if argv is None else [str(a) for a in argv]
    try:
        args = build_parser(_verb(argv)).parse_args(argv)
        status = int(args.func(args, argv) or 0)
        sys.stdout.flush()  # a reader that left shows here, not in the flush at exit
        return status
    except CLIError as err:
        print(f"fricjam: error: {' '.join(str(err).split())}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("fricjam: error: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader left (``fricjam info FILE | head``): stop quietly, as a shell tool does,
        # and keep the interpreter's final flush from raising again
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 128 + signal.SIGPIPE
