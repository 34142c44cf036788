"""The engine at large N: cost per packing against N, with fitted exponents.

Two sources, one table each, appended (machine, date, commit) to
benchmarks/results/scaling.md:

- ``--points CSV`` (default ``results/finite_size/points.csv``, the finite-size study's
  per-point table): mean CPU seconds and force evaluations per packing and CPU
  microseconds per evaluation for every curve, against N, the exponents ``p`` of
  ``cost ~ N^p`` fitted on log-log axes over ``--fit-range`` (default 96 to 768), and per
  model the bound ``a N^p`` on the CPU seconds per packing that sets the cluster's time
  limits (``fricjam.cluster.PACKING_COST``, ``packing_cost_bound``). ``--points`` may also
  name a recorded ``scaling.md``, whose latest study table is read back;
- ``--remeasure MODEL``: the table read from ``--points`` with the rows of ``MODEL``'s
  curves measured again under today's defaults (``--packings`` each, means over packings
  ``0..P-1`` of seed 0, one thread each, ``--workers`` processes), for a model whose
  engine changed since the study ran; the bound is then fitted to the mixed table, which
  says which rows are new;
- ``--measure``: the engine's targets measured directly (one thread, ``--packings`` each,
  means): GA ``Na = 16`` at ``N = 384``, ``mu_eff = 0.1`` (target 10 s), frictionless
  ``N = 384`` (4 s), CS ``N = 192``, ``mu = 1`` (20 s), and the cost of one force
  evaluation on random configurations at ``phi = 0.8`` from ``N = 48`` to 1024. Each
  ``--candidate KEY=VALUE ...`` (``QuenchParameters`` fields) is timed on the same seeds in
  the same run, with its cost as a ratio to the default's: a lever's speed. Whether it
  keeps the physics is the ensemble gate's question (``benchmarks/equivalence.py``).

    python benchmarks/scaling.py                        # the study's table
    python benchmarks/scaling.py --measure --packings 2 # also the targets
    python benchmarks/scaling.py --points '' --measure --candidate approach=10
    python benchmarks/scaling.py --points benchmarks/results/scaling.md --no-record
    python benchmarks/scaling.py --points benchmarks/results/scaling.md --remeasure cs \
        --packings 16
"""

import argparse
import csv
import math
from pathlib import Path

import numpy as np

from fricjam.models import MODELS
from _common import overrides, packing_rng, publish  # noqa: E402  (same folder)
from pack_speed import time_evaluation  # noqa: E402

RESULTS = Path(__file__).parent / "results" / "scaling.md"
#: (model, N, mu, target CPU s per packing) of the engine's targets (issue 20).
TARGETS = (("ga", 384, 0.1, 10.0), ("frictionless", 384, 0.0, 4.0), ("cs", 192, 1.0, 20.0))
#: Largest exponent of cost against N the engine aims at.
TARGET_EXPONENT = 1.5


def read_points(path):
    """Rows of the finite-size study's ``points.csv``, or those of the latest study table
    recorded in a ``scaling.md`` (``recorded_points``)."""
    if str(path).endswith(".md"):
        return recorded_points(Path(path).read_text())
    with open(path, newline="") as handle:
        return [{k: (v if k in ("model", "lost_statuses") else float(v or "nan"))
                 for k, v in row.items()} for row in csv.DictReader(handle)]


def exponent(n, values):
    """Least-squares slope of ``log values`` against ``log n`` (NaN with fewer than 2)."""
    n, values = np.asarray(n, float), np.asarray(values, float)
    keep = np.isfinite(values) & (values > 0)
    if keep.sum() < 2:
        return math.nan
    return float(np.polyfit(np.log(n[keep]), np.log(values[keep]), 1)[0])


def recorded_points(text):
    """The rows (``model``, ``Na``, ``mu``, ``N``, ``cpu_s_mean``,
    ``force_evaluations_mean``) of the last table ``study_table`` wrote into ``text``, at
    the precision it printed them."""
    table = text[text.rindex("| curve | N = "):].split("\n\n")[0].splitlines()
    sizes = [int(cell.removeprefix("N = ")) for cell in table[0].split(" | ")[1:-3]]
    rows = []
    for line in table[2:]:
        cells = [cell.strip() for cell in line.strip("| ").split(" | ")]
        words = cells[0].split()
        curve = {"model": words[0], "Na": float(words[words.index("Na") + 1])
                 if "Na" in words else 0.0,
                 "mu": float(words[words.index("mu") + 1]) if "mu" in words else 0.0}
        for n, cell in zip(sizes, cells[1:1 + len(sizes)]):
            if cell != "-":
                cpu, evals, _ = (float(value) for value in cell.split(" / "))
                rows.append(curve | {"N": float(n), "cpu_s_mean": cpu,
                                     "force_evaluations_mean": evals})
    return rows


def _round_up(value, digits):
    """``value`` rounded up to ``digits`` significant digits."""
    scale = 10 ** (digits - 1 - math.floor(math.log10(value)))
    return math.ceil(value * scale - 1e-9) / scale


def packing_cost_bound(points, low, high):
    """Model -> ``(a, p)``: the least ``a N^p`` at or above the mean CPU seconds per packing
    of every point of the model, ``p`` the largest exponent of its curves fitted over
    ``low <= N <= high`` (rounded up to 2 decimals) and ``a`` rounded up to 3 significant
    digits, so that the bound stays above every point it was fitted to."""
    bound = {}
    for model in sorted({r["model"] for r in points}, key=MODELS.index):
        rows = [r for r in points if r["model"] == model]
        slopes = []
        for curve in {(r["Na"], r["mu"]) for r in rows}:
            fit = [r for r in rows if (r["Na"], r["mu"]) == curve and low <= r["N"] <= high]
            slopes.append(exponent([r["N"] for r in fit], [r["cpu_s_mean"] for r in fit]))
        p = math.ceil(100 * max(s for s in slopes if math.isfinite(s)) - 1e-9) / 100
        a = max(r["cpu_s_mean"] / r["N"] ** p for r in rows)
        bound[model] = (_round_up(a, 3), p)
    return bound


def study_table(points, low, high):
    """Per curve: cost at every N and the fitted exponents over ``low <= N <= high``."""
    curves = sorted({(r["model"], int(r["Na"]), r["mu"]) for r in points},
                    key=lambda k: (MODELS.index(k[0]), k[1], k[2]))
    sizes = sorted({int(r["N"]) for r in points})
    lines = ["CPU s per packing (mean) / force evaluations per packing (mean) / CPU us per "
             "evaluation, and the exponents p of cost ~ N^p over "
             f"{low} <= N <= {high}:", "",
             "| curve | " + " | ".join(f"N = {n}" for n in sizes)
             + " | p(CPU) | p(evaluations) | p(us/eval) |",
             "|---|" + "---|" * (len(sizes) + 3)]
    for model, na, mu in curves:
        rows = {int(r["N"]): r for r in points
                if (r["model"], int(r["Na"]), r["mu"]) == (model, na, mu)}
        cells, fit = [], {"n": [], "cpu": [], "evals": [], "per": []}
        for n in sizes:
            r = rows.get(n)
            if r is None:
                cells.append("-")
                continue
            per = 1e6 * r["cpu_s_mean"] / r["force_evaluations_mean"]
            cells.append(f"{r['cpu_s_mean']:.3g} / {r['force_evaluations_mean']:.3g} / "
                         f"{per:.3g}")
            if low <= n <= high:
                for key, value in (("n", n), ("cpu", r["cpu_s_mean"]),
                                   ("evals", r["force_evaluations_mean"]), ("per", per)):
                    fit[key].append(value)
        p = [exponent(fit["n"], fit[key]) for key in ("cpu", "evals", "per")]
        flag = "" if not p[0] > TARGET_EXPONENT else " (above 1.5)"
        name = f"{model}" + (f" Na {na}" if na else "") + (f" mu {mu:g}" if mu else "")
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {p[0]:.2f}{flag} | "
                     f"{p[1]:.2f} | {p[2]:.2f} |")
    # fitted to the table as printed, so that the record's table gives back its bound
    bound = packing_cost_bound(recorded_points("\n".join(lines)), low, high)
    lines += ["", f"Bound a N^p on the CPU s per packing, per model (fricjam.cluster."
              f"PACKING_COST): {bound}"]
    return "\n".join(lines) + "\n"


def _load_kernels():
    """Pool worker start: load every model's compiled kernels, so that no timed packing
    pays for it."""
    from fricjam.protocol import quench

    for model, na in (("ga", 16), ("cs", 0), ("frictionless", 0)):
        quench(model, 6, 0.1, na, np.random.default_rng(0))


def _packing_cost(job, protocol=None):
    """CPU seconds and force evaluations of packing ``k`` of seed 0 at one point (one
    thread), and its status; ``protocol``: ``QuenchParameters`` overrides (none: the
    defaults)."""
    from fricjam._numeric import set_threads
    from fricjam.protocol import QuenchParameters, quench

    model, n, na, mu, k = job
    set_threads(1)
    packing = quench(model, n, mu if mu else 1.0, na, packing_rng(k),
                     QuenchParameters(**(protocol or {})))
    return packing.extra["cpu_time_s"], packing.n_force_evaluations, packing.status


def remeasured(points, model, packings, workers):
    """``points`` with every row of ``model`` replaced by its mean CPU seconds and force
    evaluations per packing measured now (``_packing_cost``); prints each point."""
    from concurrent.futures import ProcessPoolExecutor

    rows = [r for r in points if r["model"] == model]
    jobs = [(model, int(r["N"]), int(r["Na"]), float(r["mu"]), k)
            for r in rows for k in range(packings)]
    if workers == 1:
        costs = [_packing_cost(job) for job in jobs]
    else:
        with ProcessPoolExecutor(workers) as pool:
            costs = list(pool.map(_packing_cost, jobs, chunksize=1))
    fresh = []
    for index, row in enumerate(rows):
        cpu, evals, statuses = zip(*costs[index * packings:(index + 1) * packings])
        fresh.append({**row, "cpu_s_mean": float(np.mean(cpu)),
                      "force_evaluations_mean": float(np.mean(evals))})
        print(f"{model} N={int(row['N'])} mu={row['mu']:g}: {np.mean(cpu):.3g} s, "
              f"{np.mean(evals):.3g} evaluations, "
              f"{ {s: statuses.count(s) for s in sorted(set(statuses))} }", flush=True)
    return [r for r in points if r["model"] != model] + fresh


def measured_targets(packings, candidates=()):
    """The targets, measured under the default protocol and each candidate (a list of
    ``KEY=VALUE`` words) on the same seeds: mean CPU s, evaluations, statuses, and each
    candidate's CPU and evaluations as ratios to the default's."""
    from fricjam._numeric import set_threads
    from fricjam.protocol import QuenchParameters, quench

    set_threads(1)
    arms = [("default", QuenchParameters())] + [
        (" ".join(words), QuenchParameters(**overrides(words))) for words in candidates]
    quench("ga", 6, 0.1, 16, np.random.default_rng(0), arms[0][1])  # load the kernels
    lines = ["Targets, one thread (means over the packings, the same seeds in every "
             "setting; ratios to the default):", "",
             "| model | N | mu | setting | packings | CPU s/packing | target | "
             "force evaluations | us/eval | CPU ratio | evaluations ratio | statuses |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for model, n, mu, target in TARGETS:
        base = None
        for name, params in arms:
            cpu, evals, statuses = [], [], []
            for seed in range(packings):
                p = quench(model, n, mu or 1.0, 16, np.random.default_rng(seed), params)
                cpu.append(p.extra["cpu_time_s"])
                evals.append(p.n_force_evaluations)
                statuses.append(p.status)
                print(f"{model} N={n} mu={mu:g} {name} seed {seed}: {cpu[-1]:.1f} s, "
                      f"{p.status}", flush=True)
            mean, mean_evals = float(np.mean(cpu)), float(np.mean(evals))
            base = base or (mean, mean_evals)
            verdict = "met" if mean <= target else "missed"
            counts = {s: statuses.count(s) for s in sorted(set(statuses))}
            lines.append(f"| {model} | {n} | {mu:g} | {name} | {packings} | {mean:.2f} | "
                         f"{target:g} s: {verdict} | {mean_evals:.3g} | "
                         f"{1e6 * mean / mean_evals:.3g} | {mean / base[0]:.2f} | "
                         f"{mean_evals / base[1]:.2f} | {counts} |")
    lines += ["", "One force evaluation on random configurations at phi = 0.8:", "",
              "| model | N | us/eval | us/eval/particle |", "|---|---|---|---|"]
    for model, mu in (("ga", 0.1), ("frictionless", 1.0)):
        costs = []
        for n in (48, 96, 192, 384, 768, 1024):
            cost = time_evaluation(model, n, mu, QuenchParameters().asperity_skin)
            costs.append(cost)
            lines.append(f"| {model} | {n} | {cost:.2f} | {cost / n:.4f} |")
        lines.append(f"| {model} | exponent | {exponent([48, 96, 192, 384, 768, 1024], costs):.2f}"
                     " | |")
    return "\n".join(lines) + "\n"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", default="results/finite_size/points.csv",
                        help="the finite-size study's per-point table ('' to skip)")
    parser.add_argument("--fit-range", type=int, nargs=2, default=[96, 768],
                        metavar=("LOW", "HIGH"), help="sizes of the exponent fits")
    parser.add_argument("--measure", action="store_true", help="also measure the targets")
    parser.add_argument("--packings", type=int, default=2,
                        help="packings per target, or per point with --remeasure")
    parser.add_argument("--remeasure", choices=MODELS, default=None,
                        help="measure this model's rows of the table again")
    parser.add_argument("--workers", type=int, default=2, help="processes of --remeasure")
    parser.add_argument("--candidate", nargs="+", action="append", default=[],
                        metavar="KEY=VALUE", help="a setting to time beside the default "
                        "(QuenchParameters fields; repeat for several settings)")
    parser.add_argument("--no-record", action="store_true", help="do not append results")
    args = parser.parse_args()
    parts = []
    if args.points:
        points, source = read_points(args.points), f"From `{args.points}`"
        if args.remeasure:
            points = remeasured(points, args.remeasure, args.packings, args.workers)
            source += (f", its {args.remeasure} rows measured again under today's defaults "
                       f"({args.packings} packings a point, one thread each)")
        parts.append(f"{source}. " + study_table(points, *args.fit_range))
    if args.measure:
        parts.append(measured_targets(args.packings, args.candidate))
    if not parts:
        parser.error("nothing to do: give --points or --measure")
    publish(RESULTS, "\n".join(parts), keep=not args.no_record)


if __name__ == "__main__":
    main()
