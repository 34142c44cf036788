"""Zero-density start against the jump to the first touching density, seed by seed.

For each model and seed, makes the packing both ways and reports whether phi_J agrees to
the last digit, the largest position difference, and the relaxations and time saved.
Appends the table (machine, date, commit) to benchmarks/results/start_equivalence.md.

    python benchmarks/start_equivalence.py --N 24 --seeds 8
"""

import argparse
from pathlib import Path

import numpy as np

from fricjam._numeric import set_threads
from fricjam.models import MAIN_NA
from fricjam.protocol import QuenchParameters, quench

from _common import add_row, record  # noqa: E402  (same folder)

RESULTS = Path(__file__).parent / "results" / "start_equivalence.md"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--N", type=int, default=24)
    parser.add_argument("--seeds", type=int, default=8)
    parser.add_argument("--no-record", action="store_true")
    args = parser.parse_args()
    set_threads(1)
    points = [("frictionless", 1.0), ("ga", 0.1), ("ga", 1.0), ("cs", 0.1), ("cs", 1.0)]
    lines = [f"N = {args.N}, Na = {MAIN_NA}, seeds 0..{args.seeds - 1}", "",
             "| model | mu | same phi_J | max abs dphi_J | mean phi_J zero | mean phi_J jump | "
             "relaxations zero/jump | time zero/jump |", "|---|---|---|---|---|---|---|---|"]
    for model, mu in points:
        same, dphi, phis, mins, times = 0, [], [[], []], [[], []], [[], []]
        for seed in range(args.seeds):
            runs = [quench(model, args.N, mu, MAIN_NA, np.random.default_rng(seed),
                           QuenchParameters(start=start)) for start in ("zero", "contact")]
            for k, run in enumerate(runs):
                phis[k].append(run.phi)
                mins[k].append(run.n_minimizations)
                times[k].append(run.wall_time_s)
            same += runs[0].phi == runs[1].phi
            dphi.append(abs(runs[0].phi - runs[1].phi))
        row = (f"| {model} | {mu:g} | {same}/{args.seeds} | {max(dphi):.2g} | "
               f"{np.mean(phis[0]):.5f} | {np.mean(phis[1]):.5f} | "
               f"{np.mean(mins[0]) / np.mean(mins[1]):.3f} | "
               f"{np.sum(times[0]) / np.sum(times[1]):.3f} |")
        add_row(lines, row)
    if not args.no_record:
        record(RESULTS, "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
