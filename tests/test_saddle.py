"""The saddle escape after the quench (fricjam.saddle, stages.pack.make_packing;
docs/model.md#saddle-escape)."""

import numpy as np
import pytest

from fricjam import io, saddle
from fricjam.protocol import QuenchParameters
from fricjam.stages.pack import make_packing
from fricjam.stages.validate import validate_packings

# The point of the saddles: GA at N 48, Na 16, mu_eff 10, seed 0 (64 packings). Which of its
# packings has an onset saddle depends on rounding (the machine's libraries as much as the
# engine), and saddles are rare: 2 of the 64 on one machine, none of them on another (and
# none in 64 at mu_eff 3.16 or 32 at N 96 there). The tests take the first saddle and the
# first stable packing among the first SEARCHED packings with the escape off; the tests
# that need a saddle skip, and say so, on a machine where none of them is one.
POINT = dict(n=48, mu=10.0, na=16, seed=0, count=64)
SEARCHED = 16


def _packing(escapes, n, mu, na, seed, count, k):
    stream = np.random.SeedSequence(seed).spawn(count)[k]
    return make_packing("ga", n, mu, na, np.random.default_rng(stream),
                        QuenchParameters(saddle_escapes=escapes))


def _state(p):
    return io.PackingState.of_packing(p)


@pytest.fixture(scope="module")
def onset():
    """``{deficit: (k, packing)}``: the first saddle (deficit 1) and the first stable
    packing (deficit 0) among the first ``SEARCHED`` packings of the point, escape off."""
    found = {}
    for k in range(SEARCHED):
        p = _packing(0, **POINT, k=k)
        deficit = saddle.stability_deficit("ga", _state(p))[0] if p.status == "ok" else -1
        if deficit in (0, 1):
            found.setdefault(deficit, (k, p))
        if len(found) == 2:
            break
    assert 0 in found, f"no stable packing among the first {SEARCHED} of {POINT}"
    return found


@pytest.fixture(scope="module")
def onset_saddle(onset):
    if 1 not in onset:
        pytest.skip(f"no onset saddle among the first {SEARCHED} packings of {POINT} on this "
                    "machine (rounding decides which packings are saddles)")
    return onset[1][1]


def test_the_deficit_is_the_stability_stages_verdict(onset):
    """``stability_deficit`` > 0 exactly where ``fricjam validate`` finds a packing unstable
    (a stable packing of the point, and its saddle where there is one)."""
    for _, p in onset.values():
        ds = io.build_dataset([p], {"model": "ga", "Na": 16, "mu": 10.0, "seed": 0},
                              params=QuenchParameters())
        verdict = int(validate_packings(ds)["mechanically_stable"].values[0])
        assert (saddle.stability_deficit("ga", _state(p))[0] > 0) == (verdict == 0)


def test_the_quench_escapes_the_saddle_at_the_same_density(onset_saddle, onset):
    """With the escape: the same phi_J, the energy in the onset window, every mode of the
    stability count, and the disks that carried the soft mode now rattlers."""
    escaped = _packing(4, **POINT, k=onset[1][0])
    assert escaped.status == "ok"
    assert escaped.phi == onset_saddle.phi
    assert escaped.extra["n_saddle_escapes"] >= 1
    params = QuenchParameters()
    assert params.vtol < escaped.energy / 48 < params.window * params.vtol
    deficit, _, _, rattler, _ = saddle.stability_deficit("ga", _state(escaped))
    before = saddle.stability_deficit("ga", _state(onset_saddle))[3]
    assert deficit == 0
    assert rattler.sum() > before.sum()


def test_a_stable_packing_is_left_as_it_is(onset):
    k, a = onset[0]
    b = _packing(4, **POINT, k=k)
    assert b.extra["n_saddle_escapes"] == 0
    for name in ("x", "y", "theta"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


def test_a_kick_that_unjams_the_state_is_undone(onset_saddle):
    state = _state(onset_saddle)
    state.x, state.y, state.theta = (a.copy() for a in (state.x, state.y, state.theta))
    before = state.x.copy(), state.y.copy(), state.theta.copy()

    def relax(x, y, theta):
        x += 0.01  # anything; the state is judged unjammed
        return 0.0, 0

    escapes = saddle.escape_saddles("ga", state, 4, relax, lambda energy, outcome: False)
    assert escapes == 1
    for now, then in zip((state.x, state.y, state.theta), before):
        np.testing.assert_array_equal(now, then)


def test_softest_escape_mode_skips_translations_and_free_rotations():
    """Three disks, columns: a translation, a free rotation of disk 1, then a mode of disk
    2: the third is chosen; with the last column gone, none."""
    n = 3
    translation = np.zeros(3 * n)
    translation[0::3] = 1 / np.sqrt(n)
    rotation = np.zeros(3 * n)
    rotation[3 * 1 + 2] = 1.0
    local = np.zeros(3 * n)
    local[3 * 2] = 1.0
    vectors = np.column_stack([translation, rotation, local])
    free = np.array([False, True, False])
    chosen = saddle.softest_escape_mode(np.array([-1e-13, 0.0, 1e-13]), vectors, 3, free)
    np.testing.assert_array_equal(chosen, local)
    assert saddle.softest_escape_mode(np.zeros(2), vectors[:, :2], 3, free) is None


def test_saddle_escapes_must_be_a_count():
    with pytest.raises(ValueError, match="saddle_escapes"):
        QuenchParameters(saddle_escapes=-1).validate()
