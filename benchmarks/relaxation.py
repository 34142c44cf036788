"""The paper's relaxation against fricjam's: damped dynamics against FIRE on ensembles.

The paper relaxes "using dissipative forces proportional to the disks' translational and
angular velocities with large damping coefficients". GA and frictionless packings relax
with FIRE by default, CS packings with damped dynamics at ``damping = 0.3``. For every
point this script makes the same packings ``0..P-1`` of seed 0 under a reference arm
(FIRE for GA and frictionless disks, the default damping for CS) and under damped dynamics
at each ``--damping`` value, and compares every damped arm with the reference exactly as
``benchmarks/equivalence.py`` does (one family of ``fricjam.statistics.judge``: the means
of ``phi_J``, ``z_pp``, ``nu``, ``Nr/N`` and the ``xi >= 0.98`` share, the ``phi_J``
distribution and the lost share, at the speed-accuracy study's resolutions): the arm's
verdict is the family's ``overall`` one, ``same``, ``differs`` or ``not resolved``.

The damping is ``gamma = damping / sigma_min`` per unit mass (docs/model.md#relaxation). Its
scale is the critical damping of one small-small contact: two unit masses on the spring
``k = 1 / sigma_min**2`` vibrate at ``omega_0 = sqrt(2) / sigma_min`` in their relative
coordinate, critically damped at ``gamma = 2 omega_0``, i.e. ``damping = 2 sqrt(2)``; the
table gives every damping as that fraction ``zeta``.

Every packing's row goes to benchmarks/results/equivalence_rows.csv as soon as it is made
(arm names ``fire``, ``damped damping=D``, ``cs damping=D``), so that ``--reuse COMMIT...``
can resume an interrupted run from the rows of commits whose engine is bit-identical to
this one; the table (machine, date, commit) is appended to benchmarks/results/relaxation.md.

    python benchmarks/relaxation.py --points ga:0.1 ga:1 ga:10 frictionless:0 cs:1 cs:10 \\
        --damping 0.3 1 --packings 128
    python benchmarks/relaxation.py --points ga:1 --damping 2.83 --packings 8 --no-record
"""

import argparse
import math
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from fricjam import statistics
from fricjam.models import MAIN_NA
from fricjam.statistics import mean_sem
from _common import record  # noqa: E402  (same folder)
from equivalence import (DISTRIBUTION, LOST, METRICS, _append_rows, compare, one,  # noqa: E402
                         stored_rows)

RESULTS = Path(__file__).parent / "results" / "relaxation.md"
#: CS's default damping (``QuenchParameters.damping``), its reference arm.
CS_DAMPING = 0.3
#: Critical damping of one small-small contact in units of ``1 / sigma_min``.
CRITICAL = 2.0 * math.sqrt(2.0)


def arms_of(model, dampings):
    """``{arm name: QuenchParameters overrides}``, the reference first."""
    if model == "cs":
        # without the search's expansion, the engine of the recorded rows
        arms = {f"cs damping={d:g}": {"expand": 1.0, "damping": d}
                for d in [CS_DAMPING] + [d for d in dampings if d != CS_DAMPING]}
        return arms
    arms = {"fire": {"minimizer": "fire"}}
    arms.update({f"damped damping={d:g}": {"minimizer": "damped", "damping": d}
                 for d in dampings})
    return arms


def point_rows(model, mu, n, na, arms, packings, caps, workers, reuse, keep):
    """Rows of every arm at one point (computed, or reused from the commits ``reuse`` when
    it is not None), and the wall time; with ``keep`` each computed row is stored at once."""
    count = {arm: min(packings, caps.get(changes.get("damping"), packings))
             for arm, changes in arms.items()}
    jobs, stored = [], {}
    for arm, changes in arms.items():
        stored[arm] = stored_rows(arm, model, n, mu, na, reuse) if reuse is not None else {}
        jobs += [(arm, changes, model, n, mu, na, k) for k in range(count[arm])
                 if k not in stored[arm]]
    wall = time.perf_counter()
    computed = []
    with ProcessPoolExecutor(workers) as pool:
        for row in pool.map(one, jobs, chunksize=1):
            computed.append(row)
            if keep:
                _append_rows([row])
    wall = time.perf_counter() - wall
    rows = {arm: sorted([r for r in computed if r["arm"] == arm]
                        + [r for k, r in stored[arm].items() if k < count[arm]],
                        key=lambda r: r["k"])
            for arm in arms}
    return rows, computed, wall


def table_lines(label, rows, arms):
    """Markdown rows: every damped arm against the reference arm (the first)."""
    names = list(arms)
    reference = rows[names[0]]
    lines = []
    for name in names:
        mine = rows[name]
        ok = [r for r in mine if r["status"] == "ok"]
        damping = arms[name].get("damping")
        zeta = f"{damping / CRITICAL:.2f}" if damping is not None else "FIRE"
        cpu = sorted(r["cpu"] for r in mine)
        median = cpu[len(cpu) // 2] if cpu else math.nan
        phi, phi_sem = mean_sem([r["phi"] for r in ok])[:2]
        lost = sum(r["status"] != "ok" or not r["stable"] for r in mine) / max(len(mine), 1)
        cells = [label, name, zeta, f"{len(ok)}/{len(mine)}",
                 f"{phi:.4f} +- {phi_sem:.4f}", f"{lost:.3f}", f"{median:.1f}"]
        if name == names[0]:
            lines.append("| " + " | ".join(cells + ["reference"] + [""] * 7) + " |")
            continue
        # the gate needs a comparable sample: the reference cut to the packings of this arm
        kept = {r["k"] for r in mine}
        family = {c.quantity: c for c in compare([r for r in reference if r["k"] in kept],
                                                 mine)}
        diffs = [f"{family[m].difference:+.4f} ({family[m].z:+.1f})" if m in family else ""
                 for m in (*METRICS, LOST)]
        lines.append("| " + " | ".join(cells + [statistics.overall(family.values())] + diffs
                                       + [f"{family[DISTRIBUTION].p:.3f}"]) + " |")
    return lines


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", nargs="+", default=["ga:0.1", "ga:1", "ga:10",
                                                        "frictionless:0", "cs:1", "cs:10"],
                        help="MODEL:MU items (mu = mu_eff for GA)")
    parser.add_argument("--damping", nargs="+", type=float, default=[0.3, 1.0],
                        help="damped arms (for CS beside its default %g)" % CS_DAMPING)
    parser.add_argument("--cap", nargs="*", default=[], metavar="DAMPING:PACKINGS",
                        help="fewer packings for a dear damping, e.g. 2.83:16")
    parser.add_argument("--N", type=int, default=48)
    parser.add_argument("--Na", type=int, default=MAIN_NA)
    parser.add_argument("--packings", type=int, default=128, help="packings per arm")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--reuse", nargs="*", metavar="COMMIT",
                        help="take packings from equivalence_rows.csv where an earlier run of "
                             "the same arm made them at one of these commits (any commit when "
                             "none is given); valid while the engine is bit-identical")
    parser.add_argument("--no-record", action="store_true")
    args = parser.parse_args()
    caps = {}
    for item in args.cap:
        damping, sep, count = item.partition(":")
        try:
            caps[float(damping)] = int(count)
        except ValueError:
            raise SystemExit(f"relaxation.py: error: --cap {item!r} is not DAMPING:PACKINGS")
    if any(d <= 0 for d in args.damping):
        raise SystemExit("relaxation.py: error: --damping values must be positive")

    header = ("| point | arm | zeta | ok | <phi_J> | lost share | median CPU s | verdict | "
              "delta phi_J (z) | delta z_pp | delta nu | delta Nr/N | delta xi>=0.98 | "
              "delta lost share | KS p |")
    lines = [header, "|" + "---|" * 15]
    print(header, flush=True)
    for point in args.points:
        model, _, mu = point.partition(":")
        mu = float(mu) if model != "frictionless" else 1.0
        na = args.Na if model == "ga" else 0
        arms = arms_of(model, args.damping)
        rows, computed, wall = point_rows(model, mu, args.N, na, arms, args.packings, caps,
                                          args.workers, args.reuse, not args.no_record)
        label = f"{model} N={args.N}" + (f" Na={na} mu_eff={mu:g}" if na else
                                          f" mu={mu:g}" if model == "cs" else "")
        new = table_lines(label, rows, arms)
        lines += new
        print("\n".join(new) + f"\n({wall:.0f} s wall)", flush=True)
    if not args.no_record:
        record(RESULTS, f"Damped dynamics against FIRE (GA, frictionless) and against the "
               f"default damping {CS_DAMPING:g} (CS); zeta = damping / 2 sqrt(2), the "
               f"fraction of a small-small contact's critical damping.\n\n"
               + "\n".join(lines))


if __name__ == "__main__":
    main()
