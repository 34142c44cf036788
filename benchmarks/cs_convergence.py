"""Does every CS packing converge? Statuses, the balance check and the Coulomb bound over N
and mu.

For each ``(N, mu)`` the script makes packings ``0..P-1`` of seed 0 (the streams of
``equivalence.py``) with the given ``QuenchParameters`` overrides and reports: how many end
``ok`` and ``not_converged`` (and any other status); how many ``ok`` packings fail the
stability stage's force and torque balance check (residuals below 1e-3 of the mean normal
force); the largest ``xi = |f_t| / (mu f_n)`` over non-rattler contacts of ``ok`` packings
(the Coulomb bound: at most 1); the ``phi`` at which ``not_converged`` packings stopped;
median and mean CPU seconds and force evaluations per packing (costs have heavy tails:
the mean over the median says how heavy). Appends the table (machine, date,
commit) to benchmarks/results/cs_convergence.md.

    python benchmarks/cs_convergence.py --sizes 48 --packings 64 --workers 2
    python benchmarks/cs_convergence.py --sizes 96 --packings 32 --set dt_damped=0.2
"""

import argparse
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from _common import overrides, publish  # noqa: E402  (same folder)
from equivalence import one  # noqa: E402

RESULTS = Path(__file__).parent / "results" / "cs_convergence.md"
MUS = (1e-3, 0.01, 0.1, 1.0, 10.0)


def table_row(n, mu, rows):
    """One markdown row of the table for the packings ``rows`` of point ``(n, mu)``."""
    statuses = [r["status"] for r in rows]
    ok = [r for r in rows if r["status"] == "ok"]
    lost = [r["phi"] for r in rows if r["status"] == "not_converged"]
    others = {s: statuses.count(s) for s in sorted(set(statuses) - {"ok", "not_converged"})}
    phi_lost = f"{np.mean(lost):.4f}" if lost else "-"
    largest = max((r["max_xi"] for r in ok), default=float("nan"))
    return (f"| {n} | {mu:g} | {len(rows)} | {len(ok)} | {statuses.count('not_converged')} | "
            f"{others or '-'} | {sum(not r['stable'] for r in ok)} | {largest:.9f} | "
            f"{phi_lost} | {np.median([r['cpu'] for r in rows]):.2f} | "
            f"{np.median([r['evaluations'] for r in rows]):.0f} | "
            f"{np.mean([r['cpu'] for r in rows]):.2f} | "
            f"{np.mean([r['evaluations'] for r in rows]):.3g} |")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[48, 96])
    parser.add_argument("--mus", type=float, nargs="+", default=list(MUS))
    parser.add_argument("--packings", type=int, default=64, help="packings per point")
    parser.add_argument("--set", nargs="*", metavar="KEY=VALUE", default=[],
                        help="QuenchParameters overrides (default: none, today's defaults)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--no-record", action="store_true")
    args = parser.parse_args()
    for name, value in (("--packings", args.packings), ("--workers", args.workers)):
        if value < 1:
            parser.error(f"argument {name}: must be >= 1, got {value}")
    if min(args.sizes) < 6 or min(args.mus) <= 0:
        parser.error("argument --sizes/--mus: N must be >= 6 and mu > 0")
    changes = overrides(args.set)
    label = " ".join(args.set) or "(defaults)"
    jobs = [(label, changes, "cs", n, mu, 0, k)
            for n in args.sizes for mu in args.mus for k in range(args.packings)]
    wall = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        results = list(pool.map(one, jobs, chunksize=2))
    wall = time.perf_counter() - wall
    lines = [f"CS engine {label}: packings 0..{args.packings - 1} of seed 0 per point, "
             f"{wall:.0f} s wall on {args.workers} workers", "",
             "| N | mu | packings | ok | not_converged | other | ok failing balance | "
             "largest xi | phi of not_converged | median CPU s | median evaluations | "
             "mean CPU s | mean evaluations |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for n in args.sizes:
        for mu in args.mus:
            lines.append(table_row(n, mu, [r for job, r in zip(jobs, results)
                                           if job[3] == n and job[4] == mu]))
    publish(RESULTS, "\n".join(lines), keep=not args.no_record)


if __name__ == "__main__":
    main()
