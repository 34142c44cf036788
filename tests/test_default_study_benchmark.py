"""benchmarks/default_study.py: the record of a default-study run (its times, jobs and the
quench CPU per model), read from a clone's files."""

import sys
from pathlib import Path

import numpy as np
import xarray as xr

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCHMARKS))
import default_study  # noqa: E402


def test_the_jobs_are_the_last_steps_line_of_the_latest_log(tmp_path):
    assert default_study.jobs_done(tmp_path) is None
    log = tmp_path / ".snakemake" / "log"
    log.mkdir(parents=True)
    (log / "2026-12-01T100000.000000.snakemake.log").write_text("1 of 4 steps (25%) done\n")
    (log / "2026-12-02T100000.000000.snakemake.log").write_text(
        "Job stats: ...\n3 of 239 steps (1%) done\n239 of 239 steps (100%) done\n")
    assert default_study.jobs_done(tmp_path) == 239


def test_the_quench_cpu_is_summed_per_model_over_the_packing_files(tmp_path):
    for model, name, seconds in (("ga", "a", [1.0, 2.5]), ("ga", "b", [4.0]),
                                 ("cs", "c", [0.5, 0.25, 0.25])):
        folder = tmp_path / "results" / "packings" / model / "N12_Na16_mu1"
        folder.mkdir(parents=True, exist_ok=True)
        xr.Dataset({"cpu_time_s": ("packing", np.array(seconds))},
                   attrs={"model": model}).to_netcdf(folder / f"seed_{name}.nc")
    pattern = str(tmp_path / "results" / "packings" / "*" / "*" / "*.nc")
    assert default_study.quench_cpu(pattern) == {"ga": (3, 7.5), "cs": (3, 1.0)}


def test_the_summary_says_the_times_jobs_and_quench_share():
    text = default_study.summary("4d71f34", 2, 2132.0, 4008.0, 239,
                                 {"ga": (680, 2272.4), "cs": (228, 974.0)}, "Cold cache.")
    assert text.startswith("Default study of commit 4d71f34, `snakemake --cores 2 ")
    assert "Cold cache." in text
    assert "35 min 32 s wall, 66.8 CPU-minutes" in text
    assert "239 jobs" in text
    assert "3246 s, 81% of the CPU time: cs 974 s for 228, ga 2272 s for 680." in text


def test_the_summary_names_the_dearest_points_and_their_share():
    points = {f"ga N48 Na32 mu{m:g}": (n, t) for m, n, t in
              ((1e-4, 8, 268.0), (1e-3, 32, 192.0), (0.1, 32, 30.0))}
    points.update({"cs N48 Na0 mu10": (36, 162.0), "frictionless N48 Na0 mu0": (56, 10.0)})
    models = {"ga": (72, 490.0), "cs": (36, 162.0), "frictionless": (56, 10.0)}
    text = default_study.summary("abc", 2, 60.0, 720.0, 10, models, "", points)
    assert ("Dearest points (quench CPU): ga N48 Na32 mu0.0001 268 s for 8 (33.5 s a packing); "
            "ga N48 Na32 mu0.001 192 s for 32 (6.0 s a packing); cs N48 Na0 mu10 162 s for 36 "
            "(4.5 s a packing); ga N48 Na32 mu0.1 30 s for 32 (0.9 s a packing); together "
            "98% of the quench CPU.") in text


def test_point_name_reads_the_file_s_point():
    ds = xr.Dataset(attrs={"model": "ga", "N": 48, "Na": 32, "mu": 1e-4})
    assert default_study.point_name(ds) == "ga N48 Na32 mu0.0001"
