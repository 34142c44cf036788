"""GA against CS phi_J at large friction, under every large-asperity convention and area
definition a reader could use.

The paper: "<phi_J> is 1% larger at large mu_eff for the GA model, as expected for finite
Na". fricjam's default study measures GA about 2% *below* CS at mu_eff = 10. This script
makes GA packings at N = 48, mu_eff 1, 3.16 and 10, Na 16 and 32, under both conventions
for the large disks' asperities (``similar``: round(1.4 Na), ``same_count``: Na), and
reports phi_J under each area definition, all from the same jammed configurations:

- ``union``: the exact union of core and asperity disks (fricjam's phi, docs/model.md#packing-fraction);
- ``outer``: the outer disk ``pi s**2`` (``phi_outer``, also stored);
- ``core``: the core disk ``pi R**2``;
- ``core_half``: ``pi R**2 + n pi a**2 / 2``, the core plus half of every asperity (the
  half outside the rim, were asperities not to overlap each other);
- ``core_full``: ``pi R**2 + n pi a**2``, the core plus whole asperity disks (overlaps
  counted twice).

Beside them CS packings at the same mu and at the measured GA friction cap (the largest
small-small ``|f_t/f_n|`` of the two-disk sliding test of each GA point, about 1.45 for
Na = 16 and 1.58 for Na = 32 at mu_eff >= 3; caps within 2% of each other share one CS
point at their mean). Packing k of every point starts from the
same random configuration (stream ``SeedSequence(seed).spawn(packings)[k]``); only status
``ok`` packings count. The comparison is ``GA / CS - 1`` with first-order errors and the
verdict of ``fricjam.stages.claims`` against the paper's +1% (precision 0.5%). Appends the tables
(machine, date, commit) to benchmarks/results/ga_cs_phi.md.

    python benchmarks/ga_cs_phi.py --packings 64 --workers 2            # the full run
    python benchmarks/ga_cs_phi.py --N 12 --packings 2 --mus 1 10 --Na 16 --no-record
"""

import argparse
import math
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from fricjam.statistics import mean_sem
from _common import publish  # noqa: E402  (same folder)

RESULTS = Path(__file__).parent / "results" / "ga_cs_phi.md"
AREAS = ("union", "outer", "core", "core_half", "core_full")
CONVENTIONS = ("similar", "same_count")


def area_sums(particles) -> dict[str, float]:
    """Total particle area under each definition of ``AREAS`` (module docstring)."""
    s, rim, asp = particles.outer_radius, particles.rim_radius, particles.asperity_radius
    n = particles.n_asperities
    core = np.pi * rim**2
    return {"union": float(np.sum(particles.area)), "outer": float(np.sum(np.pi * s**2)),
            "core": float(np.sum(core)),
            "core_half": float(np.sum(core + n * np.pi * asp**2 / 2)),
            "core_full": float(np.sum(core + n * np.pi * asp**2))}


def one(job):
    """``(job, status, {area: phi}, cpu seconds)`` of packing ``k`` of one point."""
    from fricjam._numeric import set_threads
    from fricjam.protocol import QuenchParameters, quench

    model, n, mu, na, convention, seed, count, k = job
    set_threads(1)
    stream = np.random.SeedSequence(seed).spawn(count)[k]
    start = time.process_time()
    packing = quench(model, n, mu, na, np.random.default_rng(stream),
                     QuenchParameters(large_asperities=convention))
    cpu = time.process_time() - start
    sums = area_sums(packing.particles)
    box = packing.box_length**2
    phi = {name: value / box for name, value in sums.items()}
    return job, packing.status, phi, cpu


def friction_caps(mus, nas, conventions):
    """Measured small-small friction of each GA point, ``{(na, mu, convention): cap}``."""
    from fricjam.particles import GAGeometry
    from fricjam.slide import measured_effective_friction

    return {(na, mu, conv): float(measured_effective_friction(
                                      mu, na, geometry=GAGeometry(large_asperities=conv))
                                  ["small-small"])
            for na in nas for mu in mus for conv in conventions}


def cs_frictions(caps: dict, tolerance: float = 0.02) -> dict:
    """The CS friction run for each GA point's cap: caps within ``tolerance`` (relative) of
    their neighbour share one CS point at their mean, to 3 significant digits."""
    ordered = sorted(set(caps.values()))
    groups = [[ordered[0]]] if ordered else []
    for cap in ordered[1:]:
        if cap <= groups[-1][-1] * (1 + tolerance):
            groups[-1].append(cap)
        else:
            groups.append([cap])
    shared = {cap: float(f"{np.mean(group):.3g}") for group in groups for cap in group}
    return {key: shared[cap] for key, cap in caps.items()}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--N", type=int, default=48)
    parser.add_argument("--mus", type=float, nargs="+", default=[1.0, 3.16228, 10.0])
    parser.add_argument("--Na", type=int, nargs="+", default=[16, 32])
    parser.add_argument("--conventions", nargs="+", choices=CONVENTIONS,
                        default=list(CONVENTIONS))
    parser.add_argument("--packings", type=int, default=64)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--no-record", action="store_true")
    args = parser.parse_args()
    for name, value, least in (("--N", args.N, 6), ("--packings", args.packings, 1),
                               ("--workers", args.workers, 1)):
        if value < least:
            parser.error(f"argument {name}: must be >= {least}, got {value}")
    if min(args.Na) < 3 or min(args.mus) <= 0:
        parser.error("argument --Na/--mus: Na must be >= 3 and mu > 0")
    from fricjam.stages.claims import Measure, relative_excess, verdict

    caps = friction_caps(args.mus, args.Na, args.conventions)
    cs_at_cap = cs_frictions(caps)
    cs_mus = sorted(set(args.mus) | set(cs_at_cap.values()))
    points = [("ga", mu, na, conv) for conv in args.conventions for na in args.Na
              for mu in args.mus] + [("cs", mu, 0, "similar") for mu in cs_mus]
    jobs = [(model, args.N, mu, na, conv, args.seed, args.packings, k)
            for model, mu, na, conv in points for k in range(args.packings)]
    wall = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        results = list(pool.map(one, jobs))
    wall = time.perf_counter() - wall

    table = {}
    for model, mu, na, conv in points:
        rows = [r for r in results if r[0][:5] == (model, args.N, mu, na, conv)]
        ok = [r for r in rows if r[1] == "ok"]
        names = AREAS if model == "ga" else ("union",)
        table[(model, mu, na, conv)] = {
            "ok": len(ok), "cpu": float(np.mean([r[3] for r in rows])),
            **{a: mean_sem([r[2][a] for r in ok])[:2] for a in names}}

    lines = [f"N = {args.N}, packings 0..{args.packings - 1} of seed {args.seed} per point, "
             f"{args.workers} workers, {wall:.0f} s wall; phi_J mean +- sem over status-ok "
             "packings", "",
             "| model | convention | Na | mu | friction cap | ok | " + " | ".join(
                 f"phi {a}" for a in AREAS) + " | CPU s |",
             "|---|---|---|---|---|---|" + "---|" * len(AREAS) + "---|"]
    for (model, mu, na, conv), row in table.items():
        cap = f"{caps[(na, mu, conv)]:.3f}" if model == "ga" else "-"
        cells = [f"{row[a][0]:.4f} +- {row[a][1]:.4f}" if a in row else "-" for a in AREAS]
        lines.append(f"| {model} | {conv if model == 'ga' else '-'} | {na or '-'} | {mu:g} | "
                     f"{cap} | {row['ok']}/{args.packings} | " + " | ".join(cells)
                     + f" | {row['cpu']:.1f} |")
    lines += ["", "GA / CS - 1 (paper: +0.01, precision 0.005; verdict as fricjam.stages.claims):",
              "", "| convention | Na | mu_eff | CS at | " + " | ".join(AREAS) + " |",
              "|---|---|---|---|" + "---|" * len(AREAS)]
    agreeing = []
    for conv in args.conventions:
        for na in args.Na:
            for mu in args.mus:
                ga = table[("ga", mu, na, conv)]
                cap = cs_at_cap[(na, mu, conv)]
                for label, cs_mu in [("same mu", mu)] + ([("cap", cap)] if cap != mu else []):
                    cs = table[("cs", cs_mu, 0, "similar")]["union"]
                    cells = []
                    for a in AREAS:
                        d = relative_excess(Measure(*ga[a], ga["ok"]), Measure(*cs, 0))
                        v = verdict("value", d.value, d.sem, 0.01, 0.005)
                        cells.append(f"{100 * d.value:+.2f}% +- {100 * d.sem:.2f}% ({v})")
                        if v == "agrees":
                            agreeing.append(f"{conv}, Na {na}, mu_eff {mu:g}, CS at {label}, "
                                            f"{a} area")
                    lines.append(f"| {conv} | {na} | {mu:g} | {label} ({cs_mu:g}) | "
                                 + " | ".join(cells) + " |")
    lines += ["", "Combinations that agree with the paper's +1%: "
              + ("; ".join(agreeing) if agreeing else "none")]
    publish(RESULTS, "\n".join(lines) + "\n", keep=not args.no_record)


if __name__ == "__main__":
    main()
