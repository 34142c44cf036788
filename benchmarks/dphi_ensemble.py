"""Initial compression step dphi = 1e-4 (default) against 1e-3: ensembles, not seeds.

Per-seed comparisons cannot decide whether a coarser first step biases the packings,
because any change of the protocol sends a seed to another packing. This script makes the
same seeds with both steps and compares the ensembles: mean and spread of phi_J, z_pp and
nu (constraint-counting rattlers), a two-sample Kolmogorov-Smirnov test of phi_J, and the
CPU time per packing. Packings run in a process pool (one thread each). Appends the table
(machine, date, commit) to benchmarks/results/dphi_ensemble.md.

    python benchmarks/dphi_ensemble.py --model ga --N 48 --mu 0.1 --packings 64 --workers 2
"""

import argparse
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from _common import publish  # noqa: E402  (same folder)

RESULTS = Path(__file__).parent / "results" / "dphi_ensemble.md"
STEPS = (1e-4, 1e-3)


def one(job):
    """``(dphi, k, status, phi, z_pp, nu, cpu seconds)`` of packing ``k`` of seed 0."""
    from fricjam._numeric import set_threads
    from fricjam.analysis import ContactSummary
    from fricjam.protocol import QuenchParameters, quench

    model, n, mu, na, count, k, dphi = job
    set_threads(1)
    stream = np.random.SeedSequence(0).spawn(count)[k]
    start = time.process_time()
    packing = quench(model, n, mu, na, np.random.default_rng(stream),
                     QuenchParameters(dphi=dphi))
    cpu = time.process_time() - start
    summary = ContactSummary().compute(model, packing, mu=mu)
    return dphi, k, packing.status, packing.phi, summary.z_pp, summary.nu, cpu


def _stats(values):
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    sem = values.std(ddof=1) / np.sqrt(values.size) if values.size > 1 else np.nan
    return values.mean(), values.std(ddof=1) if values.size > 1 else np.nan, sem


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="ga", choices=("ga", "cs", "frictionless"))
    parser.add_argument("--N", type=int, default=48)
    parser.add_argument("--mu", type=float, default=0.1)
    parser.add_argument("--Na", type=int, default=16)
    parser.add_argument("--packings", type=int, default=64)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--no-record", action="store_true")
    args = parser.parse_args()
    from scipy.stats import ks_2samp

    na = args.Na if args.model == "ga" else 0
    jobs = [(args.model, args.N, args.mu, na, args.packings, k, dphi)
            for k in range(args.packings) for dphi in STEPS]
    wall = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        results = list(pool.map(one, jobs))
    wall = time.perf_counter() - wall
    by_step = {dphi: [r for r in results if r[0] == dphi and r[2] == "ok"] for dphi in STEPS}
    lines = [f"{args.model} N = {args.N}, Na = {na}, mu = {args.mu:g}, packings 0.."
             f"{args.packings - 1} of seed 0, {args.workers} workers, {wall:.0f} s wall", "",
             "| dphi | ok | phi_J mean +- sem (std) | z_pp mean +- sem | nu mean +- sem | "
             "CPU s / packing |", "|---|---|---|---|---|---|"]
    for dphi in STEPS:
        rows = by_step[dphi]
        phi, z, nu = (_stats([r[i] for r in rows]) for i in (3, 4, 5))
        cpu = np.mean([r[6] for r in results if r[0] == dphi])
        lines.append(f"| {dphi:g} | {len(rows)}/{args.packings} | {phi[0]:.5f} +- {phi[2]:.5f} "
                     f"({phi[1]:.4f}) | {z[0]:.4f} +- {z[2]:.4f} | {nu[0]:.4f} +- {nu[2]:.4f} "
                     f"| {cpu:.2f} |")
    a = [r[3] for r in by_step[STEPS[0]]]
    b = [r[3] for r in by_step[STEPS[1]]]
    test = ks_2samp(a, b)
    same = sum(1 for ra in by_step[STEPS[0]] for rb in by_step[STEPS[1]]
               if ra[1] == rb[1] and ra[3] == rb[3])
    lines += ["", f"phi_J difference of means {np.mean(b) - np.mean(a):+.5f}; KS D = "
              f"{test.statistic:.3f}, p = {test.pvalue:.3f}; same phi_J seed by seed: "
              f"{same} of {min(len(a), len(b))}"]
    publish(RESULTS, "\n".join(lines) + "\n", keep=not args.no_record)


if __name__ == "__main__":
    main()
