"""benchmarks/equivalence.py: the gate's verdict on constructed ensembles, its arm
options, and one tiny run end to end."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCHMARKS))
import equivalence  # noqa: E402


def ensemble(count, seed, phi_shift=0.0, unstable=0):
    """Rows of ``count`` packings drawn like a GA point, ``unstable`` of them unstable."""
    g = np.random.default_rng(seed)
    return [{"status": "ok", "phi": 0.826 + phi_shift + 0.01 * g.standard_normal(),
             "z_pp": 3.88 + 0.07 * g.standard_normal(), "nu": 1.0 + 0.003 * g.random(),
             "rattler_share": 0.05 + 0.03 * g.random(), "stable": k >= unstable}
            for k in range(count)]


def test_same_ensemble_passes():
    rows = ensemble(256, 1)
    out, ks, stable, passed = equivalence.compare(rows, [dict(r) for r in rows])
    assert passed and ks.pvalue == 1.0 and stable == (1.0, 1.0)
    assert all(out[name][4] == 0.0 for name in equivalence.METRICS)


def test_independent_draws_of_one_ensemble_pass():
    assert equivalence.compare(ensemble(256, 1), ensemble(256, 2))[3]


def test_shifted_phi_fails():
    """A shift of 0.002 in phi_J (3 combined standard errors) fails the gate."""
    out, _, _, passed = equivalence.compare(ensemble(256, 1), ensemble(256, 2, 0.002))
    assert not passed and out["phi"][2] - out["phi"][0] > 0.001


def test_stable_share_two_percent_apart_fails():
    assert not equivalence.compare(ensemble(256, 1), ensemble(256, 2, unstable=6))[3]


def test_failed_packings_are_excluded_from_means_but_count_in_the_stable_share():
    rows = ensemble(100, 3)
    broken = [dict(r) for r in rows]
    for r in broken[:10]:
        r.update(status="not_converged", phi=0.5, stable=False)
    out, _, stable, _ = equivalence.compare(rows, broken)
    assert out["phi"][2] == pytest.approx(np.mean([r["phi"] for r in rows[10:]]))
    assert stable == (1.0, 0.9)


def test_arm_overrides_are_typed_and_checked():
    assert equivalence.overrides(["asperity_skin=0", "max_steps=10"]) == {
        "asperity_skin": 0.0, "max_steps": 10}
    with pytest.raises(SystemExit, match="dphii"):
        equivalence.overrides(["dphii=1e-4"])
    with pytest.raises(ValueError, match="asperity_skin"):
        equivalence.overrides(["asperity_skin=-1"])


@pytest.mark.slow
def test_tiny_run_prints_the_table(tmp_path):
    result = subprocess.run(
        [sys.executable, str(BENCHMARKS / "equivalence.py"), "--points", "frictionless:0",
         "--N", "12", "--packings", "2", "--workers", "1", "--no-record"],
        capture_output=True, text=True, timeout=600, cwd=BENCHMARKS)
    assert result.returncode == 0, result.stderr
    assert "identical phi_J seed by seed: 2 of 2; gate:" in result.stdout
