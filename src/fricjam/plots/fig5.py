"""Fig. 5: vibrational density of states of GA packings, from vibrations aggregates
(``fricjam.stages.aggregate_modes``), as four panels where the paper has a main panel and insets:

(a) ``D(omega)`` at the largest GA ``N`` for ``Na`` 16 (solid) and 32 (dashed) and
    ``mu_eff`` in ``TARGET_MU`` (those present), with the frictionless ``D(omega)`` at that
    ``N`` (dotted); the area under each curve is the mean number of non-zero modes;
(b) ``Otilde(omega)`` after shear (right triangles) and compression (left triangles) at the
    lowest and highest ``mu_eff`` with a response, with vertical lines at ``omega_max``;
(c) ``R/T`` of the modes (bin means) against ``omega`` on a linear axis;
(d) ``omega_max`` and ``D(omega_max)`` of the low-frequency peak against ``mu_eff`` for
    ``Na = 32`` (16 when there is no 32), with lines of slope 1 and -1 (dotted), the
    weighted least-squares power laws over ``mu_eff <= SLOPE_MU_MAX``
    (``stages.aggregate_modes.peak_slope``, solid) and, in the inset, their residuals in
    ``log10``.
"""

from __future__ import annotations

import math

import numpy as np

from ..stages.aggregate_modes import SLOPE_MU_MAX, peak_slope
from . import Selection, style

TARGET_MU = (1e-3, 1e-1, 1.0, 10**0.5)
NA_STYLES = {16: "-", 32: "--"}


def mu_colors(mus):
    from matplotlib import colormaps

    cmap = colormaps["plasma"]
    return {mu: cmap(x) for mu, x in zip(mus, np.linspace(0.0, 0.8, max(len(mus), 1)))}


def chosen_mu(ds, targets=TARGET_MU):
    """The ``mu > 0`` of ``ds`` that match ``targets`` (relative 1e-4), else every ``mu > 0``."""
    mus = [float(m) for m in ds["mu"].values if m > 0]
    hits = [m for m in mus if any(math.isclose(m, t, rel_tol=1e-4) for t in targets)]
    return hits or mus


def _ga_at_main_n(selection):
    ga = selection.model("ga")
    if not ga:
        raise ValueError("fig5 needs vibrations aggregates of model ga")
    n_max = max(int(ds.attrs["N"]) for ds in ga)
    return {int(ds.attrs["Na"]): ds for ds in ga if int(ds.attrs["N"]) == n_max}, n_max


def _dos_panel(ax, by_na, reference, colors):
    for na, ds in sorted(by_na.items()):
        for mu in chosen_mu(ds):
            if mu not in colors:
                continue
            dos = ds["dos"].sel(mu=mu).values
            keep = dos > 0
            ax.plot(ds["omega"].values[keep], dos[keep], color=colors[mu],
                    linestyle=NA_STYLES.get(na, "-."),
                    label=rf"$\mu_{{\rm eff}}={mu:.3g}$, $N_a={na}$")
    if reference is not None:
        dos = reference["dos"].isel(mu=0).values
        keep = dos > 0
        ax.plot(reference["omega"].values[keep], dos[keep], color="black", linestyle=":",
                label=r"frictionless ($\mu=0$)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\omega$")
    ax.set_ylabel(r"$D(\omega)$")
    ax.legend(fontsize=5, loc="upper right", ncol=2)


def _overlap_panel(ax, ds, colors):
    with_response = [float(m) for m, n in zip(ds["mu"].values, ds["n_response"].values)
                     if n > 0 and m > 0]
    shown = sorted({min(with_response), max(with_response)}) if with_response else []
    for mu in shown:
        color = colors.get(mu, "gray")
        upper = ds["omega_upper"].values
        for kind, marker in (("shear", ">"), ("compression", "<")):
            curve = ds[f"otilde_{kind}"].sel(mu=mu).values
            keep = np.isfinite(curve)
            ax.plot(upper[keep], curve[keep], color=color, marker=marker, markersize=2.5,
                    linewidth=0.8, label=rf"{kind}, $\mu_{{\rm eff}}={mu:.3g}$")
        peak = float(ds["omega_max"].sel(mu=mu))
        if math.isfinite(peak):
            ax.axvline(peak, color=color, linewidth=0.8)
    ax.set_xscale("log")
    ax.set_ylim(0, 1.02)
    ax.set_xlabel(r"$\omega$")
    ax.set_ylabel(r"$\tilde O(\omega)$")
    if shown:
        ax.legend(fontsize=5, loc="lower right")
    else:
        ax.text(0.5, 0.5, "no response data", transform=ax.transAxes, ha="center")


def _content_panel(ax, ds, colors):
    for mu in chosen_mu(ds):
        if mu not in colors:
            continue
        rot = ds["rotational"].sel(mu=mu).values
        tra = ds["translational"].sel(mu=mu).values
        with np.errstate(invalid="ignore", divide="ignore"):
            ratio = rot / tra
        keep = np.isfinite(ratio) & (ratio > 0)
        ax.plot(ds["omega"].values[keep], ratio[keep], color=colors[mu], marker="o",
                markersize=2, linewidth=0.8)
    ax.set_yscale("log")
    ax.set_xlabel(r"$\omega$ (linear)")
    ax.set_ylabel(r"$R/T$")


def _peak_panel(ax, ds):
    """Panel (d); returns the two ``peak_slope`` fits (None where there is none)."""
    mu = np.asarray(ds["mu"].values, float)
    keep = mu > 0
    right = ax.twinx()
    fits = []
    for axis, name, color, marker, symbol, sign in (
            (ax, "omega_max", "#d62728", "o", r"\omega_{\max}", 1),
            (right, "dos_max", "#1f4fbf", "s", r"D(\omega_{\max})", -1)):
        values = np.asarray(ds[name].values, float)
        fit = peak_slope(ds, name)
        fits.append(fit)
        text = "" if fit is None else f" (slope {fit.slope:.2f}" + (
            f" $\\pm$ {fit.se:.2f})" if math.isfinite(fit.se) else ")")
        axis.plot(mu[keep], values[keep], marker=marker, linestyle="none", color=color,
                  label=rf"${symbol}${text}")
        finite = np.isfinite(values) & keep
        if finite.any():  # the paper's power law through the smallest mu_eff
            m0, v0 = mu[finite][0], values[finite][0]
            grid = np.array([mu[keep].min(), mu[keep].max()])
            axis.plot(grid, v0 * (grid / m0) ** sign, color=color, linewidth=0.6,
                      linestyle=":")
        if fit is not None:
            grid = np.array([fit.mu.min(), fit.mu.max()])
            axis.plot(grid, 10 ** (fit.intercept + fit.slope * np.log10(grid)), color=color,
                      linewidth=0.9)
        axis.set_xscale("log")
        axis.set_yscale("log")
    ax.set_xlabel(rf"$\mu_{{\rm eff}}$ ($N_a={int(ds.attrs['Na'])}$)")
    ax.set_ylabel(r"$\omega_{\max}$", color="#d62728")
    right.set_ylabel(r"$D(\omega_{\max})$", color="#1f4fbf")
    lines = ax.get_lines()[:1] + right.get_lines()[:1]
    ax.legend(lines, [line.get_label() for line in lines], fontsize=5, loc="lower center")
    inset = style.inset(ax, (0.08, 0.62, 0.36, 0.3))
    for fit, color, marker in zip(fits, ("#d62728", "#1f4fbf"), ("o", "s")):
        if fit is not None:
            inset.plot(fit.mu, fit.residuals, marker=marker, color=color, linestyle="none",
                       markersize=2.5)
    inset.axhline(0.0, color="0.5", linewidth=0.5)
    inset.set_xscale("log")
    inset.set_title("residuals, log$_{10}$", fontsize=5, pad=2)
    return fits


def draw(datasets):
    """The figure and a one-line summary of the measured slopes and peak shares."""
    selection = Selection(datasets)
    by_na, n_max = _ga_at_main_n(selection)
    reference = selection.frictionless(n_max)
    main = by_na.get(16) or by_na[min(by_na)]
    peak_source = by_na.get(32) or main
    mus = sorted({mu for ds in by_na.values() for mu in chosen_mu(ds)})
    colors = mu_colors(mus)
    fig = style.new_figure(7.0, 5.6)
    axes = fig.subplots(2, 2)
    _dos_panel(axes[0, 0], by_na, reference, colors)
    axes[0, 0].set_title(f"(a) GA $N={n_max}$: $D(\\omega)$")
    response_source = next((ds for ds in (main, peak_source) if int(ds["n_response"].sum())),
                           main)
    _overlap_panel(axes[0, 1], response_source, colors)
    axes[0, 1].set_title(rf"(b) $\tilde O(\omega)$, $N_a={int(response_source.attrs['Na'])}$")
    _content_panel(axes[1, 0], main, colors)
    axes[1, 0].set_title(rf"(c) rotational / translational, $N_a={int(main.attrs['Na'])}$")
    fits = _peak_panel(axes[1, 1], peak_source)
    axes[1, 1].set_title("(d) low-frequency peak")
    fig.tight_layout()
    slopes = ", ".join(f"{name} {'-' if fit is None else f'{fit.slope:.3f}'} "
                       f"({0 if fit is None else fit.mu.size} points)"
                       for name, fit in zip(("omega_max", "D(omega_max)"), fits))
    return fig, (f"slopes {slopes} (mu_eff <= {SLOPE_MU_MAX:g}, "
                 f"Na={int(peak_source.attrs['Na'])})")
