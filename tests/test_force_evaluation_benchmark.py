"""benchmarks/force_evaluation.py: its states are what it says, and each floor computes
the energy of the kernel it is the floor of (else its table compares unlike things)."""

import sys
from pathlib import Path

import numpy as np
import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCHMARKS))
import force_evaluation  # noqa: E402


@pytest.fixture(scope="module")
def states(tmp_path_factory):
    path = tmp_path_factory.mktemp("states") / "states.npz"
    force_evaluation.make_states(path, [48])
    return np.load(path)


def test_the_ga_state_is_jammed_just_above_onset(states):
    from fricjam.io import PackingState
    from fricjam.observables import forces

    for model, mu, na in force_evaluation.models():
        if model == "ga":
            p = force_evaluation._particles(model, mu, na, 48, states)
            x, y, th = force_evaluation._state(model, mu, na, 48, states)
            state = PackingState(model=model, mu=mu, box_length=1.0, x=x, y=y, theta=th,
                                 outer_radius=p.outer_radius, rim_radius=p.rim_radius,
                                 asperity_radius=p.asperity_radius,
                                 n_asperities=p.n_asperities, ut=None,
                                 core_radius=p.core_radius)
            per_particle = forces(model, state).energy / 48
            assert (force_evaluation.GA_JAMMED < per_particle
                    < 100 * force_evaluation.GA_JAMMED)
            assert p.outer_radius[0] > float(states["scale48"])


@pytest.mark.parametrize("model, mu, na", force_evaluation.models())
def test_floor_has_the_kernels_energy_and_counts_make_sense(states, model, mu, na):
    """``kernel_and_floor`` stops when the energies differ; the counts are those of a
    packing: every disk has a neighbour, some pairs overlap and some do not."""
    evaluation, floor, visited, overlapping = force_evaluation.kernel_and_floor(
        model, mu, na, 48, states, repeats=1)
    assert evaluation > 0 and floor > 0
    assert 0 < overlapping < visited


def test_the_floor_check_catches_other_arithmetic():
    with pytest.raises(SystemExit, match="not the same arithmetic"):
        force_evaluation._same_energy("cs", 48, 1.0, 1.0 + 1e-6)
