"""Statistical equivalence of two packing engines: the gate for any change that can move
results (kernel, minimizer, stopping rule, list policy).

Each arm is a set of ``QuenchParameters`` overrides; both arms make the same packings
``0..P-1`` of seed 0 (streams ``SeedSequence(0).spawn(P)``), so that any difference is the
engine's. For every point the script compares the ensembles of status-ok packings:
``<phi_J>``, ``<z_pp>``, ``<nu>``, ``<Nr/N>`` (constraint-counting rattlers) and the share
of non-rattler contacts with ``xi >= 0.98`` as the difference of means in units of the
combined standard error, a two-sample Kolmogorov-Smirnov test on ``phi_J``, and the share
of status-ok packings that are mechanically stable (the stability stage: dynamical-matrix
mode count for GA and frictionless disks, force and torque balance for CS; how many
packings end ``ok`` at all is printed beside it, and is a matter of convergence, not of
physics). Verdict per point: every
difference below 2 combined standard errors, ``|delta <phi_J>| < --max-phi-shift``
(default 0.001; 0 turns it off), KS ``p >= 0.01`` and the stable shares within 1%.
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

from fricjam.statistics import mean_sem
from _common import overrides, record  # noqa: E402  (same folder)

RESULTS = Path(__file__).parent / "results" / "equivalence.md"
ROWS = Path(__file__).parent / "results" / "equivalence_rows.csv"
# default arms: the engine before the asperity-level neighbour list, and today's default
PREVIOUS = {"asperity_skin": 0.0}
POINTS = ("ga:0.1", "ga:1", "frictionless:0")
METRICS = ("phi", "z_pp", "nu", "rattler_share", "high_xi_share")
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
    stream = np.random.SeedSequence(0).spawn(k + 1)[k]  # packing k of seed 0, any count
    params = QuenchParameters(**changes)
    start = time.process_time()
    packing = make_packing(model, n, mu, na, np.random.default_rng(stream), params)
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


def compare(rows_a, rows_b, subset="ok", max_phi_shift=1e-3):
    """Per metric ``(mean a, sem a, mean b, sem b, difference / combined sem)``, the KS
    test on phi_J, stable shares and the verdict, over the status-ok packings of each arm
    (``subset='previous-ok'``: only packings ``k`` that arm ``a`` brought to ``ok``)."""
    from scipy.stats import ks_2samp

    if subset not in SUBSETS:
        raise ValueError(f"subset must be one of {SUBSETS}, got {subset!r}")
    if subset == "previous-ok":
        kept = {r["k"] for r in rows_a if r["status"] == "ok"}
        rows_b = [r for r in rows_b if r["k"] in kept]
        rows_a = [r for r in rows_a if r["k"] in kept]
    ok_a = [r for r in rows_a if r["status"] == "ok"]
    ok_b = [r for r in rows_b if r["status"] == "ok"]
    out = {}
    for name in METRICS:
        ma, sa = mean_sem([r[name] for r in ok_a])[:2]
        mb, sb = mean_sem([r[name] for r in ok_b])[:2]
        combined = math.hypot(sa, sb)
        out[name] = (ma, sa, mb, sb, (mb - ma) / combined if combined > 0 else 0.0)
    ks = ks_2samp([r["phi"] for r in ok_a], [r["phi"] for r in ok_b])
    stable_a = sum(r["stable"] for r in ok_a) / max(len(ok_a), 1)
    stable_b = sum(r["stable"] for r in ok_b) / max(len(ok_b), 1)
    passed = (all(abs(out[name][4]) < 2.0 for name in METRICS if math.isfinite(out[name][4]))
              and (max_phi_shift <= 0 or abs(out["phi"][2] - out["phi"][0]) < max_phi_shift)
              and ks.pvalue >= 0.01
              and abs(stable_b - stable_a) <= 0.01)
    return out, ks, (stable_a, stable_b), passed


def stored_rows(arm, model, n, mu, na, commits=()):
    """Rows of earlier runs of ``arm`` at this point, by packing index: made at any commit,
    or only at those whose hash starts with one of ``commits``."""
    import csv

    if not ROWS.exists():
        return {}
    floats = ("mu", "phi", "z_pp", "nu", "rattler_share", "high_xi_share", "max_xi", "cpu")
    out = {}
    with ROWS.open(newline="") as stored:
        for row in csv.DictReader(stored):
            if (row["arm"], row["model"], row.get("N"), row.get("Na")) != (
                    arm, model, str(n), str(na)) or float(row["mu"]) != mu:
                continue
            if commits and not any(row["commit"].startswith(c) for c in commits):
                continue
            typed = {key: (float(value) if value != "" else math.nan) if key in floats
                     else value for key, value in row.items() if key != "commit"}
            typed.update(N=n, Na=na, k=int(row["k"]), stable=row["stable"] == "True",
                         evaluations=int(row["evaluations"] or 0))
            out[typed["k"]] = typed
    return out


def _append_rows(results):
    import csv

    from _common import commit

    fields = ["commit"] + list(results[0])
    old = []
    if ROWS.exists():
        with ROWS.open(newline="") as existing:
            old = list(csv.DictReader(existing))
        fields += [f for f in (old[0] if old else {}) if f not in fields]
    with ROWS.open("w", newline="") as out:  # rewritten: older rows lack newer columns
        writer = csv.DictWriter(out, fields, restval="")
        writer.writeheader()
        writer.writerows(old)
        writer.writerows({"commit": commit(), **row} for row in results)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", nargs="+", default=list(POINTS),
                        help="MODEL:MU items (mu = mu_eff for GA)")
    parser.add_argument("--N", type=int, default=48)
    parser.add_argument("--Na", type=int, default=16)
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
    parser.add_argument("--max-phi-shift", type=float, default=1e-3,
                        help="largest |delta <phi_J>| that passes; 0: no such bound")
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
        out, ks, stable, passed = compare(rows[names[0]], rows[names[1]], args.subset,
                                          args.max_phi_shift)
        same = sum(1 for a, b in zip(rows[names[0]], rows[names[1]]) if a["phi"] == b["phi"])
        label = f"{model} N = {args.N}" + (f", Na = {na}, mu_eff = {mu:g}" if na else "")
        if not args.no_record and computed:
            _append_rows(computed)
        how = (f"{wall:.0f} s wall on {args.workers} workers" if computed else
               "every row reused from benchmarks/results/equivalence_rows.csv")
        lines += [f"### {label}: packings {packings.start}..{packings.stop - 1} per arm, "
                  f"{how}", "",
                  "| quantity | " + " | ".join(names) + " | difference / combined sem |",
                  "|---|---|---|---|"]
        for name in METRICS:
            ma, sa, mb, sb, z = out[name]
            lines.append(f"| <{name}> | {ma:.5f} +- {sa:.5f} | {mb:.5f} +- {sb:.5f} | "
                         f"{z:+.2f} |")
        statuses = {arm: {s: [r["status"] for r in rows[arm]].count(s)
                          for s in sorted({r["status"] for r in rows[arm]})} for arm in names}
        cpu = {arm: np.median([r["cpu"] for r in rows[arm]]) for arm in names}
        ends = {arm: {ok: mean_sem([r["phi"] for r in rows[arm] if (r["status"] == "ok") == ok])
                      for ok in (True, False)} for arm in names}
        lines.append("| <phi> at the end, ok / not ok | " + " | ".join(
            f"{ends[arm][True][0]:.5f} / {ends[arm][False][0]:.5f} +- {ends[arm][False][1]:.5f}"
            for arm in names) + " | |")
        lines.append("| largest xi | " + " | ".join(
            f"{max((r['max_xi'] for r in rows[arm] if r['status'] == 'ok'), default=math.nan):.9f}"
            for arm in names) + " | |")
        lines += [f"| stable share | {stable[0]:.4f} | {stable[1]:.4f} | "
                  f"{stable[1] - stable[0]:+.4f} |",
                  f"| statuses | {statuses[names[0]]} | {statuses[names[1]]} | |",
                  f"| median CPU s / packing | {cpu[names[0]]:.3f} | {cpu[names[1]]:.3f} | "
                  f"ratio {cpu[names[0]] / cpu[names[1]]:.2f} |", "",
                  f"delta <phi_J> = {out['phi'][2] - out['phi'][0]:+.5f}; KS D = "
                  f"{ks.statistic:.3f}, p = {ks.pvalue:.3f}; identical phi_J seed by seed: "
                  f"{same} of {args.packings}; gate: {'PASS' if passed else 'FAIL'}", ""]
        print("\n".join(lines[-(len(METRICS) + 12):]), flush=True)
    if not args.no_record:
        record(RESULTS, f"Arms: {'; '.join(arms)}; compared: {args.subset}\n\n"
               + "\n".join(lines))


if __name__ == "__main__":
    main()
