"""``figs/stability.pdf``, the stability study's figure, from the rows of
``stages.stability_study.packing_table`` and ``friction_rows``.

Columns: one per GA ``Na`` and one for CS. Rows: category fractions pooled over ``N``
(stacked bars); the failure fraction ``1 - ok`` per ``N``; median ``n_force_evaluations``
and ``n_minimizations`` per packing (bars: smallest to largest); the median condition
number of the dynamical matrix over ``ok`` packings (bars: smallest to largest; GA only).
The CS column's last panel shows the measured effective friction of the three GA pair
types against nominal ``mu_eff``. Given the lost shares of the speed-accuracy study's arms
(``stages.speed_accuracy.lost_shares``), a last row spanning the columns shows, per point
and per setting or simpler model, the share of packings lost (status not ok, or unstable)
with 95% Wilson intervals.

matplotlib is imported only when a figure is drawn.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from ..stages.stability_study import CATEGORIES, summary

CATEGORY_COLORS = {"ok": "#4daf4a", "unstable": "#e41a1c", "not_converged": "#377eb8",
                   "max_minimizations": "#984ea3", "max_force_evaluations": "#ff7f00",
                   "dphi_underflow": "#a65628", "non_finite": "black",
                   "minimum_image": "#999999", "interpenetrated": "#8c564b"}
PAIR_STYLES = {"small-small": "-", "small-large": "--", "large-large": ":"}


# --------------------------------------------------------------------------- figure


def _columns(rows):
    """Column keys: ``("ga", Na)`` sorted, then ``("cs", 0)`` when present."""
    ga = sorted({r["Na"] for r in rows if r["model"] == "ga"})
    cols = [("ga", na) for na in ga]
    if any(r["model"] == "cs" for r in rows):
        cols.append(("cs", 0))
    return cols


def _range_plot(ax, mu, triples, color, label, marker="o"):
    mid = np.array([t[0] for t in triples])
    low = mid - np.array([t[1] for t in triples])
    high = np.array([t[2] for t in triples]) - mid
    ax.errorbar(mu, mid, yerr=[low, high], color=color, marker=marker, label=label,
                markersize=3, linewidth=1.0, capsize=1.5)


def draw(rows: Sequence[dict], friction: Sequence[dict], lost: Sequence[dict] = ()):
    """The figure (a ``matplotlib.figure.Figure``) of ``packing_table`` rows,
    ``friction`` rows and, optionally, the ``lost`` shares of speed-accuracy arms."""
    from . import style

    if not rows:
        raise ValueError("no packings to plot")
    stats = summary(rows)
    cols = _columns(rows)
    sizes = sorted({r["N"] for r in rows})
    colors = style.sequential_colors(sizes)
    n_rows = 6 if lost else 5
    fig = style.new_figure(max(2.6 * len(cols), 7.0), 11.0 * n_rows / 5)
    grid = fig.add_gridspec(n_rows, len(cols))
    axes = np.array([[fig.add_subplot(grid[r, c]) for c in range(len(cols))]
                     for r in range(5)])
    fig.subplots_adjust(left=0.08, right=0.98, top=0.94, bottom=0.06,
                        hspace=0.45 if lost else 0.35, wspace=0.3)
    if lost:
        _lost_panel(fig.add_subplot(grid[5, :]), lost)
    for c, (model, na) in enumerate(cols):
        _column(axes[:, c], model, na, stats, sizes, colors, friction)
    _axes_and_legends(fig, axes, cols, [r["mu"] for r in rows])
    return fig


def _column(axes, model: str, na: int, stats: dict, sizes, colors, friction) -> None:
    """The five panels of one column (``axes``, top to bottom) of ``model`` at ``na``."""
    keys = sorted(k for k in stats if k[0] == model and k[1] == na)
    mus = sorted({k[3] for k in keys})
    axes[0].set_title(f"GA, $N_a={na}$" if model == "ga" else "CS")
    # row 0: category fractions pooled over N, stacked bars on a log axis
    ax = axes[0]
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
                   color=CATEGORY_COLORS[cat], label=cat.replace("_", " "), linewidth=0)
            bottom += frac
    ax.set_ylim(0, 1)
    for n_row in range(1, 5):
        axes[n_row].set_xscale("log")
    ax.set_xscale("log")
    # rows 1-4: per N
    for n in sizes:
        at = [k for k in keys if k[2] == n]
        if not at:
            continue
        mu = np.array([k[3] for k in at])
        fail = [1.0 - stats[k]["categories"]["ok"] / stats[k]["count"] for k in at]
        axes[1].plot(mu, fail, marker="o", color=colors[n], label=f"$N={n}$", markersize=3)
        _range_plot(axes[2], mu, [stats[k]["n_force_evaluations"] for k in at], colors[n],
                    f"$N={n}$")
        _range_plot(axes[3], mu, [stats[k]["n_minimizations"] for k in at], colors[n],
                    f"$N={n}$")
        cond = [(k[3], stats[k]["condition_number"]) for k in at
                if stats[k]["condition_number"] is not None]
        if model == "ga" and cond:
            _range_plot(axes[4], [m for m, _ in cond], [t for _, t in cond], colors[n],
                        f"$N={n}$")
    axes[1].set_ylim(-0.03, 1.03)
    for r in (2, 3):
        axes[r].set_yscale("log")
    if model == "ga":
        axes[4].set_yscale("log")
        axes[4].set_xlabel(r"$\mu_{\rm eff}$")
    else:
        _friction_panel(axes[4], friction)


def _axes_and_legends(fig, axes, cols, mu_all) -> None:
    """The common friction range, the axis labels and the two legends on top."""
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


def _lost_panel(ax, lost):
    """Lost share of every speed-accuracy arm, grouped by point, with Wilson intervals."""
    from ..statistics import wilson_interval

    points = sorted({(a["model"], a["Na"], a["mu"]) for a in lost})
    settings = list(dict.fromkeys(a["setting"] for a in sorted(
        lost, key=lambda a: (a["setting"] != "default", a["setting"]))))
    markers = ("*", "o", "s", "^", "v", "D", "<", ">", "p", "h", "P", "X", "d", "8")
    width = 0.8 / max(len(settings), 1)
    for k, setting in enumerate(settings):
        xs, ys, lows, highs = [], [], [], []
        for a in lost:
            if a["setting"] != setting:
                continue
            low, high = wilson_interval(a["lost"], a["packings"])
            share = a["lost"] / a["packings"]
            xs.append(points.index((a["model"], a["Na"], a["mu"])) - 0.4 + (k + 0.5) * width)
            ys.append(share)
            lows.append(share - low)
            highs.append(high - share)
        ax.errorbar(xs, ys, yerr=[lows, highs], fmt=markers[k % len(markers)],
                    markersize=3, linewidth=0.7, capsize=1, label=setting,
                    color="black" if setting == "default" else None)
    ax.set_xticks(range(len(points)))
    ax.set_xticklabels([f"{m} {'Na=' + str(na) + ' ' if na else ''}"
                        f"{'mu=' + format(mu, 'g') if mu else ''}".strip()
                        for m, na, mu in points], fontsize=5.5, rotation=30, ha="right")
    ax.set_ylabel("lost share\n(95% Wilson)")
    ax.set_ylim(bottom=0)
    ax.set_title("speed-accuracy study: packings lost per setting and simpler model",
                 fontsize=7)
    ax.legend(fontsize=5, ncol=8, loc="upper left")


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
