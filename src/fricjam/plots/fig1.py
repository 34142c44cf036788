"""Fig. 1: twin CS and GA packings, the two tangential force laws and the GA geometry.

Inputs: the packing and contacts datasets of both models (``fricjam pack``, ``validate``,
``contacts``), made from the same root seeds, and optionally the two sliding curves of
``fricjam slide -o CSV``.

- Top: the first twin (``fricjam.stages.twins.find_twin``): CS (left) and GA (right) packings
  from one initial condition with the same contacting pairs among non-rattlers, drawn to
  scale in the periodic unit box (particles crossing a side are drawn on both sides). GA
  disks are drawn with their core and asperities; each contact is a segment between the
  centres (minimum image), for GA solid when one asperity-level interaction holds the pair
  (single), dashed for two (double), dotted for three or more; dots mark the asperity-level
  contact points. Rattlers are grey.
- Bottom left: ``f_t/f_n`` against ``u_t / u_a`` at fixed overlap, ``u_a`` being the
  smallest ``|u_t|`` at which each curve reaches its largest ``|f_t/f_n|`` (CS: the
  Coulomb displacement ``mu f_n / k_t``; GA: an asperity reaching the groove of the other
  disk). The GA curve covers one asperity period of the CSV and is repeated once to the
  right (turning a disk by ``2 pi / Na`` restores the configuration).
- Bottom right: two small GA disks of the GA packing's parameters (``fricjam.particles``),
  one asperity of the right disk resting in the groove between two asperities of the left
  one at zero overlap, with ``R``, ``R_a``, the angle ``2 pi / Na`` and the contact tilt
  ``arctan mu_eff`` drawn to scale.
"""

from __future__ import annotations

import math

import numpy as np

from ..analysis.contacts import asperity_contact_points
from ..io import ga_geometry, stage_of
from ..models import get_model
from . import style
from .packing import DISK_FILLS, contact_vectors, disk_images, image_shifts

MODELS = ("cs", "ga")
#: GA contact styles by number of asperity-level interactions (3 stands for 3 or more).
BOND_STYLES = {1: ("-", "single"), 2: ((0, (2.0, 1.2)), "double"), 3: (":", "triple")}
_RATTLER = "#d9d9d9"


def read_curve(path) -> dict:
    """A ``fricjam slide -o CSV`` file as ``{"u_t": array, "ratio": array}``."""
    with open(path, errors="replace") as handle:
        header = handle.readline().strip()
        if header.split(",") != ["u_t", "ratio"]:
            raise ValueError(f"{path}: not a fricjam slide CSV (its first line is not "
                             "'u_t,ratio')")
        try:
            data = np.loadtxt(handle, delimiter=",", ndmin=2)
        except ValueError as err:
            raise ValueError(f"{path}: unreadable row ({err})") from None
    if data.shape[0] < 2 or data.shape[1] != 2:
        raise ValueError(f"{path}: needs at least two rows of u_t,ratio")
    return {"u_t": data[:, 0], "ratio": data[:, 1]}


class Selection:
    """The twin of packing and contacts datasets, and everything drawn about it.

    ``twin``: ``fricjam.stages.twins.Twin``; ``states[model]``: ``io.PackingState``;
    ``summaries[model]``: ``analysis.ContactSummary`` under the contacts file's rattler
    rule; ``numbers[model]``: ``twins.packing_numbers``; ``attrs[model]``: the packing
    file's attributes.
    """

    def __init__(self, datasets, max_rattlers=None):
        from .. import io
        from ..stages import twins
        from ..analysis import ContactSummary

        files = {(stage, model): [] for stage in ("packing", "contacts") for model in MODELS}
        for ds in datasets:
            stage = stage_of(ds)
            model = str(ds.attrs.get("model"))
            if (stage, model) not in files:
                raise ValueError(f"fig1 reads cs and ga packing and contacts datasets, got a "
                                 f"{model} {stage} dataset")
            files[stage, model].append(ds)
        for key, found in files.items():
            if not found:
                raise ValueError(f"fig1 needs {key[1]} {key[0]} datasets, none given")
        self.twin = twins.find_twin(files["contacts", "cs"], files["contacts", "ga"],
                                    max_rattlers)
        every = list(twins.candidates(files["contacts", "cs"], files["contacts", "ga"],
                                      max_rattlers))
        self.n_candidates = len(every)
        self.n_twins = sum(c.reason is None for c in every)
        k = self.twin.packing
        self.states, self.summaries, self.numbers, self.attrs = {}, {}, {}, {}
        for model in MODELS:
            contacts = next(ds for ds in files["contacts", model]
                            if int(ds.attrs["seed"]) == self.twin.seed)
            packing = [ds for ds in files["packing", model]
                       if int(ds.attrs["seed"]) == self.twin.seed
                       and ds.attrs.get("config_hash") == contacts.attrs.get("config_hash")]
            if not packing:
                raise ValueError(f"no {model} packing dataset of seed {self.twin.seed} with "
                                 "the config_hash of its contacts dataset")
            state = io.packing_state(packing[0], k)
            summary = ContactSummary().compute(model, state,
                                               rule=str(contacts.attrs["rattler_rule"]))
            kept = summary.bonds.select(summary.nonrattler_bonds)
            if tuple(sorted(zip(kept.i.tolist(), kept.j.tolist()))) != self.twin.pairs:
                raise ValueError(f"the {model} packing dataset of seed {self.twin.seed} does "
                                 "not give the contacts of its contacts dataset")
            self.states[model], self.summaries[model] = state, summary
            self.numbers[model] = twins.packing_numbers(contacts, k)
            self.attrs[model] = dict(packing[0].attrs)

    def describe(self) -> str:
        """One line: the twin, how it was found, its packing fractions, contacts and GA
        asperity contact counts."""
        t, cs, ga = self.twin, self.numbers["cs"], self.numbers["ga"]
        search = self.attrs["ga"]
        if "twin_candidates" in search:  # written by fricjam twins
            how = (f"fricjam twins tried {search['twin_candidates']} seeds, rejected before "
                   f"it: {search['twin_rejected']}")
        else:
            rejected = ", ".join(f"{r} {n}" for r, n in t.rejected.items())
            statuses = "; ".join(f"{m} " + ", ".join(f"{s} {n}" for s, n in sorted(c.items()))
                                 for m, c in t.statuses.items())
            how = (f"candidate {t.searched} of {self.n_candidates}, {self.n_twins} twins; "
                   f"rejected before it: {rejected}; statuses: {statuses}")
        return (f"twin seed {t.seed} packing {t.packing} ({how}): Npp {cs['n_pp']}, "
                f"Nr {cs['n_rattlers']}; phi_J cs {cs['phi']:.4f}, ga {ga['phi']:.4f}; "
                f"ga Ncaa {ga['n_caa']} (single {ga['n_single']}, double {ga['n_double']}, "
                f"triple {ga['n_triple']}); cs sliding {cs['n_sliding']}")


# --------------------------------------------------------------------------- packings


def _draw_disk(ax, model, state, i, cx, cy, color, edge, zorder):
    from matplotlib.patches import Circle

    if not get_model(model).asperities:
        ax.add_patch(Circle((cx, cy), state.outer_radius[i], facecolor=color, edgecolor=edge,
                            linewidth=0.6, zorder=zorder))
        return
    rim, a, n = state.rim_radius[i], state.asperity_radius[i], int(state.n_asperities[i])
    core = state.core_radius[i]
    ax.add_patch(Circle((cx, cy), core, facecolor=color, edgecolor=edge, linewidth=0.6,
                        zorder=zorder))
    angles = state.theta[i] + 2 * np.pi * np.arange(n) / n
    for phi in angles:
        ax.add_patch(Circle((cx + rim * math.cos(phi), cy + rim * math.sin(phi)), a,
                            facecolor=color, edgecolor=edge, linewidth=0.4,
                            zorder=zorder + 0.1))
    # cover the inner arcs of the asperities: the outline is that of the union
    ax.add_patch(Circle((cx, cy), core, facecolor=color, edgecolor="none", zorder=zorder + 0.2))


def draw_packing(ax, model, selection) -> None:
    """One packing of the twin in the unit box (module docstring)."""
    from matplotlib.collections import LineCollection

    state = selection.states[model]
    summary = selection.summaries[model]
    box = state.box_length
    small = state.outer_radius <= np.min(state.outer_radius) * (1 + 1e-9)
    for i, cx, cy, _ in disk_images(state):
        color = _RATTLER if summary.rattlers[i] else DISK_FILLS[model][0 if small[i] else 1]
        _draw_disk(ax, model, state, i, cx, cy, color, "0.25", zorder=1)
    bonds = summary.bonds.select(summary.nonrattler_bonds)
    vectors = contact_vectors(state, bonds.i, bonds.j)
    by_kind = {}
    points = []
    for b in range(len(bonds)):
        i, j = int(bonds.i[b]), int(bonds.j[b])
        d = vectors[b]
        asperities = get_model(model).asperities
        kind = min(int(bonds.n_asperity_contacts[b]), 3) if asperities else 1
        for sx, sy in image_shifts(box):
            start = np.array([state.x[i] + sx, state.y[i] + sy])
            by_kind.setdefault(kind, []).append([start, start + d])
            if asperities:
                points.append(start + asperity_contact_points(state, i, j))
    for kind, segments in sorted(by_kind.items()):
        ax.add_collection(LineCollection(segments, colors="0.1", linewidths=1.3,
                                         linestyles=[BOND_STYLES[kind][0]], zorder=3,
                                         capstyle="butt"))
    if points:
        pts = np.concatenate(points)
        ax.plot(pts[:, 0], pts[:, 1], linestyle="none", marker="o", markersize=2.0,
                color="black", zorder=4)
    ax.set_xlim(0, box)
    ax.set_ylim(0, box)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    for spine in ax.spines.values():
        spine.set_linewidth(1.0)
    numbers = selection.numbers[model]
    symbol = style.friction_symbol(model)
    mu = float(selection.attrs[model]["mu"])
    title = (f"{style.MODEL_LABELS[model]}, ${symbol}={mu:g}$, $\\phi_J={numbers['phi']:.3f}$"
             f"\n$N_{{pp}}={numbers['n_pp']}$")
    if get_model(model).asperities:
        title += (f", $N_{{caa}}={numbers['n_caa']}$ ({numbers['n_single']} single, "
                  f"{numbers['n_double']} double)")
    else:
        title += f", {numbers['n_sliding']} sliding"
    ax.set_title(title, fontsize=8)


# --------------------------------------------------------------------------- force laws


def sliding_displacement(curve) -> float:
    """``u_a``: the smallest ``|u_t|`` where ``|f_t/f_n|`` reaches its maximum (to 1e-9)."""
    u = np.asarray(curve["u_t"], float)
    r = np.abs(np.asarray(curve["ratio"], float))
    at_max = r >= np.nanmax(r) * (1 - 1e-9)
    return float(np.min(np.abs(u[at_max])))


def draw_force_laws(ax, curves, mu) -> None:
    """``f_t/f_n`` against ``u_t / u_a`` for each model (module docstring)."""
    for model in MODELS:
        if model not in curves:
            continue
        u = np.asarray(curves[model]["u_t"], float)
        r = np.asarray(curves[model]["ratio"], float)
        ua = sliding_displacement(curves[model])
        if model == "ga":  # one period in the CSV; repeat it once to the right
            period = u[-1] - u[0]
            u, r = np.concatenate([u, u + period]), np.concatenate([r, r])
        label = f"{style.MODEL_LABELS[model]}: $u_a={ua:.2g}\\,\\sigma_{{ij}}$"
        ax.plot(u / ua, r, color=style.MODEL_COLORS[model],
                linestyle=style.MODEL_LINESTYLES[model], label=label)
    if "ga" in curves:  # where the GA pair has one and two asperity-level contacts
        for x, text in ((0.0, "single"), (1.0, "double")):
            ax.annotate(text, (x, 0.0), xytext=(x + 0.1, -0.55 * (mu or 0.3)), fontsize=6,
                        color=style.MODEL_COLORS["ga"],
                        arrowprops={"arrowstyle": "-", "color": style.MODEL_COLORS["ga"],
                                    "linewidth": 0.5})
    if mu is not None:
        for sign in (1, -1):
            ax.axhline(sign * mu, color="0.5", linewidth=0.6, linestyle=":", zorder=0)
    ax.axhline(0.0, color="0.7", linewidth=0.5, zorder=0)
    ax.set_xlabel(r"$u_t / u_a$")
    ax.set_ylabel(r"$f_t / f_n$")
    ax.legend(loc="lower left", fontsize=6, handlelength=2.5)


# --------------------------------------------------------------------------- geometry


def _ga_outline(ax, cx, cy, theta, rim, a, n, color, core, zorder=1):
    from matplotlib.patches import Circle

    ax.add_patch(Circle((cx, cy), core, facecolor=color, edgecolor="0.25", linewidth=0.6,
                        zorder=zorder))
    for k in range(n):
        phi = theta + 2 * math.pi * k / n
        ax.add_patch(Circle((cx + rim * math.cos(phi), cy + rim * math.sin(phi)), a,
                            facecolor=color, edgecolor="0.25", linewidth=0.5,
                            zorder=zorder + 0.1))
    ax.add_patch(Circle((cx, cy), core, facecolor=color, edgecolor="none",
                        zorder=zorder + 0.2))


def draw_geometry(ax, mu_eff, n_asperities, geometry) -> None:
    """Two small GA disks at unit outer radius under the readings ``geometry``
    (``particles.GAGeometry``), an asperity of the right one resting in the groove between
    two asperities of the left one at zero overlap."""
    from matplotlib.patches import Arc

    from ..particles import ga_disks

    disks = ga_disks(2, mu_eff, n_asperities, geometry)
    rim, a = float(disks.rim_radius[0]), float(disks.asperity_radius[0])
    core = float(disks.core_radius[0])
    n = int(disks.n_asperities[0])
    half = math.pi / n
    # centre of the resting asperity of the right disk: it touches two asperities of the left
    dist = rim * math.cos(half) + math.sqrt(4 * a * a - (rim * math.sin(half)) ** 2)
    _ga_outline(ax, 0.0, 0.0, half, rim, a, n, DISK_FILLS["ga"][0], core)
    _ga_outline(ax, dist + rim, 0.0, math.pi, rim, a, n, DISK_FILLS["ga"][1], core)
    line = {"color": "black", "linewidth": 0.8, "zorder": 3}
    label = {"fontsize": 8, "zorder": 4,
             "bbox": {"boxstyle": "round,pad=0.1", "facecolor": "white", "edgecolor": "none",
                      "alpha": 0.8}}
    # R: centre to asperity centres; the angle 2 pi / Na between two adjacent asperities
    up, down = (rim * math.cos(half), rim * math.sin(half)), (rim * math.cos(half),
                                                              -rim * math.sin(half))
    far = (rim * math.cos(half + 6 * 2 * half), rim * math.sin(half + 6 * 2 * half))
    for p in (up, down, far):
        ax.plot([0, p[0]], [0, p[1]], **line)
    ax.plot(0, 0, marker="o", markersize=2, color="black", zorder=4)
    ax.text(0.5 * far[0], 0.5 * far[1] + 0.05, r"$R$", ha="center", va="bottom", **label)
    ax.add_patch(Arc((0, 0), 0.9 * rim, 0.9 * rim, theta1=-math.degrees(half),
                     theta2=math.degrees(half), **line))
    ax.text(0.5 * rim, -0.2 * rim, r"$2\pi/N_a$", ha="left", va="top", **label)
    # R_a: radius of the asperity at the end of the R line
    tip = (far[0] + a * math.cos(half + 12 * half), far[1] + a * math.sin(half + 12 * half))
    ax.plot([far[0], tip[0]], [far[1], tip[1]], **line)
    ax.text(tip[0] - 0.05, tip[1] + 0.02, r"$R_a$", ha="right", va="bottom", **label)
    # contact normal of the resting asperity and its tilt from the line of centres
    ga_line = dict(line, color=style.MODEL_COLORS["ga"])
    ax.plot([dist, up[0]], [0.0, up[1]], **ga_line)
    ax.plot([-0.1, dist + rim], [0.0, 0.0], color="0.35", linewidth=0.6, linestyle="--",
            zorder=3)
    tilt = math.degrees(math.atan2(up[1], up[0] - dist))
    ax.add_patch(Arc((dist, 0), 1.8 * a, 1.8 * a, theta1=tilt, theta2=180.0, **ga_line))
    ax.text(dist - 0.05, 0.45 * rim, r"$\tan^{-1}\mu_{\rm eff}$", ha="center",
            va="bottom", color=style.MODEL_COLORS["ga"], **label)
    ax.set_xlim(-1.08, dist + 0.75 * rim)
    ax.set_ylim(-1.08, 1.08)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title(f"GA, small disks: $N_a={n}$, $R_a/R={a / rim:.3f}$, "
                 f"$\\mu_{{\\rm eff}}={mu_eff:g}$", fontsize=8)


# --------------------------------------------------------------------------- figure


def draw(datasets, curves=None, max_rattlers=None):
    """The figure and a one-line description of the twin (``Selection.describe``)."""
    from matplotlib.lines import Line2D

    selection = Selection(datasets, max_rattlers)
    fig = style.new_figure(6.8, 6.6)
    grid = fig.add_gridspec(2, 2, height_ratios=[1.15, 1.0], hspace=0.32, wspace=0.12)
    for col, model in enumerate(MODELS):
        draw_packing(fig.add_subplot(grid[0, col]), model, selection)
    handles = [Line2D([], [], color="0.1", linestyle=BOND_STYLES[k][0], linewidth=1.3,
                      label=f"{BOND_STYLES[k][1]} asperity contact (GA)" if k > 1 else
                      "contact (CS), single asperity contact (GA)")
               for k in sorted({min(int(c), 3) for c in selection.summaries["ga"].bonds.select(
                   selection.summaries["ga"].nonrattler_bonds).n_asperity_contacts})]
    handles.append(Line2D([], [], color="black", marker="o", markersize=2.5, linestyle="none",
                          label="asperity-level contact point"))
    if any(s.n_rattlers for s in selection.summaries.values()):
        handles.append(Line2D([], [], color=_RATTLER, marker="o", markersize=6,
                              linestyle="none", label="rattler"))
    fig.legend(handles=handles, loc="center", bbox_to_anchor=(0.5, 0.485), ncol=len(handles),
               fontsize=7)
    attrs = selection.attrs["ga"]
    mu_eff = float(attrs["mu"])
    ax = fig.add_subplot(grid[1, 0])
    if curves:
        draw_force_laws(ax, curves, mu_eff)
    else:
        ax.text(0.5, 0.5, "no sliding curves given", ha="center", va="center",
                transform=ax.transAxes)
    draw_geometry(fig.add_subplot(grid[1, 1]), mu_eff, int(attrs["Na"]), ga_geometry(attrs))
    t = selection.twin
    which = f"seed {t.seed}" + (f", packing {t.packing}" if selection.n_candidates > 1 else "")
    fig.suptitle(f"$N={selection.states['cs'].n}$, {which}", fontsize=8, y=0.995)
    return fig, selection.describe()
