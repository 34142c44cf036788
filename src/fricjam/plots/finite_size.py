"""figs/finite_size.pdf: the finite-size study (``fricjam.stages.finite_size``).

Top row: ``<phi_J>``, ``<z_pp>`` and ``Nr/N`` against ``N^-w`` (``w``: the frictionless
free fit's, per observable), so that a straight line means the fit ``q_inf - A N^-w``
holds; the lines are the fits (frictional curves: ``w`` fixed; frictionless: free) and the
open markers at ``N^-w = 0`` their limits with 2-SE bars. Bottom row: the share of lost
packings per point, the ``phi`` at which each lost packing stopped minus the point's kept
mean, and GA minus CS ``<phi_J>`` against ``N^-w`` with its limit.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from ..models import MODELS
from . import style

#: Marker of each friction value; mu = 0 (frictionless) draws circles too.
MU_MARKERS = {0.0: "o", 0.001: "o", 1.0: "s", 10.0: "^"}
_FALLBACK = ("D", "v", "P", "X")


def _curve_key(row) -> tuple:
    return str(row["model"]), int(row["Na"]), float(row["mu"])


def _shade(model: str, mu: float, mus: Sequence[float]) -> tuple:
    """The model's colour, lighter for smaller friction (greyscale keeps the order)."""
    from matplotlib.colors import to_rgb

    base = np.array(to_rgb(style.MODEL_COLORS[model]))
    if model == "frictionless" or len(mus) < 2:
        return tuple(base)
    rank = sorted(mus).index(mu) / (len(mus) - 1)  # 0 for the smallest mu
    return tuple(base + (1.0 - base) * 0.55 * (1.0 - rank))


def _marker(mu: float, others: Sequence[float]) -> str:
    if mu in MU_MARKERS:
        return MU_MARKERS[mu]
    return _FALLBACK[sorted(others).index(mu) % len(_FALLBACK)]


def _label(model: str, na: int, mu: float) -> str:
    if model == "frictionless":
        return "frictionless"
    symbol = style.friction_symbol(model)
    return f"{style.MODEL_LABELS[model]}" + (f" $N_a$={na}" if na else "") + \
        f", ${symbol}$={mu:g}"


def make_finite_size_figure(points: Sequence[dict], packings: Sequence[dict],
                            fits: Sequence[dict], differences: Sequence[dict],
                            output_path) -> None:
    """Draw the figure from the tables of ``fricjam finite-size fit`` and write it
    atomically; ``ValueError`` when there is no frictionless free fit of ``phi`` (the
    x axis needs its exponent)."""
    exponents = {r["observable"]: float(r["w"]) for r in fits
                 if r["model"] == "frictionless" and r["fit"] == "free"}
    if "phi" not in exponents:
        raise ValueError("no frictionless free fit of phi (at least four sizes needed)")
    keys = sorted({_curve_key(r) for r in points},
                  key=lambda k: (MODELS.index(k[0]), k[1], k[2]))
    mus = {m: sorted({k[2] for k in keys if k[0] == m}) for m in MODELS}
    look = {k: dict(color=_shade(k[0], k[2], mus[k[0]]), marker=_marker(k[2], mus[k[0]]),
                    linestyle=style.MODEL_LINESTYLES[k[0]]) for k in keys}

    with style.style_context():
        fig = style.new_figure(7.0, 5.2)
        axes = fig.subplots(2, 3)
        for ax, q in zip(axes[0], ("phi", "z_pp", "rattler_fraction")):
            w = exponents.get(q, exponents["phi"])
            for key in keys:
                rows = sorted((r for r in points if _curve_key(r) == key), key=lambda r: r["N"])
                x = np.array([r["N"] for r in rows], float) ** -w
                y = np.array([r[f"{q}_mean"] for r in rows])
                e = 2 * np.array([r[f"{q}_se"] for r in rows])
                ax.errorbar(x, y, e, color=look[key]["color"], marker=look[key]["marker"],
                            linestyle="none", label=_label(*key))
                kind = "free" if key[0] == "frictionless" else "fixed"
                fit = [r for r in fits if _curve_key(r) == key and r["observable"] == q
                       and r["fit"] == kind]
                if fit:
                    f = fit[0]
                    grid = np.linspace(0.0, x.max(), 50)  # N^-w_fit = grid^(w_fit / w)
                    ax.plot(grid, f["value_inf"] - f["A"] * grid ** (f["w"] / w),
                            color=look[key]["color"], linestyle=look[key]["linestyle"],
                            linewidth=0.9)
                    ax.errorbar([0.0], [f["value_inf"]], [2 * f["se"]], color=look[key]["color"],
                                marker=look[key]["marker"], markerfacecolor="white")
            ax.set_xlabel(rf"$N^{{-{w:.2f}}}$")
            ax.set_ylabel(style.SYMBOLS[q])
            ax.set_xlim(left=-0.004)

        ax = axes[1, 0]
        for key in keys:
            rows = sorted((r for r in points if _curve_key(r) == key), key=lambda r: r["N"])
            ax.plot([r["N"] for r in rows], [r["lost"] / r["packings"] for r in rows],
                    **look[key], linewidth=0.9, label=_label(*key))
        _log_n_axis(ax)
        ax.set_ylabel("lost share (not ok or unstable)")
        ax.legend(loc="upper left", fontsize=5, ncol=1)

        ax = axes[1, 1]
        means = {(_curve_key(r), int(r["N"])): r["phi_mean"] for r in points}
        for key in keys:
            lost = [r for r in packings if _curve_key(r) == key and r["kept"] != 1]
            if lost:
                ax.plot([r["N"] for r in lost],
                        [r["phi_stopped"] - means[(key, int(r["N"]))] for r in lost],
                        color=look[key]["color"], marker=look[key]["marker"],
                        linestyle="none", markerfacecolor="none")
        ax.axhline(0.0, color="0.5", linewidth=0.6)
        _log_n_axis(ax)
        ax.set_ylabel(r"lost: $\phi$ at stop $-\ \langle\phi_J\rangle$")

        ax = axes[1, 2]
        w = exponents["phi"]
        for mu in sorted({r["mu"] for r in differences}):
            rows = [r for r in differences if r["mu"] == mu]
            x = np.array([0.0 if not np.isfinite(r["N"]) else r["N"] ** -w for r in rows])
            ax.errorbar(x, [r["difference"] for r in rows], [2 * r["se"] for r in rows],
                        color=style.MODEL_COLORS["ga"], marker=_marker(mu, mus["ga"]),
                        linestyle="-", linewidth=0.8, label=rf"$\mu$={mu:g}")
        ax.axhline(0.0, color="0.5", linewidth=0.6)
        ax.set_xlabel(rf"$N^{{-{w:.2f}}}$ (0: $N\to\infty$)")
        ax.set_ylabel(r"$\langle\phi_J\rangle_{GA} - \langle\phi_J\rangle_{CS}$")
        if differences:
            ax.legend(loc="best")
        fig.tight_layout()
        style.write_figure(fig, output_path)


def _log_n_axis(ax) -> None:
    """A log ``N`` axis labelled at the sizes' decades only."""
    from matplotlib.ticker import NullFormatter

    ax.set_xscale("log")
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel(r"$N$")
