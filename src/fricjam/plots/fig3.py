"""Fig. 3: cumulative mobilization distributions ``A(xi)`` at the largest N, CS (top) and
GA (bottom) in one column of the paper's width, one curve per ``mu`` / ``mu_eff`` in (1e-3, 1e-1, 1, 10) that the aggregate holds
(every ``mu > 0`` of the aggregate when it holds none of them). ``A`` is drawn at the bin
upper edges from ``A(0) = 0``; the bin at ``xi = 1`` holds every ``xi >= 1``, so ``A(1) = 1``.
"""

from __future__ import annotations

import numpy as np

from . import style

TARGET_MU = (1e-3, 1e-1, 1.0, 10.0)


def select_mu(mu_values, targets=TARGET_MU, rtol=1e-6):
    """The entries of ``mu_values`` matching ``targets`` (to ``rtol``); every ``mu > 0`` when
    none matches."""
    mu_values = np.asarray(mu_values, dtype=float)
    chosen = [m for m in mu_values if m > 0 and np.any(np.isclose(m, targets, rtol=rtol,
                                                                    atol=0))]
    if not chosen:
        chosen = [m for m in mu_values if m > 0]
    return chosen


def _panel(ax, ds, title, variable="A_xi", count="n_xi_contacts"):
    """``variable`` (an ``A(xi)`` of the aggregate) against ``xi``, one curve per chosen mu."""
    model = str(ds.attrs["model"])
    mus = select_mu(ds["mu"].values)
    colors = _colors(len(mus))
    xi = np.concatenate([[0.0], np.asarray(ds["xi"].values, dtype=float)])
    drawn = 0
    for mu, color in zip(mus, colors):
        a = np.asarray(ds[variable].sel(mu=mu).values, dtype=float)
        if not np.all(np.isfinite(a)):
            continue
        n = int(ds[count].sel(mu=mu)) if count in ds else None
        symbol = style.friction_symbol(model)
        label = rf"${symbol}={mu:g}$" + (f" ({n})" if n is not None else "")
        ax.plot(xi, np.concatenate([[0.0], a]), color=color,
                linestyle=style.MODEL_LINESTYLES.get(model, "-"), label=label)
        drawn += 1
    ax.set_xlim(0, 1.02)
    ax.set_ylim(0, 1.02)
    ax.set_xlabel(style.SYMBOLS["xi"])
    ax.set_title(title)
    if drawn:
        ax.legend(loc="upper left", title="(number of contacts)", title_fontsize=6)
    else:
        ax.text(0.5, 0.5, "no finite A(xi)", transform=ax.transAxes, ha="center")


def _colors(n):
    from matplotlib import colormaps

    cmap = colormaps["viridis"]
    return [cmap(x) for x in np.linspace(0.0, 0.85, max(n, 1))][:n]


def draw(selection):
    fig = style.new_figure(style.COLUMN_WIDTH, 5.6)
    top, bottom = fig.subplots(2, 1, sharex=True)
    cs, ga = selection.main("cs"), selection.main("ga")
    _panel(top, cs, f"CS, {style.size_label(cs)[3:]}")
    _panel(bottom, ga, f"GA, {style.size_label(ga)[3:]}")
    top.set_xlabel("")
    for ax in (top, bottom):
        ax.set_ylabel(style.SYMBOLS["A_xi"])
    fig.tight_layout()
    return fig
