"""What a state is, without moving it: its contact forces, its energy and generalized
forces, its virial pressure (the quench, the stages and the analysis read these).

Positions are taken as given (not wrapped) and the CS history is read, not advanced.
"""

from typing import NamedTuple

import numpy as np

from .geometry import candidate_pairs, minimum_image_array
from .minimize import (
    History, Positions, System, evaluate, kernel_shapes_of, no_history, pair_neighbours,
    work_arrays,
)
from .models import KT_RATIO, cs, disks, ga, get_model


class Forces(NamedTuple):
    """The energy ``V`` of a state and its generalized forces ``fx``, ``fy``, ``fu`` (shape
    ``(N,)``; ``fu = tau / s``, zeros for frictionless disks)."""

    energy: float
    fx: np.ndarray
    fy: np.ndarray
    fu: np.ndarray


def forces(model, state, offset: float = 0.0) -> Forces:
    """The ``Forces`` of ``state``: anything with the fields of an ``io.PackingState``
    (``x``, ``y``, ``theta``, ``box_length``, the particle sizes, and for CS ``ut``,
    ``kt_ratio`` and ``mu``). ``model``: a name or a ``models.Model``; ``offset``:
    Lees-Edwards shift."""
    m = get_model(model)
    x = np.array(state.x, dtype=np.float64)
    y = np.array(state.y, dtype=np.float64)
    box = float(state.box_length)
    shapes = kernel_shapes_of(state)
    history = no_history()
    if m.history:
        history = History(np.array(state.ut, dtype=np.float64), float(state.kt_ratio),
                          float(state.mu))
    work = work_arrays(len(x))
    pairs = pair_neighbours(x, y, shapes.outer_radius, box, offset, 0.0)
    energy = evaluate(m.id, Positions(x, y, np.array(state.theta, dtype=np.float64)),
                      System(shapes, box, float(offset)), (pairs.pi, pairs.pj, pairs.images),
                      history, work, False, ga.scratch_buffer(shapes.n_asperities))
    return Forces(float(energy), work.fx, work.fy, work.fu)


class ContactTable(NamedTuple):
    """Contacting pairs ``i < j`` of one state, the same columns for every model; every
    array has shape ``(M,)``.

    - ``i``, ``j``: the disks (int64);
    - ``dx``, ``dy``: the minimum-image separation ``r_j - r_i``;
    - ``fx``, ``fy``: the total force ``F`` on ``j`` from ``i``;
    - ``f_n = F.n``, ``f_t = F.t``: its components along ``n = (dx, dy) / r`` and
      ``t = (-n_y, n_x)`` (the CS kernel gives these, and ``F`` follows from them; the
      other kernels give ``F``);
    - ``n_aa``, ``n_ac``, ``n_ca``: GA asperity-level interactions by kind (zeros for smooth
      disks); ``n_asperity_contacts``: their sum for GA, 1 for smooth disks;
    - ``sliding``: CS contacts at the Coulomb limit, False otherwise;
    - ``overlap``: relative overlap, summed over the pair's interactions for GA
      (``sum (d0 - r) / sigma_ij``), ``(sigma_ij - r_ij) / sigma_ij`` for smooth disks.
    """

    i: np.ndarray
    j: np.ndarray
    dx: np.ndarray
    dy: np.ndarray
    fx: np.ndarray
    fy: np.ndarray
    f_n: np.ndarray
    f_t: np.ndarray
    n_aa: np.ndarray
    n_ac: np.ndarray
    n_ca: np.ndarray
    n_asperity_contacts: np.ndarray
    sliding: np.ndarray
    overlap: np.ndarray


def contact_table(model, shapes, x, y, theta, box: float, offset: float = 0.0, ut=None,
                  kt_ratio: float = KT_RATIO, mu: float = 0.0) -> ContactTable:
    """The ``ContactTable`` of a state as given (positions are not wrapped, the CS history
    ``ut`` is read, not advanced).

    ``model``: a name or a ``models.Model``; ``shapes``: anything with ``outer_radius``,
    ``rim_radius``, ``asperity_radius`` and ``n_asperities`` of shape ``(N,)`` (a
    ``particles.Particles``, an ``io.PackingState``); ``ut``: the CS history, shape
    ``(N, N)``; ``kt_ratio``, ``mu``: CS ``k_t/k_n`` and Coulomb coefficient (read by CS
    only); ``offset``: Lees-Edwards shift.
    """
    m = get_model(model)
    x = np.ascontiguousarray(x, dtype=float)
    y = np.ascontiguousarray(y, dtype=float)
    s = np.ascontiguousarray(shapes.outer_radius, dtype=float)
    pi, pj = candidate_pairs(x, y, s, box, offset, 0.0)
    if m.asperities:
        nasp = np.ascontiguousarray(shapes.n_asperities, dtype=np.int64)
        ci, cj, n_aa, n_ac, n_ca, fx, fy, overlap = ga.contact_table(
            x, y, np.ascontiguousarray(theta, dtype=float), s,
            np.ascontiguousarray(shapes.rim_radius, dtype=float),
            np.ascontiguousarray(shapes.asperity_radius, dtype=float),
            np.ascontiguousarray(shapes.core_radius, dtype=float), nasp, box, offset,
            pi, pj, ga.scratch_buffer(nasp))
        sliding = np.zeros(len(ci), dtype=bool)
    elif m.history:
        n = len(x)
        if ut is None or np.shape(ut) != (n, n):
            raise ValueError(f"a CS packing needs its tangential history ut of shape ({n}, {n})")
        ci, cj, f_n, f_t, _, sliding, overlap = cs.contact_table(
            x, y, s, box, offset, pi, pj, np.ascontiguousarray(ut, dtype=float),
            float(kt_ratio), float(mu))
    else:
        ci, cj, fx, fy, overlap = disks.contact_table(x, y, s, box, offset, pi, pj)
        sliding = np.zeros(len(ci), dtype=bool)
    dx, dy = minimum_image_array(x[cj] - x[ci], y[cj] - y[ci], box, offset)
    r = np.hypot(dx, dy)
    nx, ny = dx / r, dy / r
    if m.history:
        fx = f_n * nx - f_t * ny
        fy = f_n * ny + f_t * nx
    else:
        f_n = fx * nx + fy * ny
        f_t = -fx * ny + fy * nx
    if m.asperities:
        n_contacts = n_aa + n_ac + n_ca
    else:
        count = len(ci)
        n_aa = np.zeros(count, np.int64)
        n_ac = np.zeros(count, np.int64)
        n_ca = np.zeros(count, np.int64)
        n_contacts = np.ones(count, np.int64)
    return ContactTable(i=ci, j=cj, dx=dx, dy=dy, fx=fx, fy=fy, f_n=f_n, f_t=f_t, n_aa=n_aa,
                        n_ac=n_ac, n_ca=n_ca, n_asperity_contacts=n_contacts,
                        sliding=sliding, overlap=overlap)


def virial_pressure(model, shapes, x, y, theta, box: float, ut=None, mu: float = 0.0,
                    kt_ratio: float = KT_RATIO) -> float:
    """``P = sum_pairs (r_j - r_i) . F_ij / (2 L**2)`` with ``F_ij`` the force on ``j``
    (arguments as ``contact_table``'s)."""
    tab = contact_table(model, shapes, x, y, theta, box, 0.0, ut, kt_ratio, mu)
    return float(np.sum(tab.dx * tab.fx + tab.dy * tab.fy) / (2.0 * box * box))
