"""Periodic square box with optional Lees-Edwards shear, and candidate-pair lists.

Conventions: the box is ``[0, L) x [0, L)``. A Lees-Edwards offset ``delta`` (= shear
strain * L) shifts the periodic images above the box by ``+delta`` in x. The minimum image
of ``r_j - r_i`` is taken first in y (which fixes the image row and so the x shift), then
in x.

Candidate pairs are all ``i < j`` whose centres are closer than ``s_i + s_j + skin``. For
small systems they come from a plain double loop; above ``CELL_LIST_MIN_N`` particles from a
cell list. Both give the same set (tested), so the choice only changes speed.
"""

import math

import numpy as np

from ._numeric import jit, jit_inline

CELL_LIST_MIN_N = 128


@jit_inline
def _image(dx, dy, box, offset):
    """``(row, column)``: the box lengths the minimum image of ``(dx, dy)`` subtracts, first
    in y (which fixes the Lees-Edwards shift in x), then in x."""
    row = math.floor(dy / box + 0.5)
    return row, math.floor((dx - row * offset) / box + 0.5)


@jit_inline
def minimum_image(dx, dy, box, offset):
    """Return the minimum image ``(dx, dy)`` of a separation vector (scalars)."""
    row, column = _image(dx, dy, box, offset)
    return dx - row * offset - column * box, dy - row * box


@jit
def pair_images(x, y, box, offset, pi, pj):
    """The periodic image ``minimum_image`` picks for each pair ``(pi[p], pj[p])`` at these
    positions: ``images[p] = (row, column)``, the box lengths it subtracts in y and then in x
    (floats), shape ``(P, 2)``; ``pair_separation`` applies them."""
    images = np.empty((pi.shape[0], 2))
    for p in range(pi.shape[0]):
        i, j = pi[p], pj[p]
        images[p, 0], images[p, 1] = _image(x[j] - x[i], y[j] - y[i], box, offset)
    return images


@jit_inline
def pair_separation(x, y, i, j, images, p, box, offset):
    """``r_j - r_i`` in the periodic image ``images[p] = (row, column)`` of pair ``p``
    (``pair_images``): the arithmetic of ``minimum_image``, bit for bit, without its two
    divisions and floors. It is the minimum image as long as that has not changed since
    the images were taken, which holds for every pair that can overlap while no separation
    has changed by more than ``L/2 - s_i - s_j`` (the relaxation retakes them after each
    pair-list build and after wrapping the positions)."""
    row = images[p, 0]
    dy = y[j] - y[i] - row * box
    dx = x[j] - x[i] - row * offset - images[p, 1] * box
    return dx, dy


def minimum_image_array(dx, dy, box, offset):
    """``minimum_image`` of arrays of separations (numpy; the same formula, so the same image)."""
    row = np.floor(dy / box + 0.5)
    dy = dy - row * box
    dx = dx - row * offset
    dx = dx - np.floor(dx / box + 0.5) * box
    return dx, dy


@jit
def wrap_positions(x, y, box, offset):
    """Wrap positions into ``[0, L)`` in place, shifting x by the offset per y image."""
    for i in range(x.shape[0]):
        row = math.floor(y[i] / box)
        y[i] -= row * box
        x[i] -= row * offset
        x[i] -= math.floor(x[i] / box) * box
        if y[i] >= box:  # rounding of a tiny negative y
            y[i] -= box
            x[i] -= offset
            x[i] -= math.floor(x[i] / box) * box
        if x[i] >= box:
            x[i] -= box


@jit
def _append_pair(pi, pj, m, i, j):
    """Store pair ``m``, doubling the buffers when full."""
    if m == pi.shape[0]:
        pi2 = np.empty(2 * m, np.int64)
        pj2 = np.empty(2 * m, np.int64)
        pi2[:m] = pi
        pj2[:m] = pj
        pi, pj = pi2, pj2
    pi[m] = i
    pj[m] = j
    return pi, pj


@jit
def _pairs_all(x, y, s, box, offset, skin):
    n = x.shape[0]
    pi = np.empty(8 * n + 8, np.int64)
    pj = np.empty(8 * n + 8, np.int64)
    m = 0
    for i in range(n - 1):
        for j in range(i + 1, n):
            dx, dy = minimum_image(x[j] - x[i], y[j] - y[i], box, offset)
            cut = s[i] + s[j] + skin
            if dx * dx + dy * dy < cut * cut:
                pi, pj = _append_pair(pi, pj, m, i, j)
                m += 1
    return pi[:m].copy(), pj[:m].copy()


@jit
def _pairs_cells(x, y, s, box, offset, skin):
    n = x.shape[0]
    smax = 0.0
    for i in range(n):
        smax = max(smax, s[i])
    cutoff = 2.0 * smax + skin
    ncell = max(int(box / cutoff), 1)
    if ncell < 4:
        return _pairs_all(x, y, s, box, offset, skin)
    width = box / ncell
    # cells from wrapped copies: callers may pass positions that drifted out of the box
    xw = x.copy()
    yw = y.copy()
    wrap_positions(xw, yw, box, offset)
    head = -np.ones(ncell * ncell, np.int64)
    nxt = -np.ones(n, np.int64)
    for i in range(n):
        cx = min(int(xw[i] / width), ncell - 1)
        cy = min(int(yw[i] / width), ncell - 1)
        c = cy * ncell + cx
        nxt[i] = head[c]
        head[c] = i
    pi = np.empty(8 * n + 8, np.int64)
    pj = np.empty(8 * n + 8, np.int64)
    m = 0
    for i in range(n):
        cy = min(int(yw[i] / width), ncell - 1)
        for ddy in range(-1, 2):
            ry = cy + ddy
            shift = 0.0
            if ry < 0:
                ry += ncell
                shift = -offset
            elif ry >= ncell:
                ry -= ncell
                shift = offset
            # Images in a row across a sheared boundary sit at x_j + shift.
            lo = int(math.floor((xw[i] - shift - cutoff) / width))
            hi = int(math.floor((xw[i] - shift + cutoff) / width))
            if hi - lo + 1 >= ncell:
                lo, hi = 0, ncell - 1
            for col in range(lo, hi + 1):
                j = head[ry * ncell + col % ncell]
                while j >= 0:
                    if j > i:
                        dx, dy = minimum_image(xw[j] - xw[i], yw[j] - yw[i], box, offset)
                        cut = s[i] + s[j] + skin
                        if dx * dx + dy * dy < cut * cut:
                            pi, pj = _append_pair(pi, pj, m, i, j)
                            m += 1
                    j = nxt[j]
    # (i, j) order, as from the double loop: force sums then do not depend on the method
    order = np.argsort(pi[:m] * n + pj[:m])
    return pi[:m][order].copy(), pj[:m][order].copy()


@jit
def candidate_pairs(x, y, s, box, offset, skin):
    """Pairs ``(i, j)``, ``i < j``, with centre distance below ``s_i + s_j + skin``.

    Sorted by ``(i, j)``. Plain double loop below ``CELL_LIST_MIN_N`` particles, cell list
    above; positions may lie outside the box.
    """
    if x.shape[0] < CELL_LIST_MIN_N:
        return _pairs_all(x, y, s, box, offset, skin)
    return _pairs_cells(x, y, s, box, offset, skin)
