"""Time limits of cluster jobs (``workflow/profiles/slurm/config.yaml``): the CPU seconds
of a packing bounded from above per model, and the minutes of a job of ``packings``."""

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
#: Minutes of every job beside its packings: start-up (Python, numba's cached kernels,
#: the scheduler's job step) and margin.
START_MINUTES = 5
#: The bound is on means, and packings have heavy tails (CS creeps at large ``mu``).
TAIL_FACTOR = 2


def asperity_factor(model: str, Na: int) -> float:
    """GA cost relative to ``Na = 16``, the only ``Na`` of the fitted table: not measured,
    assumed to grow linearly with the asperities per disk (0.75 + Na/64); 1 for the other
    models."""
    return 0.75 + Na / 64 if model == "ga" else 1.0


def packing_seconds(model: str, N: int, Na: int) -> float:
    """Upper estimate of the mean CPU seconds of one packing (``PACKING_COST``)."""
    a, p = PACKING_COST[model]
    return a * N ** p * asperity_factor(model, Na)


def job_minutes(model: str, N: int, Na: int, packings: int, attempt: int = 1) -> int:
    """Time limit in minutes of a job of ``packings`` packings, doubled with every retry:
    ``START_MINUTES`` plus ``TAIL_FACTOR`` times the estimate of its packings."""
    return attempt * (START_MINUTES
                      + int(TAIL_FACTOR * packings * packing_seconds(model, N, Na) / 60))


def study_cost(config) -> dict:
    """The size of a validated workflow config (``fricjam.configuration.validate_config``
    with ``workflow/schemas/config.schema.yaml``): its ``points``, ``packings`` (every seed
    of every point) and ``cpu_hours``, the packings at ``packing_seconds`` each: an upper
    estimate of the quenches' CPU time, as the bound is on the mean per packing."""
    from .configuration import packings_per_point

    counts = packings_per_point(config["studies"], config["packings_per_seed"])
    packings = {point: count * config["seeds"] for point, count in counts.items()}
    seconds = sum(count * packing_seconds(model, n, na)
                  for (model, n, na, _), count in packings.items())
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
            f"({cost['packings']:,} packings), at most about {cost['cpu_hours']:,.0f} "
            "CPU-hours of quenches by `fricjam.cluster.PACKING_COST`.")
