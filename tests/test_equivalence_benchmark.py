"""benchmarks/equivalence.py: the gate's verdict on constructed ensembles, its arm
options, and one tiny run end to end."""

import csv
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


def by_quantity(family):
    return {c.quantity: c for c in family}


def test_same_ensemble_passes():
    rows = ensemble(256, 1)
    family = by_quantity(equivalence.compare(rows, [dict(r) for r in rows]))
    assert equivalence.passes(family.values())
    assert family[equivalence.DISTRIBUTION].p == 1.0
    assert all(family[name].difference == 0.0 for name in equivalence.METRICS)
    assert family["phi"].verdict == "same"


def test_independent_draws_of_one_ensemble_pass():
    assert equivalence.passes(equivalence.compare(ensemble(256, 1), ensemble(256, 2)))


def test_the_gate_judges_at_the_study_resolution():
    """The speed-accuracy study's resolutions (0.005 in phi_J): a shift of 0.004 (4.5
    combined standard errors) differs; one of 0.002 (2.3) is within the resolution at 256
    packings an arm, and not resolved when phi_J is judged to 0.001."""
    assert not equivalence.passes(equivalence.compare(ensemble(256, 1),
                                                      ensemble(256, 2, 0.004)))
    small = by_quantity(equivalence.compare(ensemble(256, 1), ensemble(256, 2, 0.002)))
    assert small["phi"].resolution == 0.005 and small["phi"].verdict == "same"
    fine = by_quantity(equivalence.compare(ensemble(256, 1), ensemble(256, 2, 0.002),
                                           resolution={"phi": 0.001}))
    assert fine["phi"].verdict == "not resolved"
    assert equivalence.passes(fine.values())


def test_lost_packings_are_gated_as_a_share():
    """20 unstable packings of 256 against none differ; 2 do not."""
    assert not equivalence.passes(equivalence.compare(ensemble(256, 1),
                                                      ensemble(256, 2, unstable=20)))
    few = by_quantity(equivalence.compare(ensemble(256, 1), ensemble(256, 2, unstable=2)))
    assert few[equivalence.LOST].difference == pytest.approx(2 / 256)
    assert few[equivalence.LOST].verdict != "differs"


def test_failed_packings_are_excluded_from_means_and_counted_lost():
    """Not converging is a lost packing; the means are over ok packings."""
    rows = ensemble(100, 3, unstable=5)
    broken = [dict(r) for r in rows]
    for r in broken[5:15]:
        r.update(status="not_converged", phi=0.5, stable=False)
    family = by_quantity(equivalence.compare(rows, broken))
    assert family["phi"].mean_b == pytest.approx(np.mean([r["phi"] for r in rows
                                                          if r["k"] not in range(5, 15)]))
    lost = family[equivalence.LOST]
    assert (lost.mean_a, lost.mean_b) == (0.05, 0.15)


def test_previous_ok_subset_drops_what_the_previous_engine_lost():
    """A candidate that also converges packings the previous engine lost (here with a
    different phi) is compared on the previous engine's ok packings only."""
    previous = ensemble(200, 4)
    candidate = [dict(r) for r in previous]
    for r in previous[:40]:
        r.update(status="not_converged")
    for r in candidate[:40]:
        r.update(phi=0.80)
    assert not equivalence.passes(equivalence.compare(previous, candidate))
    family = by_quantity(equivalence.compare(previous, candidate, "previous-ok"))
    assert equivalence.passes(family.values()) and family["phi"].difference == 0.0
    assert family[equivalence.LOST].n_a == 160


def test_quantities_no_arm_has_are_left_out():
    """Frictionless rows have no mobilization: no comparison of it, and the family can
    still be ``same``."""
    a = [dict(r, high_xi_share=float("nan")) for r in ensemble(2000, 7)]
    b = [dict(r, high_xi_share=float("nan")) for r in ensemble(2000, 8)]
    family = equivalence.compare(a, b)
    assert "high_xi_share" not in by_quantity(family)
    assert equivalence.statistics.overall(family) == "same"


def test_high_mobilization_share_is_gated():
    a = ensemble(128, 6)
    b = [dict(r, high_xi_share=r["high_xi_share"] + 0.02) for r in a]
    family = by_quantity(equivalence.compare(a, b))
    assert family["high_xi_share"].verdict == "differs"
    assert not equivalence.passes(family.values())


def test_resolution_overrides_are_checked():
    assert equivalence.resolution_overrides(["phi=0.001"]) == {"phi": 0.001}
    with pytest.raises(SystemExit, match="phii"):
        equivalence.resolution_overrides(["phii=0.001"])
    with pytest.raises(SystemExit, match="positive"):
        equivalence.resolution_overrides(["phi=0"])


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
    assert "identical phi_J seed by seed: 2 of 2; verdict: " in result.stdout
    assert "| phi distribution |" in result.stdout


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
    # the same overrides on the other side: an earlier candidate as a later previous engine
    assert equivalence.stored_rows("candidate x=1", "cs", 48, 1.0, 0)[3]["arm"] == "candidate x=1"
    assert equivalence.stored_rows("candidate x=2", "cs", 48, 1.0, 0) == {}


def _append_one(args):
    """Worker of the concurrency test: append one row to the rows file ``path``."""
    path, k = args
    sys.path.insert(0, str(BENCHMARKS))
    import equivalence as bench

    bench.ROWS = Path(path)
    bench._append_rows([{"arm": "a", "model": "cs", "N": 48, "Na": 0, "mu": 1.0, "k": k,
                         "status": "ok", "phi": 0.7}])


def test_runs_appending_at_once_keep_every_row(tmp_path):
    """Processes adding rows to one file at the same time (two benchmark runs) lose none:
    the rewrite is locked and atomic."""
    from concurrent.futures import ProcessPoolExecutor

    rows = tmp_path / "rows.csv"
    with ProcessPoolExecutor(4) as pool:
        list(pool.map(_append_one, [(str(rows), k) for k in range(40)]))
    assert sorted(int(r["k"]) for r in csv.DictReader(rows.open())) == list(range(40))
