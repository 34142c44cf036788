"""The Python interface for notebooks (docs/api.md): the datasets the command line writes,
returned instead of written. Every function is a thin layer over ``fricjam.stages``, with
the checks the CLI uses; a bad parameter raises ``ValueError`` naming it.

- ``pack(model, N, mu=..., Na=..., count=..., seed=..., **protocol)``: packings by the
  compressive quench (``fricjam pack``);
- ``validate(packings)``: rattlers and mechanical stability (``fricjam validate``);
- ``contacts(packings, stability)``: contact numbers, classes and the contact table
  (``fricjam contacts``);
- ``modes(packings, stability)``: vibrational modes (``fricjam modes``);
- ``aggregate(contacts_list)``: averages against ``mu`` of one ``(model, N, Na)``
  (``fricjam aggregate``);
- ``open_study(path)``: a workflow run's aggregates, vibrations aggregates and claims,
  indexed by ``(model, N, Na, mu)``;
- ``finite_size(packings, contacts)``: the finite-size study's tables (``fricjam
  finite-size fit``);
- ``speed_accuracy(study, root=...)``: the speed-accuracy study's ensemble table
  (``fricjam speed-accuracy ensemble``);
- ``stability_study(packings, stability)``: the stability study's per-packing table
  (``fricjam stability-study figure --table``), and ``soft_modes(packings, stability,
  share=...)`` the disks that carry the soft modes of its unstable GA packings
  (``fricjam stability-study soft-modes``).

``packings``, ``stability`` and ``contacts`` arguments take a dataset or the path of a
file of that stage (the studies: a list of them). The studies' tables are
``pandas.DataFrame``s with the columns of their CSV files. Heavy modules load on first use,
so ``import fricjam`` stays fast.
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence


def _dataset(value, stage: str, name: str):
    """A dataset of ``stage`` from a dataset or a path; ``ValueError`` naming ``name``."""
    from .stages._common import read_source

    try:
        return read_source(value, stage)
    except ValueError as err:
        raise ValueError(f"{name}: {err}") from None


def _integer(name: str, value, low: int) -> int:
    """``value`` as an integer no smaller than ``low``; ``ValueError`` naming ``name``."""
    if int(value) != value or value < low:
        raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
    return int(value)


def _source_reader(names: dict):
    """A ``read(source, stage)`` for the side studies' stages whose errors name the
    argument ``names[stage]``."""
    return lambda source, stage: _dataset(source, stage, names[stage])


def _frame(rows: Sequence[dict], columns: Sequence[str]):
    import pandas

    return pandas.DataFrame(list(rows), columns=list(columns))


def quench_parameters(**protocol):
    """Checked ``protocol.QuenchParameters`` from keyword overrides; an unknown key or a
    bad value raises ``ValueError`` naming it."""
    from .protocol import QuenchParameters

    known = {f.name for f in dataclasses.fields(QuenchParameters)}
    unknown = sorted(set(protocol) - known)
    if unknown:
        raise ValueError(f"{unknown[0]}: not a protocol parameter (one of "
                         f"{', '.join(sorted(known))})")
    params = QuenchParameters(**protocol)
    params.validate()
    return params


def pack(model: str, N: int, *, mu: float | None = None, Na: int | None = None,
         count: int = 1, seed: int = 0, threads: int | None = None, **protocol):
    """``count`` packings of one point as a packing dataset (``fricjam pack``).

    Packing ``k`` of root seed ``seed`` uses the stream
    ``SeedSequence(seed).spawn(count)[k]``, so it is the same whatever ``count``.
    ``protocol``: ``QuenchParameters`` overrides (``dphi=1e-3``, ``minimizer="damped"``,
    ...); ``threads``: numba threads (default: ``$FRICJAM_THREADS`` or numba's).
    """
    from ._numeric import set_threads
    from .stages.pack import Point, pack_batch

    params = quench_parameters(**protocol)
    count, seed = _integer("count", count, 1), _integer("seed", seed, 0)
    point = Point(model, N, mu, Na).resolved(params.ga_geometry)
    set_threads(threads)
    return pack_batch(point.model, point.N, point.mu, point.Na, seed, count, params,
                      command="fricjam.pack")


def validate(packings, *, rattler_rule: str = "constraints", eigen_tolerance: float = 1e-12,
             free_rotations: str = "exempt"):
    """The stability dataset of a packing dataset or file (``fricjam validate``)."""
    from .stages.validate import StabilityParameters, validate_packings

    StabilityParameters(rattler_rule, eigen_tolerance, free_rotations).validate()
    return validate_packings(_dataset(packings, "packing", "packings"), rattler_rule,
                             eigen_tolerance, free_rotations, command="fricjam.validate")


def contacts(packings, stability, *, xi_split: float = 0.5):
    """The contacts dataset of a packing dataset and its stability dataset (or files)
    (``fricjam contacts``)."""
    from .stages.contacts import check_xi_split, contact_dataset

    return contact_dataset(_dataset(packings, "packing", "packings"),
                           _dataset(stability, "stability", "stability"),
                           xi_split=check_xi_split(xi_split), command="fricjam.contacts")


def modes(packings, stability):
    """The modes dataset of the stable packings of a packing dataset (``fricjam modes``)."""
    from .stages.modes import mode_dataset

    return mode_dataset(_dataset(packings, "packing", "packings"),
                        _dataset(stability, "stability", "stability"), command="fricjam.modes")


def aggregate(contacts_list: Sequence, *, xi_bins: int = 50):
    """The aggregate dataset (means against ``mu``) of contacts datasets or files of one
    ``(model, N, Na)`` (``fricjam aggregate``)."""
    from .stages.aggregate import aggregate as aggregate_stage

    return aggregate_stage([_dataset(c, "contacts", "contacts_list") for c in contacts_list],
                           xi_bins=xi_bins)


@dataclass
class Study:
    """A workflow run gathered from its ``results/`` folder.

    - ``aggregates``: every ``results/aggregate/{model}/N{N}_Na{Na}.nc`` in one
      ``xarray.Dataset`` with dimensions ``model``, ``N``, ``Na``, ``mu`` (and the
      aggregates' own, e.g. ``xi``); NaN where a combination was not run;
    - ``modes``: the same for the vibrations aggregates (``..._modes.nc``), or None;
    - ``claims``: ``results/claims.csv`` as a ``pandas.DataFrame``, or None;
    - ``path``: the study folder.
    """

    path: Path
    aggregates: Any
    modes: Any
    claims: Any

    def points(self) -> list[tuple]:
        """The ``(model, N, Na, mu)`` of every aggregated point with an included packing."""
        ds = self.aggregates
        if ds is None or "n_included" not in ds:
            return []
        table = ds["n_included"].to_dataframe().dropna()
        return [tuple(index) for index, row in table.iterrows() if row["n_included"] > 0]


def _combined(paths: Sequence[Path]):
    """One dataset of several aggregates, each given the dimensions model, N, Na."""
    import xarray as xr

    from . import io

    parts = []
    for path in paths:
        ds = io.read_packings(path)
        key = {"model": [str(ds.attrs["model"])], "N": [int(ds.attrs["N"])],
               "Na": [int(ds.attrs["Na"])]}
        parts.append(ds.expand_dims(key))
    if not parts:
        return None
    return xr.merge(parts, join="outer", combine_attrs="drop_conflicts", compat="no_conflicts")


def open_study(path: str | os.PathLike = ".") -> Study:
    """The results of the workflow run in folder ``path`` (``Study``); ``path`` may also be
    that folder's ``results`` itself."""
    root = Path(path)
    if not (root / "results").is_dir() and (root / "aggregate").is_dir():
        root = root.parent  # the results folder was given
    results = root / "results"
    if not results.is_dir():
        raise ValueError(f"path: no results folder in {root} (run the workflow there first)")
    files = sorted((results / "aggregate").glob("*/N*_Na*.nc"))
    contacts_files = [p for p in files if not p.stem.endswith("_modes")]
    modes_files = [p for p in files if p.stem.endswith("_modes")]
    claims = None
    if (results / "claims.csv").is_file():
        import pandas

        claims = pandas.read_csv(results / "claims.csv")
    return Study(root, _combined(contacts_files), _combined(modes_files), claims)


def finite_size(packings: Sequence, contacts: Sequence, *, xi_bins: int = 50,
                bootstrap: int = 1000, seed: int = 0) -> dict:
    """The finite-size study's tables from the paired packing and contacts datasets (or
    files) of its points, any number per point (``fricjam finite-size fit``): ``fits``,
    ``points``, ``packings`` and ``differences`` -> ``pandas.DataFrame``
    (``stages.finite_size.TABLE_COLUMNS``); ``bootstrap`` replicates with ``seed`` give the
    fits' standard errors."""
    from .stages import finite_size as fs

    tables = fs.study_tables(list(packings), list(contacts), _integer("xi_bins", xi_bins, 1),
                             bootstrap, _integer("seed", seed, 0),
                             read=_source_reader({"packing": "packings",
                                                  "contacts": "contacts"}))
    return {name: _frame(getattr(tables, name), columns)
            for name, columns in fs.TABLE_COLUMNS.items()}


def speed_accuracy(study: dict, *, root: str | os.PathLike = ".", xi_bins: int = 50,
                   available: bool = False):
    """The speed-accuracy study's ensemble table (``fricjam speed-accuracy ensemble``) as a
    ``pandas.DataFrame`` (``stages.speed_accuracy.COLUMNS``): ``study`` as the workflow
    completes it (``config/speed_accuracy.yaml`` with the schema's defaults), its arms'
    files under ``root/results/speed_accuracy/``; a missing file raises ``ValueError``
    unless ``available``, which leaves its arm out."""
    from .stages import speed_accuracy as sa

    table = sa.ensemble(study, _integer("xi_bins", xi_bins, 1), available, root=root,
                        read=_source_reader({"packing": "study", "contacts": "study"}))
    return _frame(table.rows, sa.COLUMNS)


def stability_study(packings: Sequence, stability: Sequence):
    """The stability study's per-packing table (``stages.stability_study.TABLE_COLUMNS``:
    status, category, iterations, condition number) of paired packing and stability
    datasets (or files) as a ``pandas.DataFrame``."""
    from .stages import stability_study as study

    rows = study.packing_table([_dataset(p, "packing", "packings") for p in packings],
                               [_dataset(s, "stability", "stability") for s in stability])
    return _frame(rows, study.TABLE_COLUMNS)


def soft_modes(packings: Sequence, stability: Sequence, share: float = 0.05):
    """The disks that carry at least ``share`` of the soft modes of the unstable ``ok`` GA
    packings of paired packing and stability datasets (or files), as a
    ``pandas.DataFrame`` (``stages.stability_study.SOFT_MODE_COLUMNS``)."""
    from .stages import stability_study as study

    rows = study.soft_modes([_dataset(p, "packing", "packings") for p in packings],
                            [_dataset(s, "stability", "stability") for s in stability], share)
    return _frame(rows, study.SOFT_MODE_COLUMNS)
