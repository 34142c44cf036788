"""The bisection's expansion (``QuenchParameters.expand``): a reference replay of the search
from the energies of a quench's trace, and the broken brackets of CS creep it re-brackets."""

import math

import numpy as np

from fricjam.protocol import QuenchParameters, quench


def replay(trace, params):
    """The densities the bisection (module docstring of ``fricjam.protocol``) visits, given
    the relaxed energies ``trace[:, 1]`` (``V/N``) of a default-start quench, written out
    step by step; the indices of the relaxations after which it expanded ``dphi``; and the
    ``dphi`` of each step."""
    dphi0, vtol = params.dphi, params.vtol
    k = round(trace[0, 0] / dphi0)
    phi, dphi, direction, halved, top = k * dphi0, dphi0, 1, False, math.inf
    visited, expanded, steps = [phi], [], []
    for m, per_particle in enumerate(trace[:-1, 1]):
        if per_particle < vtol:  # empty: compress
            if params.expand > 1 and halved and phi >= top - 0.25 * dphi:
                dphi = min(dphi * params.expand, dphi0)
                expanded.append(m)
            if direction < 0:
                dphi, direction = 0.5 * dphi, 1
            if halved:
                phi = phi + dphi
            else:
                k += 1
                phi = k * dphi0
        else:  # jammed: decompress
            halved, top = True, phi
            if direction > 0:
                dphi, direction = 0.5 * dphi, -1
            phi = phi - dphi
        visited.append(phi)
        steps.append(dphi)
    return np.array(visited), expanded, steps


def traced(seed, **changes):
    """A CS quench at mu = 10 with single steps (``replay`` has no approach) and ``changes``,
    its trace and parameters."""
    params = QuenchParameters(**{"approach": 1, **changes})
    trace = np.zeros((params.max_minimizations, 3))
    packing = quench("cs", 16, 10.0, 0, np.random.default_rng(seed), params, trace=trace)
    return packing, trace[:packing.n_minimizations], params


def test_expansion_re_brackets_an_onset_that_creep_moved():
    """CS at mu = 10: the first seed whose search comes back empty at a density it was
    jammed at. Without expansion the search crawls on by its halved step (every step from
    there the same); with it, the step doubles from that relaxation on, up to the first
    dphi, and the search ends in fewer relaxations. Both quenches visit exactly the
    densities of the reference replay."""
    for seed in range(16):
        crawl, crawl_trace, off = traced(seed, expand=1.0)
        _, expanded, _ = replay(crawl_trace, QuenchParameters(approach=1, expand=2.0))
        np.testing.assert_array_equal(replay(crawl_trace, off)[0], crawl_trace[:, 0])
        if expanded:
            break
    else:
        raise AssertionError("no CS quench of seeds 0-15 broke its bracket: choose others")
    packing, trace, on = traced(seed, expand=2.0)
    visited, expanded, steps = replay(trace, on)
    np.testing.assert_array_equal(visited, trace[:, 0])
    first = expanded[0]
    np.testing.assert_array_equal(trace[:first + 1], crawl_trace[:first + 1])  # same path
    assert steps[first] == min(2 * steps[first - 1], on.dphi)
    assert replay(crawl_trace, off)[2][first] == steps[first - 1]  # the crawl keeps its step
    assert packing.n_minimizations < crawl.n_minimizations
