"""benchmarks/compare_results.py: two result trees are the same study up to timings and
history, and any other difference is named."""

import sys
from pathlib import Path

import numpy as np
import xarray as xr

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCHMARKS))
import compare_results  # noqa: E402


def tree(root, wall=1.0, phi=0.84, history="run 1", extra=False):
    base = root / "results" / "packings"
    base.mkdir(parents=True)
    ds = xr.Dataset({"phi": (("packing",), np.array([phi, np.nan])),
                     "wall_time_s": (("packing",), np.array([wall, wall]))},
                    attrs={"model": "ga", "history": history})
    ds.to_netcdf(base / "seed0.nc")
    (root / "results" / "claims.csv").write_text("claim,verdict\nz,agrees\n")
    if extra:
        (root / "results" / "more.csv").write_text("x\n")
    return root


def test_timings_and_history_are_left_out(tmp_path):
    a = tree(tmp_path / "a")
    b = tree(tmp_path / "b", wall=2.0, history="run 2")
    lines, same = compare_results.compare_trees(a, b)
    assert lines == [] and same == 2
    assert compare_results.main([str(a), str(b)]) == 0


def test_other_differences_are_named(tmp_path):
    a = tree(tmp_path / "a")
    b = tree(tmp_path / "b", phi=0.85, extra=True)
    lines, same = compare_results.compare_trees(a, b)
    assert same == 1
    assert any(line.endswith("more.csv") and line.startswith("only in") for line in lines)
    assert "packings/seed0.nc: values of phi" in lines
    assert compare_results.main([str(a), str(b)]) == 1
