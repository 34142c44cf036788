"""A batch of packings of one parameter point and seed (docs/model.md#quench-protocol;
``fricjam pack``).

``pack_batch`` makes ``count`` packings by the compressive quench (``protocol.quench``).
Packing ``k`` of root seed ``s`` uses the random stream
``numpy.random.default_rng(numpy.random.SeedSequence(s).spawn(count)[k])``, which does not
depend on ``count``: a batch of 1 reproduces the first packing of a batch of 3.

The dataset (schema v1, ``io.build_dataset``) carries ``model``, ``N``, ``Na``, ``mu``,
``seed`` and the ``config_hash`` of these with ``count`` and the protocol; a GA batch also
carries the per-pair-type friction the two-disk sliding test measures
(``measured_friction``), which the contacts stage divides by for ``xi_measured``.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import time
from dataclasses import dataclass

#: Overlap of the two-disk sliding test behind the ``measured_mu_eff_*`` attributes.
SLIDING_OVERLAP = 1e-6


@dataclass(frozen=True)
class Point:
    """One parameter point: ``model``, ``N`` disks, friction ``mu`` (``mu_eff`` for GA) and
    ``Na`` asperities on a small disk. The smooth models have ``Na = 0`` and frictionless
    disks ``mu = 0``; for them ``None`` means the same. ``resolved`` checks the point."""

    model: str
    N: int
    mu: float | None = None
    Na: int | None = None

    def resolved(self, geometry=None) -> "Point":
        """The point with ``mu`` a float and ``Na`` an int; ``ValueError`` whose message
        starts with the bad parameter's name otherwise. ``geometry`` is the
        ``particles.GAGeometry`` its GA particles are built with (``protocol.
        make_particles``; None: the default readings)."""
        from ..particles import GAGeometry
        from ..protocol import make_particles

        mu, na = friction_arguments(self.model, self.mu, self.Na)
        make_particles(self.model, self.N, mu, na, geometry or GAGeometry())
        return Point(self.model, int(self.N), mu, na)


def friction_arguments(model: str, mu, na) -> tuple[float, int]:
    """``(mu, Na)`` of a model, checked: ``mu > 0`` and finite unless frictionless (then 0
    or None), ``Na >= 3`` for GA, 0 or None for the smooth models."""
    from ..models import get_model

    descriptor = get_model(model)
    if not descriptor.asperities and na not in (None, 0):
        raise ValueError(f"Na must be 0 or omitted: model {model} has no asperities, got {na}")
    if descriptor.friction is None:
        if mu not in (None, 0.0):
            raise ValueError(f"mu must be 0 or omitted: model {model} has no friction, "
                             f"got {mu:g}")
        return 0.0, 0
    if mu is None:
        raise ValueError(f"mu is required for model {model}")
    if not (math.isfinite(mu) and mu > 0):
        raise ValueError(f"mu must be a positive finite number, got {mu:g}")
    if not descriptor.asperities:
        return float(mu), 0
    if na is None:
        raise ValueError(f"Na is required for model {model}")
    if na < 3:
        raise ValueError(f"Na must be an integer >= 3, got {na}")
    return float(mu), int(na)


def measured_friction(mu: float, na: int, geometry) -> dict:
    """Per-pair-type effective friction of the two-disk sliding test of GA disks under the
    readings ``geometry`` (``particles.GAGeometry``), as attributes: ``measured_mu_eff`` (a
    mapping pair type -> largest ``|f_t/f_n|``) and ``measured_mu_eff_overlap``."""
    return {"measured_mu_eff": dict(_sliding_test(float(mu), int(na), geometry)),
            "measured_mu_eff_overlap": SLIDING_OVERLAP}


@functools.lru_cache(maxsize=None)
def _sliding_test(mu: float, na: int, geometry) -> tuple:
    """The sliding test once per point (a twin search packs many batches of one point)."""
    from ..slide import measured_effective_friction

    measured = measured_effective_friction(mu, na, overlap=SLIDING_OVERLAP,
                                           geometry=geometry)
    return tuple((pair, float(value)) for pair, value in measured.items())


def batch_attributes(model: str, n_particles: int, mu: float, na: int, seed: int, count: int,
                     params) -> dict:
    """Key attributes of a batch, the GA measured friction, and its ``config_hash``."""
    from .. import io
    from ..models import get_model

    attrs = {"model": model, "N": n_particles, "Na": na, "mu": mu, "seed": seed}
    if get_model(model).asperities:
        attrs.update(measured_friction(mu, na, params.ga_geometry))
    attrs["config_hash"] = io.config_hash({
        "model": model, "N": n_particles, "Na": na, "mu": mu, "seed": seed,
        "count": count, "protocol": dataclasses.asdict(params)})
    return attrs


def quench_identity(params, model) -> str:
    """``io.config_hash`` of the ``QuenchParameters`` ``params`` as they bear on the packings
    of ``model`` (a name or a ``models.Model``): every field (the approach resolved,
    ``QuenchParameters.resolved_approach``), the GA geometry readings and
    ``rotation_residual`` only for a model with asperities, ``saddle_escapes`` only for
    one with a dynamical matrix, and of ``near_skin`` only whether GA evaluates a near list
    (any value > 0 gives the same packings bit for bit, tests/test_near_list.py). The
    workflow's pack rules carry it as a param, so that a
    changed default of fricjam reruns the packings it changes, and only those."""
    from .. import io
    from ..models import GAGeometry, get_model

    resolved = dataclasses.asdict(params)
    # the approach as it bears on this model, so that a model whose approach a new default
    # leaves as it was keeps its packings
    resolved["approach"] = params.resolved_approach(model)
    near_skin = resolved.pop("near_skin")
    if get_model(model).asperities:
        resolved["near_list"] = near_skin > 0
    if not get_model(model).asperities:
        for reading in dataclasses.fields(GAGeometry):
            del resolved[reading.name]
        del resolved["rotation_residual"]
    if not get_model(model).hessian:
        del resolved["saddle_escapes"]
    return io.config_hash(resolved)


def make_packing(model, n_particles: int, mu: float, na: int, rng, params):
    """One packing of the pack stage: ``protocol.quench``, then, for a model with a
    dynamical matrix and ``params.saddle_escapes`` > 0, the saddle escape of an ``ok``
    onset state (``fricjam.saddle``, docs/model.md#saddle-escape), relaxed with the
    quench's own minimizer and settings; it stays a packing at onset while ``V/N`` is in
    the quench's window. ``extra['n_saddle_escapes']`` counts the kicks; ``energy`` and
    ``pressure`` are those of the final state, ``cpu_time_s`` the quench's alone."""
    from ..geometry import wrap_positions
    from ..io import PackingState
    from ..minimize import CONVERGED, relax_state, rotational_masses
    from ..models import get_model
    from ..observables import forces, virial_pressure
    from ..protocol import quench, relaxation_settings
    from ..saddle import escape_saddles

    packing = quench(model, n_particles, mu, na, rng, params)
    m = get_model(model)
    packing.extra["n_saddle_escapes"] = 0
    if not (packing.status == "ok" and m.hessian and params.saddle_escapes):
        return packing
    p, box, mu = packing.particles, packing.box_length, float(packing.mu)
    settings = relaxation_settings(params, m)
    masses = rotational_masses(p, m, mu)
    state = PackingState.of_packing(packing)

    def relax(x, y, theta):
        result = relax_state(m, p, x, y, theta, settings, masses, box)
        return result.energy, result.outcome

    def jammed(energy, outcome):
        return (outcome == CONVERGED
                and params.vtol < energy / n_particles < params.window * params.vtol)

    escapes = escape_saddles(m, state, int(params.saddle_escapes), relax, jammed)
    packing.extra["n_saddle_escapes"] = escapes
    if escapes:
        wrap_positions(packing.x, packing.y, box, 0.0)
        packing.energy = forces(m, PackingState.of_packing(packing)).energy
        packing.extra["pressure"] = virial_pressure(m, p, packing.x, packing.y,
                                                    packing.theta, box, None, mu,
                                                    params.kt_ratio)
    return packing


def pack_batch(model: str, n_particles: int, mu: float, na: int, seed: int, count: int,
               params, *, command: str | None = None, progress=None):
    """The packing dataset of ``count`` quenches of root seed ``seed`` (module docstring).

    ``params``: ``protocol.QuenchParameters``; ``progress``: optional callable
    ``progress(packing, seconds)`` after each packing. ``command`` goes into ``history``.
    """
    import numpy as np

    from .. import io

    if count < 1:
        raise ValueError(f"count must be >= 1, got {count}")
    attrs = batch_attributes(model, n_particles, mu, na, seed, count, params)
    packings = []
    for stream in np.random.SeedSequence(seed).spawn(count):
        start = time.perf_counter()
        packing = make_packing(model, n_particles, mu, na, np.random.default_rng(stream),
                               params)
        packings.append(packing)
        if progress is not None:
            progress(packing, time.perf_counter() - start)
    return io.build_dataset(packings, attrs, params=params,
                            command=command or "fricjam.stages.pack.pack_batch")
