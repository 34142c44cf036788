"""Time limits of cluster jobs (``workflow/profiles/slurm/config.yaml``): the CPU seconds
of a packing bounded from above per model, and the minutes of a job of ``packings``."""

#: Model -> ``(a, p)`` of the bound ``a N^p`` on the mean CPU seconds per packing (one
#: thread; GA at ``Na = 16``) that ``benchmarks/scaling.py`` fits to the finite-size
#: study's per-point table (``packing_cost_bound``), as recorded in
#: ``benchmarks/results/scaling.md`` (run of 2026-12-22, commit 8c9166c);
#: ``tests/test_cluster.py`` refits it from that record.
PACKING_COST = {"frictionless": (0.00259, 1.42), "ga": (0.00932, 1.51),
                "cs": (0.00221, 2.22)}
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
