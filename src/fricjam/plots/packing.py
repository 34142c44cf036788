"""One packing as people draw them (``fricjam draw``), and the drawing helpers Fig. 1 shares.

``draw_packing(packing_ds, k)`` draws packing ``k`` of a packing dataset (``fricjam pack``)
to scale in its periodic box:

- every disk at its stored position and size, small and large disks in two shades of the
  model's colour (``DISK_FILLS``); a GA disk is the outline of the union of its core and
  its asperities (``disk_outline``), a smooth disk a circle. Rattlers (the stability
  dataset's ``rattler``) are hollow;
- the periodic images of the disks that cross a side of the box, on the other side
  (``disk_images``; a sheared packing's Lees-Edwards offset included); everything is
  clipped to the box, whose outline is drawn;
- the contact network of the contacts dataset (contacts between non-rattlers): a segment
  from each centre to the minimum image of the other (``contact_vectors``), its width
  proportional to ``f_n`` (the largest ``f_n`` of the packing gets ``widest_line``
  points), sliding contacts (``xi >= XI_SLIDING``) in ``SLIDING_COLOR``; a segment that
  leaves the box is drawn again where it comes back in;
- a title with the model, ``N``, ``Na``, the friction coefficient, ``phi`` and the
  packing, plus its status when it is not ``ok`` or not mechanically stable.

The stability and contacts datasets, when given, must belong to the packing dataset
(``stages._common.stability_mismatch``, ``contacts_mismatch``); the missing ones are computed
in memory for packing ``k`` alone (``stages.validate.validate_packings``, then
``stages.contacts.contact_dataset``, on ``one_packing``), so a drawing from the packing
file alone shows what ``fricjam validate`` and ``fricjam contacts`` would find.

The artists carry gids, for tests and for editing the SVG: ``disk-<i>`` and
``image-<i>-<n>`` (the ``n``-th periodic image of disk ``i``) patches, the ``contacts`` and
``contact-images`` line collections (one segment per contact in ``contacts``, in the order
of the contacts table) and the ``box`` rectangle.
"""

from __future__ import annotations

import math
import os
from typing import NamedTuple

import numpy as np

from ..io import stage_of
from ..models import get_model
from . import style

#: Output formats of ``make_packing_figure`` (the suffix of the output path).
FORMATS = ("pdf", "png", "svg")
#: Resolution of the png output, and its colours: a palette image is a third of the size of
#: the RGBA one and looks the same.
DPI = 150
PNG_COLORS = 256
#: Mobilization from which a contact is drawn as sliding.
XI_SLIDING = 0.98
SLIDING_COLOR = "#2ca02c"
CONTACT_COLOR = "0.1"
EDGE_COLOR = "0.25"
#: Fill of small and large disks by model.
DISK_FILLS = {"cs": ("#b9c9ef", "#8aa3e0"), "ga": ("#f3b9b4", "#e88a82"),
              "frictionless": ("#d4d4d4", "#ababab")}
#: Vertices along each asperity arc of a GA outline.
ARC_POINTS = 12
#: Width in inches of the square box on the page.
BOX_INCHES = 3.6


# --------------------------------------------------------------------------- geometry


def image_shifts(box: float, offset: float = 0.0) -> list[tuple[float, float]]:
    """The 9 shifts ``(dx, dy)`` of the periodic cell and its neighbours (``(0, 0)`` the
    fifth); a row of cells above or below the box moves by the Lees-Edwards ``offset``."""
    offset = math.fmod(offset, box)
    return [(a * box + b * offset, b * box) for a in (-1, 0, 1) for b in (-1, 0, 1)]


def disk_images(state, offset: float = 0.0):
    """``(i, cx, cy, n)`` for every disk of a packing state (``io.PackingState``) and each
    of its periodic images that reaches into the box, by disk then by shift
    (``image_shifts``); ``n`` is 0 for the disk itself and numbers its images from 1."""
    box = state.box_length
    shifts = image_shifts(box, offset)
    for i in range(state.n):
        s = state.outer_radius[i]
        n = 0
        for sx, sy in shifts:
            cx, cy = state.x[i] + sx, state.y[i] + sy
            if -s < cx < box + s and -s < cy < box + s:
                home = sx == 0 and sy == 0
                if not home:
                    n += 1
                yield i, cx, cy, 0 if home else n


def contact_vectors(state, i, j, offset: float = 0.0) -> np.ndarray:
    """``(M, 2)``: the minimum image of ``r_j - r_i`` of each contact ``(i[m], j[m])``."""
    from ..geometry import minimum_image_array

    i, j = np.asarray(i, dtype=np.int64), np.asarray(j, dtype=np.int64)
    dx, dy = minimum_image_array(state.x[j] - state.x[i], state.y[j] - state.y[i],
                                 state.box_length, offset)
    return np.column_stack([dx, dy])


def disk_outline(cx: float, cy: float, theta: float, rim: float, asperity: float,
                 n_asperities: int, points: int = ARC_POINTS, core: float | None = None
                 ) -> np.ndarray:
    """Vertices ``(m, 2)`` of the outline of a GA disk: the union of its core (radius
    ``core``, by default ``rim``; 0: none) and ``n_asperities`` asperity disks of radius
    ``asperity`` centred on the rim, the first at angle ``theta``.

    Seen from the centre, asperity ``k`` is the farthest boundary within a polar angle
    ``delta0`` of its own, where its outer arc meets the core circle
    (``cos delta0 = (R**2 + C**2 - a**2) / (2 R C)``; for ``C = R``,
    ``arccos(1 - rho**2 / 2)``, ``rho = a / R``), or where the ray from the centre grazes it
    (``sin delta0 = a / R``) when the core lies deeper than that; all of its half sector
    when ``delta0 >= pi / Na``, the neighbours' arcs then meeting in a cusp on the
    bisector. The core shows between asperities farther apart. With the default core the
    union is star-shaped about the centre and every vertex lies on its boundary, cusps
    included; a deeper core leaves a notch under each asperity, which the outline closes
    along the grazing ray.
    """
    half = math.pi / n_asperities
    core = rim if core is None else core
    grazing = not (core * core >= rim * rim - asperity * asperity and core > 0)
    if not grazing:
        cos_delta0 = (rim * rim + core * core - asperity * asperity) / (2 * rim * core)
        delta0 = math.acos(max(-1.0, min(1.0, cos_delta0)))
    else:
        delta0 = math.asin(min(1.0, asperity / rim))
    reach = min(delta0, half)
    delta = np.linspace(-reach, reach, points + 1)
    # farthest intersection of the ray at polar angle delta (from the asperity) with it
    radius = rim * np.cos(delta) + np.sqrt(np.maximum(
        asperity**2 - (rim * np.sin(delta)) ** 2, 0.0))
    parts_angle, parts_radius = [], []
    gap = np.linspace(reach, 2 * half - reach, points + 1)[1:-1] if delta0 < half else None
    if gap is not None and grazing:  # the grazing ray down to the core
        gap = np.concatenate([[reach], gap, [2 * half - reach]])
    for k in range(n_asperities):
        centre = theta + 2 * half * k
        parts_angle.append(centre + delta[:-1] if gap is None else centre + delta)
        parts_radius.append(radius[:-1] if gap is None else radius)
        if gap is not None:  # the core between this asperity and the next
            parts_angle.append(centre + gap)
            parts_radius.append(np.full(len(gap), core))
    angle, r = np.concatenate(parts_angle), np.concatenate(parts_radius)
    return np.column_stack([cx + r * np.cos(angle), cy + r * np.sin(angle)])


# --------------------------------------------------------------------------- inputs


class PackingInputs(NamedTuple):
    """Packing ``k`` of a packing dataset with its stability and contacts datasets, each a
    dataset of that one packing (``one_packing``)."""

    packing: object
    stability: object
    contacts: object


#: Per-contact variables ``draw_packing`` reads from a contacts dataset.
CONTACT_VARIABLES = ("contact_packing", "contact_i", "contact_j", "f_n", "xi")


def one_packing(ds, k: int):
    """Packing ``k`` (positional) of a packing, stability or contacts dataset as a dataset
    of that one packing: its ``packing`` coordinate keeps the value of ``k``, its flat
    ``contact`` rows (a CS history or a contacts table) are those of ``k``, numbered 0."""
    one = ds.isel(packing=[k])
    if "contact_packing" in ds:
        rows = np.flatnonzero(np.asarray(ds["contact_packing"].values) == k)
        one = one.isel(contact=rows)
        one = one.assign(contact_packing=one["contact_packing"].copy(
            data=np.zeros(len(rows), dtype=one["contact_packing"].dtype)))
    return one


def contacts_mismatch(packing_ds, contacts_ds) -> str | None:
    """Why ``contacts_ds`` does not belong to ``packing_ds`` (None when it does): its stage,
    its contact table, the key attributes (``io.MATCH_KEYS``: model, ``N``, ``Na``,
    ``mu``, seed, the number of packings, ``config_hash``) and the statuses."""
    from ..io import mismatch

    stage = stage_of(contacts_ds)
    if stage != "contacts":
        return f"it is a {stage} file, not a contacts file"
    lacking = [name for name in CONTACT_VARIABLES if name not in contacts_ds]
    if lacking:
        return f"it has no {lacking[0]} variable"
    why = mismatch(packing_ds, contacts_ds)
    if why is not None:
        return why
    index = np.asarray(contacts_ds["contact_i"].values)
    other = np.asarray(contacts_ds["contact_j"].values)
    if index.size and max(index.max(), other.max()) >= int(packing_ds.attrs["N"]):
        return "a contact names a disk beyond N"
    if not np.array_equal(np.asarray(contacts_ds["status"].values),
                          np.asarray(packing_ds["status"].values)):
        return "status differs"
    return None


def packing_inputs(packing_ds, k: int = 0, stability=None, contacts=None) -> PackingInputs:
    """Packing ``k`` of ``packing_ds`` with its stability and contacts datasets, each of
    that one packing (``PackingInputs``).

    ``stability`` and ``contacts``: datasets of ``fricjam validate`` and ``fricjam
    contacts`` of the whole packing file, or None to compute them for packing ``k`` alone
    (the stability under the contacts dataset's rattler rule when that one is given, else
    the default rule). ``ValueError`` when ``k`` is out of range or its state is not
    finite (messages start with ``packing``), or when a dataset does not belong to the
    packing dataset or to the other one (messages start with ``stability`` or
    ``contacts``).
    """
    from .. import io
    from ..stages._common import finite_state, stability_mismatch
    from ..stages.contacts import contact_dataset
    from ..stages.validate import validate_packings

    stage = stage_of(packing_ds)
    if stage != "packing":
        raise ValueError(f"packing dataset expected, got a {stage} dataset")
    count = packing_ds.sizes["packing"]
    if not 0 <= k < count:
        raise ValueError(f"packing {k} out of range: the packing dataset has {count}")
    if not finite_state(io.packing_state(packing_ds, k)):
        raise ValueError(f"packing {k} has non-finite coordinates: nothing to draw")
    for name, ds, mismatch in (("stability", stability, stability_mismatch),
                               ("contacts", contacts, contacts_mismatch)):
        why = None if ds is None else mismatch(packing_ds, ds)
        if why is not None:
            raise ValueError(f"{name} dataset does not belong to the packing dataset: {why}")
    one = one_packing(packing_ds, k)
    if stability is None:
        rule = "constraints" if contacts is None else str(
            contacts.attrs.get("rattler_rule", "constraints"))
        stability = validate_packings(one, rattler_rule=rule)
    else:
        stability = one_packing(stability, k)
    if contacts is None:
        try:
            contacts = contact_dataset(one, stability)
        except ValueError:  # the only check left: rattlers that are not found now
            raise ValueError(f"stability dataset: its rattlers of packing {k} differ from "
                             "those found now under its rattler rule") from None
        return PackingInputs(one, stability, contacts)
    contacts = one_packing(contacts, k)
    rules = (str(contacts.attrs.get("rattler_rule")), str(stability.attrs.get("rattler_rule")))
    if rules[0] != rules[1]:
        raise ValueError(f"contacts dataset uses rattler rule {rules[0]!r}, the stability "
                         f"dataset {rules[1]!r}")
    rattler = np.asarray(stability["rattler"].values[0]).astype(bool)
    ends = np.concatenate([contacts["contact_i"].values, contacts["contact_j"].values])
    if rattler[ends.astype(np.int64)].any():
        raise ValueError(f"contacts dataset has contacts of packing {k} on rattlers of the "
                         "stability dataset")
    return PackingInputs(one, stability, contacts)


# --------------------------------------------------------------------------- figure


def widest_line(state) -> float:
    """Width in points of the line of the largest ``f_n``: a quarter of the smallest outer
    radius on the page (the box is ``BOX_INCHES`` wide), at most 3."""
    points = float(np.min(state.outer_radius)) / state.box_length * BOX_INCHES * 72.0
    return min(3.0, 0.25 * points)


def _title(packing_ds, stability, k_label) -> str:
    from .. import io

    attrs = packing_ds.attrs
    model = str(attrs["model"])
    parts = [style.MODEL_LABELS.get(model, model), f"$N={int(attrs['N'])}$"]
    descriptor = get_model(model)
    if descriptor.asperities:
        parts.append(f"$N_a={int(attrs['Na'])}$")
    if descriptor.friction is not None:
        parts.append(f"${style.friction_symbol(model)}={float(attrs['mu']):g}$")
    parts.append(f"$\\phi={float(packing_ds['phi'].values[0]):.4f}$")
    title = ", ".join(parts) + f", packing {k_label}"
    status = str(io.status_names(packing_ds)[0])
    if status != "ok":
        title += f" ({status.replace('_', ' ')})"
    elif int(stability["mechanically_stable"].values[0]) != 1:
        title += " (not mechanically stable)"
    return title


def _draw_disks(ax, state, model, rattler, offset) -> None:
    from matplotlib.patches import Circle, Polygon

    small = state.outer_radius <= np.min(state.outer_radius) * (1 + 1e-9)
    asperities = get_model(model).asperities
    for i, cx, cy, n in disk_images(state, offset):
        hollow = bool(rattler[i])
        look = {"facecolor": DISK_FILLS[model][0 if small[i] else 1], "fill": not hollow,
                "edgecolor": EDGE_COLOR, "linewidth": 0.6, "zorder": 1,
                "gid": f"disk-{i}" if n == 0 else f"image-{i}-{n}"}
        if asperities:
            patch = Polygon(disk_outline(cx, cy, state.theta[i], state.rim_radius[i],
                                         state.asperity_radius[i], int(state.n_asperities[i]),
                                         core=state.core_radius[i]),
                            closed=True, **look)
        else:
            patch = Circle((cx, cy), state.outer_radius[i], **look)
        ax.add_patch(patch)


def _draw_contacts(ax, state, contacts, offset) -> None:
    from matplotlib.collections import LineCollection

    i = np.asarray(contacts["contact_i"].values, dtype=np.int64)
    j = np.asarray(contacts["contact_j"].values, dtype=np.int64)
    f_n = np.asarray(contacts["f_n"].values, dtype=float)
    xi = np.asarray(contacts["xi"].values, dtype=float)
    start = np.column_stack([state.x[i], state.y[i]])
    segments = np.stack([start, start + contact_vectors(state, i, j, offset)], axis=1)
    top = float(np.max(f_n)) if len(f_n) else 1.0
    widths = widest_line(state) * f_n / top if top > 0 else np.zeros(len(f_n))
    colors = np.where(np.nan_to_num(xi, nan=0.0) >= XI_SLIDING, SLIDING_COLOR, CONTACT_COLOR)
    line = {"capstyle": "round", "zorder": 3}
    ax.add_collection(LineCollection(segments, linewidths=widths, colors=list(colors),
                                     gid="contacts", **line))
    box = state.box_length
    images, image_widths, image_colors = [], [], []
    for sx, sy in image_shifts(box, offset):
        if sx == 0 and sy == 0:
            continue
        moved = segments + np.array([sx, sy])
        low, high = moved.min(axis=1), moved.max(axis=1)
        inside = np.all((high > 0) & (low < box), axis=1)
        images.extend(moved[inside])
        image_widths.extend(widths[inside])
        image_colors.extend(colors[inside])
    ax.add_collection(LineCollection(images, linewidths=image_widths, colors=image_colors,
                                     gid="contact-images", **line))


def _legend(ax, model, n_rattlers) -> None:
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color=CONTACT_COLOR, linewidth=1.5,
                      label=r"contact, width $\propto f_n$")]
    if get_model(model).friction is not None:
        handles.append(Line2D([], [], color=SLIDING_COLOR, linewidth=1.5,
                              label=f"sliding, $\\xi\\geq{XI_SLIDING:g}$"))
    if n_rattlers:
        handles.append(Line2D([], [], color=EDGE_COLOR, marker="o", markersize=6,
                              markerfacecolor="none", linestyle="none", label="rattler"))
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.0),
              ncol=len(handles), fontsize=7, handlelength=1.8, columnspacing=1.2)


def draw_packing(packing_ds, k: int = 0, stability=None, contacts=None):
    """The figure of packing ``k`` of a packing dataset (module docstring), a matplotlib
    ``Figure`` on the Agg canvas.

    ``stability``, ``contacts``: the datasets of ``fricjam validate`` and ``fricjam
    contacts`` of the packing file, or None to compute them for this packing in memory
    (``packing_inputs``, whose ``ValueError`` it raises for inputs that do not fit).
    """
    from matplotlib.patches import Rectangle

    from .. import io
    from ..stages._common import packing_offset

    inputs = packing_inputs(packing_ds, k, stability, contacts)
    one = inputs.packing
    state = io.packing_state(one, 0)
    offset = packing_offset(one, 0)
    model = str(one.attrs["model"])
    rattler = np.asarray(inputs.stability["rattler"].values[0]).astype(bool)
    box = state.box_length
    width, height = BOX_INCHES + 0.4, BOX_INCHES + 0.85  # room for the title and legend
    fig = style.new_figure(width, height)
    ax = fig.add_axes([0.2 / width, 0.45 / height, BOX_INCHES / width, BOX_INCHES / height])
    _draw_disks(ax, state, model, rattler, offset)
    _draw_contacts(ax, state, inputs.contacts, offset)
    ax.add_patch(Rectangle((0, 0), box, box, fill=False, edgecolor="black", linewidth=1.0,
                           zorder=4, clip_on=False, gid="box"))
    ax.set_xlim(0, box)
    ax.set_ylim(0, box)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title(_title(one, inputs.stability, int(one["packing"].values[0])), fontsize=8)
    _legend(ax, model, int(rattler.sum()))
    return fig


def figure_format(output_path) -> str:
    """The format of an output path: its suffix, one of ``FORMATS``; ``ValueError``
    otherwise."""
    suffix = os.path.splitext(os.fspath(output_path))[1].lstrip(".").lower()
    if suffix not in FORMATS:
        raise ValueError(f"unknown figure format {suffix or '(no suffix)'!r}: the file name "
                         f"must end in {', '.join('.' + f for f in FORMATS)}")
    return suffix


def save_figure(fig, path, suffix: str) -> None:
    """Write ``fig`` to ``path`` in format ``suffix`` (``FORMATS``): png at ``DPI`` with a
    palette of ``PNG_COLORS`` colours."""
    if suffix != "png":
        fig.savefig(path, format=suffix)
        return
    from io import BytesIO

    from PIL import Image

    buffer = BytesIO()
    fig.savefig(buffer, format="png", dpi=DPI)
    buffer.seek(0)
    with Image.open(buffer) as image:
        palette = image.convert("RGB").quantize(PNG_COLORS, method=Image.MEDIANCUT,
                                                dither=Image.NONE)
    palette.save(path, format="png", optimize=True)


def make_packing_figure(packing_ds, output_path, k: int = 0, stability=None,
                        contacts=None) -> None:
    """Draw packing ``k`` (``draw_packing``) into ``output_path``, atomically; the format
    follows the suffix (``FORMATS``, ``save_figure``)."""
    from ..io import atomic_write

    suffix = figure_format(output_path)
    with style.style_context():
        fig = draw_packing(packing_ds, k, stability, contacts)
        atomic_write(output_path, lambda tmp: save_figure(fig, tmp, suffix))
