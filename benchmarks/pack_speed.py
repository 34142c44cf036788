"""Speed of the packing engine: wall time per packing, force evaluations, cost per evaluation.

Runs the compressive quench with default parameters (one thread) for GA (Na = 16), CS and
frictionless disks over N and mu, and times one force evaluation against N up to 1024 on
random configurations at phi = 0.8. Prints a table and appends it, with machine, date and
commit, to benchmarks/results/pack_speed.md.

    python benchmarks/pack_speed.py                 # the full table (tens of minutes)
    python benchmarks/pack_speed.py --packings 1 --sizes 6 24 --mus 0.1 1
    python benchmarks/pack_speed.py --models ga --sizes 48 --asperity-skins 0.1 0.3 0

GA runs once per engine (``--asperity-skins``): the asperity-level neighbour list and the
window search it replaced, in the same run, so that their ratio is measured. CS runs once
per damped-dynamics engine (``--cs-engines``, ``CS_ENGINES``): today's defaults, the
explicit steps without projective steps, and the original engine (time step
``0.2 sigma_min``, relaxations capped at 1e6 steps, no expansion of the search).
"""

import argparse
import math
import time
from pathlib import Path

import numpy as np

from fricjam.models import MAIN_NA

from _common import add_row, record  # noqa: E402  (same folder)
from fricjam._numeric import set_threads
from fricjam.geometry import candidate_pairs, pair_images
from fricjam.minimize import (
    History, Positions, System, evaluate, kernel_shapes_of, pair_neighbours, work_arrays,
)
from fricjam.models import MODEL_ID, ga
from fricjam.protocol import QuenchParameters, initial_state, make_particles, quench

RESULTS = Path(__file__).parent / "results" / "pack_speed.md"
# CS damped-dynamics engines (QuenchParameters overrides)
CS_ENGINES = {"default": {}, "explicit": {"projective": 0.0},
              "original": {"dt_damped": 0.2, "max_steps": 1_000_000, "projective": 0.0,
                           "expand": 1.0}}


def time_packings(model, n, mu, count, params):
    """Medians over ``count`` packings: CPU and wall seconds, force evaluations, CPU
    microseconds per evaluation; and the statuses."""
    cpus, walls, evals, statuses = [], [], [], []
    for seed in range(count):
        packing = quench(model, n, mu, 16, np.random.default_rng(seed), params)
        cpus.append(packing.extra["cpu_time_s"])
        walls.append(packing.wall_time_s)
        evals.append(packing.n_force_evaluations)
        statuses.append(packing.status)
    per_eval = 1e6 * np.array(cpus) / np.maximum(evals, 1)
    return (float(np.median(cpus)), float(np.median(walls)), float(np.median(evals)),
            float(np.median(per_eval)), statuses)


def time_evaluation(model, n, mu, asperity_skin, repeats=200):
    """Microseconds per force evaluation at phi = 0.8 on random positions; for GA with
    ``asperity_skin > 0`` over the asperity-level list (its build not counted)."""
    unit = make_particles(model, n, mu, MAIN_NA)
    x, y, theta = initial_state(n, np.random.default_rng(0))
    scale = math.sqrt(0.8 / np.sum(unit.area))
    p = unit.scaled(scale)
    skin = 0.1 * p.outer_radius.min()
    pi, pj = candidate_pairs(x, y, p.outer_radius, 1.0, 0.0, skin)
    buf = ga.scratch_buffer(p.n_asperities)
    arrays = [np.zeros(n) for _ in range(3)]
    if model == "ga" and asperity_skin > 0:
        lists = ga.interaction_list(x, y, theta, p.outer_radius, p.rim_radius,
                                    p.asperity_radius, p.core_radius, p.n_asperities, 1.0,
                                    0.0, pi, pj,
                                    min(asperity_skin * p.rim_radius.min(), skin), buf)
        kernel = ga.energy_forces_listed
        args = (x, y, theta, p.outer_radius, p.rim_radius, p.asperity_radius, p.core_radius,
                1.0, 0.0, pi, pj, pair_images(x, y, 1.0, 0.0, pi, pj), *lists, *arrays,
                np.empty((len(lists[3]), 3)))
    else:
        ut = np.zeros((n, n)) if model == "cs" else np.zeros((1, 1))
        kernel = evaluate
        shapes = kernel_shapes_of(p)
        args = (MODEL_ID[model], Positions(x, y, theta), System(shapes, 1.0, 0.0),
                pair_neighbours(x, y, p.outer_radius, 1.0, 0.0, skin),
                History(ut, 1.0 / 3.0, mu), work_arrays(n), False, buf)
    kernel(*args)
    start = time.perf_counter()
    for _ in range(repeats):
        kernel(*args)
    return 1e6 * (time.perf_counter() - start) / repeats


def _engine(model, asperity_skin, cs_engine="default"):
    if model == "cs":
        return cs_engine
    if model != "ga":
        return "-"
    return f"listed {asperity_skin:g}" if asperity_skin > 0 else "windowed"


def _variants(model, args):
    """``(asperity_skin, cs engine, QuenchParameters)`` of each engine run for ``model``."""
    default_skin = QuenchParameters().asperity_skin
    if model == "ga":
        return [(skin, "default", QuenchParameters(asperity_skin=skin))
                for skin in args.asperity_skins]
    if model == "cs":
        return [(default_skin, engine, QuenchParameters(**CS_ENGINES[engine]))
                for engine in args.cs_engines]
    return [(default_skin, "default", QuenchParameters())]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--packings", type=int, default=8, help="packings per point")
    parser.add_argument("--sizes", type=int, nargs="+", default=[6, 24, 48, 96])
    parser.add_argument("--mus", type=float, nargs="+", default=[1e-3, 0.1, 1.0, 10.0])
    parser.add_argument("--models", nargs="+", default=["ga", "cs", "frictionless"])
    parser.add_argument("--eval-sizes", type=int, nargs="+", default=[48, 96, 256, 1024])
    parser.add_argument("--asperity-skins", type=float, nargs="+",
                        default=[QuenchParameters().asperity_skin, 0.0],
                        help="GA engines to compare (QuenchParameters.asperity_skin; 0 is "
                             "the window search of the previous engine)")
    parser.add_argument("--cs-engines", nargs="+", choices=tuple(CS_ENGINES),
                        default=list(CS_ENGINES),
                        help=f"CS engines to compare ({CS_ENGINES})")
    parser.add_argument("--no-record", action="store_true", help="do not append results")
    args = parser.parse_args()
    set_threads(1)

    lines = ["| model | engine | N | mu | packings | median CPU s/packing | median wall s | "
             "median force evals | median us/eval | statuses |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for model in args.models:
        mus = [0.0] if model == "frictionless" else args.mus
        for n in args.sizes:
            for mu in mus:
                for skin, cs_engine, params in _variants(model, args):
                    cpu, wall, evals, per_eval, statuses = time_packings(
                        model, n, mu or 1.0, args.packings, params)
                    counts = {s: statuses.count(s) for s in sorted(set(statuses))}
                    row = (f"| {model} | {_engine(model, skin, cs_engine)} | {n} | {mu:g} | "
                           f"{args.packings} | {cpu:.3f} | {wall:.3f} | {evals:.0f} | "
                           f"{per_eval:.2f} | {counts} |")
                    add_row(lines, row)
    lines += ["", "Force evaluation cost on random configurations at phi = 0.8:", "",
              "| model | engine | N | mu | us/eval | us/eval/particle |",
              "|---|---|---|---|---|---|"]
    for model, mu, skins in (("ga", 0.1, args.asperity_skins), ("frictionless", 1.0, [0.0])):
        for skin in skins:
            for n in args.eval_sizes:
                cost = time_evaluation(model, n, mu, skin)
                row = (f"| {model} | {_engine(model, skin)} | {n} | {mu:g} | {cost:.2f} | "
                       f"{cost / n:.4f} |")
                add_row(lines, row)
    if not args.no_record:
        record(RESULTS, "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
