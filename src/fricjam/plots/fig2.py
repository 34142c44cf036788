"""Fig. 2: packing fraction and contact number versus friction.

Top: ``<phi_J>`` versus ``mu`` (CS) / ``mu_eff`` (GA) at the largest N (GA: N = 48, Na = 16
when present); lower-left inset: ``<phi_J>`` for every other (N, Na) of GA and CS (markers of
the Fig. 4 caption, GA filled, CS open; the main curves are repeated there for reference;
one legend of those markers below the panels, beside the legend of the bottom panel, so the
figure is one column of the paper's width). Bottom: ``<z_pp>``
the same way, with a lower-left inset of the other (N, Na) and an upper-right inset of the
rattler fraction ``Nr/N`` of the main curves. The frictionless aggregate (mu = 0) is a black
dotted line (the mu -> 0 limit), with its standard error as a grey band. The main ``<z_pp>``
and ``Nr/N`` curves are drawn a second time, thin with open markers, under the other
rattler rule (``other_rule``: the paper's literal rule when the study counts constraints),
where the aggregates carry it.
"""

from __future__ import annotations

from . import style


def other_rule(ds) -> str:
    """The rattler rule the main curves do not use."""
    return "paper" if str(ds.attrs.get("rattler_rule", "constraints")) == "constraints" \
        else "constraints"


def _other_rule_curves(ax, main, name, label=True):
    """``name`` of the main curves under ``other_rule``, thin with open markers."""
    for model in ("cs", "ga"):
        ds = main[model]
        rule = other_rule(ds)
        if f"{name}_{rule}_mean" in ds:
            text = f"{style.size_label(ds)}, {rule} rattler rule" if label else None
            style.errorbar(ax, ds, f"{name}_{rule}", label=text, fill=False, linewidth=0.7,
                           alpha=0.8)


def _main_curves(ax, selection, name, main):
    for model in ("cs", "ga"):
        ds = main[model]
        style.errorbar(ax, ds, name, label=style.size_label(ds))
    fl = selection.frictionless(int(main["ga"].attrs["N"]))
    if fl is not None:
        style.reference_line(ax, fl, name, label=f"frictionless $N={int(fl.attrs['N'])}$")


def _size_inset(ax, selection, name, main, bounds):
    """Inset of ``name`` for every (N, Na) (same quantity as the main panel, so no y label);
    None when there is no other (N, Na)."""
    others = [ds for model in ("cs", "ga") for ds in selection.model(model)
              if ds is not main[model]]
    if not others:
        return None
    sub = style.inset(ax, bounds)
    for model in ("cs", "ga"):
        for ds in selection.model(model):
            style.errorbar(sub, ds, name, label=style.size_label(ds), markersize=3,
                           linewidth=0.8, fill=(model == "ga"))
    fl = selection.frictionless(int(main["ga"].attrs["N"]))
    if fl is not None:
        style.reference_line(sub, fl, name, label=None, band=False)
    style.log_mu_axis(sub, label=False)
    return sub


def draw(selection):
    main = {model: selection.main(model) for model in ("cs", "ga")}
    fig = style.new_figure(style.COLUMN_WIDTH, 7.6)
    top, bottom = fig.subplots(2, 1, sharex=True)
    fig.subplots_adjust(left=0.2, right=0.97, top=0.98, bottom=0.26, hspace=0.06)

    _main_curves(top, selection, "phi", main)
    style.log_mu_axis(top, label=False)
    top.set_ylabel(style.SYMBOLS["phi"])
    top.legend(loc="upper right")
    size_inset = _size_inset(top, selection, "phi", main, [0.2, 0.08, 0.4, 0.4])

    _main_curves(bottom, selection, "z_pp", main)
    _other_rule_curves(bottom, main, "z_pp")
    bottom.legend(loc="upper left", bbox_to_anchor=(-0.2, -0.14), fontsize=5.5)
    style.log_mu_axis(bottom)
    bottom.set_ylabel(style.SYMBOLS["z_pp"])
    _size_inset(bottom, selection, "z_pp", main, [0.2, 0.08, 0.4, 0.4])

    sub = style.inset(bottom, [0.62, 0.58, 0.35, 0.38])
    for model in ("cs", "ga"):
        style.errorbar(sub, main[model], "rattler_fraction", markersize=3, linewidth=0.8)
    _other_rule_curves(sub, main, "rattler_fraction", label=False)
    fl = selection.frictionless(int(main["ga"].attrs["N"]))
    if fl is not None:
        style.reference_line(sub, fl, "rattler_fraction", label=None, band=False)
    style.log_mu_axis(sub, label=False)
    sub.set_ylabel(style.SYMBOLS["rattler_fraction"], labelpad=1)

    if size_inset is not None:  # one legend of the (N, Na) markers of both insets
        handles, labels = size_inset.get_legend_handles_labels()
        fig.legend(handles, labels, loc="upper right", bbox_to_anchor=(0.99, 0.215),
                   title="insets: (N, Na)", title_fontsize=6, fontsize=5.5)
    return fig
