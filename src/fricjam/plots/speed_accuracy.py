"""Speed against accuracy of protocol settings: CPU time per packing against each error
(``fricjam.stages.speed_accuracy``), one row per model, one point per setting (averaged over the
model's parameter points), the Pareto front joined by a line, the defaults and the
reference marked.
"""

from __future__ import annotations

import os

import numpy as np

from ..stages.speed_accuracy import ERRORS, pareto_front, summarize
from .style import MODEL_COLORS, MODEL_LABELS, new_figure, style_context

ERROR_LABELS = {
    "phi_error": r"$\langle|\phi_J-\phi_J^{\rm ref}|\rangle$",
    "network_changed": "contact network changed",
    "unstable": "not ok or unstable",
    "isostaticity_error": {"ga": r"$\langle|\nu-1|\rangle$",
                           "frictionless": r"$\langle|\nu-1|\rangle$",
                           "cs": r"$\langle|z_{pp}-z_{pp}^{\rm ref}|\rangle$"},
}
#: Errors drawn on a symmetric-log axis (linear below the threshold, so 0 is shown).
SYMLOG = {"phi_error": 1e-9, "isostaticity_error": 1e-4}


def _label(error, model):
    label = ERROR_LABELS[error]
    return label[model] if isinstance(label, dict) else label


#: One marker per setting, in the order the settings first appear in the table.
SETTING_MARKERS = ("o", "s", "^", "v", "D", "<", ">", "p", "h", "P", "X", "*", "d", "8")


def draw(table, default: str = "default"):
    """The figure of a ``compare_settings`` table; ``default`` names the setting of the
    defaults, ringed (the reference, the table's ``reference`` attribute, is squared).
    Filled markers in the model's colour are on the Pareto front, grey ones dominated."""
    from matplotlib.lines import Line2D
    from matplotlib.ticker import NullFormatter

    reference = str(table.attrs.get("reference", "reference"))
    rows = summarize(table, by=("model", "setting"))
    models = [m for m in ("ga", "cs", "frictionless") if any(r["model"] == m for r in rows)]
    if not models:
        raise ValueError("the speed-accuracy table has no records")
    names = list(dict.fromkeys(str(s) for s in table["setting"].values))
    marker = {name: SETTING_MARKERS[k % len(SETTING_MARKERS)] for k, name in enumerate(names)}
    fig = new_figure(width=7.2, height=2.2 * len(models) + 0.8)
    axes = fig.subplots(len(models), len(ERRORS), squeeze=False)
    for r, model in enumerate(models):
        points = [row for row in rows if row["model"] == model]
        times = np.array([p["cpu_time_s"] for p in points])
        color = MODEL_COLORS.get(model, "gray")
        for c, error in enumerate(ERRORS):
            ax = axes[r, c]
            values = np.array([p[error] for p in points])
            front = pareto_front(times, values)
            order = np.argsort(times[front])
            ax.plot(times[front][order], values[front][order], color=color, linewidth=0.8,
                    drawstyle="steps-post", zorder=1)
            for p, t, v, on_front in zip(points, times, values, front):
                if not np.isfinite(v):
                    continue
                name = p["setting"]
                ax.scatter([t], [v], s=16, marker=marker[name],
                           color=color if on_front else "0.65", zorder=2)
                if name == default:
                    ax.scatter([t], [v], s=90, facecolors="none", edgecolors="black",
                               linewidths=0.9, zorder=3)
                if name == reference:
                    ax.scatter([t], [v], s=70, marker="s", facecolors="none",
                               edgecolors="black", linewidths=0.6, linestyle=":", zorder=3)
            ax.set_xscale("log")
            ax.margins(x=0.12)
            ax.xaxis.set_minor_formatter(NullFormatter())
            if error in SYMLOG:
                ax.set_yscale("symlog", linthresh=SYMLOG[error])
                top = np.nanmax(values) if np.any(np.isfinite(values)) else 0.0
                ax.set_ylim(0, max(3.0 * top, 10.0 * SYMLOG[error]))
            else:
                ax.set_ylim(-0.05, 1.05)
            ax.set_ylabel(_label(error, model), fontsize=7)
            ax.tick_params(labelsize=6)
            if r == len(models) - 1:
                ax.set_xlabel("CPU time per packing (s)", fontsize=7)
            if c == 0:
                n_packings = sum(p["n_packings"] for p in points) // max(len(points), 1)
                ax.set_title(f"{MODEL_LABELS.get(model, model)} (about {n_packings} "
                             "packings per setting)", fontsize=7, loc="left")
    handles = [Line2D([], [], linestyle="", marker=marker[n], color="0.3", label=n)
               for n in names]
    handles.append(Line2D([], [], linestyle="", marker="o", markersize=9, markerfacecolor="none",
                          markeredgecolor="black", label=f"{default} (defaults)"))
    handles.append(Line2D([], [], linestyle="", marker="s", markersize=8, markerfacecolor="none",
                          markeredgecolor="black", label=f"{reference} (reference)"))
    handles.append(Line2D([], [], color="0.3", linewidth=0.8, label="Pareto front"))
    fig.legend(handles=handles, loc="lower center", ncol=7, fontsize=6,
               bbox_to_anchor=(0.5, 0.0))
    fig.subplots_adjust(wspace=0.5, hspace=0.35, bottom=0.2)
    return fig


def make_speed_accuracy_figure(table, output_path, default: str = "default") -> None:
    """Draw the figure of a ``compare_settings`` table into ``output_path`` (format from
    the suffix, pdf by default), atomically."""
    from ..io import atomic_write

    suffix = os.path.splitext(os.fspath(output_path))[1].lstrip(".").lower() or "pdf"
    with style_context():
        fig = draw(table, default=default)
        atomic_write(output_path, lambda tmp: fig.savefig(tmp, format=suffix))
