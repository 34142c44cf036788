"""A batch of packings of one parameter point and seed (docs/model.md#protocol;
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
import time

#: Overlap of the two-disk sliding test behind the ``measured_mu_eff_*`` attributes.
SLIDING_OVERLAP = 1e-6


def measured_friction(mu: float, na: int, large_asperities: str) -> dict:
    """Per-pair-type effective friction of the two-disk sliding test, as attributes:
    ``measured_mu_eff`` (a mapping pair type -> largest ``|f_t/f_n|``) and
    ``measured_mu_eff_overlap``."""
    return {"measured_mu_eff": dict(_sliding_test(float(mu), int(na), large_asperities)),
            "measured_mu_eff_overlap": SLIDING_OVERLAP}


@functools.lru_cache(maxsize=None)
def _sliding_test(mu: float, na: int, large_asperities: str) -> tuple:
    """The sliding test once per point (a twin search packs many batches of one point)."""
    from ..slide import measured_effective_friction

    measured = measured_effective_friction(mu, na, overlap=SLIDING_OVERLAP,
                                           large_asperities=large_asperities)
    return tuple((pair, float(value)) for pair, value in measured.items())


def batch_attributes(model: str, n_particles: int, mu: float, na: int, seed: int, count: int,
                     params) -> dict:
    """Key attributes of a batch, the GA measured friction, and its ``config_hash``."""
    from .. import io

    attrs = {"model": model, "N": n_particles, "Na": na, "mu": mu, "seed": seed}
    if model == "ga":
        attrs.update(measured_friction(mu, na, params.large_asperities))
    attrs["config_hash"] = io.config_hash({
        "model": model, "N": n_particles, "Na": na, "mu": mu, "seed": seed,
        "count": count, "protocol": dataclasses.asdict(params)})
    return attrs


def pack_batch(model: str, n_particles: int, mu: float, na: int, seed: int, count: int,
               params, *, command: str | None = None, progress=None):
    """The packing dataset of ``count`` quenches of root seed ``seed`` (module docstring).

    ``params``: ``protocol.QuenchParameters``; ``progress``: optional callable
    ``progress(packing, seconds)`` after each packing. ``command`` goes into ``history``.
    """
    import numpy as np

    from .. import io
    from ..protocol import quench

    if count < 1:
        raise ValueError(f"count must be >= 1, got {count}")
    attrs = batch_attributes(model, n_particles, mu, na, seed, count, params)
    packings = []
    for stream in np.random.SeedSequence(seed).spawn(count):
        start = time.perf_counter()
        packing = quench(model, n_particles, mu, na, np.random.default_rng(stream), params)
        packings.append(packing)
        if progress is not None:
            progress(packing, time.perf_counter() - start)
    return io.build_dataset(packings, attrs, params=params,
                            command=command or "fricjam.stages.pack.pack_batch")
