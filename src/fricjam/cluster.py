"""Time limits of cluster jobs (``workflow/profiles/slurm/config.yaml``): the CPU seconds
of a packing estimated per model (a bound fitted at ``Na = 16``, measured factors for the
other asperity counts), and the minutes of a job of ``packings``."""

import math

#: Model -> ``(a, p)`` of the bound ``a N^p`` on the mean CPU seconds per packing (one
#: thread; GA at ``Na = 16``) that ``benchmarks/scaling.py`` fits to the finite-size
#: study's per-point table (``packing_cost_bound``), as recorded in the section of
#: ``benchmarks/results/scaling.md`` that ``PACKING_COST_RECORD`` names: the run of
#: 2026-12-22 (commit 8c9166c), its CS rows measured again with the search's expansion
#: (``scaling.py --remeasure cs``, 8 packings a point); ``tests/test_cluster.py`` refits it
#: from that record.
PACKING_COST = {"frictionless": (0.00259, 1.42), "ga": (0.00932, 1.51),
                "cs": (0.00468, 1.85)}
#: The key (``fricjam.records.section``) of the scaling record ``PACKING_COST`` is fitted to.
PACKING_COST_RECORD = "2026-12-24T11:56:00"
#: GA cost relative to ``Na = 16``, the count of ``PACKING_COST``'s table: ``Na -> ((mu_eff,
#: factor), ...)`` by increasing ``mu_eff``, the mean CPU per packing over that of
#: ``Na = 16`` at the same ``mu_eff``, measured in one run at ``N = 48`` by
#: ``benchmarks/asperity_cost.py``, as recorded in the section of
#: ``benchmarks/results/asperity_cost.md`` that ``ASPERITY_FACTOR_RECORD`` names
#: (``tests/test_cluster.py`` reads it back). The factor is taken to hold at every ``N``.
ASPERITY_FACTOR = {
    8: ((0.0001, 1.8), (0.000316228, 7.6), (0.001, 0.87), (0.003, 0.77),
         (0.01, 0.49), (0.03, 1.15), (0.1, 0.86), (0.3, 1.12),
         (1.0, 0.64), (3.0, 0.92), (10.0, 0.88)),
    32: ((0.0001, 0.45), (0.000316228, 2.3), (0.001, 2.57), (0.003, 2.81),
          (0.01, 1.47), (0.03, 1.43), (0.1, 1.6), (0.3, 1.27),
          (1.0, 1.11), (3.0, 1.73), (10.0, 1.6)),
}
#: The key of the record ``ASPERITY_FACTOR`` is read from.
ASPERITY_FACTOR_RECORD = "2026-12-24T14:17:40"
#: Minutes of every job beside its packings: start-up (Python, numba's cached kernels,
#: the scheduler's job step) and margin.
START_MINUTES = 5
#: The bound is on means, and packings have heavy tails (CS creeps at large ``mu``).
TAIL_FACTOR = 2


def asperity_factor(model: str, Na: int, mu: float) -> float:
    """GA cost relative to ``Na = 16`` at this ``mu_eff`` (``ASPERITY_FACTOR``): linear in
    ``log mu_eff`` between the measured values (the nearest one outside them), then linear in
    ``Na`` through the measured counts and 1 at ``Na = 16``, beyond them along the nearest
    segment, never below the least of those factors; 1 for the other models."""
    if model != "ga":
        return 1.0
    known = sorted([(16, 1.0)] + [(na, _at_mu(table, mu))
                                  for na, table in ASPERITY_FACTOR.items()])
    right = next((k for k in range(1, len(known)) if Na <= known[k][0]), len(known) - 1)
    (n0, f0), (n1, f1) = known[right - 1], known[right]
    return max(f0 + (f1 - f0) * (Na - n0) / (n1 - n0), min(f for _, f in known))


def _at_mu(table, mu: float) -> float:
    """A factor of ``ASPERITY_FACTOR`` at ``mu``: linear in ``log mu`` between its rows,
    the nearest row's outside them."""
    import numpy as np

    mus, factors = zip(*table)
    return float(np.interp(math.log(mu), np.log(mus), factors))


def packing_seconds(model: str, N: int, Na: int, mu: float) -> float:
    """Estimate of the mean CPU seconds of one packing: ``PACKING_COST``'s bound times the
    ``asperity_factor``."""
    a, p = PACKING_COST[model]
    return a * N ** p * asperity_factor(model, Na, mu)


def job_minutes(model: str, N: int, Na: int, mu: float, packings: int,
                attempt: int = 1) -> int:
    """Time limit in minutes of a job of ``packings`` packings, doubled with every retry:
    ``START_MINUTES`` plus ``TAIL_FACTOR`` times the estimate of its packings."""
    return attempt * (START_MINUTES
                      + int(TAIL_FACTOR * packings * packing_seconds(model, N, Na, mu) / 60))


def study_cost(config) -> dict:
    """The size of a validated workflow config (``fricjam.configuration.validate_config``
    with ``workflow/schemas/config.schema.yaml``): its ``points``, ``packings`` (every seed
    of every point) and ``cpu_hours``, the packings at ``packing_seconds`` each: an estimate
    of the quenches' CPU time from above where the bound holds (its table's means), scaled by
    measured ratios for the other asperity counts."""
    from .configuration import packings_per_point

    counts = packings_per_point(config["studies"], config["packings_per_seed"])
    packings = {point: count * config["seeds"] for point, count in counts.items()}
    seconds = sum(count * packing_seconds(model, n, na, float(mu))
                  for (model, n, na, mu), count in packings.items())
    return {"points": len(packings), "packings": sum(packings.values()),
            "cpu_hours": seconds / 3600}


def cost_text(config_path, root=".") -> str:
    """One sentence on the size of the study ``config_path`` (``study_cost``; paths from
    the repository's ``root``), for docs/cluster.md (its ``cluster-cost`` block, filled by
    ``python -m fricjam.records``)."""
    from pathlib import Path

    import yaml

    from .configuration import validate_config

    config = validate_config(yaml.safe_load((Path(root) / config_path).read_text()),
                             Path(root) / "workflow" / "schemas" / "config.schema.yaml",
                             str(config_path))
    cost = study_cost(config)
    return (f"`{Path(config_path).as_posix()}`: {cost['points']} points, "
            f"{config['seeds']} seeds of {config['packings_per_seed']} packings each "
            f"({cost['packings']:,} packings), about {cost['cpu_hours']:,.0f} CPU-hours of "
            "quenches by `fricjam.cluster.packing_seconds`, the estimate from above that the "
            "time limits rest on.")
