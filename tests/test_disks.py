"""Frictionless disks kernel (models/disks.py); their relaxation: tests/test_minimize.py."""

import functools

import numpy as np
import pytest

import reference as ref
from fricjam import geometry, particles
from fricjam.models import disks

BOX = 1.0
N = 12


@functools.lru_cache(maxsize=None)
def dense(offset, seed, n=N, phi_outer=1.1):
    """Random bidisperse disks at outer packing fraction 1.1 (many overlaps)."""
    g = np.random.default_rng([seed, 11])
    p = particles.smooth_disks(n)
    s = p.outer_radius * np.sqrt(phi_outer * BOX**2 / np.sum(p.area))
    assert 2 * s.max() < 0.5 * BOX  # the minimum image is exact
    x = g.uniform(0.0, BOX, n)
    y = g.uniform(0.0, BOX, n)
    pi, pj = geometry.candidate_pairs(x, y, s, BOX, offset, 0.1 * s.min())
    return x, y, s, pi, pj


def forces(x, y, s, offset, pi, pj):
    n = len(x)
    fx, fy, fu = np.zeros(n), np.ones(n), np.ones(n)  # fu must be overwritten with zeros
    e = disks.energy_forces(x, y, s, BOX, offset, pi, pj,
                            geometry.pair_images(x, y, BOX, offset, pi, pj), fx, fy, fu)
    return e, fx, fy, fu


CASES = [(0.0, 1), (0.0, 2), (0.29, 3), (-0.41, 4)]


@pytest.mark.parametrize("offset,seed", CASES)
def test_energy_matches_reference(offset, seed):
    """Energy = sum 1/(2 sigma^2)(sigma - r)^2 over overlapping pairs (brute-force images)."""
    x, y, s, pi, pj = dense(offset, seed)
    e = forces(x, y, s, offset, pi, pj)[0]
    assert e > 0
    assert e == pytest.approx(ref.disks_energy(x, y, s, BOX, offset), rel=1e-12)


@pytest.mark.parametrize("offset,seed", CASES)
def test_forces_are_minus_gradient(offset, seed):
    """Forces = -central FD of the reference energy; no rotational force."""
    x, y, s, pi, pj = dense(offset, seed)
    _, fx, fy, fu = forces(x, y, s, offset, pi, pj)
    assert np.all(fu == 0.0)
    scale = max(np.max(np.abs(fx)), np.max(np.abs(fy)))
    for comp, got in ((0, fx), (1, fy)):
        fd = np.zeros(N)
        for p in range(N):
            h = 1e-7 * s[p]
            vals = []
            for sign in (1, -1):
                xx, yy = x.copy(), y.copy()
                (xx if comp == 0 else yy)[p] += sign * h
                vals.append(ref.disks_energy(xx, yy, s, BOX, offset))
            fd[p] = -(vals[0] - vals[1]) / (2 * h)
        np.testing.assert_allclose(got, fd, rtol=0, atol=1e-6 * scale)


@pytest.mark.parametrize("offset,seed", CASES)
def test_newton_third_law(offset, seed):
    """Pair forces are equal and opposite: the forces sum to zero."""
    x, y, s, pi, pj = dense(offset, seed)
    _, fx, fy, _ = forces(x, y, s, offset, pi, pj)
    assert abs(np.sum(fx)) < 1e-13 * np.sum(np.abs(fx))
    assert abs(np.sum(fy)) < 1e-13 * np.sum(np.abs(fy))


@pytest.mark.parametrize("offset,seed", CASES)
def test_forces_are_central(offset, seed):
    """Every pair force is along the line of centres and repulsive."""
    x, y, s, pi, pj = dense(offset, seed)
    ci, cj, fxj, fyj, overlap = disks.contact_table(x, y, s, BOX, offset, pi, pj)
    assert len(ci) > 5
    for k, (i, j) in enumerate(zip(ci, cj)):
        dx, dy = geometry.minimum_image(x[j] - x[i], y[j] - y[i], BOX, offset)
        r = np.hypot(dx, dy)
        sig = s[i] + s[j]
        assert fxj[k] * dy - fyj[k] * dx == pytest.approx(0.0, abs=1e-15)
        assert fxj[k] * dx + fyj[k] * dy > 0  # pushes j away from i
        assert np.hypot(fxj[k], fyj[k]) == pytest.approx((sig - r) / sig**2, rel=1e-12)
        assert overlap[k] == pytest.approx((sig - r) / sig, rel=1e-12)


def _hessian_fd(x, y, s, offset, pi, pj):
    h_fd = np.zeros((2 * N, 2 * N))
    for p in range(N):
        h = 1e-7 * s[p]
        for comp in range(2):
            cols = []
            for sign in (1, -1):
                xx, yy = x.copy(), y.copy()
                (xx if comp == 0 else yy)[p] += sign * h
                _, fx, fy, _ = forces(xx, yy, s, offset, pi, pj)
                cols.append(np.column_stack([fx, fy]).ravel())
            h_fd[:, 2 * p + comp] = -(cols[0] - cols[1]) / (2 * h)
    return h_fd


@pytest.mark.parametrize("offset,seed", CASES)
def test_hessian_matches_fd(offset, seed):
    """Analytic Hessian = FD of forces; symmetric; uniform translations are zero modes."""
    x, y, s, pi, pj = dense(offset, seed)
    hess = disks.hessian(x, y, s, BOX, offset, pi, pj, np.arange(N))
    scale = np.max(np.abs(hess))
    np.testing.assert_allclose(hess, hess.T, rtol=0, atol=1e-13 * scale)
    np.testing.assert_allclose(hess, _hessian_fd(x, y, s, offset, pi, pj), rtol=0,
                               atol=1e-6 * scale)
    for comp in (0, 1):
        t = np.zeros(2 * N)
        t[comp::2] = 1.0
        assert np.max(np.abs(hess @ t)) < 1e-12 * scale * N
