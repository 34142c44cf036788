"""Lees-Edwards boundaries in every model: energies are periodic in the offset, and a
sheared configuration's energy equals that of its explicit periodic images."""

import numpy as np
import pytest

from fricjam import geometry, particles
from fricjam.minimize import (
    History, Positions, System, evaluate, kernel_shapes_of, pair_neighbours, work_arrays,
)
from fricjam.models import MODEL_ID, ga

BOX = 1.0
N = 24


def _config(model, seed):
    rng = np.random.default_rng(seed)
    if model == "ga":
        p = particles.ga_disks(N, 0.1, 16)
    else:
        p = particles.smooth_disks(N)
    p = p.scaled(np.sqrt(1.05 * BOX**2 / np.sum(np.pi * p.outer_radius**2)))
    x, y = rng.uniform(0, BOX, N), rng.uniform(0, BOX, N)
    th = rng.uniform(-np.pi, np.pi, N)
    ut = rng.uniform(-1e-3, 1e-3, (N, N)) if model == "cs" else np.zeros((1, 1))
    return p, x, y, th, ut


def _energy(model, p, x, y, th, ut, offset):
    x, y = x.copy(), y.copy()
    geometry.wrap_positions(x, y, BOX, offset)
    neighbours = pair_neighbours(x, y, p.outer_radius, BOX, offset, 0.0)
    shapes = kernel_shapes_of(p)
    return evaluate(MODEL_ID[model], Positions(x, y, th.copy()), System(shapes, BOX, offset),
                    (neighbours.pi, neighbours.pj, neighbours.images),
                    History(ut.copy(), 1.0 / 3.0, 10.0),
                    work_arrays(N), False, ga.scratch_buffer(shapes.n_asperities))


@pytest.mark.parametrize("model", ["frictionless", "ga", "cs"])
@pytest.mark.parametrize("seed", range(3))
def test_energy_is_periodic_in_the_offset(model, seed):
    p, x, y, th, ut = _config(model, seed)
    for offset in (0.0, 0.137, 0.5, 0.93):
        e0 = _energy(model, p, x, y, th, ut, offset)
        assert e0 > 0
        for shift in (BOX, -BOX, 2 * BOX):
            assert _energy(model, p, x, y, th, ut, offset + shift) == \
                pytest.approx(e0, rel=1e-12)


@pytest.mark.parametrize("model", ["frictionless", "ga", "cs"])
def test_offset_changes_the_energy_and_matches_explicit_images(model):
    """Interactions across the top edge see the images shifted by the offset: the energy
    at offset d equals the energy of an unsheared 3-row stack of images, sheared by hand,
    counted for the middle row only."""
    p, x, y, th, ut = _config(model, 5)
    offset = 0.29
    e_sheared = _energy(model, p, x, y, th, ut, offset)
    assert e_sheared != pytest.approx(_energy(model, p, x, y, th, ut, 0.0), rel=1e-9)
    # brute force: pair energies of i in the box with every image of j in 3 x 3 cells
    # (the image in row r shifted by r * offset), each pair once
    total = 0.0
    for i in range(N):
        for j in range(i + 1, N):
            best = None
            for row in (-1, 0, 1):
                for col in (-1, 0, 1):
                    dx = x[j] + row * offset + col * BOX - x[i]
                    dy = y[j] + row * BOX - y[i]
                    if best is None or dx * dx + dy * dy < best[0]:
                        best = (dx * dx + dy * dy, row, col)
            _, row, col = best
            xs = np.array([x[i], x[j] + row * offset + col * BOX])
            ys = np.array([y[i], y[j] + row * BOX])
            total += _pair_energy(model, p, i, j, xs, ys, th, ut)
    assert e_sheared == pytest.approx(total, rel=1e-10)


def _pair_energy(model, p, i, j, xs, ys, th, ut):
    """Energy of disks i, j placed at (xs, ys) in a box so large no image interacts."""
    big = 100.0
    idx = np.array([i, j])
    sub_ut = np.array([[0.0, ut[i, j]], [0.0, 0.0]]) if model == "cs" else np.zeros((1, 1))
    shapes = kernel_shapes_of(p.select(idx))
    xs, ys = xs + big / 2, ys + big / 2
    neighbours = pair_neighbours(xs, ys, shapes.outer_radius, big, 0.0, 0.0)
    return evaluate(MODEL_ID[model], Positions(xs, ys, th[idx].copy()),
                    System(shapes, big, 0.0), (neighbours.pi, neighbours.pj, neighbours.images),
                    History(sub_ut, 1.0 / 3.0, 10.0),
                    work_arrays(2), False, ga.scratch_buffer(shapes.n_asperities))
