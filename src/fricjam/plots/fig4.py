"""Fig. 4: contact classes and isostaticity.

Top: probability ``P_c`` of single (rightward triangles) and double (leftward triangles)
asperity contacts (GA) and of low (``xi < xi_c``, squares) and high (``xi >= xi_c``,
pentagons) mobilization contacts versus ``mu`` / ``mu_eff`` at the largest N (GA: Na = 16
when present); each class has its own colour (``style.CLASS_COLORS``), GA curves are solid
with filled markers, CS curves dashed with open ones. Bottom: ``<nu>`` versus ``mu_eff`` for every GA
(N, Na) with the markers of the Fig. 4 caption, and a black line at ``nu = 1`` (isostatic).
A frictionless aggregate, when given, adds its (finite) ``<nu>`` as a dotted reference line
(mu -> 0 limit); its mobilization classes are undefined (NaN) and not drawn.
"""

from __future__ import annotations

from . import style


def draw(selection):
    fig = style.new_figure(style.COLUMN_WIDTH, 7.0)
    top, bottom = fig.subplots(2, 1)
    fig.subplots_adjust(left=0.17, right=0.97, top=0.96, bottom=0.2, hspace=0.75)
    ga, cs = selection.main("ga"), selection.main("cs")

    for ds, names in ((ga, ("p_single", "p_double", "p_low", "p_high")),
                      (cs, ("p_low", "p_high"))):
        model = str(ds.attrs["model"])
        for name in names:
            style.errorbar(top, ds, name, marker=style.CLASS_MARKERS[name],
                           color=style.CLASS_COLORS[name], fill=model == "ga",
                           label=f"{style.MODEL_LABELS[model]} {style.CLASS_LABELS[name]}")
    style.log_mu_axis(top)
    top.set_ylabel(style.SYMBOLS["p"])
    top.set_ylim(-0.03, 1.03)
    xi_c = ga.attrs.get("xi_split", 0.5)
    top.set_title(f"{style.size_label(ga)}; {style.size_label(cs)}; "
                  rf"$\xi_c={float(xi_c):g}$", fontsize=7)
    top.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2, fontsize=6)

    for ds in selection.model("ga"):
        style.errorbar(bottom, ds, "nu", label=style.size_label(ds)[3:], markersize=5)
    bottom.axhline(1.0, color="black", linewidth=0.8, label=r"$\nu=1$", zorder=0)
    fl = selection.frictionless()
    if fl is not None:
        style.reference_line(bottom, fl, "nu",
                             label=f"frictionless $N={int(fl.attrs['N'])}$", band=False)
    style.log_mu_axis(bottom, label=False)
    bottom.set_xlabel(r"$\mu_{\rm eff}$")
    bottom.set_ylabel(style.SYMBOLS["nu"])
    bottom.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2, fontsize=6)
    return fig
