"""Cost of one step of the relaxation: microseconds per force evaluation of
``minimize.relax_state`` on fixed random states, FIRE for frictionless and GA disks, damped
dynamics for CS, no stopping rule met before ``--steps`` evaluations; the least of
``--repeats`` relaxations, so that a busy machine inflates it as little as it can.

A change of the relaxation loop that must not cost speed is compared with the tree before
it in the same run, rounds alternating between the two (the other one in a subprocess with
``PYTHONPATH=OTHER``, timed by that tree's own copy of this script, so that the two may call
the relaxation through different signatures):

    python benchmarks/relax_step.py --against ../before/src --rounds 6

prints the least over the rounds for each case, the ratio of this tree to the other, and
appends the table to benchmarks/results/relax_step.md (``--no-record``: print only).
"""

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

from _common import REPO, publish  # noqa: E402  (same folder)

RESULTS = Path(__file__).parent / "results" / "relax_step.md"
#: (model, N, method): the relaxation's inner loop at the sizes of the default study.
CASES = (("frictionless", 24, "fire"), ("cs", 24, "damped"), ("cs", 48, "damped"),
         ("ga", 48, "fire"))
PHI, MU, NA = 0.86, 0.1, 16


def step_cost(model: str, n: int, method: str, steps: int, repeats: int) -> float:
    """Least microseconds per force evaluation over ``repeats`` relaxations."""
    import numpy as np

    from fricjam import minimize, particles
    from fricjam.models import KT_RATIO
    from fricjam.protocol import QuenchParameters, relaxation_settings

    g = np.random.default_rng(1)
    p = particles.ga_disks(n, MU, NA) if model == "ga" else particles.smooth_disks(n)
    scale = np.sqrt(PHI / np.sum(p.area))
    shapes = minimize.kernel_shapes_of(p.scaled(scale))
    start = g.uniform(0, 1, n), g.uniform(0, 1, n), np.zeros(n)
    # ftol and vtol out of reach: every relaxation runs its --steps evaluations
    settings = relaxation_settings(QuenchParameters(max_steps=steps, ftol=1e-30, vtol=1e-300,
                                                    minimizer=method), model)
    masses = minimize.rotational_masses(p, model, MU)
    best = float("inf")
    for _ in range(repeats + 1):  # the first compiles or loads the cache
        x, y, th = (a.copy() for a in start)
        history = minimize.History(np.zeros((n, n)), KT_RATIO, MU) if model == "cs" else None
        begin = time.perf_counter()
        evaluations = minimize.relax_state(model, shapes, x, y, th, settings, masses,
                                           history=history).evaluations
        best = min(best, (time.perf_counter() - begin) / evaluations)
    return 1e6 * best


def _worker(args) -> None:
    print(json.dumps([step_cost(m, n, method, args.steps, args.repeats)
                      for m, n, method in CASES]))


def _round(source: str, args) -> list[float]:
    env = dict(os.environ, PYTHONPATH=source)
    script = Path(source).parent / "benchmarks" / Path(__file__).name
    command = [sys.executable, str(script), "--worker", "--steps", str(args.steps),
               "--repeats", str(args.repeats)]
    out = subprocess.run(command, env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def _commit(source: str) -> str:
    """The commit of the tree holding ``source``, as the table names it (no paths)."""
    out = subprocess.run(["git", "-C", source, "rev-parse", "--short", "HEAD"],
                         capture_output=True, text=True)
    dirty = subprocess.run(["git", "-C", source, "status", "--porcelain", "--", "."],
                           capture_output=True, text=True).stdout.strip()
    if out.returncode:
        return "a tree outside git"
    return f"commit {out.stdout.strip()}" + (" with changes" if dirty else "")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--against", metavar="OTHER", default=None,
                        help="source folder of the tree to compare with (its src/)")
    parser.add_argument("--rounds", type=int, default=4, help="rounds of each tree")
    parser.add_argument("--steps", type=int, default=20_000,
                        help="force evaluations per relaxation")
    parser.add_argument("--repeats", type=int, default=12, help="relaxations per case")
    parser.add_argument("--no-record", action="store_true", help="do not append results")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        return _worker(args)
    if args.against is not None and not Path(args.against, "fricjam").is_dir():
        parser.error(f"argument --against: no fricjam package in {args.against}")
    trees = [("this", str(REPO / "src"))] + ([("other", str(Path(args.against).resolve()))]
                                             if args.against else [])
    least = {name: [float("inf")] * len(CASES) for name, _ in trees}
    for number in range(args.rounds):
        for name, source in trees:
            costs = _round(source, args)
            least[name] = [min(a, b) for a, b in zip(least[name], costs)]
            print(f"round {number + 1} {name}: " + " ".join(f"{c:.3f}" for c in costs),
                  flush=True)
    head = "| model | N | method | this tree us/eval |"
    rule = "|---|---|---|---|"
    if args.against:
        head += " other tree us/eval | this / other |"
        rule += "---|---|"
    lines = [f"Least over {args.rounds} rounds of {args.repeats} relaxations of "
             f"{args.steps} force evaluations" + (f"; other tree: {_commit(args.against)}"
                                                  if args.against else "") + ".", "",
             head, rule]
    for k, (model, n, method) in enumerate(CASES):
        row = f"| {model} | {n} | {method} | {least['this'][k]:.3f} |"
        if args.against:
            row += f" {least['other'][k]:.3f} | {least['this'][k] / least['other'][k]:.3f} |"
        lines.append(row)
    publish(RESULTS, "\n".join(lines) + "\n", keep=not args.no_record)


if __name__ == "__main__":
    main()
