"""GA's cost against its asperities per disk: the factors by which the cluster's time
limits scale the cost bound of ``Na = 16`` (``fricjam.cluster.ASPERITY_FACTOR``).

The cost bound (``fricjam.cluster.PACKING_COST``, ``benchmarks/scaling.py``) is fitted to
GA at ``Na = 16`` only. This measures, in one run, the mean CPU seconds (one thread) and
force evaluations per packing of GA at ``--N`` (default 48), packings ``0..P-1`` of seed 0,
for every ``Na`` of ``--Na`` at every ``mu_eff`` of ``--mu`` (default: the paper's grid of
``config/paper.yaml`` and the default study's smaller values), and prints each mean CPU
over the one of ``Na = 16`` at the same ``mu_eff``: the factor, rounded up to 2 decimals
(``asperity_factors``). Appends the table (machine, date, commit) to
benchmarks/results/asperity_cost.md.

    python benchmarks/asperity_cost.py --packings 8
"""

import argparse
import math
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from _common import publish  # noqa: E402  (same folder)
from scaling import _load_kernels, _packing_cost  # noqa: E402

RESULTS = Path(__file__).parent / "results" / "asperity_cost.md"
#: the count of the cost bound's table, which every factor is relative to
REFERENCE_NA = 16
MUS = (1e-4, 3.16228e-4, 1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3, 1.0, 3.0, 10.0)


def cost_table(n, counts, mus, packings, workers):
    """``{(Na, mu): (mean CPU s, mean force evaluations, statuses)}`` of GA at ``n``."""
    jobs = [("ga", n, na, mu, k) for mu in mus for na in counts for k in range(packings)]
    with ProcessPoolExecutor(workers, initializer=_load_kernels) as pool:
        costs = list(pool.map(_packing_cost, jobs, chunksize=1))
    table = {}
    for index in range(0, len(jobs), packings):
        _, _, na, mu, _ = jobs[index]
        cpu, evals, statuses = zip(*costs[index:index + packings])
        table[(na, mu)] = (float(np.mean(cpu)), float(np.mean(evals)),
                           {s: statuses.count(s) for s in sorted(set(statuses))})
    return table


def asperity_factors(table):
    """``{Na: ((mu, factor), ...)}`` for every ``Na`` but ``REFERENCE_NA``: the mean CPU
    over that of ``REFERENCE_NA`` at the same ``mu``, rounded up to 2 decimals, by
    increasing ``mu``."""
    counts = sorted({na for na, _ in table} - {REFERENCE_NA})
    mus = sorted({mu for _, mu in table})
    return {na: tuple((mu, math.ceil(100 * table[(na, mu)][0]
                                     / table[(REFERENCE_NA, mu)][0] - 1e-9) / 100)
                      for mu in mus) for na in counts}


def table_text(n, packings, table):
    """The recorded table: per ``mu_eff``, mean CPU s / evaluations of every ``Na``, and
    the factors; then the factors as ``fricjam.cluster.ASPERITY_FACTOR`` holds them."""
    counts = sorted({na for na, _ in table})
    mus = sorted({mu for _, mu in table})
    others = [na for na in counts if na != REFERENCE_NA]
    factors = asperity_factors(table)
    lines = [f"GA N = {n}, packings 0..{packings - 1} of seed 0 per point, one thread each. "
             "Mean CPU s / mean force evaluations per packing, and the mean CPU over that of "
             f"Na = {REFERENCE_NA} at the same mu_eff (rounded up):", "",
             "| mu_eff | " + " | ".join(f"Na = {na}" for na in counts) + " | "
             + " | ".join(f"factor Na = {na}" for na in others) + " | lost |",
             "|---|" + "---|" * (len(counts) + len(others) + 1)]
    for index, mu in enumerate(mus):
        cells = [f"{table[(na, mu)][0]:.3g} / {table[(na, mu)][1]:.3g}" for na in counts]
        cells += [f"{factors[na][index][1]:.2f}" for na in others]
        lost = sum(count for na in counts for status, count in table[(na, mu)][2].items()
                   if status != "ok")
        lines.append(f"| {mu:g} | " + " | ".join(cells) + f" | {lost} |")
    lines += ["", f"Factors (fricjam.cluster.ASPERITY_FACTOR): {factors}"]
    return "\n".join(lines) + "\n"


def recorded_factors(text):
    """The factors of the last table ``table_text`` wrote into ``text``."""
    import ast

    line = text[text.rindex("Factors (fricjam.cluster.ASPERITY_FACTOR): "):].splitlines()[0]
    return ast.literal_eval(line.split(": ", 1)[1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--N", type=int, default=48)
    parser.add_argument("--Na", type=int, nargs="+", default=[8, REFERENCE_NA, 32])
    parser.add_argument("--mu", type=float, nargs="+", default=list(MUS))
    parser.add_argument("--packings", type=int, default=8, help="packings per point")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--no-record", action="store_true")
    args = parser.parse_args()
    if REFERENCE_NA not in args.Na:
        parser.error(f"--Na must include {REFERENCE_NA}, the count the factors are relative to")
    table = cost_table(args.N, args.Na, args.mu, args.packings, args.workers)
    publish(RESULTS, table_text(args.N, args.packings, table), keep=not args.no_record)


if __name__ == "__main__":
    main()
