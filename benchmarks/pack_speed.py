"""Speed of the packing engine: wall time per packing, force evaluations, cost per evaluation.

Runs the compressive quench with default parameters (one thread) for GA (Na = 16), CS and
frictionless disks over N and mu, and times one force evaluation against N up to 1024 on
random configurations at phi = 0.8. Prints a table and appends it, with machine, date and
commit, to benchmarks/results/pack_speed.md.

    python benchmarks/pack_speed.py                 # the full table (tens of minutes)
    python benchmarks/pack_speed.py --packings 1 --sizes 6 24 --mus 0.1 1
"""

import argparse
import datetime
import math
import platform
import subprocess
import time
from pathlib import Path

import numpy as np

from fricjam import __version__
from fricjam._numeric import set_threads
from fricjam.geometry import candidate_pairs
from fricjam.minimize import evaluate
from fricjam.models import MODEL_ID, ga
from fricjam.protocol import QuenchParameters, initial_state, make_particles, quench

RESULTS = Path(__file__).parent / "results" / "pack_speed.md"


def time_packings(model, n, mu, count):
    """Median wall time, force evaluations and statuses over ``count`` packings."""
    walls, evals, statuses = [], [], []
    for seed in range(count):
        packing = quench(model, n, mu, 16, np.random.default_rng(seed), QuenchParameters())
        walls.append(packing.wall_time_s)
        evals.append(packing.n_force_evaluations)
        statuses.append(packing.status)
    return float(np.median(walls)), float(np.median(evals)), statuses


def time_evaluation(model, n, mu, repeats=200):
    """Microseconds per force evaluation at phi = 0.8 on random positions."""
    unit = make_particles(model, n, mu, 16)
    x, y, theta = initial_state(n, np.random.default_rng(0))
    scale = math.sqrt(0.8 / np.sum(unit.area))
    p = unit.scaled(scale)
    pi, pj = candidate_pairs(x, y, p.outer_radius, 1.0, 0.0, 0.1 * p.outer_radius.min())
    buf = ga.scratch_buffer(p.n_asperities)
    arrays = [np.zeros(n) for _ in range(6)]
    ut = np.zeros((n, n)) if model == "cs" else np.zeros((1, 1))
    args = (MODEL_ID[model], x, y, theta, p.outer_radius, p.rim_radius, p.asperity_radius,
            p.n_asperities, 1.0, 0.0, pi, pj, ut, 1.0 / 3.0, mu, *arrays, False, buf)
    evaluate(*args)
    start = time.perf_counter()
    for _ in range(repeats):
        evaluate(*args)
    return 1e6 * (time.perf_counter() - start) / repeats


def machine():
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                                text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        commit = "unknown"
    cpu = platform.processor() or platform.machine()
    return (f"{datetime.datetime.now().isoformat(timespec='seconds')}, fricjam {__version__}, "
            f"commit {commit}, {platform.node()} ({cpu}, Python {platform.python_version()})")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--packings", type=int, default=3, help="packings per point")
    parser.add_argument("--sizes", type=int, nargs="+", default=[6, 24, 48, 96])
    parser.add_argument("--mus", type=float, nargs="+", default=[1e-3, 0.1, 1.0, 10.0])
    parser.add_argument("--models", nargs="+", default=["ga", "cs", "frictionless"])
    parser.add_argument("--eval-sizes", type=int, nargs="+", default=[48, 96, 256, 1024])
    parser.add_argument("--no-record", action="store_true", help="do not append results")
    args = parser.parse_args()
    set_threads(1)

    lines = ["| model | N | mu | packings | median s/packing | median force evals | "
             "us/eval | statuses |", "|---|---|---|---|---|---|---|---|"]
    for model in args.models:
        mus = [0.0] if model == "frictionless" else args.mus
        for n in args.sizes:
            for mu in mus:
                wall, evals, statuses = time_packings(model, n, mu or 1.0, args.packings)
                counts = {s: statuses.count(s) for s in sorted(set(statuses))}
                row = (f"| {model} | {n} | {mu:g} | {args.packings} | {wall:.3f} | "
                       f"{evals:.0f} | {1e6 * wall / max(evals, 1):.2f} | {counts} |")
                lines.append(row)
                print(row, flush=True)
    lines += ["", "Force evaluation cost on random configurations at phi = 0.8:", "",
              "| model | N | mu | us/eval | us/eval/particle |", "|---|---|---|---|---|"]
    for model, mu in (("ga", 0.1), ("frictionless", 1.0)):
        for n in args.eval_sizes:
            cost = time_evaluation(model, n, mu)
            row = f"| {model} | {n} | {mu:g} | {cost:.2f} | {cost / n:.4f} |"
            lines.append(row)
            print(row, flush=True)
    if not args.no_record:
        RESULTS.parent.mkdir(parents=True, exist_ok=True)
        with RESULTS.open("a") as out:
            out.write(f"\n## {machine()}\n\n" + "\n".join(lines) + "\n")
        print(f"recorded in {RESULTS}")


if __name__ == "__main__":
    main()
