"""Statistical equivalence of two packing engines: the gate for any change that can move
results (kernel, minimizer, stopping rule, list policy).

Each arm is a set of ``QuenchParameters`` overrides; both arms make the same packings
``0..P-1`` of seed 0 (streams ``SeedSequence(0).spawn(P)``), so that any difference is the
engine's. For every point the script compares the two ensembles as one family of
``fricjam.statistics.judge`` (the comparison the speed-accuracy study makes, at the study's
default resolutions, ``_common.resolutions``): the means over status-ok packings of
``phi_J``, ``z_pp``, ``nu``, ``Nr/N`` (constraint-counting rattlers) and the share of
non-rattler contacts with ``xi >= 0.98`` (each where the model has it), the distribution of
``phi_J`` (two-sample Kolmogorov-Smirnov) and the share of packings lost (status not
``ok``, or mechanically unstable: the stability stage's dynamical-matrix mode count for GA
and frictionless disks, force and torque balance for CS). Holm over the family; each
quantity ``same``, ``differs`` or ``not resolved``, and the point's ``overall`` verdict.
The gate passes when no quantity differs; ``not resolved`` says the sample is too small
to call the arms the same at the resolution, and each row prints the difference its
sample could detect. ``--resolution phi=0.001`` judges a quantity more finely.
``--subset previous-ok`` compares both arms on the packings the previous engine brought to
status ``ok`` only (for an engine that converges more often, so that the comparison is not
biased by which packings converge); the excluded packings' ``phi`` at the end (the cap) is
reported beside the ``ok`` ones. Packings run in a process pool, one thread each. Appends the table
(machine, date, commit) to benchmarks/results/equivalence.md.

    python benchmarks/equivalence.py --packings 256 --workers 2
    python benchmarks/equivalence.py --points ga:0.1 --first 256 --packings 256  # replicate
    python benchmarks/equivalence.py --points ga:0.1 --packings 16 --no-record
    python benchmarks/equivalence.py --points cs:0.001 cs:0.1 cs:1 --packings 128 \
        --previous dt_damped=0.2 --candidate dt_damped=0.5 --subset previous-ok

Per-packing rows also go to benchmarks/results/equivalence_rows.csv (with the commit), so
that replicates can be pooled later.
"""

import argparse
import math
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from fricjam import statistics
from fricjam.models import MAIN_NA
from fricjam.statistics import mean_sem
from _common import overrides, packing_rng, record, resolutions  # noqa: E402

RESULTS = Path(__file__).parent / "results" / "equivalence.md"
ROWS = Path(__file__).parent / "results" / "equivalence_rows.csv"
# default arms: the engine before the asperity-level neighbour list, and today's default
PREVIOUS = {"asperity_skin": 0.0}
POINTS = ("ga:0.1", "ga:1", "frictionless:0")
#: Per-packing means compared, with the speed-accuracy observable whose resolution each takes.
METRICS = {"phi": "phi", "z_pp": "z_pp", "nu": "nu", "rattler_share": "rattler_fraction",
           "high_xi_share": "p_xi_top"}
#: The share of packings lost (status not ok, or unstable), and the phi_J distribution.
LOST, DISTRIBUTION = "lost_fraction", "phi distribution"
SUBSETS = ("ok", "previous-ok")


def one(job):
    """Metrics of packing ``k``: status, phi_J, z_pp, nu, Nr/N, the share of contacts with
    ``xi >= 0.98`` and the largest ``xi`` (non-rattlers), stable, CPU seconds, force
    evaluations."""
    from fricjam import io
    from fricjam._numeric import set_threads
    from fricjam.analysis import ContactSummary
    from fricjam.protocol import QuenchParameters
    from fricjam.stages.pack import make_packing
    from fricjam.stages.validate import validate_packings

    arm, changes, model, n, mu, na, k = job
    set_threads(1)
    params = QuenchParameters(**changes)
    start = time.process_time()
    packing = make_packing(model, n, mu, na, packing_rng(k), params)
    cpu = time.process_time() - start
    dataset = io.build_dataset([packing], {"model": model, "Na": na, "mu": mu, "seed": 0},
                               params=params)
    stable = validate_packings(dataset)["mechanically_stable"].values[0]
    summary = ContactSummary().compute(model, io.packing_state(dataset, 0))
    xi = summary.bonds.xi[summary.nonrattler_bonds]
    high = float(np.mean(xi >= 0.98)) if xi.size and model != "frictionless" else math.nan
    return {"arm": arm, "model": model, "N": n, "Na": na, "mu": mu, "k": k,
            "status": packing.status, "phi": packing.phi,
            "z_pp": summary.z_pp, "nu": summary.nu,
            "rattler_share": summary.n_rattlers / summary.n_particles,
            "high_xi_share": high, "max_xi": float(np.max(xi)) if xi.size else math.nan,
            "stable": bool(stable), "cpu": cpu, "evaluations": packing.n_force_evaluations}


def compare(rows_a, rows_b, subset="ok", resolution=None, alpha=0.05):
    """The judged family (``statistics.judge``) of arm ``b`` against arm ``a``: the
    ``METRICS`` means over status-ok packings (those with a finite value in either arm),
    the ``phi_J`` distribution and the lost share (``subset='previous-ok'``: only packings
    ``k`` that arm ``a`` brought to ``ok``); ``resolution``: observable -> negligible
    difference (default ``_common.resolutions()``)."""
    if subset not in SUBSETS:
        raise ValueError(f"subset must be one of {SUBSETS}, got {subset!r}")
    resolution = {**resolutions(), **(resolution or {})}
    if subset == "previous-ok":
        kept = {r["k"] for r in rows_a if r["status"] == "ok"}
        rows_b = [r for r in rows_b if r["k"] in kept]
        rows_a = [r for r in rows_a if r["k"] in kept]
    ok_a = [r for r in rows_a if r["status"] == "ok"]
    ok_b = [r for r in rows_b if r["status"] == "ok"]
    family = []
    for name, observable in METRICS.items():
        a, b = [r[name] for r in ok_a], [r[name] for r in ok_b]
        if np.isfinite(a + b).any():
            family.append(statistics.compare_means(name, a, b, resolution[observable]))
    family.append(statistics.compare_distributions(
        DISTRIBUTION, [r["phi"] for r in ok_a], [r["phi"] for r in ok_b]))
    lost_a, lost_b = (sum(r["status"] != "ok" or not r["stable"] for r in rows)
                      for rows in (rows_a, rows_b))
    family.append(statistics.compare_shares(LOST, lost_a, len(rows_a), lost_b, len(rows_b),
                                            resolution[LOST]))
    return statistics.judge(family, alpha)


def resolution_overrides(items):
    """``{observable: value}`` from ``OBSERVABLE=VALUE`` words (observables of
    ``_common.resolutions``)."""
    known, out = resolutions(), {}
    for item in items:
        name, sep, value = item.partition("=")
        try:
            if not sep or name not in known:
                raise ValueError
            out[name] = float(value)
        except ValueError:
            raise SystemExit(f"equivalence.py: error: --resolution {item!r} is not "
                             f"OBSERVABLE=VALUE with OBSERVABLE one of {', '.join(known)}")
        if not out[name] > 0:
            raise SystemExit(f"equivalence.py: error: --resolution {name} must be positive")
    return out


def family_lines(family, names):
    """Markdown rows of a judged family: the two arms' means, the difference with its
    standard error, what the sample could detect, the Holm p-value and the verdict."""
    text = statistics.value_error_text
    lines = ["| quantity | " + " | ".join(names) + " | difference | detectable | resolution "
             "| p (Holm) | verdict |", "|---|---|---|---|---|---|---|---|"]
    for c in family:
        means = ((f"{c.mean_a:.5f}", f"{c.mean_b:.5f}") if c.quantity != DISTRIBUTION else
                 (f"median {c.mean_a:.5f}", f"median {c.mean_b:.5f}"))
        difference = (text(c.difference, c.se) if c.quantity != DISTRIBUTION
                      else f"KS D = {c.difference:.3f}")
        lines.append(f"| {c.quantity} | {means[0]} | {means[1]} | {difference} | "
                     f"{c.detectable:.2g} | {c.resolution:g} | {c.p_adjusted:.3g} | "
                     f"{c.verdict} |")
    return lines


def passes(family) -> bool:
    """The gate: no quantity of the judged family differs."""
    return statistics.overall(family) != "differs"


def _settings(arm):
    """An arm's name without its side (``previous``, ``candidate``): its overrides."""
    side, _, settings = arm.partition(" ")
    return settings if side in ("previous", "candidate") else arm


def stored_rows(arm, model, n, mu, na, commits=()):
    """Rows of earlier runs of ``arm`` at this point, by packing index: made at any commit,
    or only at those whose hash starts with one of ``commits``. Rows of the same overrides
    made on the other side count (an earlier candidate is a later previous engine), named
    ``arm``."""
    import csv

    if not ROWS.exists():
        return {}
    floats = ("mu", "phi", "z_pp", "nu", "rattler_share", "high_xi_share", "max_xi", "cpu")
    out = {}
    with ROWS.open(newline="") as stored:
        for row in csv.DictReader(stored):
            if (_settings(row["arm"]), row["model"], row.get("N"), row.get("Na")) != (
                    _settings(arm), model, str(n), str(na)) or float(row["mu"]) != mu:
                continue
            if commits and not any(row["commit"].startswith(c) for c in commits):
                continue
            typed = {key: (float(value) if value != "" else math.nan) if key in floats
                     else value for key, value in row.items() if key != "commit"}
            typed.update(arm=arm, N=n, Na=na, k=int(row["k"]), stable=row["stable"] == "True",
                         evaluations=int(row["evaluations"] or 0))
            out[typed["k"]] = typed
    return out


def _append_rows(results):
    """Add ``results`` (with the commit) to ``ROWS``. The file is rewritten, since older rows
    lack newer columns: under an exclusive lock and by an atomic replace, so that runs
    appending at the same time keep each other's rows."""
    import csv
    import fcntl
    import os

    from _common import commit

    with open(ROWS.parent / ".equivalence_rows.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        fields = ["commit"] + list(results[0])
        old = []
        if ROWS.exists():
            with ROWS.open(newline="") as existing:
                old = list(csv.DictReader(existing))
            fields += [f for f in (old[0] if old else {}) if f not in fields]
        partial = ROWS.with_suffix(".csv.partial")
        with partial.open("w", newline="") as out:
            writer = csv.DictWriter(out, fields, restval="")
            writer.writeheader()
            writer.writerows(old)
            writer.writerows({"commit": commit(), **row} for row in results)
        os.replace(partial, ROWS)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", nargs="+", default=list(POINTS),
                        help="MODEL:MU items (mu = mu_eff for GA)")
    parser.add_argument("--N", type=int, default=48)
    parser.add_argument("--Na", type=int, default=MAIN_NA)
    parser.add_argument("--packings", type=int, default=256, help="packings per arm")
    parser.add_argument("--first", type=int, default=0,
                        help="first packing index (an independent replicate: --first 256)")
    parser.add_argument("--previous", nargs="*", metavar="KEY=VALUE",
                        default=[f"{k}={v}" for k, v in PREVIOUS.items()],
                        help="QuenchParameters overrides of the previous engine (default: "
                             "%(default)s)")
    parser.add_argument("--candidate", nargs="*", metavar="KEY=VALUE", default=[],
                        help="overrides of the candidate (default: none, today's defaults)")
    parser.add_argument("--subset", choices=SUBSETS, default="ok",
                        help="packings compared (module docstring)")
    parser.add_argument("--resolution", nargs="*", metavar="OBSERVABLE=VALUE", default=[],
                        help="the difference called negligible, overriding the speed-accuracy "
                             f"study's default for {', '.join(resolutions())}")
    parser.add_argument("--reuse", nargs="*", choices=("previous", "candidate"), default=[],
                        help="take this arm's packings from equivalence_rows.csv where an "
                             "earlier run of the same arm made them (valid while that arm's "
                             "engine is bit-identical to the one that made them)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--no-record", action="store_true")
    args = parser.parse_args()
    arms = {f"previous {' '.join(args.previous) or '(defaults)'}": overrides(args.previous),
            f"candidate {' '.join(args.candidate) or '(defaults)'}": overrides(args.candidate)}
    args.reuse = [name for name in arms if name.split()[0] in args.reuse]
    resolution = resolution_overrides(args.resolution)

    lines = []
    for point in args.points:
        model, mu = point.split(":")
        mu = float(mu) if model != "frictionless" else 1.0
        na = args.Na if model == "ga" else 0
        packings = range(args.first, args.first + args.packings)
        stored = {arm: stored_rows(arm, model, args.N, mu, na) if arm in args.reuse else {}
                  for arm in arms}
        jobs = [(arm, changes, model, args.N, mu, na, k)
                for k in packings for arm, changes in arms.items() if k not in stored[arm]]
        wall = time.perf_counter()
        with ProcessPoolExecutor(args.workers) as pool:
            computed = list(pool.map(one, jobs, chunksize=4))
        wall = time.perf_counter() - wall
        results = computed + [stored[arm][k] for arm in arms for k in packings
                              if k in stored[arm]]
        results.sort(key=lambda r: r["k"])
        names = list(arms)
        rows = {arm: [r for r in results if r["arm"] == arm] for arm in names}
        family = compare(rows[names[0]], rows[names[1]], args.subset, resolution)
        same = sum(1 for a, b in zip(rows[names[0]], rows[names[1]]) if a["phi"] == b["phi"])
        label = f"{model} N = {args.N}" + (f", Na = {na}, mu_eff = {mu:g}" if na else
                                           f", mu = {mu:g}" if model == "cs" else "")
        if not args.no_record and computed:
            _append_rows(computed)
        how = (f"{wall:.0f} s wall on {args.workers} workers" if computed else
               "every row reused from benchmarks/results/equivalence_rows.csv")
        first = len(lines)
        lines += [f"### {label}: packings {packings.start}..{packings.stop - 1} per arm, "
                  f"{how}", ""] + family_lines(family, names)
        statuses = {arm: {s: [r["status"] for r in rows[arm]].count(s)
                          for s in sorted({r["status"] for r in rows[arm]})} for arm in names}
        cpu = {arm: np.median([r["cpu"] for r in rows[arm]]) for arm in names}
        ends = {arm: {ok: mean_sem([r["phi"] for r in rows[arm] if (r["status"] == "ok") == ok])
                      for ok in (True, False)} for arm in names}
        lines.append("| <phi> at the end, ok / not ok | " + " | ".join(
            f"{ends[arm][True][0]:.5f} / {ends[arm][False][0]:.5f} +- {ends[arm][False][1]:.5f}"
            for arm in names) + " | |||||")
        lines.append("| largest xi | " + " | ".join(
            f"{max((r['max_xi'] for r in rows[arm] if r['status'] == 'ok'), default=math.nan):.9f}"
            for arm in names) + " | |||||")
        mean_cpu = {arm: np.mean([r["cpu"] for r in rows[arm]]) for arm in names}
        evals = {arm: np.mean([r["evaluations"] for r in rows[arm]]) for arm in names}
        lines += [f"| statuses | {statuses[names[0]]} | {statuses[names[1]]} | |||||",
                  f"| median CPU s / packing | {cpu[names[0]]:.3f} | {cpu[names[1]]:.3f} | "
                  f"ratio {cpu[names[0]] / cpu[names[1]]:.2f} |||||",
                  f"| mean CPU s / packing (/ median) | "
                  + " | ".join(f"{mean_cpu[arm]:.3f} ({mean_cpu[arm] / cpu[arm]:.2f})"
                               for arm in names)
                  + f" | ratio {mean_cpu[names[0]] / mean_cpu[names[1]]:.2f} |||||",
                  f"| mean force evaluations / packing | {evals[names[0]]:.3g} | "
                  f"{evals[names[1]]:.3g} | ratio {evals[names[0]] / evals[names[1]]:.2f} "
                  "|||||", "",
                  f"identical phi_J seed by seed: {same} of {args.packings}; verdict: "
                  f"{statistics.overall(family)}; gate: "
                  f"{'PASS' if passes(family) else 'FAIL'}", ""]
        print("\n".join(lines[first:]), flush=True)
    if not args.no_record:
        record(RESULTS, f"Arms: {'; '.join(arms)}; compared: {args.subset}\n\n"
               + "\n".join(lines))


if __name__ == "__main__":
    main()
