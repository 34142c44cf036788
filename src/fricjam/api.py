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
  indexed by ``(model, N, Na, mu)``.

``packings``, ``stability`` and ``contacts`` arguments take a dataset or the path of a
file of that stage. Heavy modules load on first use, so ``import fricjam`` stays fast.
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

from .io import stage_of


def _dataset(value, stage: str, name: str):
    """A dataset of ``stage`` from a dataset or a path; ``ValueError`` naming ``name``."""
    from . import io

    if isinstance(value, (str, os.PathLike)):
        if not os.path.isfile(value):
            raise ValueError(f"{name}: no such file: {value}")
        value = io.read_packings(value)
    found = stage_of(value)
    if found != stage:
        raise ValueError(f"{name}: a {found} dataset, not a {stage} dataset")
    return value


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
    for name, value, low in (("count", count, 1), ("seed", seed, 0)):
        if int(value) != value or value < low:
            raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
    point = Point(model, N, mu, Na).resolved(params.ga_geometry)
    set_threads(threads)
    return pack_batch(point.model, point.N, point.mu, point.Na, int(seed), int(count), params,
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
