"""Beyond the paper: ``D(omega)`` of GA (left) and CS (right) packings at the largest ``N``
side by side, from vibrations aggregates. GA modes come from the dynamical matrix, CS modes
from the symmetric part of the stiffness matrix with sliding contacts slipping
(``models.cs.stiffness``). Same ``mu`` colours in both panels (``TARGETS`` where
present), the frictionless ``D(omega)`` dotted in both.
"""

from __future__ import annotations

from ..models import MAIN_NA
from . import Selection, style
from .fig5 import TARGET_MU, chosen_mu, mu_colors

#: fig5's friction values and 10, the largest CS point of the default study.
TARGETS = TARGET_MU + (10.0,)


def _largest(selection, model, na=MAIN_NA):
    items = selection.model(model)
    if not items:
        raise ValueError(f"fig5_cs needs vibrations aggregates of model {model}")
    n_max = max(int(ds.attrs["N"]) for ds in items)
    at_n = [ds for ds in items if int(ds.attrs["N"]) == n_max]
    return next((ds for ds in at_n if int(ds.attrs["Na"]) == na), at_n[0])


def _panel(ax, ds, reference, colors, title):
    for mu in chosen_mu(ds, TARGETS):
        dos = ds["dos"].sel(mu=mu).values
        keep = dos > 0
        ax.plot(ds["omega"].values[keep], dos[keep], color=colors.get(mu, "gray"),
                linestyle=style.MODEL_LINESTYLES.get(str(ds.attrs["model"]), "-"),
                label=rf"$\mu={mu:.3g}$ ({int(ds['n_analysed'].sel(mu=mu))})")
    if reference is not None:
        dos = reference["dos"].isel(mu=0).values
        keep = dos > 0
        ax.plot(reference["omega"].values[keep], dos[keep], color="black", linestyle=":",
                label="frictionless")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\omega$")
    ax.set_title(title)
    ax.legend(fontsize=5, loc="upper right", title="(packings)", title_fontsize=5)


def draw(datasets):
    selection = Selection(datasets)
    ga = _largest(selection, "ga")
    cs = _largest(selection, "cs")
    mus = sorted(set(chosen_mu(ga, TARGETS)) | set(chosen_mu(cs, TARGETS)))
    colors = mu_colors(mus)
    fig = style.new_figure(7.0, 3.0)
    left, right = fig.subplots(1, 2, sharey=True)
    _panel(left, ga, selection.frictionless(int(ga.attrs["N"])), colors,
           rf"GA $N={int(ga.attrs['N'])}$, $N_a={int(ga.attrs['Na'])}$: dynamical matrix")
    _panel(right, cs, selection.frictionless(int(cs.attrs["N"])), colors,
           rf"CS $N={int(cs.attrs['N'])}$: stiffness, sliding contacts slip")
    left.set_ylabel(r"$D(\omega)$")
    fig.tight_layout()
    return fig
