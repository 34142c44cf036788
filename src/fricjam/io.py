"""Packing datasets: netCDF schema v1 (docs/design.md#packing-dataset).

One file holds a batch of packings of one ``(model, N, Na, mu, seed)`` point and is enough,
alone, to rebuild every particle and re-evaluate its energy (``packing_state``).

Layout (``fricjam_schema = 1``)
--------------------------------

Dimensions ``packing`` (coordinate ``packing = 0..count-1``: packing ``k`` of a file written
by ``fricjam pack`` used the random stream ``numpy.random.SeedSequence(seed).spawn(k + 1)[k]``),
``particle`` (the first half small disks, the second half large) and, for CS only,
``contact``.

- ``(packing, particle)``: ``x``, ``y`` (wrapped into ``[0, box_length)``), ``theta``,
  ``outer_radius`` and, for GA, ``rim_radius``, ``asperity_radius``. Sizes depend on the
  packing because the quench rescales every disk by one common, per-packing factor.
- ``(particle,)``: ``species`` (0 small, 1 large) and, for GA, ``n_asperities``.
- ``(packing,)``: ``phi``, ``phi_outer``, ``energy_per_particle``, ``pressure``, ``status``
  (a byte flag with CF ``flag_values``/``flag_meanings`` from ``protocol.STATUSES``),
  ``n_minimizations``, ``n_force_evaluations``, ``wall_time_s``, ``mean_overlap``,
  ``shear_strain`` (0 for quench packings), plus numeric scalars from ``Packing.extra``
  (e.g. ``n_force_evaluations_search``).
- ``(contact,)``, CS only: the tangential-spring history as a flat list of the non-zero
  entries of the upper triangle of each packing's ``ut`` matrix: ``contact_packing``,
  ``contact_i < contact_j`` and ``ut``. Entries not listed are 0. Order: by packing, then
  ``i``, then ``j``.

``pressure``: ``Packing.extra['pressure']``, the virial pressure the protocol computes of
the final state (``observables.virial_pressure``); NaN when it has none (a quench that could
not start). io computes no physics quantity itself.

Units: quantities in the model's reduced units carry ``units = "1"`` and a
``reduced_units`` attribute naming the scale: ``L`` (the simulation length unit: the box
side is ``box_length`` of them, 1 by default), ``eps`` (the spring energy scale) or
``eps L-2`` (2D pressure). Angles are in ``rad``, wall time in ``s``.

Global attributes: ``model``, ``N``, ``Na`` (0 for smooth disks), ``mu`` (``mu_eff`` too,
for GA), ``seed``, ``box_length``, every ``QuenchParameters`` field as ``protocol_<field>``,
``fricjam_version``, ``fricjam_schema``, ``Conventions``, ``history``, ``config_hash`` and
any extra attributes given (nested dicts are flattened: ``{"measured_mu_eff":
{"small-small": 0.9}}`` becomes ``measured_mu_eff_small_small = 0.9``).

Files are written atomically: into a temporary file in the target directory, then
``os.replace``. A crash or an error leaves no partial file under the final name and never
destroys an existing file there.
"""

from __future__ import annotations

import dataclasses
import datetime
import hashlib
import json
import math
import os
import sys
import tempfile
import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Mapping, NamedTuple, Sequence

import numpy as np

from .models import KT_RATIO, MODELS

if TYPE_CHECKING:  # pragma: no cover
    import xarray

    from .protocol import Packing, QuenchParameters

SCHEMA_VERSION = 1
CONVENTIONS = "CF-1.10"
ENGINE = "netcdf4"

LENGTH = {"units": "1", "reduced_units": "L"}
ENERGY = {"units": "1", "reduced_units": "eps"}
COUNT = {"units": "1"}

# Metadata of numeric scalars that the protocol may put in ``Packing.extra``.
EXTRA_VARIABLES: dict[str, dict[str, str]] = {
    "n_force_evaluations_search": {
        "long_name": "force evaluations after the first decompression (bisection)", **COUNT},
    "n_capped_relaxations": {
        "long_name": "relaxations that reached max_steps, counted as jammed "
                     "(protocol capped_relaxations)", **COUNT},
    "cpu_time_s": {"long_name": "CPU time of the quench (process time, one thread)",
                   "units": "s"},
    "n_saddle_escapes": {"long_name": "kicks along a soft mode after onset "
                                      "(protocol saddle_escapes; fricjam.saddle)", **COUNT},
}

_ATTR_RESERVED = ("model", "N", "Na", "mu", "seed", "box_length")


class SchemaError(ValueError):
    """A file that is not a fricjam packing dataset of a supported schema version."""


def config_hash(config: Mapping[str, Any]) -> str:
    """SHA-256 of the canonical JSON of ``config`` (sorted keys, no spaces)."""
    text = json.dumps(config, sort_keys=True, separators=(",", ":"), default=_json_default,
                      allow_nan=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _json_default(value):
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return dataclasses.asdict(value)
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"cannot hash a {type(value).__name__} in a config")


def _attr_value(value):
    """A netCDF-storable attribute value (no bools, no None, no nested containers)."""
    if isinstance(value, (bool, np.bool_)):
        return int(value)
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (list, tuple)):
        return np.asarray(value)
    if value is None:
        return ""
    return value


def _flatten(prefix: str, value, out: dict) -> None:
    if isinstance(value, Mapping):
        for key, sub in value.items():
            name = str(key).replace("-", "_").replace(" ", "_")
            _flatten(f"{prefix}_{name}" if prefix else name, sub, out)
    else:
        out[prefix] = _attr_value(value)


def history_line(command: str | None) -> str:
    """A ``history`` line: the UTC time and the command that wrote the dataset."""
    stamp = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
    if command is None:
        command = "fricjam.io.write_packings (" + " ".join(sys.argv) + ")"
    return f"{stamp}: {command}"


#: Attributes of the settings a model's defaults resolve (``QuenchParameters.resolved_*``):
#: provenance, not part of the protocol the config hash is taken of.
RESOLVED_ATTRS = ("protocol_minimizer_resolved", "protocol_approach_resolved")


def _protocol_attrs(params) -> dict:
    return {f"protocol_{f.name}": _attr_value(getattr(params, f.name))
            for f in dataclasses.fields(params)}


#: Per-particle variables ``(packing, particle)``: name -> (``Particles`` field or None for
#: the coordinates of ``Packing``, which models carry it, attributes).
PARTICLE_VARIABLES = {
    "x": (None, "all", {"long_name": "x coordinate of the disk centre", **LENGTH}),
    "y": (None, "all", {"long_name": "y coordinate of the disk centre", **LENGTH}),
    "theta": (None, "all", {"long_name": "orientation of the disk", "units": "rad"}),
    "outer_radius": ("outer_radius", "all", {"long_name": "outer radius s of the disk",
                                             **LENGTH}),
    "rim_radius": ("rim_radius", "asperities", {
        "long_name": "rim radius R of the disk (core radius; asperity centres sit on it)",
        **LENGTH}),
    "asperity_radius": ("asperity_radius", "asperities", {
        "long_name": "radius a of the asperities of the disk", **LENGTH}),
}

#: Per-packing variables ``(packing,)``: name -> (value of a ``Packing`` and ``N``, dtype,
#: attributes). ``status`` is added from ``status.STATUSES``.
PACKING_VARIABLES = {
    "phi": (lambda p, n: p.phi, np.float64, {
        "long_name": "packing fraction (exact particle areas)", "units": "1"}),
    "phi_outer": (lambda p, n: p.phi_outer, np.float64, {
        "long_name": "packing fraction of the outer disks, sum pi s**2 / L**2", "units": "1"}),
    "energy_per_particle": (lambda p, n: p.energy / n, np.float64, {
        "long_name": "potential energy per particle V/N", **ENERGY}),
    "pressure": (lambda p, n: p.extra.get("pressure", math.nan), np.float64, {
        "long_name": "pressure", "units": "1", "reduced_units": "eps L-2",
        "comment": "from the protocol when it provides it, NaN otherwise"}),
    "status": (None, np.int8, {"long_name": "outcome of the quench"}),
    "n_minimizations": (lambda p, n: p.n_minimizations, np.int64, {
        "long_name": "number of relaxations to a local energy minimum", **COUNT}),
    "n_force_evaluations": (lambda p, n: p.n_force_evaluations, np.int64, {
        "long_name": "number of force evaluations", **COUNT}),
    "wall_time_s": (lambda p, n: p.wall_time_s, np.float64, {
        "long_name": "wall-clock time of the quench", "units": "s"}),
    "mean_overlap": (lambda p, n: p.mean_overlap, np.float64, {
        "long_name": "mean overlap d0 - r of the overlapping interactions (asperity level "
                     "for GA)", "units": "1", "reduced_units": "L"}),
    "shear_strain": (lambda p, n: p.extra.get("shear_strain", 0.0), np.float64, {
        "long_name": "Lees-Edwards shear strain (offset / L)", "units": "1"}),
}

#: The CS history ``(contact,)``: the non-zero upper-triangle entries of each ``ut``.
HISTORY_VARIABLES = {
    "contact_packing": {"long_name": "packing index of the contact", **COUNT},
    "contact_i": {"long_name": "first particle index of the contact (i < j)", **COUNT},
    "contact_j": {"long_name": "second particle index of the contact (j > i)", **COUNT},
    "ut": {"long_name": "accumulated tangential displacement u_t of the Cundall-Strack "
                        "spring, along t = (-n_y, n_x) with n the unit vector from i to j",
           **LENGTH},
}


def _check_batch(packings, attrs) -> tuple[int, float]:
    """``(N, box_length)`` of a batch whose packings agree with each other and ``attrs``."""
    from .status import STATUSES

    if len(packings) == 0:
        raise ValueError("write_packings needs at least one packing")
    missing = [key for key in ("model", "Na", "mu", "seed") if key not in attrs]
    if missing:
        raise ValueError(f"attrs lack {', '.join(missing)}")
    if str(attrs["model"]) not in MODELS:
        raise ValueError(f"model must be one of {MODELS}, got {str(attrs['model'])!r}")
    n = len(packings[0].x)
    box = float(packings[0].box_length)
    for k, p in enumerate(packings):
        if len(p.x) != n or len(p.y) != n or len(p.theta) != n:
            raise ValueError(f"packing {k} has {len(p.x)} particles, packing 0 has {n}")
        if float(p.box_length) != box:
            raise ValueError(f"packing {k} has box_length {p.box_length}, packing 0 has {box}")
        if p.status not in STATUSES:
            raise ValueError(f"packing {k} has unknown status {p.status!r}")
    if "N" in attrs and int(attrs["N"]) != n:
        raise ValueError(f"attrs N = {attrs['N']} but the packings have {n} particles")
    if "box_length" in attrs and float(attrs["box_length"]) != box:
        raise ValueError(f"attrs box_length = {attrs['box_length']} but the packings have {box}")
    return n, box


def _particle_variables(packings, asperities: bool) -> dict:
    pp = ("packing", "particle")
    out = {}
    for name, (field, models, meta) in PARTICLE_VARIABLES.items():
        if models == "asperities" and not asperities:
            continue
        get = ((lambda p, name=name: getattr(p, name)) if field is None
               else (lambda p, field=field: getattr(p.particles, field)))
        out[name] = (pp, np.stack([np.asarray(get(p), dtype=np.float64) for p in packings]),
                     meta)
        if name == "outer_radius":  # species right after the sizes it is read from
            outer0 = np.asarray(packings[0].particles.outer_radius)
            species = (outer0 > np.min(outer0) * (1 + 1e-9)).astype(np.int8)
            out["species"] = (("particle",), species, {
                "long_name": "species of the disk", "units": "1",
                "flag_values": np.array([0, 1], np.int8), "flag_meanings": "small large"})
    if asperities:
        nasp = np.asarray(packings[0].particles.n_asperities, dtype=np.int32)
        for k, p in enumerate(packings):
            if not np.array_equal(np.asarray(p.particles.n_asperities), nasp):
                raise ValueError(f"packing {k} has other asperity counts than packing 0")
        out["n_asperities"] = (("particle",), nasp, {
            "long_name": "number of asperities of the disk", **COUNT})
    return out


def _packing_variables(packings, n: int) -> dict:
    from .status import STATUSES

    index = {name: i for i, name in enumerate(STATUSES)}
    out = {}
    for name, (get, dtype, meta) in PACKING_VARIABLES.items():
        if name == "status":
            values = np.array([index[p.status] for p in packings], dtype=dtype)
            meta = {**meta, "flag_values": np.arange(len(STATUSES), dtype=np.int8),
                    "flag_meanings": " ".join(STATUSES), "units": "1"}
        else:
            values = np.array([get(p, n) for p in packings], dtype=dtype)
        out[name] = (("packing",), values, meta)
    return out


def _extra_variables(packings, taken) -> dict:
    """Numeric scalars of ``Packing.extra`` not already written, as ``(packing,)``."""
    keys = []
    for p in packings:
        for key, value in p.extra.items():
            if key in ("pressure", "shear_strain") or key in keys:
                continue
            if isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(
                    value, (bool, np.bool_)):
                keys.append(key)
            else:
                warnings.warn(f"Packing.extra[{key!r}] is not a numeric scalar: not written",
                              stacklevel=4)
    out = {}
    for key in keys:
        if key in taken:
            raise ValueError(f"Packing.extra[{key!r}] collides with a schema variable")
        values = [p.extra.get(key) for p in packings]
        if all(isinstance(v, (int, np.integer)) for v in values):
            array = np.array(values, dtype=np.int64)
        else:
            array = np.array([math.nan if v is None else float(v) for v in values])
        meta = dict(EXTRA_VARIABLES.get(key) or {
            "long_name": key.replace("_", " "), "units": "1",
            "comment": "units not declared in fricjam.io.EXTRA_VARIABLES"})
        out[key] = (("packing",), array, meta)
    return out


def _history_variables(packings, n: int) -> dict:
    """The CS spring history as the flat ``contact`` table (``HISTORY_VARIABLES``)."""
    columns = {name: [] for name in HISTORY_VARIABLES}
    for k, p in enumerate(packings):
        if p.ut is None:
            raise ValueError(f"CS packing {k} has no ut history")
        ut = np.asarray(p.ut, dtype=np.float64)
        if ut.shape != (n, n):
            raise ValueError(f"CS packing {k} has ut of shape {ut.shape}, expected {(n, n)}")
        if np.any(np.tril(ut) != 0):
            raise ValueError(f"CS packing {k} has non-zero ut on or below the diagonal")
        i, j = np.nonzero(ut)
        columns["contact_packing"].append(np.full(len(i), k, np.int32))
        columns["contact_i"].append(i.astype(np.int32))
        columns["contact_j"].append(j.astype(np.int32))
        columns["ut"].append(ut[i, j])
    return {name: (("contact",), np.concatenate(parts), HISTORY_VARIABLES[name])
            for name, parts in columns.items()}


def build_dataset(packings: Sequence["Packing"], attrs: Mapping[str, Any], *,
                  params: "QuenchParameters | None" = None,
                  command: str | None = None) -> "xarray.Dataset":
    """The schema-v1 dataset of ``packings`` (see the module docstring).

    ``attrs`` must give ``model``, ``Na``, ``mu`` and ``seed``; ``N`` and ``box_length`` are
    taken from the packings (and checked against ``attrs`` when given there too). The
    protocol parameters come from ``params`` or, when it is None, must already be in
    ``attrs`` as ``protocol_*`` keys (a later stage copying attributes forward).
    ``config_hash`` is taken from ``attrs`` or else computed from the write's own
    parameters. ``command`` goes into the ``history`` line (prepended to any ``history``
    already in ``attrs``).
    """
    import xarray as xr

    from . import __version__
    from .models import get_model

    attrs = dict(attrs)
    n, box = _check_batch(packings, attrs)
    model = get_model(attrs["model"])
    count = len(packings)
    data_vars = _particle_variables(packings, model.asperities)
    data_vars.update(_packing_variables(packings, n))
    data_vars.update(_extra_variables(packings, data_vars))
    if model.history:
        data_vars.update(_history_variables(packings, n))
    ds = xr.Dataset(data_vars, coords={"packing": ("packing", np.arange(count, dtype=np.int64), {
        "long_name": "packing index k within the file (random stream: child k of "
                     "numpy.random.SeedSequence(seed).spawn)", "units": "1"})})

    mu = float(attrs["mu"])
    out = {
        "title": f"fricjam {model.name} packings at jamming onset",
        "Conventions": CONVENTIONS,
        "fricjam_schema": SCHEMA_VERSION,
        "fricjam_version": __version__,
        "numpy_version": np.__version__,
        "model": model.name,
        "N": n,
        "Na": int(attrs["Na"]),
        "mu": mu,
        "seed": int(attrs["seed"]),
        "box_length": box,
        "packings": count,
    }
    if model.friction == "mu_eff":
        out["mu_eff"] = mu
    if params is not None:
        out.update(_protocol_attrs(params))
        out["protocol_minimizer_resolved"] = params.resolved_minimizer(model.name)
        out["protocol_approach_resolved"] = params.resolved_approach(model.name)
    elif not any(key.startswith("protocol_") for key in attrs):
        raise ValueError("write_packings needs params (QuenchParameters) or protocol_* attrs")
    if model.history:
        out["contact_layout"] = (
            "flat: entry c is packing contact_packing[c], pair contact_i[c] < contact_j[c], "
            "history ut[c]; pairs not listed have ut = 0")
    out["units_convention"] = (
        "reduced units: units = '1' with reduced_units L (simulation length unit, box side = "
        "box_length), eps (energy scale) or eps L-2")
    previous_history = str(attrs.pop("history", "") or "")
    for key, value in attrs.items():
        if key in _ATTR_RESERVED or key in ("config_hash",):
            continue
        _flatten(str(key), value, out)
    line = history_line(command)
    out["history"] = line + ("\n" + previous_history if previous_history else "")
    if "config_hash" in attrs:
        out["config_hash"] = str(attrs["config_hash"])
    else:
        config = {"model": model.name, "N": n, "Na": out["Na"], "mu": mu, "seed": out["seed"],
                  "count": count,
                  "protocol": {k[len("protocol_"):]: v for k, v in sorted(out.items())
                               if k.startswith("protocol_") and k not in RESOLVED_ATTRS}}
        out["config_hash"] = config_hash(config)
    ds.attrs.update(out)
    return ds


def _encoding(ds) -> dict:
    encoding = {}
    for name, var in ds.variables.items():
        enc = {"_FillValue": None}
        if var.size > 0 and var.ndim > 0 and name != "packing":
            enc.update(zlib=True, complevel=4, shuffle=True)
        encoding[name] = enc
    return encoding


def atomic_write(path, write) -> None:
    """Call ``write(tmp)`` on a temporary file in the directory of ``path``, then rename it
    to ``path``. On any failure the temporary file is removed and an existing file at
    ``path`` is left as it was, so a crash never leaves a partial file under the name."""
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    if os.path.isdir(path):
        raise IsADirectoryError(f"{path} is a directory")
    fd, tmp = tempfile.mkstemp(dir=directory, prefix="." + os.path.basename(path) + ".",
                               suffix=".tmp")
    os.close(fd)
    try:
        write(tmp)
        with open(tmp, "rb+") as handle:
            os.fsync(handle.fileno())
        os.chmod(tmp, _file_mode(path))
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    try:  # make the rename durable; not essential
        dir_fd = os.open(directory, os.O_RDONLY)
        try:
            os.fsync(dir_fd)
        finally:
            os.close(dir_fd)
    except OSError:
        pass


def write_text(path, text: str) -> None:
    """Write ``text`` to ``path`` atomically (``atomic_write``)."""

    def write(tmp):
        with open(tmp, "w") as handle:
            handle.write(text)

    atomic_write(path, write)


def write_rows(path, rows: Sequence[Mapping[str, Any]], columns: Sequence[str]) -> None:
    """Write ``rows`` (mappings of ``columns``) as CSV atomically; floats as ``repr``, so
    they read back exactly."""
    import csv

    def write(tmp):
        with open(tmp, "w", newline="") as handle:
            writer = csv.DictWriter(handle, fieldnames=list(columns))
            writer.writeheader()
            for row in rows:
                writer.writerow({c: (repr(v) if isinstance(v, float) else v)
                                 for c, v in row.items()})

    atomic_write(path, write)


def replace_block(path, name: str, text: str) -> None:
    """Put ``text`` between the markers ``<!-- NAME:begin -->`` and ``<!-- NAME:end -->`` of
    the Markdown file ``path`` (each present once, in order), leaving the rest of the file
    as it was; ``ValueError`` when the markers are not so."""
    with open(path) as handle:
        content = handle.read()
    begin, end = f"<!-- {name}:begin -->", f"<!-- {name}:end -->"
    if content.count(begin) != 1 or content.count(end) != 1 or (
            content.index(begin) > content.index(end)):
        raise ValueError(f"{path}: needs one {begin!r} line before one {end!r} line")
    head, rest = content.split(begin)
    _, tail = rest.split(end)
    write_text(path, f"{head}{begin}\n{text.strip()}\n{end}{tail}")


def read_rows(path, text: Sequence[str], what: str, column: str) -> list[dict]:
    """The rows of a CSV table written by ``write_rows``, numbers as floats but in the
    ``text`` columns; ``ValueError`` naming ``what`` when it has no ``column``."""
    import csv

    with open(path, newline="") as handle:
        reader = csv.DictReader(handle)
        if reader.fieldnames is None or column not in reader.fieldnames:
            raise ValueError(f"{path} is not {what} (no {column!r} column)")
        return [{key: value if key in text else
                 (float(value) if value not in ("", "nan") else math.nan)
                 for key, value in row.items()} for row in reader]


def write_dataset(path, ds) -> None:
    """Write ``ds`` to ``path`` as netCDF-4, atomically (see ``atomic_write``)."""
    atomic_write(path, lambda tmp: ds.to_netcdf(tmp, engine=ENGINE, format="NETCDF4",
                                                encoding=_encoding(ds)))


def _file_mode(path: str) -> int:
    try:
        return os.stat(path).st_mode & 0o7777
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def write_packings(path, packings: Sequence["Packing"], attrs: Mapping[str, Any], *,
                   params: "QuenchParameters | None" = None,
                   command: str | None = None) -> "xarray.Dataset":
    """Write ``packings`` to ``path`` as a schema-v1 netCDF file, atomically.

    See ``build_dataset`` for ``attrs``, ``params`` and ``command``. Returns the dataset
    written.
    """
    ds = build_dataset(packings, attrs, params=params, command=command)
    write_dataset(path, ds)
    return ds


def read_packings(path) -> "xarray.Dataset":
    """Load a packing file into memory (the file is closed on return).

    Raises ``FileNotFoundError`` when it does not exist and ``SchemaError`` when it is not
    a fricjam dataset of schema version 1.
    """
    import xarray as xr

    path = os.fspath(path)
    if not os.path.exists(path):
        raise FileNotFoundError(f"no such file: {path}")
    try:
        with xr.open_dataset(path, engine=ENGINE, decode_times=False,
                             decode_timedelta=False) as ds:
            ds = ds.load()
    except (OSError, ValueError) as err:
        raise SchemaError(f"{path} is not a readable netCDF file ({err})") from err
    version = ds.attrs.get("fricjam_schema")
    if version is None:
        raise SchemaError(f"{path} has no fricjam_schema attribute: not a fricjam dataset")
    if int(version) != SCHEMA_VERSION:
        raise SchemaError(f"{path} has fricjam_schema = {version}, this fricjam reads "
                          f"{SCHEMA_VERSION}")
    return ds


def stage_of(ds) -> str:
    """The stage that wrote a dataset: its ``stage`` attribute; a file without one (or
    with an empty one) is a packing file."""
    return str(ds.attrs.get("stage", "packing") or "packing")


def status_names(ds) -> np.ndarray:
    """The ``status`` of each packing as strings (decoded with ``flag_meanings`` and
    ``flag_values``, which default to ``0, 1, ...``); a value without a meaning reads
    ``unknown_<value>``. One-line errors for a status variable that cannot be decoded."""
    var = ds["status"]
    if "flag_meanings" not in var.attrs:
        raise ValueError(f"{stage_of(ds)} dataset: variable 'status' has no flag_meanings "
                         "attribute")
    meanings = str(var.attrs["flag_meanings"]).split()
    values = var.attrs.get("flag_values", np.arange(len(meanings)))
    values = [int(v) for v in np.atleast_1d(np.asarray(values)).ravel()]
    if len(values) != len(meanings):
        raise ValueError(f"{stage_of(ds)} dataset: status flag_values and flag_meanings "
                         "differ in length")
    lookup = dict(zip(values, meanings))
    return np.array([lookup.get(int(v), f"unknown_{int(v)}") for v in np.asarray(var.values)],
                    dtype=object)


class Point(NamedTuple):
    """A parameter point: model, ``N``, ``Na`` (0 for smooth disks) and ``mu``
    (``mu_eff`` for GA; canonical, ``canonical_mu``)."""

    model: str
    N: int
    Na: int
    mu: float


def canonical_mu(mu) -> float:
    """``mu`` to 12 significant digits, so that a value written ``3.16228`` in one file and
    computed as ``10**0.5`` in another name the same point."""
    return float(f"{float(mu):.12g}")


def curve_of(ds) -> tuple[str, int, int]:
    """``(model, N, Na)`` of a dataset: the curve an aggregate file (every ``mu``) is."""
    try:
        return str(ds.attrs["model"]), int(ds.attrs["N"]), int(ds.attrs["Na"])
    except KeyError as err:
        raise ValueError(f"{stage_of(ds)} dataset lacks the attribute {err.args[0]!r}") from None


def point_of(ds) -> Point:
    """The ``Point`` of a per-point dataset (packing, contacts, stability, modes)."""
    try:
        return Point(*curve_of(ds), canonical_mu(ds.attrs["mu"]))
    except KeyError as err:
        raise ValueError(f"{stage_of(ds)} dataset lacks the attribute {err.args[0]!r}") from None


#: Attributes that must agree between datasets of one run (a packing file and the
#: stability, contacts or modes file made from it); ``packings`` is the packing count.
MATCH_KEYS = ("model", "N", "Na", "mu", "seed", "packings", "config_hash")


def _differ(a, b) -> bool:
    if a is None or b is None:
        return True
    try:
        return not float(a) == float(b)
    except (TypeError, ValueError):
        return str(a) != str(b)


def mismatch(a, b, keys: Sequence[str] = MATCH_KEYS) -> str | None:
    """Why dataset ``b`` does not belong with dataset ``a`` (``MATCH_KEYS``, or the
    ``keys`` given), None when it does: the first key whose values differ, named with both
    values. A key neither dataset has is not compared."""
    for key in keys:
        if key == "packings":
            va, vb = a.sizes.get("packing"), b.sizes.get("packing")
        else:
            va, vb = a.attrs.get(key), b.attrs.get(key)
        if va is None and vb is None:
            continue
        if _differ(va, vb):
            return f"{key} differs: {vb} in the {stage_of(b)} file, {va} in the {stage_of(a)} file"
    return None


@dataclass
class PackingState:
    """The stored arrays of packing ``k`` of a dataset: enough to rebuild its particles
    (``particles.Particles.from_radii``) and evaluate its energy
    (``observables.forces``)."""

    model: str
    mu: float
    box_length: float
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    outer_radius: np.ndarray
    rim_radius: np.ndarray
    asperity_radius: np.ndarray
    n_asperities: np.ndarray
    ut: np.ndarray | None  # (N, N), upper triangle; CS only
    kt_ratio: float = KT_RATIO
    core_radius: np.ndarray | None = None  # GA core radii; None: the rim radii

    def __post_init__(self):
        if self.core_radius is None:
            self.core_radius = np.array(self.rim_radius, dtype=np.float64)

    @property
    def n(self) -> int:
        return len(self.x)

    @classmethod
    def of_packing(cls, packing) -> "PackingState":
        """The state of a ``protocol.Packing`` (its arrays, not copies)."""
        p = packing.particles
        return cls(model=packing.model, mu=float(packing.mu), box_length=packing.box_length,
                   x=packing.x, y=packing.y, theta=packing.theta, outer_radius=p.outer_radius,
                   rim_radius=p.rim_radius, asperity_radius=p.asperity_radius,
                   n_asperities=p.n_asperities, ut=packing.ut, kt_ratio=packing.kt_ratio,
                   core_radius=p.core_radius)


def packing_state(ds, k: int) -> PackingState:
    """Arrays of packing ``k`` (positional index along ``packing``) of a schema-v1 dataset.

    Smooth disks get ``rim_radius = outer_radius``, ``asperity_radius = 0`` and
    ``n_asperities = 0``; GA disks the ``core_radius`` of the file's ``protocol_ga_core``
    reading (``ga_geometry``); ``ut`` is the dense ``(N, N)`` CS history (upper triangle)
    or None.
    """
    from .particles import core_radius_of
    from .models import get_model

    model = get_model(ds.attrs["model"])
    count = ds.sizes["packing"]
    if not -count <= k < count:
        raise IndexError(f"packing {k} out of range: the dataset has {count}")
    k = k % count

    def row(name):
        return np.array(ds[name].values[k], dtype=np.float64)

    x, y, theta, outer = row("x"), row("y"), row("theta"), row("outer_radius")
    n = len(x)
    if model.asperities:
        rim, asp = row("rim_radius"), row("asperity_radius")
        nasp = np.array(ds["n_asperities"].values, dtype=np.int64)
        core = core_radius_of(rim, asp, ga_geometry(ds.attrs).ga_core)
    else:
        rim, asp, nasp = outer.copy(), np.zeros(n), np.zeros(n, np.int64)
        core = outer.copy()
    ut = None
    if model.history:
        ut = np.zeros((n, n))
        sel = np.asarray(ds["contact_packing"].values) == k
        ut[np.asarray(ds["contact_i"].values)[sel], np.asarray(ds["contact_j"].values)[sel]] = \
            np.asarray(ds["ut"].values)[sel]
    kt_ratio = float(ds.attrs.get("protocol_kt_ratio", KT_RATIO))
    return PackingState(model=model.name, mu=float(ds.attrs["mu"]),
                        box_length=float(ds.attrs["box_length"]), x=x, y=y, theta=theta,
                        outer_radius=outer, rim_radius=rim, asperity_radius=asp,
                        n_asperities=nasp, ut=ut, kt_ratio=kt_ratio, core_radius=core)


def ga_geometry(attrs):
    """The ``particles.GAGeometry`` a dataset's GA disks were built under, from its
    ``protocol_*`` attributes; a file written before a reading existed has that reading's
    default (the only one there was)."""
    import dataclasses

    from .particles import GAGeometry

    return GAGeometry(**{f.name: str(attrs.get(f"protocol_{f.name}", f.default))
                         for f in dataclasses.fields(GAGeometry)})
