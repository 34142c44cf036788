"""Capped relaxations (``QuenchParameters.capped_relaxations``): a relaxation that reaches
``max_steps`` counts as jammed, up to that many per packing; packings none of whose
relaxations reach the cap are the same bit for bit whatever the setting."""

import numpy as np
import pytest

from fricjam.protocol import QuenchParameters, quench


def make(model, mu, seed, n=12, **kwargs):
    params = QuenchParameters(**kwargs)
    trace = np.zeros((params.max_minimizations, 4))
    packing = quench(model, n, mu, 16, np.random.default_rng(seed), params, trace=trace)
    return packing, trace[:packing.n_minimizations]


@pytest.mark.parametrize("model,mu", [("frictionless", 0.0), ("ga", 1.0), ("cs", 0.5)])
def test_packings_that_never_reach_the_cap_are_unchanged(model, mu):
    for seed in range(2):
        before, _ = make(model, mu, seed, capped_relaxations=0)
        after, _ = make(model, mu, seed, capped_relaxations=3)
        assert before.status == after.status == "ok"
        assert before.extra["n_capped_relaxations"] == after.extra["n_capped_relaxations"] == 0
        for name in ("x", "y", "theta"):
            np.testing.assert_array_equal(getattr(before, name), getattr(after, name))
        assert (before.phi, before.n_force_evaluations) == (after.phi, after.n_force_evaluations)


def test_a_capped_relaxation_counts_as_jammed():
    """CS, N = 12, steps capped at 3000 (seeds 1 and 2 of ``default_rng``): the first
    capped relaxation ends the packing under the previous engine; with room for more,
    each capped state is left for a looser one (the next relaxation is at a lower
    density), none is accepted, and the packing ends ok at the stopping criterion."""
    for seed in (1, 2):
        stopped, trace = make("cs", 0.5, seed, max_steps=3000, capped_relaxations=0)
        assert stopped.status == "not_converged"
        assert stopped.extra["n_capped_relaxations"] == 1
        assert np.flatnonzero(trace[:, 3]).tolist() == [len(trace) - 1]
        assert trace[-1, 2] >= 3000
        packing, trace = make("cs", 0.5, seed, max_steps=3000, capped_relaxations=100)
        assert packing.status == "ok"
        count = packing.extra["n_capped_relaxations"]
        assert 1 <= count <= 100
        capped = np.flatnonzero(trace[:, 3])
        assert len(capped) == count and np.all(trace[capped, 2] >= 3000)
        assert 1e-14 < packing.energy / 12 < 1.01e-14 and packing.mean_overlap < 1e-7
        later = capped[capped + 1 < len(trace)]
        assert np.all(trace[later + 1, 0] < trace[later, 0])


def test_the_capped_relaxation_beyond_the_allowance_ends_the_packing():
    packing, _ = make("cs", 0.5, 1, max_steps=300, capped_relaxations=2)
    assert packing.status == "not_converged"
    assert packing.extra["n_capped_relaxations"] == 3


@pytest.mark.parametrize("value", [-1, 1.5, "2"])
def test_bad_capped_relaxations_names_the_key(value):
    with pytest.raises(ValueError, match="capped_relaxations"):
        QuenchParameters(capped_relaxations=value).validate()
