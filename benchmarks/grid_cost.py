"""What a study's grid costs, measured at its own points: the CPU-hours of its quenches.

``fricjam.cluster.study_cost`` prices a study by the cluster's cost bound
(``fricjam.cluster.packing_seconds``), an estimate from above that sets time limits: one
curve ``a N^p`` per model through the dearest mean of the finite-size table, times GA's
asperity factor. This measures instead, in one run, the mean CPU seconds (one thread) and
force evaluations per packing of every point of a config's studies (default
``config/paper.yaml``), packings ``0..P-1`` of seed 0 under the config's protocol, and
prints per point the mean with its standard error, the lost packings and the bound over the
mean (``bound / mean`` below 1: the bound, and so the time limit's estimate, is short).
The study's CPU-hours are every point's mean times its packings (seeds times packings per
seed), with the standard error that the points' means carry; the last line gives them
beside the bound's. Appends the table (machine, date, commit) to
benchmarks/results/grid_cost.md; ``--N`` restricts the points to some sizes (their
CPU-hours are then those sizes' share).

    python benchmarks/grid_cost.py --packings 8
"""

import argparse
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np

from fricjam.records import GRID_COST, GRID_COST_LINE

from _common import REPO, publish  # noqa: E402  (same folder)
from scaling import _load_kernels, _packing_cost  # noqa: E402

RESULTS = Path(__file__).parent / "results" / GRID_COST


def grid(config_path, sizes=None):
    """The validated config at ``config_path`` (from the repository's root) and its points ``{(model, N, Na, mu):
    packings}`` (every seed; ``mu`` a float), those of ``sizes`` only when given."""
    import yaml

    from fricjam.configuration import packings_per_point, validate_config

    config = validate_config(yaml.safe_load((REPO / config_path).read_text()),
                             REPO / "workflow" / "schemas" / "config.schema.yaml",
                             str(config_path))
    counts = packings_per_point(config["studies"], config["packings_per_seed"])
    points = {(model, n, na, float(mu)): count * config["seeds"]
              for (model, n, na, mu), count in counts.items()
              if sizes is None or n in sizes}
    if not points:
        raise SystemExit(f"grid_cost.py: error: --N {sizes}: no point of {config_path} "
                         "has these sizes")
    return config, points


def measure(points, protocol, packings, workers):
    """``{point: (CPU s, force evaluations, statuses)}`` per packing, packings
    ``0..packings-1`` of seed 0 of every point, the dearest points (by the cluster's bound)
    first; prints a line as each point finishes."""
    from fricjam.cluster import packing_seconds

    order = sorted(points, key=lambda point: -packing_seconds(*point))
    done = {point: [] for point in order}
    begin = time.monotonic()
    with ProcessPoolExecutor(workers, initializer=_load_kernels) as pool:
        futures = {pool.submit(_packing_cost, (*point, k), protocol): point
                   for point in order for k in range(packings)}
        for future in as_completed(futures):
            point = futures[future]
            done[point].append(future.result())
            if len(done[point]) == packings:
                finished = sum(len(v) == packings for v in done.values())
                cpu = np.mean([c for c, _, _ in done[point]])
                print(f"[{finished}/{len(order)} points, {time.monotonic() - begin:.0f} s] "
                      f"{_name(point)}: {cpu:.3g} CPU s a packing", file=sys.stderr,
                      flush=True)
    return done


def _name(point):
    model, n, na, mu = point
    return (f"{model} N {n}" + (f" Na {na}" if model == "ga" else "")
            + (f" mu {mu:g}" if model != "frictionless" else ""))


def point_costs(done):
    """``{point: (mean CPU s, its standard error, mean force evaluations, lost)}``."""
    costs = {}
    for point, rows in done.items():
        cpu = np.array([c for c, _, _ in rows], dtype=float)
        error = float(cpu.std(ddof=1) / math.sqrt(len(cpu))) if len(cpu) > 1 else math.nan
        costs[point] = (float(cpu.mean()), error, float(np.mean([e for _, e, _ in rows])),
                        sum(status != "ok" for _, _, status in rows))
    return costs


def grid_hours(points, costs):
    """``(CPU-hours, standard error, {model: CPU-hours})`` of the study: every point's
    mean CPU times its packings."""
    hours = {}
    variance = 0.0
    for point, count in points.items():
        mean, error, _, _ = costs[point]
        hours[point[0]] = hours.get(point[0], 0.0) + count * mean / 3600
        variance += (count * error / 3600) ** 2 if math.isfinite(error) else 0.0
    return sum(hours.values()), math.sqrt(variance), hours


def table_text(config_path, points, costs, packings, sizes=None):
    """The recorded table: every point's mean CPU s and evaluations, lost packings and the
    bound over the mean, by model, N, Na and mu; then the study's CPU-hours."""
    from fricjam.cluster import packing_seconds

    total, error, by_model = grid_hours(points, costs)
    lines = [f"`{config_path}`" + (f", N = {', '.join(map(str, sizes))} only" if sizes else "")
             + f": packings 0..{packings - 1} of seed 0 at every point, one thread each. "
             "Mean CPU s per packing +- its standard error, mean force evaluations, lost "
             "packings (status not ok), the cluster's bound (fricjam.cluster."
             "packing_seconds) over the mean:", "",
             "| point | CPU s | evaluations | lost | bound / mean |", "|---|---|---|---|---|"]
    for point in sorted(points, key=lambda p: (p[0], p[1], p[2], p[3])):
        mean, err, evals, lost = costs[point]
        bound = packing_seconds(*point)
        lines.append(f"| {_name(point)} | {mean:.3g} +- {err:.2g} | {evals:.3g} | {lost} | "
                     f"{bound / mean:.2f} |")
    shares = ", ".join(f"{model} {hours:,.0f}" for model, hours in sorted(by_model.items()))
    bound_hours = sum(count * packing_seconds(*point) for point, count in points.items()) / 3600
    lines += ["", f"{GRID_COST_LINE}{total:,.0f} +- {error:,.0f} measured ({shares}), "
              f"{sum(points.values()):,} packings; by the cluster's bound "
              f"{bound_hours:,.0f}."]
    return "\n".join(lines) + "\n"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default="config/paper.yaml",
                        help="the study (from the repository's root)")
    parser.add_argument("--N", type=int, nargs="+", default=None,
                        help="only the points of these sizes")
    parser.add_argument("--packings", type=int, default=8, help="packings per point")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--no-record", action="store_true")
    args = parser.parse_args()
    if args.packings < 2:
        parser.error("--packings must be at least 2 (a mean's standard error needs two)")
    if not (REPO / args.config).is_file():
        parser.error(f"--config {args.config}: no such file (paths are from the repository's "
                     "root)")
    config, points = grid(args.config, args.N)
    done = measure(points, config["protocol"], args.packings, args.workers)
    publish(RESULTS, table_text(args.config, points, point_costs(done), args.packings, args.N),
            keep=not args.no_record)


if __name__ == "__main__":
    main()
