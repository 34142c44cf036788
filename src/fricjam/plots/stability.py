"""Where the methods fail: ``figs/stability.pdf`` of the stability study.

Two commands (``python -m fricjam.plots.stability VERB``):

- ``friction --Na NA --mu MU [MU ...] -o CSV``: the two-disk sliding test
  (``fricjam.slide.measured_effective_friction``) at every nominal ``mu_eff``; CSV columns
  ``Na, mu_eff, pair, measured`` (largest ``|f_t/f_n|`` of the pair type).
- ``figure --packings P.nc ... --stability S.nc ... --friction F.csv ... -o OUT.pdf
  [--table CSV]``: the figure, from packing files and their stability files (same order)
  and the friction tables; ``--table`` also writes the per-packing table it plots.

Every packing falls in one category: its protocol status (``protocol.STATUSES``) when that
is not ``ok``; otherwise ``ok`` when the stability check passes and ``unstable`` when it
fails (GA: not exactly ``3N' - 2`` positive modes; CS: force or torque balance residual
above ``balance_tolerance``). Columns: one per GA ``Na`` and one for CS. Rows: category
fractions pooled over ``N`` (stacked bars); the failure fraction ``1 - ok`` per ``N``;
median ``n_force_evaluations`` and ``n_minimizations`` per packing (bars: smallest to
largest); the median condition number of the dynamical matrix over ``ok`` packings
(bars: smallest to largest; GA only). The CS column's last panel shows the measured
effective friction of the three GA pair types against nominal ``mu_eff``.

matplotlib is imported only when a figure is drawn.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import sys
from typing import Sequence

import numpy as np

#: Category order of the stacked bars: ok, failing the stability check, protocol statuses.
CATEGORIES = ("ok", "unstable", "not_converged", "max_minimizations",
              "max_force_evaluations", "dphi_underflow", "non_finite", "minimum_image",
              "interpenetrated")
CATEGORY_COLORS = {"ok": "#4daf4a", "unstable": "#e41a1c", "not_converged": "#377eb8",
                   "max_minimizations": "#984ea3", "max_force_evaluations": "#ff7f00",
                   "dphi_underflow": "#a65628", "non_finite": "black",
                   "minimum_image": "#999999", "interpenetrated": "#8c564b"}
TABLE_COLUMNS = ("model", "N", "Na", "mu", "seed", "packing", "status", "category",
                 "phi", "n_force_evaluations", "n_minimizations", "n_nonrattlers",
                 "condition_number")
PAIR_STYLES = {"small-small": "-", "small-large": "--", "large-large": ":"}


# --------------------------------------------------------------------------- data


def packing_table(packing_datasets: Sequence, stability_datasets: Sequence) -> list[dict]:
    """One row per packing (``TABLE_COLUMNS``) of paired packing and stability datasets.

    Raises ``ValueError`` when the lists differ in length or a stability dataset does not
    belong to its packing dataset (key attributes or statuses differ).
    """
    from ..io import status_names

    if len(packing_datasets) != len(stability_datasets):
        raise ValueError(f"{len(packing_datasets)} packing files but "
                         f"{len(stability_datasets)} stability files")
    rows = []
    for pk, st in zip(packing_datasets, stability_datasets):
        key = {name: pk.attrs.get(name) for name in ("model", "N", "Na", "mu", "seed")}
        for name, value in key.items():
            if st.attrs.get(name) != value:
                raise ValueError(f"stability file of {key} has {name} = "
                                 f"{st.attrs.get(name)!r}")
        status = status_names(pk)
        if list(status) != list(status_names(st)):
            raise ValueError(f"stability file of {key} has other statuses than its packings")
        stable = np.asarray(st["mechanically_stable"].values)
        cond = (np.asarray(st["condition_number"].values, dtype=float)
                if "condition_number" in st else np.full(len(status), math.nan))
        for k, name in enumerate(status):
            category = name if name != "ok" else ("ok" if stable[k] == 1 else "unstable")
            rows.append({
                "model": str(key["model"]), "N": int(key["N"]), "Na": int(key["Na"]),
                "mu": float(key["mu"]), "seed": int(key["seed"]), "packing": k,
                "status": str(name), "category": category,
                "phi": float(pk["phi"].values[k]),
                "n_force_evaluations": int(pk["n_force_evaluations"].values[k]),
                "n_minimizations": int(pk["n_minimizations"].values[k]),
                "n_nonrattlers": int(st["n_nonrattlers"].values[k]),
                "condition_number": float(cond[k]),
            })
    return rows


def friction_rows(n_asperities: int, mu_values: Sequence[float], overlap: float = 1e-6,
                  large_asperities: str = "similar") -> list[dict]:
    """Measured effective friction per pair type at every nominal ``mu_eff``."""
    from ..slide import measured_effective_friction

    rows = []
    for mu in mu_values:
        measured = measured_effective_friction(mu, n_asperities, overlap, large_asperities)
        rows += [{"Na": int(n_asperities), "mu_eff": float(mu), "pair": pair,
                  "measured": float(value)} for pair, value in measured.items()]
    return rows


def write_csv(path, rows: Sequence[dict], columns: Sequence[str]) -> None:
    """Rows as CSV, written atomically."""
    from ..io import atomic_write

    def write(tmp):
        with open(tmp, "w", newline="") as handle:
            writer = csv.DictWriter(handle, fieldnames=list(columns))
            writer.writeheader()
            for row in rows:
                writer.writerow({c: (repr(v) if isinstance(v, float) else v)
                                 for c, v in row.items()})

    atomic_write(path, write)


def read_friction(path) -> list[dict]:
    """Rows of a ``friction`` CSV; ``ValueError`` naming the file when a column is missing."""
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle))
    need = {"Na", "mu_eff", "pair", "measured"}
    if not rows or not need <= set(rows[0]):
        raise ValueError(f"{path} is not a friction table (columns {sorted(need)})")
    return [{"Na": int(r["Na"]), "mu_eff": float(r["mu_eff"]), "pair": r["pair"],
             "measured": float(r["measured"])} for r in rows]


def summary(rows: Sequence[dict]) -> dict:
    """Per ``(model, Na, N, mu)``: packing count, category counts, medians and ranges of
    the iteration counts and of the condition number over ``ok`` packings."""
    groups: dict = {}
    for row in rows:
        groups.setdefault((row["model"], row["Na"], row["N"], row["mu"]), []).append(row)
    out = {}
    for key, items in groups.items():
        cats = {c: sum(r["category"] == c for r in items) for c in CATEGORIES}
        entry = {"count": len(items), "categories": cats}
        for name in ("n_force_evaluations", "n_minimizations"):
            values = np.array([r[name] for r in items], dtype=float)
            entry[name] = (float(np.median(values)), float(values.min()), float(values.max()))
        cond = np.array([r["condition_number"] for r in items if r["category"] == "ok"])
        cond = cond[np.isfinite(cond)]
        entry["condition_number"] = ((float(np.median(cond)), float(cond.min()),
                                      float(cond.max())) if cond.size else None)
        out[key] = entry
    return out


# --------------------------------------------------------------------------- figure


def _columns(rows):
    """Column keys: ``("ga", Na)`` sorted, then ``("cs", 0)`` when present."""
    ga = sorted({r["Na"] for r in rows if r["model"] == "ga"})
    cols = [("ga", na) for na in ga]
    if any(r["model"] == "cs" for r in rows):
        cols.append(("cs", 0))
    return cols


def _n_colors(sizes):
    import matplotlib

    cmap = matplotlib.colormaps["viridis"]
    span = max(len(sizes) - 1, 1)
    return {n: cmap(0.9 * i / span) for i, n in enumerate(sizes)}


def _range_plot(ax, mu, triples, color, label, marker="o"):
    mid = np.array([t[0] for t in triples])
    low = mid - np.array([t[1] for t in triples])
    high = np.array([t[2] for t in triples]) - mid
    ax.errorbar(mu, mid, yerr=[low, high], color=color, marker=marker, label=label,
                markersize=3, linewidth=1.0, capsize=1.5)


def draw(rows: Sequence[dict], friction: Sequence[dict]):
    """The figure (a ``matplotlib.figure.Figure``) of ``packing_table`` rows and
    ``friction`` rows."""
    from . import style

    if not rows:
        raise ValueError("no packings to plot")
    stats = summary(rows)
    cols = _columns(rows)
    sizes = sorted({r["N"] for r in rows})
    colors = _n_colors(sizes)
    fig = style.new_figure(2.6 * len(cols), 11.0)
    axes = np.atleast_2d(fig.subplots(5, len(cols), squeeze=False))
    fig.subplots_adjust(left=0.08, right=0.98, top=0.94, bottom=0.06, hspace=0.35,
                        wspace=0.3)
    for c, (model, na) in enumerate(cols):
        keys = sorted(k for k in stats if k[0] == model and k[1] == na)
        mus = sorted({k[3] for k in keys})
        title = f"GA, $N_a={na}$" if model == "ga" else "CS"
        axes[0, c].set_title(title)
        # row 0: category fractions pooled over N, stacked bars on a log axis
        ax = axes[0, c]
        bottom = np.zeros(len(mus))
        for cat in CATEGORIES:
            frac = []
            for mu in mus:
                pooled = [stats[k] for k in keys if k[3] == mu]
                total = sum(p["count"] for p in pooled)
                frac.append(sum(p["categories"][cat] for p in pooled) / total)
            frac = np.array(frac)
            if np.any(frac > 0):
                widths = np.array(mus) * 0.9
                ax.bar(np.array(mus) / 1.6, frac, width=widths, bottom=bottom, align="edge",
                       color=CATEGORY_COLORS[cat], label=cat.replace("_", " "),
                       linewidth=0)
                bottom += frac
        ax.set_ylim(0, 1)
        for n_row in range(1, 5):
            axes[n_row, c].set_xscale("log")
        ax.set_xscale("log")
        # rows 1-4: per N
        for n in sizes:
            at = [k for k in keys if k[2] == n]
            if not at:
                continue
            mu = np.array([k[3] for k in at])
            fail = [1.0 - stats[k]["categories"]["ok"] / stats[k]["count"] for k in at]
            axes[1, c].plot(mu, fail, marker="o", color=colors[n], label=f"$N={n}$",
                            markersize=3)
            _range_plot(axes[2, c], mu, [stats[k]["n_force_evaluations"] for k in at],
                        colors[n], f"$N={n}$")
            _range_plot(axes[3, c], mu, [stats[k]["n_minimizations"] for k in at],
                        colors[n], f"$N={n}$")
            cond = [(k[3], stats[k]["condition_number"]) for k in at
                    if stats[k]["condition_number"] is not None]
            if model == "ga" and cond:
                _range_plot(axes[4, c], [m for m, _ in cond], [t for _, t in cond],
                            colors[n], f"$N={n}$")
        axes[1, c].set_ylim(-0.03, 1.03)
        for r in (2, 3):
            axes[r, c].set_yscale("log")
        if model == "ga":
            axes[4, c].set_yscale("log")
            axes[4, c].set_xlabel(r"$\mu_{\rm eff}$")
        else:
            _friction_panel(axes[4, c], friction)
    mu_all = [r["mu"] for r in rows]
    for ax in axes[:4].ravel():
        ax.set_xlim(min(mu_all) / 3, max(mu_all) * 3)
    for ax in axes[4, [c for c, (model, _) in enumerate(cols) if model == "ga"]]:
        ax.set_xlim(min(mu_all) / 3, max(mu_all) * 3)
    axes[0, 0].set_ylabel("fraction of packings")
    axes[1, 0].set_ylabel("failure fraction\n(not ok and stable)")
    axes[2, 0].set_ylabel("force evaluations\nper packing")
    axes[3, 0].set_ylabel("minimizations\nper packing")
    axes[4, 0].set_ylabel(r"condition number $\lambda_{\max}/\lambda_{\min}$")
    for r in range(4):
        axes[r, -1].set_xlabel(r"$\mu$" if cols[-1][0] == "cs" else r"$\mu_{\rm eff}$")
    for row, anchor in ((0, 0.975), (1, 0.955)):  # categories, then sizes
        handles = {}
        for ax in axes[row]:
            for h, lab in zip(*ax.get_legend_handles_labels()):
                handles.setdefault(lab, h)
        fig.legend(list(handles.values()), list(handles), loc="lower center",
                   ncol=len(handles), bbox_to_anchor=(0.5, anchor), fontsize=7)
    return fig


def _friction_panel(ax, friction):
    """Measured effective friction per pair type against nominal ``mu_eff``."""
    if not friction:
        ax.set_axis_off()
        return
    nas = sorted({r["Na"] for r in friction})
    colors = {na: c for na, c in zip(nas, ("#e41a1c", "#377eb8", "#4daf4a", "#984ea3",
                                          "#ff7f00"))}
    for na in nas:
        for pair, ls in PAIR_STYLES.items():
            pts = sorted((r["mu_eff"], r["measured"]) for r in friction
                         if r["Na"] == na and r["pair"] == pair)
            if pts:
                ax.plot(*zip(*pts), linestyle=ls, color=colors.get(na, "gray"), marker=".",
                        markersize=3, label=f"$N_a={na}$" if pair == "small-small" else None)
    for pair, ls in PAIR_STYLES.items():  # line style legend
        ax.plot([], [], linestyle=ls, color="gray", label=pair)
    lo = min(r["mu_eff"] for r in friction)
    hi = max(r["mu_eff"] for r in friction)
    ax.plot([lo, hi], [lo, hi], color="black", linewidth=0.6, label="nominal")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"nominal $\mu_{\rm eff}$")
    ax.set_ylabel(r"measured max $|f_t/f_n|$")
    ax.set_title("GA two-disk sliding test", fontsize=7)
    ax.legend(fontsize=5.5, loc="upper left")


# --------------------------------------------------------------------------- command


def _parser():
    from ..cli import _Parser

    parser = _Parser(prog="python -m fricjam.plots.stability",
                     description="Stability study of fricjam: sliding-test table and figure.")
    verbs = parser.add_subparsers(dest="verb", required=True, parser_class=_Parser)
    fr = verbs.add_parser("friction", help="measured effective friction table (CSV)")
    fr.add_argument("--Na", type=int, required=True)
    fr.add_argument("--mu", type=float, nargs="+", required=True)
    fr.add_argument("--overlap", type=float, default=1e-6)
    fr.add_argument("--large-asperities", default="similar", choices=("similar", "same_count"))
    fr.add_argument("-o", "--output", required=True)
    fg = verbs.add_parser("figure", help="draw figs/stability.pdf")
    fg.add_argument("--packings", nargs="+", required=True)
    fg.add_argument("--stability", nargs="+", required=True)
    fg.add_argument("--friction", nargs="*", default=[])
    fg.add_argument("--table", default=None, help="also write the per-packing table (CSV)")
    fg.add_argument("-o", "--output", required=True)
    return parser


def _friction_command(args) -> None:
    from ..cli import CLIError, _check_output

    if args.Na < 3:
        raise CLIError(f"argument --Na: must be an integer >= 3, got {args.Na}")
    bad = [m for m in args.mu if not (math.isfinite(m) and m > 0)]
    if bad:
        raise CLIError(f"argument --mu: must be positive finite numbers, got {bad[0]:g}")
    if not (math.isfinite(args.overlap) and args.overlap > 0):
        raise CLIError(f"argument --overlap: must be a positive finite number, got "
                       f"{args.overlap:g}")
    output = _check_output(args.output, "-o/--output")
    rows = friction_rows(args.Na, args.mu, args.overlap, args.large_asperities)
    write_csv(output, rows, ("Na", "mu_eff", "pair", "measured"))


def _figure_command(args) -> None:
    from ..cli import CLIError, _check_output, _read_stage_file
    from ..io import atomic_write
    from .style import style_context

    if len(args.packings) != len(args.stability):
        raise CLIError(f"argument --stability: {len(args.stability)} files for "
                       f"{len(args.packings)} packing files")
    output = _check_output(args.output, "-o/--output")
    table = _check_output(args.table, "--table") if args.table else None
    packings = [_read_stage_file(p, "--packings", "packing") for p in args.packings]
    stab = [_read_stage_file(p, "--stability", "stability") for p in args.stability]
    friction = []
    for path in args.friction:
        if not os.path.isfile(path):
            raise CLIError(f"argument --friction: no such file: {path}")
        try:
            friction += read_friction(path)
        except ValueError as err:
            raise CLIError(f"argument --friction: {err}") from None
    try:
        rows = packing_table(packings, stab)
    except ValueError as err:
        raise CLIError(f"argument --stability: {err}") from None
    if table:
        write_csv(table, rows, TABLE_COLUMNS)
    suffix = os.path.splitext(output)[1].lstrip(".").lower() or "pdf"
    with style_context():
        fig = draw(rows, friction)
        atomic_write(output, lambda tmp: fig.savefig(tmp, format=suffix))


def main(argv=None) -> int:
    """Run a command; one line ``error: ...`` and status 2 on bad input."""
    from ..cli import CLIError

    argv = sys.argv[1:] if argv is None else [str(a) for a in argv]
    try:
        args = _parser().parse_args(argv)
        (_friction_command if args.verb == "friction" else _figure_command)(args)
    except CLIError as err:
        print(f"fricjam.plots.stability: error: {' '.join(str(err).split())}",
              file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
