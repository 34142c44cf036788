"""benchmarks/ga_cs_phi.py: the area definitions, and one tiny run end to end."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCHMARKS))
import ga_cs_phi  # noqa: E402

from fricjam.particles import GAGeometry, ga_disks, smooth_disks  # noqa: E402


@pytest.mark.parametrize("mu_eff", [1.0, 10.0])
@pytest.mark.parametrize("convention", ["similar", "same_count"])
def test_area_definitions_are_ordered(mu_eff, convention):
    """core < core + half asperities < union < outer disk, union < core + whole asperities:
    an asperity centred on the rim has more than half of its area outside the convex core,
    and neighbouring asperities do not overlap at these mu_eff."""
    disks = ga_disks(12, mu_eff, 16, GAGeometry(large_asperities=convention))
    sums = ga_cs_phi.area_sums(disks)
    assert sums["core"] < sums["core_half"] < sums["union"] < sums["outer"]
    assert sums["union"] < sums["core_full"]
    smooth = ga_cs_phi.area_sums(smooth_disks(12))
    assert len({round(v, 12) for v in smooth.values()}) == 1  # one area for smooth disks
    assert smooth["outer"] == pytest.approx(np.pi * 6 * (1 + 1.4**2))


def test_tiny_run_prints_both_tables():
    result = subprocess.run(
        [sys.executable, "ga_cs_phi.py", "--N", "12", "--packings", "2", "--mus", "10",
         "--Na", "16", "--conventions", "similar", "--workers", "1", "--no-record"],
        cwd=BENCHMARKS, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    out = result.stdout
    assert "| ga | similar | 16 | 10 | 1.45" in out  # the measured small-small cap
    assert "| cs | - | - | 1.45 |" in out and "| cs | - | - | 10 |" in out
    assert "| similar | 16 | 10 | cap (1.45) |" in out
    assert "Combinations that agree with the paper's +1%:" in out


def test_bad_arguments_name_the_option():
    result = subprocess.run([sys.executable, "ga_cs_phi.py", "--N", "4", "--no-record"],
                            cwd=BENCHMARKS, capture_output=True, text=True)
    assert result.returncode == 2
    assert "argument --N: must be >= 6, got 4" in result.stderr


def test_near_equal_caps_share_one_cs_point():
    caps = {"a": 1.44, "b": 1.452, "c": 1.575, "d": 1.58, "e": 0.99}
    shared = ga_cs_phi.cs_frictions(caps)
    assert shared["a"] == shared["b"] == 1.45
    assert shared["c"] == shared["d"] == 1.58
    assert shared["e"] == 0.99
