"""Where the heavy tail of CS costs goes: the dearest packings of a point, relaxation by
relaxation.

For each ``mu`` the script replays packings ``0..P-1`` of seed 0 (the streams of
``equivalence.py``) at ``N`` with a per-relaxation trace (``quench(..., trace=...)``) and
splits each packing's force evaluations three ways: the approach (short relaxations before
the first overshoot), long relaxations (at least ``LONG`` evaluations each, the slow creeps of
docs/performance.md#cs-relaxation) and the search's short relaxations. In the search it
also counts the ratchet: empty relaxations at the latest jammed density or above it
(within a quarter of the last step, the condition of the protocol's expansion), where a
jammed state, decompressed and compressed back, came back empty because its contacts slid
on the way, so that the onset moved up and the bracket broke.

The table gives, per point, the evaluations' mean over their median, the share of all
evaluations spent by the dearest ``DEAREST`` of the packings, how those dearest packings
spend theirs (approach, long relaxations, search), how many of them are led by long
relaxations and how many by the search, and the median search relaxations and ratchet
steps of the dearest against all packings. Appends it (machine, date, commit) to
benchmarks/results/cs_tail.md.

    python benchmarks/cs_tail.py --mus 1 10 --packings 256 --workers 2
"""

import argparse
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from _common import overrides, packing_rng, publish  # noqa: E402  (same folder)

RESULTS = Path(__file__).parent / "results" / "cs_tail.md"
#: Evaluations from which one relaxation counts as long.
LONG = 100_000
#: The share of a point's packings, the dearest by evaluations, that the table dissects.
DEAREST = 0.05


def ratchet_steps(phi, jammed):
    """Search relaxations that came back empty at the latest jammed density or above it
    (within a quarter of the step that led there), ``phi`` and ``jammed`` over the search
    (from the first overshoot on)."""
    count = 0
    latest = np.nan
    for m in range(phi.size):
        if jammed[m]:
            latest = phi[m]
        elif m > 0 and phi[m] >= latest - 0.25 * abs(phi[m] - phi[m - 1]):
            count += 1
    return count


def dissect(task):
    """One packing's split of evaluations, from its traced quench."""
    n, mu, k, settings = task
    from fricjam._numeric import set_threads
    from fricjam.protocol import QuenchParameters, quench

    set_threads(1)
    params = QuenchParameters(**settings)
    trace = np.zeros((params.max_minimizations, 4))
    packing = quench("cs", n, mu, 0, packing_rng(k), params, trace=trace)
    phi, energy_per_particle, evals, _ = trace[:packing.n_minimizations].T
    jammed = energy_per_particle >= params.vtol
    first = int(np.argmax(jammed)) if jammed.any() else phi.size
    long = evals >= LONG
    search = np.arange(phi.size) >= first
    return {"k": k, "status": packing.status, "evaluations": float(evals.sum()),
            "approach": float(evals[~search & ~long].sum()),
            "long": float(evals[long].sum()),
            "search": float(evals[search & ~long].sum()),
            "search_relaxations": int(search.sum()),
            "ratchet": ratchet_steps(phi[first:], jammed[first:])}


def table_row(mu, rows):
    """The table's row for the packings ``rows`` of one point."""
    evaluations = np.array([r["evaluations"] for r in rows])
    order = np.argsort(evaluations)[::-1]
    dear = [rows[i] for i in order[:max(1, round(DEAREST * len(rows)))]]
    spent = sum(r["evaluations"] for r in dear)
    share = {part: sum(r[part] for r in dear) / spent for part in ("approach", "long", "search")}
    led_long = sum(r["long"] > r["search"] for r in dear)
    median = float(np.median(evaluations))

    def med(items, key):
        return f"{np.median([r[key] for r in items]):.0f}"

    return (f"| {mu:g} | {len(rows)} | {evaluations.mean():.3g} | {median:.3g} | "
            f"{evaluations.mean() / median:.2f} | {len(dear)} | "
            f"{spent / evaluations.sum():.2f} | {share['approach']:.2f} | {share['long']:.2f} | "
            f"{share['search']:.2f} | {led_long} | {len(dear) - led_long} | "
            f"{med(dear, 'search_relaxations')} ({med(rows, 'search_relaxations')}) | "
            f"{med(dear, 'ratchet')} ({med(rows, 'ratchet')}) |")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--N", type=int, default=48)
    parser.add_argument("--mus", type=float, nargs="+", default=[1.0, 10.0])
    parser.add_argument("--packings", type=int, default=256, help="packings per point")
    parser.add_argument("--set", nargs="*", metavar="KEY=VALUE", default=[],
                        help="QuenchParameters overrides")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--no-record", action="store_true")
    args = parser.parse_args()
    if args.packings < 1:
        parser.error(f"--packings must be >= 1, got {args.packings}")
    settings = overrides(args.set)
    start = time.time()
    lines = []
    with ProcessPoolExecutor(args.workers) as pool:
        for mu in args.mus:
            tasks = [(args.N, mu, k, settings) for k in range(args.packings)]
            rows = []
            for done, row in enumerate(pool.map(dissect, tasks), 1):
                rows.append(row)
                if done % 32 == 0 or done == len(tasks):
                    print(f"mu = {mu:g}: {done} of {len(tasks)} packings", flush=True)
            lines.append(table_row(mu, rows))
    label = " ".join(args.set) or "defaults"
    text = "\n".join([
        f"CS N = {args.N} ({label}): packings 0..{args.packings - 1} of seed 0 per point, "
        f"{time.time() - start:.0f} s wall on {args.workers} workers. Evaluations per "
        f"packing; the dearest: the {DEAREST:.0%} of packings with the most, their "
        f"evaluations split into approach (short relaxations before the first overshoot), "
        f"long relaxations (at least {LONG} evaluations each) and the search's short "
        f"relaxations; led by: which of long relaxations and search spent more; medians of "
        f"the dearest (of all packings in brackets).", "",
        "| mu | packings | mean | median | mean / median | dearest | their share | "
        "approach | long | search | led by long | led by search | search relaxations | "
        "ratchet steps |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|", *lines])
    publish(RESULTS, text, keep=not args.no_record)


if __name__ == "__main__":
    main()
