"""Cost of one force evaluation of each model beside the floor its arithmetic sets.

For every model (frictionless; CS at ``mu = 1``; GA at ``mu_eff = 1``, ``Na = 16`` and at
``mu_eff = 1e-4``, ``Na = 32``, up to ``LARGEST_N``, with the asperity-level neighbour list
of a relaxation) and size ``N`` the state is the frictionless packing of seed 0 at that
``N``; for GA, GA disks of the same outer radii put at it (where their asperities do not
meet: they interleave) and grown in every length by steps that start at ``GA_GROWTH`` and
double, each followed by a relaxation (FIRE, at most ``STATE_STEPS`` evaluations) from the
last empty state, then by bisection between the last empty and the first jammed size
until the relaxed state has ``GA_JAMMED < V/N < 100 GA_JAMMED``: a jammed GA state just
above its onset. Three times per case, each the least of ``--repeats``:

- ``evaluation``: the relaxation's force kernel alone, called in a compiled loop
  (``disks.energy_forces``, ``cs.energy_forces`` over the candidate pairs of the relaxation's
  skin in their periodic images; ``ga.energy_forces_listed`` over the part of its
  interaction list a relaxation evaluates, the interactions within ``near_skin``);
- ``floor``: the same interaction arithmetic over the same pairs (GA: listed asperity
  pairs) with every input a pair needs gathered beforehand into contiguous arrays in
  visiting order (separations in their images, contact distances, history), so that no
  index is followed and no image is taken. GA's floor is the kernel's two passes over the
  same list: the lever arm and radius of every point of its point table (with the ``cos,
  sin`` of the orientation of every disk with a listed point; each point's rim radius,
  orientation and radius gathered per point), then the listed interactions, which read
  their two points through the list's ``ends`` as the kernel does: that index is the
  arithmetic's own (a point serves many interactions), not a gathering left undone. The
  table's ``evaluation / floor`` says how far a kernel is from what its arithmetic needs;
- ``relaxation step``: microseconds per force evaluation of ``minimize.relax_state`` from
  the state, ``--steps`` evaluations with no stopping rule met (FIRE for GA and
  frictionless disks, damped dynamics for CS): the kernel plus the step, the stopping rule
  and the list refreshes;
- ``quench``: CPU microseconds per force evaluation of whole quenches at ``N = 48`` (seeds
  ``0..QUENCH_SEEDS-1``; the first three cases, ``QUENCHED``), what a packing pays, with
  its short relaxations far below onset.

With ``--against OTHER`` (the ``src/`` of another tree) the relaxation step and the quench
are also timed under that tree, rounds alternating, in a subprocess with
``PYTHONPATH=OTHER``, and the table gives this tree's time over the other's:

    python benchmarks/force_evaluation.py --against ../before/src --rounds 3

The table (machine, date, commit) is appended to benchmarks/results/force_evaluation.md
(``--no-record``: print only).
"""

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from fricjam.models import KT_RATIO

from _common import publish  # noqa: E402  (same folder)

RESULTS = Path(__file__).parent / "results" / "force_evaluation.md"
#: the largest N of a case whose states are dear to make (a millisecond an evaluation at 768)
LARGEST_N = {("ga", 1e-4, 32): 192}
#: how many of ``models()`` are also timed as whole quenches (the last one costs about a
#: minute a packing)
QUENCHED = 3


def models():
    """``(model, mu, Na)``: the main point of each model, and GA's dearest point of the
    default study (asperities 490 times the rim radius: each pair lists about a hundred).
    Read by this tree only: a worker under another tree is handed its cases, so that it
    needs no name an older tree lacks."""
    from fricjam.models import MAIN_NA

    return (("frictionless", 0.0, 0), ("cs", 1.0, 0), ("ga", 1.0, MAIN_NA), ("ga", 1e-4, 32))


def cases(sizes):
    """``(model, mu, Na, N)`` of every case timed at these sizes, in table order."""
    return [(m, mu, na, n) for m, mu, na in models() for n in sizes
            if n <= LARGEST_N.get((m, mu, na), n)]
SIZES = (48, 192, 384, 768)
#: GA disks grown from the frictionless packing by relative steps from GA_GROWTH up, each
#: doubling, each relaxed, then by bisection until the relaxed energy per particle lies in
#: (GA_JAMMED, 100 GA_JAMMED).
GA_GROWTH = 1e-4
GA_JAMMED = 1e-10
#: force evaluations at most of each of those relaxations: a state to time, not a minimum
STATE_STEPS = 50_000
QUENCH_SEEDS = 3


def _kernels():
    """The compiled loops (built on first use, so that ``--worker`` of an older tree needs
    only the stable API)."""
    import numba

    from fricjam.models import cs, disks, ga

    @numba.njit
    def smooth(reps, model, x, y, s, pi, pj, images, ut, fx, fy, fu, zero):
        energy = 0.0
        for _ in range(reps):
            if model == 0:
                energy = disks.energy_forces(x, y, s, 1.0, 0.0, pi, pj, images, fx, fy, fu)
            else:
                energy = cs.energy_forces(x, y, s, 1.0, 0.0, pi, pj, images, ut, 1.0 / 3.0,
                                          1.0, fx, fy, fu, zero, zero, zero, False)
        return energy

    @numba.njit
    def listed(reps, x, y, th, s, rim, asp, core, pi, pj, images, first, ends, point_first,
               asperity, direction, fx, fy, fu, points):
        energy = 0.0
        for _ in range(reps):
            energy = ga.energy_forces_listed(x, y, th, s, rim, asp, core, 1.0, 0.0, pi, pj,
                                             images, first, ends, point_first, asperity,
                                             direction, fx, fy, fu, points)
        return energy

    @numba.njit
    def smooth_floor(reps, history, dx, dy, sig, u, i_of, j_of, fx, fy, fu):
        """The frictionless (``history`` False) or CS pair arithmetic on gathered inputs."""
        energy = 0.0
        for _ in range(reps):
            fx[:] = 0.0
            fy[:] = 0.0
            fu[:] = 0.0
            energy = 0.0
            for p in range(dx.shape[0]):
                r2 = dx[p] * dx[p] + dy[p] * dy[p]
                if r2 >= sig[p] * sig[p]:
                    continue
                r = math.sqrt(r2)
                k = 1.0 / (sig[p] * sig[p])
                i, j = i_of[p], j_of[p]
                if history:
                    nx, ny = dx[p] / r, dy[p] / r
                    kt = k / 3.0
                    fn = k * (sig[p] - r)
                    cap = fn / kt
                    ut = min(max(u[p], -cap), cap)
                    ft = kt * ut
                    energy += 0.5 * k * (sig[p] - r) ** 2 + 0.5 * kt * ut * ut
                    fjx = fn * nx - ft * ny
                    fjy = fn * ny + ft * nx
                    fu[i] -= ft
                    fu[j] -= ft
                else:
                    gap = sig[p] - r
                    energy += 0.5 * k * gap * gap
                    mag = k * gap / r
                    fjx = mag * dx[p]
                    fjy = mag * dy[p]
                fx[i] -= fjx
                fy[i] -= fjy
                fx[j] += fjx
                fy[j] += fjy
        return energy

    @numba.njit
    def ga_floor(reps, th, rot, direction, points, cdx, cdy, ends, k_of, s_of, i_of, j_of,
                 fx, fy, fu, cth, sth):
        """GA's arithmetic on gathered inputs: the cos, sin of the orientations ``th`` of the
        disks with listed points; the lever arm and radius ``points`` of every listed point
        from its ``direction`` (``rot``: per point its disk's rim radius and cos, sin and
        its radius); the listed interactions, their points read through ``ends``. Flat
        arrays, as in the kernel."""
        energy = 0.0
        for _ in range(reps):
            fx[:] = 0.0
            fy[:] = 0.0
            fu[:] = 0.0
            for i in range(th.shape[0]):
                cth[i] = math.cos(th[i])
                sth[i] = math.sin(th[i])
            for q in range(rot.shape[0] // 4):
                rq, cq, sq = rot[4 * q], rot[4 * q + 1], rot[4 * q + 2]
                dc, ds = direction[2 * q], direction[2 * q + 1]
                points[3 * q] = rq * (cq * dc - sq * ds)
                points[3 * q + 1] = rq * (sq * dc + cq * ds)
                points[3 * q + 2] = rot[4 * q + 3]
            energy = 0.0
            for c in range(cdx.shape[0]):
                a, b = 3 * ends[2 * c], 3 * ends[2 * c + 1]
                lix = points[a]
                liy = points[a + 1]
                ljx = points[b]
                ljy = points[b + 1]
                d0 = points[a + 2] + points[b + 2]
                dx = lix - cdx[c] - ljx
                dy = liy - cdy[c] - ljy
                r2 = dx * dx + dy * dy
                if r2 >= d0 * d0:
                    continue
                r = math.sqrt(r2)
                gap = d0 - r
                energy += 0.5 * k_of[c] * gap * gap
                mag = k_of[c] * gap / r
                ffx = mag * dx
                ffy = mag * dy
                i, j = i_of[c], j_of[c]
                fx[i] += ffx
                fy[i] += ffy
                fx[j] -= ffx
                fy[j] -= ffy
                fu[i] += (lix * ffy - liy * ffx) / s_of[c, 0]
                fu[j] -= (ljx * ffy - ljy * ffx) / s_of[c, 1]
        return energy

    return smooth, listed, smooth_floor, ga_floor


def make_states(path, sizes):
    """The states of every size (module docstring), saved to ``path`` (``.npz``): positions
    and orientations ``x, y, theta`` of the smooth disks and of the GA disks, and the
    small disks' outer radius."""
    from fricjam import minimize
    from fricjam.protocol import QuenchParameters, quench, relaxation_settings

    arrays = {}
    for n in sizes:
        packing = quench("frictionless", n, 0.0, 0, np.random.default_rng(0))
        arrays[f"scale{n}"] = np.array(packing.particles.outer_radius[0])
        theta = np.random.default_rng(1).uniform(0, 2 * np.pi, n)
        arrays[f"smooth{n}"] = np.stack([packing.x, packing.y, theta])
        print(f"state N = {n}: frictionless phi = {packing.phi:.4f} ({packing.status})",
              flush=True)
        for model, mu, na in models():
            if model != "ga" or n > LARGEST_N.get((model, mu, na), n):
                continue
            key = _key(model, mu, na, n)
            empty, jammed = (1.0, np.stack([packing.x, packing.y, theta])), None
            step = GA_GROWTH
            for _ in range(80):
                if jammed is None:
                    growth = empty[0] + step
                    step *= 2.0
                else:
                    growth = 0.5 * (empty[0] + jammed[0])
                arrays[f"growth_{key}"] = np.array(growth)
                p = _particles(model, mu, na, n, arrays)
                x, y, th = empty[1].copy()
                energy = minimize.relax_state(
                    model, p, x, y, th,
                    relaxation_settings(QuenchParameters(max_steps=STATE_STEPS), model),
                    minimize.rotational_masses(p, model, mu)).energy
                if energy / n <= GA_JAMMED:
                    empty = (growth, np.stack([x, y, th]))
                elif energy / n < 100 * GA_JAMMED:
                    break
                else:
                    jammed = (growth, None)
            else:
                raise SystemExit(f"force_evaluation.py: no jammed state found for {key}")
            arrays[key] = np.stack([x, y, th])
            print(f"  GA mu_eff {mu:g}, Na {na}: grown by {growth:.5f}, V/N = {energy / n:.2e}",
                  flush=True)
    np.savez(path, **arrays)


def _key(model, mu, na, n):
    """The name of a case's state in the states file."""
    return f"ga_{mu:g}_{na}_{n}" if model == "ga" else f"smooth{n}"


def _particles(model, mu, na, n, states):
    from fricjam import particles

    unit = particles.ga_disks(n, mu, na) if model == "ga" else particles.smooth_disks(n)
    growth = float(states[f"growth_{_key(model, mu, na, n)}"]) if model == "ga" else 1.0
    return unit.scaled(growth * float(states[f"scale{n}"]) / unit.outer_radius[0])


def _state(model, mu, na, n, states):
    """Copies of ``x, y, theta`` of the case's state at ``N = n``."""
    return (a.copy() for a in states[_key(model, mu, na, n)])


def _least(function, args, reps, repeats):
    """Least microseconds per call of ``function(reps, *args)`` over ``repeats``, and the
    energy it returns."""
    energy = function(1, *args)  # compile
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        function(reps, *args)
        best = min(best, (time.perf_counter() - start) / reps)
    return 1e6 * best, energy


def _same_energy(model, n, kernel, floor):
    """The floor must compute what the kernel does: its energy to rounding."""
    if not math.isclose(kernel, floor, rel_tol=1e-9):
        raise SystemExit(f"force_evaluation.py: the {model} floor at N = {n} gives energy "
                         f"{floor!r}, the kernel {kernel!r}: it is not the same arithmetic")


def kernel_and_floor(model, mu, na, n, states, repeats):
    """``(evaluation us, floor us, pairs, contacts)``; GA counts listed and overlapping
    asperity pairs."""
    from fricjam import minimize
    from fricjam.geometry import candidate_pairs, minimum_image_array, pair_images
    from fricjam.models import MODEL_ID, ga
    from fricjam.protocol import QuenchParameters

    smooth, listed, smooth_floor, ga_floor = _kernels()
    p = _particles(model, mu, na, n, states)
    sh = minimize.kernel_shapes_of(p)
    s, rim, asp, nasp, core = sh
    x, y, th = _state(model, mu, na, n, states)
    skin = 0.1 * s.min()  # QuenchParameters.skin, in units of the smallest outer radius
    pi, pj = candidate_pairs(x, y, s, 1.0, 0.0, skin)
    images = pair_images(x, y, 1.0, 0.0, pi, pj)
    f = [np.zeros(n) for _ in range(5)]
    reps = max(200, int(2e6 / (len(pi) + 1)))
    dx, dy = minimum_image_array(x[pj] - x[pi], y[pj] - y[pi], 1.0, 0.0)
    sig = s[pi] + s[pj]
    if model != "ga":
        history = model == "cs"
        ut = np.zeros((n, n))
        if history:  # a history on every pair, some of it beyond the Coulomb cap
            ut[pi, pj] = np.random.default_rng(2).normal(0.0, 1e-4, len(pi))
        args = (MODEL_ID[model], x, y, s, pi, pj, images, ut, *f[:3], np.zeros(n))
        evaluation, energy = _least(smooth, args, reps, repeats)
        floor, energy_floor = _least(smooth_floor, (history, dx, dy, sig, ut[pi, pj], pi, pj,
                                                    *f[:3]), reps, repeats)
        _same_energy(model, n, energy, energy_floor)
        return evaluation, floor, len(pi), int(np.sum(dx**2 + dy**2 < sig**2))
    params = QuenchParameters()
    unit = minimize._asperity_skin_unit(rim, asp)
    askin = min(params.asperity_skin * unit, skin)
    near = params.near_skin
    lists = ga.interaction_list(x, y, th, s, rim, asp, core, nasp, 1.0, 0.0, pi, pj, askin,
                                ga.scratch_buffer(nasp), near > 0)
    if near > 0:
        lists = ga.near_interactions(x, y, th, rim, asp, core, 1.0, 0.0, pi, pj, images,
                                     *lists, np.empty((len(lists[3]), 3)),
                                     min(near * unit, askin))
    first, ends, point_first, asperity, direction = lists
    points = np.empty((len(asperity), 3))
    evaluation, energy = _least(listed, (x, y, th, s, rim, asp, core, pi, pj, images, *lists,
                                         *f[:3], points), reps, repeats)
    pair_of = np.repeat(np.arange(len(pi)), np.diff(first))
    i_of, j_of = pi[pair_of], pj[pair_of]
    disk = np.repeat(np.arange(n), np.diff(point_first))
    radius = np.where(asperity < 0, core[disk], asp[disk])
    rot = np.column_stack([rim[disk], np.cos(th[disk]), np.sin(th[disk]), radius])
    k_of = 1.0 / sig[pair_of] ** 2
    th_listed = th[np.diff(point_first) > 0]
    floor, energy_floor = _least(ga_floor, (th_listed, rot.ravel(), direction.ravel(),
                                            points.ravel(), dx[pair_of], dy[pair_of],
                                            ends.ravel(), k_of,
                                            np.column_stack([s[i_of], s[j_of]]), i_of, j_of,
                                            *f), reps, repeats)
    _same_energy(model, n, energy, energy_floor)
    arm_x = rot[:, 0] * (rot[:, 1] * direction[:, 0] - rot[:, 2] * direction[:, 1])
    arm_y = rot[:, 0] * (rot[:, 2] * direction[:, 0] + rot[:, 1] * direction[:, 1])
    gap_x = arm_x[ends[:, 0]] - dx[pair_of] - arm_x[ends[:, 1]]
    gap_y = arm_y[ends[:, 0]] - dy[pair_of] - arm_y[ends[:, 1]]
    d0 = radius[ends[:, 0]] + radius[ends[:, 1]]
    return evaluation, floor, len(ends), int(np.sum(gap_x**2 + gap_y**2 < d0**2))


def step_cost(model, mu, na, n, states, steps, repeats):
    """Least microseconds per force evaluation of ``relax_state`` from the state, the
    entry point of every tree compared. Trees before commit 447d287 (865dcd7, the
    engine before the force-evaluation work, among them) take the CS coefficient, not the
    model, in ``relaxation_settings`` and the history as an array ``ut``, and return a
    tuple whose last item is the evaluation count."""
    import inspect

    from fricjam import minimize
    from fricjam.protocol import QuenchParameters, relaxation_settings

    p = _particles(model, mu, na, n, states)
    shapes = minimize.kernel_shapes_of(p)
    params = QuenchParameters(max_steps=steps, ftol=1e-30, vtol=1e-300)
    older = "mu" in inspect.signature(relaxation_settings).parameters
    settings = relaxation_settings(params, mu if model == "cs" else 0.0) if older else \
        relaxation_settings(params, model)
    masses = minimize.rotational_masses(p, model, mu)
    best = math.inf
    for _ in range(repeats + 1):  # the first compiles or loads the cache
        x, y, th = _state(model, mu, na, n, states)
        ut = np.zeros((n, n)) if model == "cs" else None
        start = time.perf_counter()
        if older:
            evaluations = minimize.relax_state(model, shapes, x, y, th, settings, masses,
                                               ut=ut)[-1]
        else:
            history = minimize.History(ut, KT_RATIO, mu) if model == "cs" else None
            evaluations = minimize.relax_state(model, shapes, x, y, th, settings, masses,
                                               history=history).evaluations
        best = min(best, (time.perf_counter() - start) / evaluations)
    return 1e6 * best


def quench_cost(model, mu, na):
    """CPU microseconds per force evaluation over quenches of ``QUENCH_SEEDS`` seeds at
    ``N = 48`` (after one small quench that loads the compiled kernels)."""
    from fricjam.protocol import quench

    quench(model, 8, mu, na, np.random.default_rng(0))
    start = time.process_time()
    evaluations = sum(quench(model, 48, mu, na, np.random.default_rng(seed)).n_force_evaluations
                      for seed in range(QUENCH_SEEDS))
    return 1e6 * (time.process_time() - start) / evaluations


def _steps_of(n, steps):
    return max(500, steps * 48 // n)


def _worker(args):
    from fricjam._numeric import set_threads

    set_threads(1)
    states = np.load(args.states)
    timed, quenched = json.loads(args.cases)
    print(json.dumps([step_cost(m, mu, na, n, states, _steps_of(n, args.steps), args.repeats)
                      for m, mu, na, n in timed]
                     + [quench_cost(m, mu, na) for m, mu, na in quenched]))


def _round(source, args):
    env = dict(os.environ, PYTHONPATH=source)
    handed = json.dumps([cases(args.sizes), models()[:QUENCHED]])
    command = [sys.executable, __file__, "--worker", "--states", args.states, "--steps",
               str(args.steps), "--repeats", str(args.repeats), "--sizes",
               *map(str, args.sizes), "--cases", handed]
    out = subprocess.run(command, env=env, capture_output=True, text=True)
    if out.returncode:
        raise SystemExit(f"force_evaluation.py: the worker under {source} failed:\n"
                         + out.stderr[-2000:])
    return json.loads(out.stdout.splitlines()[-1])


def main():
    from _common import REPO
    from relax_step import _commit

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--against", metavar="OTHER", default=None,
                        help="source folder of the tree to compare with (its src/)")
    parser.add_argument("--rounds", type=int, default=3, help="rounds of each tree")
    parser.add_argument("--sizes", type=int, nargs="+", default=list(SIZES))
    parser.add_argument("--steps", type=int, default=20_000,
                        help="force evaluations per relaxation at N = 48 (fewer above)")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--no-record", action="store_true", help="do not append results")
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--states", help=argparse.SUPPRESS)
    parser.add_argument("--cases", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if any(n not in SIZES for n in args.sizes):
        parser.error(f"argument --sizes: each one of {SIZES}")
    if args.worker:
        return _worker(args)
    if args.against is not None and not Path(args.against, "fricjam").is_dir():
        parser.error(f"argument --against: no fricjam package in {args.against}")
    from fricjam._numeric import set_threads

    set_threads(1)
    with tempfile.TemporaryDirectory() as folder:
        args.states = str(Path(folder) / "states.npz")
        make_states(args.states, args.sizes)
        states = np.load(args.states)
        kernels = {(m, mu, na, n): kernel_and_floor(m, mu, na, n, states, args.repeats)
                   for m, mu, na, n in cases(args.sizes)}
        trees = [("this", str(REPO / "src"))] + (
            [("other", str(Path(args.against).resolve()))] if args.against else [])
        least = {name: None for name, _ in trees}
        for number in range(args.rounds):
            for name, source in trees:
                costs = _round(source, args)
                least[name] = costs if least[name] is None else [
                    min(a, b) for a, b in zip(least[name], costs)]
                print(f"round {number + 1} {name}: " + " ".join(f"{c:.3f}" for c in costs),
                      flush=True)
    head = ("| model | N | pairs visited | overlapping | evaluation us | floor us | "
            "evaluation / floor | ns per pair visited | relaxation step us/eval |")
    rule = "|---|---|---|---|---|---|---|---|---|"
    if args.against:
        head += " other tree step us/eval | this / other |"
        rule += "---|---|"
    quench_lines = ["", f"Quenches at N = 48, seeds 0-{QUENCH_SEEDS - 1}, CPU per force "
                    "evaluation, least over the rounds:", "",
                    "| model | this tree us/eval |" + (" other tree us/eval | this / other |"
                                                       if args.against else ""),
                    "|---|---|" + ("---|---|" if args.against else "")]
    for m, (model, _, _) in enumerate(models()[:QUENCHED]):
        k = len(cases(args.sizes)) + m
        row = f"| {model} | {least['this'][k]:.3f} |"
        if args.against:
            row += f" {least['other'][k]:.3f} | {least['this'][k] / least['other'][k]:.3f} |"
        quench_lines.append(row)
    lines = ["Force kernels at the states of the module docstring (GA: asperity pairs of its "
             "interaction list); least of "
             f"{args.repeats}; relaxation step over {args.steps} evaluations at N = 48 (fewer "
             f"in proportion above), least over {args.rounds} rounds"
             + (f"; other tree: {_commit(args.against)}" if args.against else "") + ".", "",
             head, rule]
    for k, (model, mu, na, n) in enumerate(cases(args.sizes)):
        evaluation, floor, pairs, overlapping = kernels[(model, mu, na, n)]
        label = model + (f" mu_eff={mu:g} Na={na}" if na else f" mu={mu:g}" if mu else "")
        row = (f"| {label} | {n} | {pairs} | {overlapping} | {evaluation:.3f} | "
               f"{floor:.3f} | {evaluation / floor:.2f} | {1e3 * evaluation / pairs:.1f} | "
               f"{least['this'][k]:.3f} |")
        if args.against:
            row += f" {least['other'][k]:.3f} | {least['this'][k] / least['other'][k]:.3f} |"
        lines.append(row)
    publish(RESULTS, "\n".join(lines + quench_lines) + "\n", keep=not args.no_record)


if __name__ == "__main__":
    main()
