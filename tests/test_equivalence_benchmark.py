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
    xi = np.random.default_rng([seed, 1]).random(count)
    return [{"k": k, "status": "ok", "phi": 0.826 + phi_shift + 0.01 * g.standard_normal(),
             "z_pp": 3.88 + 0.07 * g.standard_normal(), "nu": 1.0 + 0.003 * g.random(),
             "rattler_share": 0.05 + 0.03 * g.random(), "high_xi_share": 0.1 * xi[k],
             "stable": k >= unstable}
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


def test_failed_packings_are_excluded_from_means_and_from_the_stable_share():
    """Not converging is reported by the statuses; the stable share is over ok packings."""
    rows = ensemble(100, 3, unstable=5)
    broken = [dict(r) for r in rows]
    for r in broken[5:15]:
        r.update(status="not_converged", phi=0.5, stable=False)
    out, _, stable, _ = equivalence.compare(rows, broken)
    assert out["phi"][2] == pytest.approx(np.mean([r["phi"] for r in rows
                                                   if r["k"] not in range(5, 15)]))
    assert stable == (0.95, 85 / 90)


def test_previous_ok_subset_drops_what_the_previous_engine_lost():
    """A candidate that also converges packings the previous engine lost (here with a
    different phi) is compared on the previous engine's ok packings only."""
    previous = ensemble(200, 4)
    candidate = [dict(r) for r in previous]
    for r in previous[:40]:
        r.update(status="not_converged")
    for r in candidate[:40]:
        r.update(phi=0.80)
    assert not equivalence.compare(previous, candidate)[3]
    out, _, stable, passed = equivalence.compare(previous, candidate, "previous-ok")
    assert passed and out["phi"][4] == 0.0 and stable == (1.0, 1.0)
    for r in candidate[40:43]:
        r.update(status="not_converged")
    assert equivalence.compare(previous, candidate, "previous-ok")[2] == (1.0, 1.0)


def test_phi_shift_bound_can_be_turned_off():
    """A 0.0015 shift is under 2 combined standard errors at these widths: only the
    absolute bound fails it."""
    a, b = ensemble(64, 5), ensemble(64, 5, 0.0015)
    assert not equivalence.compare(a, b)[3]
    assert equivalence.compare(a, b, max_phi_shift=0.0)[3]


def test_high_mobilization_share_is_gated():
    a = ensemble(128, 6)
    b = [dict(r, high_xi_share=r["high_xi_share"] + 0.02) for r in a]
    out, _, _, passed = equivalence.compare(a, b)
    assert not passed and out["high_xi_share"][4] > 2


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


def test_rows_are_stored_and_reused_typed(tmp_path, monkeypatch):
    """Rows written by one run come back, typed, for the same arm and point only; an older
    file with fewer columns keeps its rows when newer columns arrive."""
    rows = tmp_path / "rows.csv"
    rows.write_text("commit,arm,model,mu,k,status,phi\nabc,old,cs,1.0,0,ok,0.7\n")
    monkeypatch.setattr(equivalence, "ROWS", rows)
    monkeypatch.setattr("_common.commit", lambda: "def")
    row = {"arm": "previous x=1", "model": "cs", "N": 48, "Na": 0, "mu": 1.0, "k": 3,
           "status": "ok", "phi": 0.76, "z_pp": 4.1, "nu": float("nan"),
           "rattler_share": 0.1, "high_xi_share": 0.2, "max_xi": 1.0, "stable": True,
           "cpu": 2.5, "evaluations": 1000}
    equivalence._append_rows([row])
    assert rows.read_text().count("\n") == 3
    back = equivalence.stored_rows("previous x=1", "cs", 48, 1.0, 0)
    assert list(back) == [3]
    got = back[3]
    assert np.isnan(got.pop("nu")) and np.isnan(row.pop("nu"))
    assert got == row
    assert equivalence.stored_rows("previous x=1", "cs", 96, 1.0, 0) == {}
    assert equivalence.stored_rows("candidate", "cs", 48, 1.0, 0) == {}
