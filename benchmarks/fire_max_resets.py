"""FIRE in deep GA grooves: the packings of ``fire_max_resets`` 0 (the engine before it)
against a shrinking largest step, and why FIRE stalls without it.

For each point (GA reading, ``mu_eff``; ``N = 48``, ``Na = 16``) both arms make packings
``0..P-1`` of seed 0 on one thread: statuses, mean and largest CPU seconds, mean force
evaluations, the largest relaxation (force evaluations) and ``<phi_J>`` of the ``ok``
ones. Then the stability of the FIRE step at the end of each ``ok`` packing of the
candidate arm: ``lambda_max dt_max**2`` of the mass-weighted Hessian of all disks
(semi-implicit Euler is stable below 4). Prints the table and appends it, with machine,
date and commit, to benchmarks/results/fire_max_resets.md.

    python benchmarks/fire_max_resets.py --packings 6
    python benchmarks/fire_max_resets.py --points inner:10 rim:10 rim:1 --packings 4 --no-record
"""

import argparse
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from _common import packing_rng, publish  # noqa: E402  (same folder)

RESULTS = Path(__file__).parent / "results" / "fire_max_resets.md"
POINTS = ("inner:10", "none:10", "rim:10", "rim:1", "inner:1")
N, NA = 48, 16
CANDIDATE = 10
TRACE_ROWS = 200_000


def one(job):
    """``(status, phi, cpu s, force evaluations, largest relaxation, lambda_max dt^2)`` of
    packing ``k`` of the point under ``fire_max_resets = resets``."""
    from fricjam._numeric import set_threads
    from fricjam.protocol import QuenchParameters, quench

    core, mu, resets, k = job
    set_threads(1)
    trace = np.zeros((TRACE_ROWS, 3))
    start = time.process_time()
    packing = quench("ga", N, mu, NA, packing_rng(k),
                     QuenchParameters(ga_core=core, fire_max_resets=resets), trace=trace)
    cpu = time.process_time() - start
    largest = int(trace[:min(packing.n_minimizations, TRACE_ROWS), 2].max())
    stiffness = step_stability(packing, mu) if packing.status == "ok" else np.nan
    return (packing.status, packing.phi, cpu, packing.n_force_evaluations, largest,
            stiffness)


def step_stability(packing, mu):
    """``lambda_max dt_max**2``: the largest eigenvalue of the Hessian of every disk over
    the relaxation's masses, times the square of FIRE's largest step."""
    from fricjam.geometry import candidate_pairs
    from fricjam.minimize import kernel_shapes_of, rotational_masses
    from fricjam.models import ga
    from fricjam.protocol import QuenchParameters

    shapes = kernel_shapes_of(packing.particles)
    n = len(packing.x)
    pi, pj = candidate_pairs(packing.x, packing.y, shapes.outer_radius, 1.0, 0.0, 0.0)
    hessian = ga.hessian(packing.x, packing.y, packing.theta, shapes.outer_radius,
                         shapes.rim_radius, shapes.asperity_radius, shapes.core_radius,
                         shapes.n_asperities, 1.0, 0.0, pi, pj, np.arange(n),
                         ga.scratch_buffer(shapes.n_asperities))
    mass = np.ones(3 * n)
    mass[2::3] = rotational_masses(packing.particles, "ga", mu)
    largest = np.linalg.eigvalsh(hessian / np.sqrt(np.outer(mass, mass)))[-1]
    dt_max = QuenchParameters().dt_max * 2.0 * float(np.min(shapes.outer_radius))
    return float(largest * dt_max**2)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", nargs="+", default=list(POINTS), metavar="CORE:MU")
    parser.add_argument("--packings", type=int, default=6, help="packings per arm")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--no-record", action="store_true")
    args = parser.parse_args()
    points = [(core, float(mu)) for core, mu in (p.split(":") for p in args.points)]
    jobs = [(core, mu, resets, k) for core, mu in points for resets in (0, CANDIDATE)
            for k in range(args.packings)]
    with ProcessPoolExecutor(args.workers) as pool:
        results = dict(zip(jobs, pool.map(one, jobs)))
    lines = [f"GA, N = {N}, Na = {NA}, default readings but the core; packings 0..P-1 of "
             "seed 0, one thread each.", "",
             "| core | mu_eff | fire_max_resets | packings | statuses | <phi_J> (ok) | "
             "mean CPU s | largest CPU s | mean force evals | largest relaxation | "
             "median lambda_max dt_max^2 (ok) |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for core, mu in points:
        for resets in (0, CANDIDATE):
            rows = [results[(core, mu, resets, k)] for k in range(args.packings)]
            status = [r[0] for r in rows]
            counts = ", ".join(f"{s} {status.count(s)}" for s in sorted(set(status)))
            ok = [r for r in rows if r[0] == "ok"]
            phi = f"{np.mean([r[1] for r in ok]):.4f}" if ok else "-"
            stiffness = (f"{np.median([r[5] for r in ok]):.2f}" if ok and resets else "-")
            lines.append(
                f"| {core} | {mu:g} | {resets} | {len(rows)} | {counts} | {phi} | "
                f"{np.mean([r[2] for r in rows]):.1f} | {max(r[2] for r in rows):.1f} | "
                f"{np.mean([r[3] for r in rows]):.3g} | {max(r[4] for r in rows):.3g} | "
                f"{stiffness} |")
    publish(RESULTS, "\n".join(lines) + "\n", keep=not args.no_record)


if __name__ == "__main__":
    main()
