"""Speed against accuracy on ensembles (``figs/speed_accuracy.pdf``), from the rows of
``results/speed_accuracy/ensemble.csv`` (``fricjam.stages.speed_accuracy``).

One column per observable. The top rows (one per model) hold the protocol settings, the
strict arm and the null controls; the bottom row the simpler models. Each marker is one
comparison: its difference from the default setting's ensemble at the same point, with a
2-SE bar, against the median CPU seconds per packing of the arm (log axis). Marker shape:
the setting or model; colour: the friction coefficient of the point; hollow: a null
control; red ring: ``differs``. A black star marks the default's own cost at each point
(difference 0), and the grey band is the study's resolution of the observable, so a
setting left of the stars whose bar stays inside the band is a free lunch.
"""

from __future__ import annotations

import math

from ..models import MODELS
from ..stages.speed_accuracy import OBSERVABLES
from .style import MODEL_LABELS, new_figure, sequential_colors, style_context, write_figure

SHORT_LABELS = {
    "phi": r"$\Delta\langle\phi_J\rangle$",
    "z_pp": r"$\Delta\langle z_{pp}\rangle$",
    "rattler_fraction": r"$\Delta\langle N_r/N\rangle$",
    "p_xi_top": r"$\Delta$ share at $\xi=1$",
    "nu": r"$\Delta\langle\nu\rangle$",
    "lost_fraction": r"$\Delta$ lost share",
}
MARKERS = ("o", "s", "^", "v", "D", "<", ">", "p", "h", "P", "X", "d", "8", "H")


def _panel(ax, rows, observable, markers, colors, default_costs):
    from matplotlib.ticker import NullFormatter

    chosen = [r for r in rows if r["observable"] == observable]
    if not chosen:
        ax.text(0.5, 0.5, "n/a", transform=ax.transAxes, ha="center", va="center",
                fontsize=6, color="0.5")
        ax.set_xticks([])
        ax.set_yticks([])
        return
    resolution = chosen[0]["resolution"]
    ax.axhspan(-resolution, resolution, color="0.88", zorder=0, linewidth=0)
    ax.axhline(0.0, color="0.6", linewidth=0.5, zorder=0)
    for r in chosen:
        x, y, se = r["cpu_s_median"], r["difference"], r["se"]
        if not (math.isfinite(x) and math.isfinite(y)):
            continue
        color = colors[r["mu"]]
        hollow = r["kind"] == "control"
        ax.errorbar([x], [y], yerr=[2 * se] if math.isfinite(se) else None, fmt="none",
                    ecolor="0.35", elinewidth=0.6, capsize=1.2, zorder=2)
        ax.scatter([x], [y], s=14, marker=markers[r["setting"]],
                   facecolors="none" if hollow else [color], edgecolors=[color],
                   linewidths=0.9, zorder=3)
        if r["verdict"] == "differs":
            ax.scatter([x], [y], s=55, marker="o", facecolors="none", edgecolors="red",
                       linewidths=0.8, zorder=4)
    for (mu, cost) in default_costs:
        if math.isfinite(cost):
            ax.scatter([cost], [0.0], s=36, marker="*", color="black", zorder=5)
    ax.set_xscale("log")
    ax.margins(x=0.15)
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.tick_params(labelsize=5.5)


def draw(rows):
    """The figure of ``ensemble.csv`` rows (module docstring)."""
    from matplotlib.lines import Line2D

    if not rows:
        raise ValueError("the ensemble table has no rows")
    protocol = [r for r in rows if r["kind"] != "fidelity"]
    fidelity = [r for r in rows if r["kind"] == "fidelity"]
    models = [m for m in MODELS if any(r["model"] == m for r in protocol)]
    names = list(dict.fromkeys(r["setting"] for r in rows))
    markers = {name: MARKERS[k % len(MARKERS)] for k, name in enumerate(names)}
    colors = sequential_colors(sorted({r["mu"] for r in rows}))
    groups = [(f"{MODEL_LABELS.get(m, m)}: protocol settings",
               [r for r in protocol if r["model"] == m]) for m in models]
    if fidelity:
        groups.append(("simpler models, against the default model", fidelity))
    observables = list(OBSERVABLES)
    height = 1.45 * len(groups) + 1.1
    fig = new_figure(width=7.2, height=height)
    axes = fig.subplots(len(groups), len(observables), squeeze=False)
    for g, (title, chosen) in enumerate(groups):
        costs = sorted({(r["model"], r["Na"], r["mu"], r["reference_cpu_s_median"])
                        for r in chosen})
        default_costs = [(mu, cost) for _, _, mu, cost in costs]
        for c, observable in enumerate(observables):
            ax = axes[g, c]
            _panel(ax, chosen, observable, markers, colors, default_costs)
            if g == 0:
                ax.set_title(SHORT_LABELS[observable], fontsize=7)
            if g == len(groups) - 1:
                ax.set_xlabel("CPU s / packing", fontsize=6)
        axes[g, 0].annotate(title, xy=(0, 1.02), xycoords="axes fraction", fontsize=6.5,
                            ha="left", va="bottom",
                            xytext=(0, 12 if g == 0 else 2), textcoords="offset points",
                            fontweight="bold")
    handles = [Line2D([], [], linestyle="", marker=markers[n], color="0.3", markersize=4,
                      label=n) for n in names]
    handles += [Line2D([], [], linestyle="", marker="s", color=colors[mu], markersize=4,
                       label=("mu = 0" if mu == 0 else f"mu = {mu:g}")) for mu in colors]
    handles += [
        Line2D([], [], linestyle="", marker="*", color="black", markersize=6,
               label="default (difference 0)"),
        Line2D([], [], linestyle="", marker="o", markerfacecolor="none",
               markeredgecolor="0.3", markersize=4, label="null control"),
        Line2D([], [], linestyle="", marker="o", markerfacecolor="none",
               markeredgecolor="red", markersize=7, label="differs (Holm)"),
        Line2D([], [], color="0.88", linewidth=5, label="resolution"),
    ]
    fig.legend(handles=handles, loc="lower center", ncol=7, fontsize=5.5,
               bbox_to_anchor=(0.5, 0.0), frameon=False)
    fig.subplots_adjust(wspace=0.55, hspace=0.5, bottom=1.05 / height,
                        top=1 - 0.45 / height, left=0.07, right=0.99)
    return fig


def make_speed_accuracy_figure(rows, output_path) -> None:
    """Draw the figure of ``ensemble.csv`` rows into ``output_path`` (format from the
    suffix, pdf by default), atomically."""
    with style_context():
        write_figure(draw(rows), output_path)

