"""Readings of the GA geometry (``figs/ga_geometry.pdf``), from the rows of
``results/ga_geometry/table.csv`` (``fricjam.stages.ga_geometry``).

One panel per observable against ``mu_eff`` (log axis): ``<phi_J>``, ``<z_pp>``,
``<Nr/N>``, single asperity contacts per non-rattler, the unstable share of the
converged packings and the measured small-small friction. One colour per reading; GA
``Na = 16`` solid with circles, ``Na = 32`` dashed with squares, at the size with the most
arms; arms at other sizes are hollow markers. Bars are 2 standard errors (means over the
kept packings; shares: Wilson). The CS arms are the black reference line where CS has
the quantity (not the asperity contacts; in the friction panel the dotted diagonal is the
nominal ``mu_eff``).
"""

from __future__ import annotations

import math
from collections import Counter

from ..models import get_model
from ..stages.ga_geometry import REFERENCE_MODEL
from .style import MODEL_LABELS, SYMBOLS, new_figure, style_context, write_figure

#: Panels: (label, table column of the value, column of its standard error or None,
#: whether the CS arms are its reference: not for the asperity quantities).
PANELS = (
    (SYMBOLS["phi"], "phi_mean", "phi_sem", True),
    (SYMBOLS["z_pp"], "z_pp_mean", "z_pp_sem", True),
    (r"$\langle N_r/N\rangle$", "rattler_fraction_mean", "rattler_fraction_sem", True),
    (r"single per non-rattler, $2n_1/N'$", "single_per_particle_mean",
     "single_per_particle_sem", False),
    ("unstable share", "unstable_share", "unstable_share_sem", True),
    (r"measured $\mu$ (small-small)", "measured_mu_eff_small_small", None, False),
)
#: Line style and marker of each Na (further ones cycle).
NA_STYLES = (("-", "o"), ("--", "s"), (":", "^"), ("-.", "v"))


def _series(ax, rows, value, error, **style):
    rows = sorted(rows, key=lambda r: r["mu"])
    x = [r["mu"] for r in rows]
    y = [r[value] for r in rows]
    bars = [2 * r[error] if error and math.isfinite(r[error]) else 0.0 for r in rows]
    ax.errorbar(x, y, yerr=bars, **style)


def draw(rows):
    """The figure of ``table.csv`` rows (module docstring)."""
    from matplotlib.lines import Line2D

    ga = [r for r in rows if get_model(r["model"]).asperities]
    if not ga:
        raise ValueError("the table has no arm with asperities")
    main_n = Counter(r["N"] for r in ga).most_common(1)[0][0]
    readings = list(dict.fromkeys(r["reading"] for r in ga))
    nas = sorted({r["Na"] for r in ga})
    colors = {name: f"C{k % 10}" for k, name in enumerate(readings)}
    styles = {na: NA_STYLES[k % len(NA_STYLES)] for k, na in enumerate(nas)}
    reference = [r for r in rows if r["model"] == REFERENCE_MODEL and r["N"] == main_n]
    fig = new_figure(width=7.2, height=5.6)
    axes = fig.subplots(2, 3).ravel()
    for ax, (label, value, error, against_cs) in zip(axes, PANELS):
        for reading in readings:
            for na in nas:
                line, marker = styles[na]
                chosen = [r for r in ga if r["reading"] == reading and r["Na"] == na]
                main = [r for r in chosen if r["N"] == main_n]
                other = [r for r in chosen if r["N"] != main_n]
                if main:
                    _series(ax, main, value, error, color=colors[reading], linestyle=line,
                            marker=marker, markersize=3, linewidth=0.9, elinewidth=0.5)
                if other:
                    _series(ax, other, value, error, color=colors[reading], linestyle="",
                            marker=marker, markersize=4, markerfacecolor="none",
                            elinewidth=0.5)
        if value == "measured_mu_eff_small_small":
            mus = sorted({r["mu"] for r in ga})
            ax.plot(mus, mus, color="black", linestyle=":", linewidth=0.8)
            ax.set_yscale("log")
        elif reference and against_cs:
            _series(ax, reference, value, error, color="black", linestyle="-", marker="D",
                    markersize=3, linewidth=1.4, elinewidth=0.5)
        ax.set_xscale("log")
        ax.set_xlabel(r"$\mu_{\rm eff}$, $\mu$")
        ax.set_ylabel(label, fontsize=8)
    handles = [Line2D([], [], color=colors[name], label=name) for name in readings]
    handles += [Line2D([], [], color="0.3", linestyle=styles[na][0], marker=styles[na][1],
                       markersize=3, label=f"GA Na = {int(na)}, N = {int(main_n)}")
                for na in nas]
    if any(r["N"] != main_n for r in ga):
        handles.append(Line2D([], [], color="0.3", linestyle="", marker="o",
                              markerfacecolor="none", label="GA, other N"))
    if reference:
        handles.append(Line2D([], [], color="black", marker="D", markersize=3,
                              label=f"{MODEL_LABELS[REFERENCE_MODEL]}, N = {int(main_n)}"))
    fig.legend(handles=handles, loc="lower center", ncol=5, fontsize=6,
               bbox_to_anchor=(0.5, 0.0), frameon=False)
    fig.subplots_adjust(wspace=0.45, hspace=0.35, bottom=0.22, top=0.98, left=0.08,
                        right=0.99)
    return fig


def make_ga_geometry_figure(rows, output_path) -> None:
    """Draw the figure of ``table.csv`` rows into ``output_path`` (format from the suffix,
    pdf by default), atomically."""
    with style_context():
        write_figure(draw(rows), output_path)
