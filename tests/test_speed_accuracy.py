"""Speed-accuracy comparison of protocol settings (fricjam.stages.speed_accuracy) on small real
packings and on hand-made tables."""

import math

import numpy as np
import pytest
import xarray as xr

from fricjam import io
from fricjam.protocol import QuenchParameters, quench
from fricjam.stages.speed_accuracy import (
    ERRORS, RECORD_VARIABLES, compare_settings, pareto_front, summarize,
)


def batch(model, mu, count=2, n=6, seed=0, **protocol):
    params = QuenchParameters(**protocol)
    streams = np.random.SeedSequence(seed).spawn(count)
    packings = [quench(model, n, mu, 16 if model == "ga" else 0,
                       np.random.default_rng(s), params) for s in streams]
    attrs = {"model": model, "N": n, "Na": 16 if model == "ga" else 0, "mu": mu,
             "seed": seed}
    return io.build_dataset(packings, attrs, params=params)


@pytest.fixture(scope="module")
def ga_sets():
    return {"reference": batch("ga", 0.1, vtol=1e-16),
            "coarse": batch("ga", 0.1, dphi=1e-2)}


@pytest.fixture(scope="module")
def cs_reference():
    return batch("cs", 0.5, n=6)


def records(table, setting):
    mask = table["setting"].values == setting
    return {name: table[name].values[mask] for name in table.data_vars}


def test_a_setting_equal_to_the_reference_has_no_error(ga_sets, cs_reference):
    """The reference compared with itself, under another name: every error is 0 (CS
    isostaticity error is the z_pp change, 0 too); GA |nu - 1| is 0 only where nu = 1."""
    from fricjam.analysis import ContactSummary

    ref = ga_sets["reference"]
    table = compare_settings({"reference": [ref, cs_reference], "same": [ref, cs_reference]})
    same = records(table, "same")
    assert set(table.data_vars) == set(RECORD_VARIABLES)
    assert np.all(same["phi_error"] == 0) and np.all(same["network_changed"] == 0)
    cs = same["model"] == "cs"
    assert np.all(same["isostaticity_error"][cs] == 0)
    for k in range(ref.sizes["packing"]):
        nu = ContactSummary().compute("ga", io.packing_state(ref, k)).nu
        assert same["isostaticity_error"][~cs][k] == pytest.approx(abs(nu - 1), abs=1e-15)


def test_errors_follow_the_changes_made_to_a_packing(ga_sets):
    """Shift phi of packing 0 and move one disk of packing 1 into another: phi_error is the
    shift, the moved disk changes the contact network; a packing marked not_converged is
    unstable and has no errors."""
    ref = ga_sets["reference"]
    changed = ref.copy(deep=True)
    changed["phi"].values[0] += 1e-3
    other = changed["x"].values[1]
    overlapping = int(np.argmin(np.abs(other - other[0]) + np.eye(len(other))[0]))
    changed["x"].values[1, overlapping] = other[0] + 1e-3
    changed["y"].values[1, overlapping] = changed["y"].values[1, 0]
    broken = ref.copy(deep=True)
    flags = dict(zip(str(broken["status"].attrs["flag_meanings"]).split(),
                     np.asarray(broken["status"].attrs["flag_values"]).ravel()))
    broken["status"].values[0] = flags["not_converged"]
    table = compare_settings({"reference": [ref], "changed": [changed]})
    rows = records(table, "changed")
    assert rows["phi_error"][0] == pytest.approx(1e-3, rel=1e-9)
    assert rows["network_changed"].tolist() == [0.0, 1.0]
    table = compare_settings({"reference": [ref], "broken": [broken]})
    rows = records(table, "broken")
    assert rows["unstable"][0] == 1 and all(math.isnan(rows[e][0]) for e in
                                            ("phi_error", "network_changed",
                                             "isostaticity_error"))
    assert rows["packing_status"][0] == "not_converged"


def test_a_coarse_setting_is_compared_packing_by_packing(ga_sets):
    """Errors of a real coarser setting pair packing k with reference packing k."""
    table = compare_settings({name: [ds] for name, ds in ga_sets.items()})
    rows = records(table, "coarse")
    ref, coarse = ga_sets["reference"], ga_sets["coarse"]
    np.testing.assert_allclose(rows["phi_error"],
                               np.abs(coarse["phi"].values - ref["phi"].values))
    np.testing.assert_array_equal(rows["cpu_time_s"], coarse["cpu_time_s"].values)
    assert np.all(rows["cpu_time_s"] > 0)
    assert set(rows["unstable"]) <= {0.0, 1.0}


def test_mismatched_inputs_are_clear_errors(ga_sets):
    ref, coarse = ga_sets["reference"], ga_sets["coarse"]
    with pytest.raises(ValueError, match="reference setting 'strict'"):
        compare_settings({"coarse": [coarse]}, reference="strict")
    with pytest.raises(ValueError, match="no reference"):
        compare_settings({"reference": [ref], "other": [batch("ga", 0.1, seed=1, count=1)]})
    with pytest.raises(ValueError, match="two datasets"):
        compare_settings({"reference": [ref, ref]})
    with pytest.raises(ValueError, match="the reference has 1"):
        compare_settings({"reference": [ref.isel(packing=[0])], "coarse": [coarse]})


def table_of(rows):
    """A comparison table from dicts (missing numbers NaN)."""
    data = {}
    for name in RECORD_VARIABLES:
        values = [row.get(name, math.nan) for row in rows]
        data[name] = (("record",), np.array(values, dtype=object if name in (
            "setting", "model", "packing_status") else float))
    return xr.Dataset(data, attrs={"reference": "reference"})


def test_summarize_averages_fractions_and_counts():
    """Means over defined values, fractions of 0/1 errors, counts, time over all packings."""
    rows = [
        {"setting": "a", "model": "ga", "packing_status": "ok", "cpu_time_s": 1.0,
         "n_force_evaluations": 10, "phi": 0.8, "phi_reference": 0.79, "phi_error": 0.01,
         "network_changed": 1.0, "unstable": 0.0, "isostaticity_error": 0.0},
        {"setting": "a", "model": "ga", "packing_status": "ok", "cpu_time_s": 3.0,
         "n_force_evaluations": 30, "phi": 0.78, "phi_reference": 0.79, "phi_error": 0.01,
         "network_changed": 0.0, "unstable": 1.0, "isostaticity_error": 0.02},
        {"setting": "a", "model": "ga", "packing_status": "not_converged", "cpu_time_s": 5.0,
         "n_force_evaluations": 50, "phi": 0.7, "phi_reference": 0.79, "unstable": 1.0},
        {"setting": "b", "model": "ga", "packing_status": "ok", "cpu_time_s": 2.0,
         "n_force_evaluations": 20, "phi": 0.79, "phi_reference": 0.79, "phi_error": 0.0,
         "network_changed": 0.0, "unstable": 0.0, "isostaticity_error": 0.0},
    ]
    a, b = summarize(table_of(rows))
    assert (a["setting"], b["setting"]) == ("a", "b")
    assert a["n_packings"] == 3 and a["cpu_time_s"] == pytest.approx(3.0)
    assert a["ok_fraction"] == pytest.approx(2 / 3)
    assert a["phi_error"] == pytest.approx(0.01) and a["phi_error_n"] == 2
    assert a["network_changed"] == pytest.approx(0.5)
    assert a["unstable"] == pytest.approx(2 / 3) and a["unstable_n"] == 3
    assert a["isostaticity_error"] == pytest.approx(0.01)
    assert a["phi_bias"] == pytest.approx(0.0, abs=1e-12)
    assert a["phi_bias_sem"] == pytest.approx(0.01)
    assert b["n_packings"] == 1 and math.isnan(b["phi_error_sem"])
    assert set(ERRORS) <= set(a)


def test_pareto_front():
    """Dominated points (slower and no more accurate) are off the front; NaN never on it."""
    times = [1.0, 2.0, 3.0, 2.5, 0.5, 4.0]
    errors = [0.5, 0.1, 0.1, 0.3, math.nan, 0.0]
    assert pareto_front(times, errors).tolist() == [True, True, False, False, False, True]
    assert pareto_front([1.0, 1.0], [0.2, 0.2]).tolist() == [True, True]


def test_cli_compare_and_figure(ga_sets, tmp_path, capsys):
    """`fricjam speed-accuracy compare` writes the table and prints a summary; `figure`
    draws it; a file that is not a comparison is a one-line error."""
    from fricjam.cli import main

    paths = {}
    for name, ds in ga_sets.items():
        paths[name] = tmp_path / f"{name}.nc"
        io.write_dataset(paths[name], ds)
    table = tmp_path / "table.nc"
    argv = ["speed-accuracy", "compare", *(f"{k}={v}" for k, v in paths.items()),
            "-o", str(table)]
    assert main(argv) == 0
    assert "coarse" in capsys.readouterr().out
    assert io.read_packings(table).sizes["record"] == 4
    pdf = tmp_path / "fig.pdf"
    assert main(["speed-accuracy", "figure", str(table), "--default", "coarse",
                 "-o", str(pdf)]) == 0
    assert pdf.read_bytes()[:4] == b"%PDF"
    assert main(["speed-accuracy", "figure", str(paths["coarse"]), "-o", str(pdf)]) == 2
    assert "is a packing file, not a speed_accuracy file" in capsys.readouterr().err


def dry_run(workdir, study):
    """`snakemake -n figs/speed_accuracy.pdf` in ``workdir`` with ``study`` as its
    config/speed_accuracy.yaml (the working directory's copy is read first)."""
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    import yaml

    root = Path(__file__).resolve().parents[1]
    exe = Path(sys.executable).with_name("snakemake")
    snakemake = str(exe) if exe.exists() else shutil.which("snakemake")
    if snakemake is None:
        pytest.skip("snakemake is not installed")
    (workdir / "config").mkdir(exist_ok=True)
    (workdir / "config" / "speed_accuracy.yaml").write_text(yaml.safe_dump(study))
    return subprocess.run([snakemake, "-s", str(root / "Snakefile"), "--directory",
                           str(workdir), "--configfile", str(root / "config" / "smoke.yaml"),
                           "-n", "figs/speed_accuracy.pdf"],
                          capture_output=True, text=True, timeout=300, cwd=workdir)


def test_workflow_builds_one_pack_job_per_setting_and_point(tmp_path):
    """Settings limited to some models run only there; bad keys are schema errors."""
    study = {"packings": 2, "points": [{"model": "ga", "N": 6, "Na": 16, "mu": [0.1, 1]},
                                       {"model": "cs", "N": 6, "mu": [0.1]}],
             "settings": {"reference": {"protocol": {"vtol": 1e-16}}, "default": {},
                          "damped": {"models": ["ga"], "protocol": {"minimizer": "damped"}}}}
    result = dry_run(tmp_path, study)
    assert result.returncode == 0, result.stderr
    import re

    assert re.search(r"^speed_accuracy_pack\s+8$", result.stdout, re.M), result.stdout
    assert "results/speed_accuracy/damped/ga/N6_Na16_mu1/seed0.nc" in result.stdout
    assert "results/speed_accuracy/damped/cs" not in result.stdout
    study["settings"]["default"] = {"protocol": {"vtoll": 1e-14}}
    result = dry_run(tmp_path, study)
    assert result.returncode != 0 and "vtoll" in result.stdout + result.stderr
    del study["settings"]["default"]
    result = dry_run(tmp_path, study)
    assert result.returncode != 0 and "'default'" in result.stdout + result.stderr
