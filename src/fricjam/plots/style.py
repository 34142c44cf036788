"""One plotting style for Figs. 2-4: fonts, colours and line styles per model (GA solid red,
CS dashed blue as in the paper, frictionless black), markers per ``(N, Na)`` as in the
Fig. 4 caption, a colour per contact class, the paper's column width, and helpers for
error bars, log ``mu`` axes and reference lines.

Figures are built on ``matplotlib.figure.Figure`` with the Agg canvas: no pyplot, no global
backend switch.
"""

from __future__ import annotations

import contextlib

import numpy as np

from ..models import MAIN_NA

RC = {
    "font.family": "serif",
    "font.serif": ["DejaVu Serif", "Times New Roman", "Times"],
    "mathtext.fontset": "dejavuserif",
    "font.size": 9,
    "axes.labelsize": 10,
    "axes.titlesize": 9,
    "legend.fontsize": 7,
    "legend.frameon": False,
    "xtick.labelsize": 8,
    "ytick.labelsize": 8,
    "xtick.direction": "in",
    "ytick.direction": "in",
    "xtick.top": True,
    "ytick.right": True,
    "lines.linewidth": 1.2,
    "lines.markersize": 4,
    "errorbar.capsize": 2,
    "pdf.fonttype": 42,
    "savefig.bbox": "tight",
}

MODEL_COLORS = {"ga": "#d62728", "cs": "#1f4fbf", "frictionless": "black"}
MODEL_LINESTYLES = {"ga": "-", "cs": "--", "frictionless": ":"}
MODEL_LABELS = {"ga": "GA", "cs": "CS", "frictionless": "frictionless"}

#: Fig. 4 caption: (N, Na) -> marker.
MARKERS = {
    (6, 16): "o", (6, 32): "s",
    (12, 16): ">", (12, 32): "<",
    (24, 16): "^", (24, 32): "v",
    (48, 16): "*", (48, 32): "h",
}
_FALLBACK_MARKERS = ("D", "P", "X", "d", "p", "8", "H", "+", "x")
#: Fig. 4 top: contact classes -> marker and colour (the model is the line style and the
#: marker fill: GA solid and filled, CS dashed and open). The colours differ in lightness
#: too, so the classes stay apart in greyscale.
CLASS_MARKERS = {"p_single": ">", "p_double": "<", "p_low": "s", "p_high": "p"}
CLASS_COLORS = {"p_single": "#e08214", "p_double": "#542788", "p_low": "#1b9e77",
                "p_high": "#111111"}
CLASS_LABELS = {"p_single": "single", "p_double": "double",
                "p_low": r"low, $\xi<\xi_c$", "p_high": r"high, $\xi\geq\xi_c$"}

MU_LABEL = r"$\mu$, $\mu_{\rm eff}$"
#: TeX symbol of each friction parameter (``models.Model.friction``).
FRICTION_SYMBOLS = {"mu": r"\mu", "mu_eff": r"\mu_{\rm eff}"}
SYMBOLS = {
    "phi": r"$\langle\phi_J\rangle$",
    "z_pp": r"$\langle z_{pp}\rangle$",
    "rattler_fraction": r"$N_r/N$",
    "nu": r"$\langle\nu\rangle$",
    "p": r"$P_c$",
    "A_xi": r"$A(\xi)$",
    "xi": r"$\xi$",
}


def friction_symbol(model: str) -> str:
    """The TeX symbol of a model's friction parameter: ``\\mu_{\\rm eff}`` for GA."""
    from ..models import get_model

    return FRICTION_SYMBOLS[get_model(model).friction]


@contextlib.contextmanager
def style_context():
    """``matplotlib.rc_context`` with ``RC`` (the one style of every fricjam figure)."""
    import matplotlib

    with matplotlib.rc_context(RC):
        yield


#: Width of one column of the paper (PRL), in inches.
COLUMN_WIDTH = 3.4


def new_figure(width=COLUMN_WIDTH, height=5.0):
    """A ``Figure`` with an Agg canvas (no pyplot state)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height))
    FigureCanvasAgg(fig)
    return fig


def write_figure(fig, output_path) -> None:
    """Write ``fig`` to ``output_path`` atomically, in the format of its suffix (pdf by
    default)."""
    import os

    from ..io import atomic_write

    suffix = os.path.splitext(os.fspath(output_path))[1].lstrip(".").lower() or "pdf"
    atomic_write(output_path, lambda tmp: fig.savefig(tmp, format=suffix))


def sequential_colors(values) -> dict:
    """``value -> colour`` along viridis (up to 0.9 of it, so the last stays visible on
    white), in the order of ``values``: lightness grows with the value, so the order
    survives greyscale."""
    import matplotlib

    cmap = matplotlib.colormaps["viridis"]
    span = max(len(values) - 1, 1)
    return {v: cmap(0.9 * i / span) for i, v in enumerate(values)}


def marker_for(n: int, na: int) -> str:
    """Fig. 4 caption marker of ``(N, Na)``; CS and frictionless (``Na = 0``) take the
    ``Na = 16`` marker of their ``N``; other pairs a stable fallback."""
    n, na = int(n), int(na)
    if (n, na) in MARKERS:
        return MARKERS[(n, na)]
    if na == 0 and (n, MAIN_NA) in MARKERS:
        return MARKERS[(n, MAIN_NA)]
    return _FALLBACK_MARKERS[(n * 7 + na) % len(_FALLBACK_MARKERS)]


def size_label(ds) -> str:
    n, na = int(ds.attrs["N"]), int(ds.attrs["Na"])
    model = MODEL_LABELS.get(str(ds.attrs["model"]), str(ds.attrs["model"]))
    return f"{model} $N={n}$" + (f", $N_a={na}$" if na else "")


def positive_mu(ds, name: str):
    """``(mu, mean, sem)`` of ``<name>_mean/_sem`` at ``mu > 0`` with a finite mean
    (log axes cannot show ``mu = 0``; NaN standard errors become 0-length bars)."""
    mu = np.asarray(ds["mu"].values, dtype=float)
    mean = np.asarray(ds[f"{name}_mean"].values, dtype=float)
    sem = np.asarray(ds[f"{name}_sem"].values, dtype=float)
    keep = (mu > 0) & np.isfinite(mean)
    return mu[keep], mean[keep], np.nan_to_num(sem[keep], nan=0.0)


def errorbar(ax, ds, name: str, *, marker=None, label=None, color=None, linestyle=None,
             markersize=None, fill=True, **kwargs):
    """Plot ``<name>_mean`` +- ``<name>_sem`` versus ``mu`` (``mu > 0``) in the model's colour
    and line style. Returns the ``ErrorbarContainer`` or None when nothing is finite."""
    model = str(ds.attrs["model"])
    mu, mean, sem = positive_mu(ds, name)
    if len(mu) == 0:
        return None
    color = color or MODEL_COLORS.get(model, "gray")
    return ax.errorbar(mu, mean, yerr=sem, color=color,
                       linestyle=linestyle or MODEL_LINESTYLES.get(model, "-"),
                       marker=marker or marker_for(ds.attrs["N"], ds.attrs["Na"]),
                       markersize=markersize, markerfacecolor=color if fill else "none",
                       markeredgecolor=color, label=label, **kwargs)


def reference_line(ax, ds, name: str, label: str | None = "frictionless", band=True):
    """Horizontal line (and +- sem band) at the frictionless ``<name>_mean`` (mu = 0
    limit). Nothing when the value is not finite. Returns the line or None."""
    if ds is None or f"{name}_mean" not in ds:
        return None
    mean = np.asarray(ds[f"{name}_mean"].values, dtype=float).ravel()
    sem = np.asarray(ds[f"{name}_sem"].values, dtype=float).ravel()
    if len(mean) == 0 or not np.isfinite(mean[0]):
        return None
    line = ax.axhline(mean[0], color=MODEL_COLORS["frictionless"],
                      linestyle=MODEL_LINESTYLES["frictionless"], linewidth=1.0, label=label,
                      zorder=0)
    if band and np.isfinite(sem[0]) and sem[0] > 0:
        ax.axhspan(mean[0] - sem[0], mean[0] + sem[0], color="0.85", zorder=-1, linewidth=0)
    return line


def log_mu_axis(ax, label=True):
    """Log ``mu`` axis with the ``mu, mu_eff`` label."""
    ax.set_xscale("log")
    if label:
        ax.set_xlabel(MU_LABEL)


def inset(ax, bounds, fontsize=6):
    """An inset axes at ``bounds`` (axes fraction) with small tick labels."""
    sub = ax.inset_axes(bounds)
    sub.tick_params(labelsize=fontsize, length=2)
    sub.xaxis.label.set_size(fontsize + 1)
    sub.yaxis.label.set_size(fontsize + 1)
    return sub
