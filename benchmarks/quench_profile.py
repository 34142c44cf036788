"""Where a packing's force evaluations go: relaxations binned by ``phi / phi_J``.

Runs the compressive quench with a per-relaxation trace (``quench(..., trace=...)``) and
bins relaxations by how close they are to the onset the packing ends at: count, mean
evaluations per relaxation and share of all evaluations, with the search after the first
overshoot as its own row. Appends the tables (machine, date, commit) to
benchmarks/results/quench_profile.md.

    python benchmarks/quench_profile.py --model ga --mu 0.1 1 --seeds 0 1
    python benchmarks/quench_profile.py --model ga --mu 0.1 --minimizer fire
"""

import argparse
from pathlib import Path

import numpy as np

from fricjam.models import MAIN_NA

from _common import record  # noqa: E402  (same folder)

RESULTS = Path(__file__).parent / "results" / "quench_profile.md"
EDGES = (0.0, 0.5, 0.8, 0.95, 0.99, 1.0 + 1e-12)


def profile(model, n, mu, na, seed, params):
    """Rows ``(label, relaxations, evaluations per relaxation, share)`` and the packing."""
    from fricjam.protocol import quench

    trace = np.zeros((params.max_minimizations, 3))
    packing = quench(model, n, mu, na, np.random.default_rng(seed), params, trace=trace)
    trace = trace[:packing.n_minimizations]
    phi, energy, evals = trace.T
    jammed = energy >= params.vtol
    first = int(np.argmax(jammed)) if jammed.any() else len(phi)
    total = evals.sum()
    rows = []
    ratio = phi[:first] / packing.phi
    for lo, hi in zip(EDGES[:-1], EDGES[1:]):
        chosen = evals[:first][(ratio >= lo) & (ratio < hi)]
        rows.append((f"{lo:g} - {min(hi, 1):g}", chosen.size,
                     chosen.mean() if chosen.size else 0.0, chosen.sum() / total))
    search = evals[first:]
    rows.append(("search after the first overshoot", search.size,
                 search.mean() if search.size else 0.0, search.sum() / total))
    return rows, packing


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="ga", choices=("ga", "cs", "frictionless"))
    parser.add_argument("--N", type=int, default=48)
    parser.add_argument("--mu", type=float, nargs="+", default=[0.1])
    parser.add_argument("--Na", type=int, default=MAIN_NA)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--minimizer", default="", help="QuenchParameters.minimizer")
    parser.add_argument("--no-record", action="store_true")
    args = parser.parse_args()
    from fricjam._numeric import set_threads
    from fricjam.protocol import QuenchParameters

    set_threads(1)
    params = QuenchParameters(minimizer=args.minimizer)
    from fricjam.protocol import quench

    # compile (or load) the kernels first, so that the times below are the engine's
    quench(args.model, 6, args.mu[0], args.Na, np.random.default_rng(0), params)
    lines = []
    for mu in args.mu:
        for seed in args.seeds:
            rows, packing = profile(args.model, args.N, mu, args.Na, seed, params)
            point = (f", Na = {args.Na}, mu = {mu:g}" if args.model == "ga" else
                     f", mu = {mu:g}" if args.model == "cs" else "")
            head = (f"{args.model} N = {args.N}{point}, seed {seed}, "
                    f"minimizer {params.resolved_minimizer(args.model)}: status "
                    f"{packing.status}, phi_J = {packing.phi:.5f}, "
                    f"{packing.n_minimizations} relaxations, "
                    f"{packing.n_force_evaluations} evaluations, {packing.wall_time_s:.2f} s")
            table = [head, "", "| phi / phi_J | relaxations | evaluations per relaxation | "
                     "share of evaluations |", "|---|---|---|---|"]
            table += [f"| {label} | {count} | {mean:.1f} | {share:.1%} |"
                      for label, count, mean, share in rows]
            print("\n".join(table) + "\n", flush=True)
            lines += table + [""]
    if not args.no_record:
        record(RESULTS, "\n".join(lines))


if __name__ == "__main__":
    main()
