"""Fig. 3 beyond the paper: GA mobilization against the nominal and the measured friction.

Left: ``A(xi)`` of GA at the largest N (``Na = 16`` when present) with ``xi = |f_t| / (mu_eff
f_n)``, as in Fig. 3. Right: the same contacts with ``xi_measured = |f_t| / (mu_pair f_n)``,
``mu_pair`` the largest ``|f_t/f_n|`` the two-disk sliding test measures for the pair type
(``fricjam.stages.contacts``), which the core caps near 1.45 at large ``mu_eff``. The legend of
each panel gives ``p_low`` (share of contacts with ``xi`` below ``xi_split``).
"""

from __future__ import annotations

import numpy as np

from . import style
from .fig3 import _panel, select_mu


def _low_shares(ax, ds, suffix):
    """Text with ``p_low`` at each drawn mu."""
    lines = []
    for mu in select_mu(ds["mu"].values):
        value = float(ds[f"p_low{suffix}_mean"].sel(mu=mu)) if f"p_low{suffix}_mean" in ds \
            else np.nan
        lines.append(rf"$\mu_{{\rm eff}}={mu:g}$: $p_{{\rm low}}={value:.2f}$")
    ax.text(0.97, 0.03, "\n".join(lines), transform=ax.transAxes, ha="right", va="bottom",
            fontsize=6)


def draw(selection):
    ga = selection.main("ga")
    if "A_xi_measured" not in ga:
        raise ValueError("fig3_measured needs a GA aggregate with A_xi_measured (rerun fricjam "
                         "contacts and fricjam aggregate)")
    fig = style.new_figure(6.4, 3.0)
    left, right = fig.subplots(1, 2, sharey=True)
    label = style.size_label(ga)[3:]
    _panel(left, ga, rf"GA, {label}: nominal $\mu_{{\rm eff}}$")
    _panel(right, ga, rf"GA, {label}: measured friction", "A_xi_measured",
           "n_xi_measured_contacts")
    _low_shares(left, ga, "")
    _low_shares(right, ga, "_measured")
    left.set_ylabel(style.SYMBOLS["A_xi"])
    fig.tight_layout()
    return fig
