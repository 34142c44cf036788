"""The command line, run as ``python -m fricjam`` in a subprocess."""

import csv
import os
import subprocess
import sys

import numpy as np
import pytest

from fricjam import io

from helpers import finish, run, start

PACK = ["pack", "--model", "frictionless", "--N", "8", "--seed", "7"]


def packing_arrays(ds, k):
    """Every per-particle and per-packing array of packing ``k`` except the timings."""
    out = {}
    for name, var in ds.data_vars.items():
        if "packing" in var.dims and not name.endswith("_time_s"):
            out[name] = var.isel(packing=k).values
    return out


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    directory = tmp_path_factory.mktemp("cli")
    files = {"a": directory / "a.nc", "b": directory / "sub" / "b.nc", "one": directory / "one.nc"}
    processes = {  # concurrently: they must not interfere
        "a": start(*PACK, "--count", 3, "-o", files["a"]),
        "b": start(*PACK, "--count", 3, "-o", files["b"]),  # also creates sub/
        "one": start(*PACK, "--count", 1, "-o", files["one"]),
    }
    return files, {key: finish(process) for key, process in processes.items()}


def test_pack_writes_and_logs_progress(runs):
    files, results = runs
    result = results["a"]
    assert result.returncode == 0, result.stderr
    progress = [line for line in result.stderr.splitlines() if " phi=" in line]
    assert len(progress) == 3
    assert progress[0].startswith("fricjam pack: 1/3 ") and "ETA" in progress[0]
    ds = io.read_packings(files["a"])
    assert ds.sizes["packing"] == 3
    assert ds.attrs["seed"] == 7 and ds.attrs["model"] == "frictionless"
    assert "fricjam pack --model frictionless" in ds.attrs["history"]
    assert len(ds.attrs["config_hash"]) == 64
    assert sorted(os.listdir(files["a"].parent)) == ["a.nc", "one.nc", "sub"]  # no temp files
    assert os.listdir(files["b"].parent) == ["b.nc"]


def test_same_seed_gives_identical_packings(runs):
    files, results = runs
    assert results["b"].returncode == 0, results["b"].stderr
    a, b = io.read_packings(files["a"]), io.read_packings(files["b"])
    assert a.attrs["config_hash"] == b.attrs["config_hash"]
    for k in range(3):
        for name, value in packing_arrays(a, k).items():
            np.testing.assert_array_equal(value, packing_arrays(b, k)[name], err_msg=name)


def test_packing_k_does_not_depend_on_count(runs):
    files, results = runs
    assert results["one"].returncode == 0, results["one"].stderr
    a, one = io.read_packings(files["a"]), io.read_packings(files["one"])
    for name, value in packing_arrays(one, 0).items():
        np.testing.assert_array_equal(value, packing_arrays(a, 0)[name], err_msg=name)
    assert not np.array_equal(a["x"].values[0], a["x"].values[1])


def test_info_into_a_closed_pipe_stops_quietly(runs):
    """``fricjam info FILE | head``: a reader that leaves at once ends the command with the
    status of a broken pipe (128 + SIGPIPE) and no traceback."""
    import signal

    files, _ = runs
    process = start("info", files["a"])
    process.stdout.close()  # the reader is gone before anything is written
    stderr = process.stderr.read()
    process.wait(timeout=600)
    assert process.returncode == 128 + signal.SIGPIPE
    assert stderr == ""


def test_info_prints_status_counts(runs):
    files, _ = runs
    result = run("info", files["a"])
    assert result.returncode == 0, result.stderr
    out = result.stdout
    assert "status counts:" in out
    statuses = io.status_names(io.read_packings(files["a"]))
    for name in set(statuses):
        assert any(line.split() == [name, str(int(np.sum(statuses == name)))]
                   for line in out.splitlines()), name
    assert "phi (all): mean" in out and "(3 packings)" in out
    assert "protocol_dphi = 0.0001" in out


BAD = [
    (["pack", "--model", "frictionless", "--N", "7"], "--N"),
    (["pack", "--model", "frictionless", "--N", "0"], "--N"),
    (["pack", "--model", "frictionless", "--N", "x"], "--N"),
    (["pack", "--model", "ga", "--N", "8", "--Na", "2", "--mu", "1"], "--Na"),
    (["pack", "--model", "ga", "--N", "8", "--mu", "1"], "--Na"),
    (["pack", "--model", "ga", "--N", "8", "--Na", "8", "--mu", "0"], "--mu"),
    (["pack", "--model", "cs", "--N", "8", "--mu", "-0.5"], "--mu"),
    (["pack", "--model", "cs", "--N", "8"], "--mu"),
    (["pack", "--model", "frictionless", "--N", "8", "--mu", "0.3"], "--mu"),
    (["pack", "--model", "granular", "--N", "8"], "--model"),
    (["pack", "--model", "frictionless", "--N", "8", "--count", "-1"], "--count"),
    (["pack", "--model", "frictionless", "--N", "8", "--count", "0"], "--count"),
    (["pack", "--model", "frictionless", "--N", "8", "--seed", "-3"], "--seed"),
    (["pack", "--model", "frictionless", "--N", "8", "--threads", "0"], "--threads"),
    (["pack", "--model", "frictionless", "--N", "8", "--dphi", "-1"], "--dphi"),
    (["pack", "--model", "frictionless", "--N", "8", "--start", "middle"], "--start"),
    (["slide", "--model", "ga", "--mu", "0", "--Na", "16"], "--mu"),
    (["slide", "--model", "ga", "--mu", "1", "--Na", "2"], "--Na"),
    (["slide", "--model", "cs", "--mu", "1", "--overlap", "-1"], "--overlap"),
]


@pytest.mark.parametrize("args,name", BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_input_is_one_line_exit_2_and_leaves_the_output_alone(tmp_path, args, name):
    output = tmp_path / "existing.nc"
    output.write_bytes(b"precious")
    stamp = os.stat(output).st_mtime_ns
    result = run(*args, "-o", output)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("fricjam: error: ") and name in lines[0], lines[0]
    assert "Traceback" not in result.stderr and result.stdout == ""
    assert output.read_bytes() == b"precious" and os.stat(output).st_mtime_ns == stamp
    assert os.listdir(tmp_path) == ["existing.nc"]


def test_unwritable_output_directory(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    result = run(*PACK, "-o", blocker / "out.nc")
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("fricjam: error: argument -o/--output")
    result = run(*PACK, "-o", tmp_path)  # a directory, not a file
    assert result.returncode == 2 and "-o/--output" in result.stderr
    assert blocker.read_text() == "not a directory"


def test_info_rejects_missing_and_foreign_files(tmp_path):
    result = run("info", tmp_path / "missing.nc")
    assert result.returncode == 2 and result.stderr.startswith("fricjam: error: argument FILE")
    foreign = tmp_path / "foreign.nc"
    foreign.write_text("hello")
    result = run("info", foreign)
    assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1


def test_no_verb_and_unknown_verb():
    for args in ([], ["validate"]):
        result = run(*args)
        assert result.returncode == 2
        assert len(result.stderr.strip().splitlines()) == 1
        assert result.stderr.startswith("fricjam: error: ")


def test_help_is_fast_and_light():
    code = ("import sys\nfrom fricjam.cli import main\ntry:\n    main(['--help'])\n"
            "except SystemExit as e:\n    assert e.code == 0\n"
            "print(sorted(m for m in ('numba', 'xarray', 'numpy', 'matplotlib') "
            "if m in sys.modules))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip().splitlines()[-1] == "[]"
    for verb in ("pack", "info", "slide"):
        result = run(verb, "--help")
        assert result.returncode == 0 and "usage: fricjam " + verb in result.stdout


def test_pack_has_one_option_per_protocol_parameter():
    from fricjam.protocol import QuenchParameters

    result = run("pack", "--help")
    for name in QuenchParameters.__dataclass_fields__:
        assert "--" + name.replace("_", "-") in result.stdout, name


@pytest.mark.parametrize("model,extra", [("ga", ["--Na", "16"]), ("cs", [])])
def test_slide_prints_largest_ratio_and_writes_csv(tmp_path, model, extra):
    output = tmp_path / "curve.csv"
    result = run("slide", "--model", model, "--mu", "0.5", *extra, "--pair", "small-small",
                 "--overlap", "1e-6", "-o", output)
    assert result.returncode == 0, result.stderr
    line = [s for s in result.stdout.splitlines() if s.startswith("max |f_t/f_n| = ")]
    assert len(line) == 1
    largest = float(line[0].split("=")[1].split()[0])
    with open(output) as handle:
        rows = list(csv.reader(handle))
    assert rows[0] == ["u_t", "ratio"] and len(rows) == 401
    ratio = np.array([float(r[1]) for r in rows[1:]])
    assert largest == pytest.approx(np.nanmax(np.abs(ratio)), rel=1e-5)
    assert 0 < largest
    if model == "cs":
        assert largest <= 0.5 * (1 + 1e-9)
    assert os.listdir(tmp_path) == ["curve.csv"]


def test_pack_ga_stores_measured_effective_friction(tmp_path):
    output = tmp_path / "g.nc"
    result = run("pack", "--model", "ga", "--N", "6", "--Na", "8", "--mu", "1", "--count", "1",
                 "-o", output)
    assert result.returncode == 0, result.stderr
    attrs = io.read_packings(output).attrs
    for pair in ("small_small", "small_large", "large_large"):
        assert attrs[f"measured_mu_eff_{pair}"] > 0


def test_slide_verb_wiring(tmp_path, monkeypatch, capsys):
    """The verb's plumbing (arguments passed, output, CSV) against a test double of
    fricjam.slide; the physics is tested above with the real module."""
    import types

    from fricjam.cli import main

    calls = []

    def sliding_curve(model, pair, mu, n_asperities, overlap, n_points=400, geometry=None):
        calls.append((model, pair, mu, n_asperities, overlap, n_points,
                      geometry.large_asperities))
        u = np.linspace(0.0, 1.0, n_points)
        return {"u_t": u, "ratio": -0.75 * np.sin(np.pi * u)}

    fake = types.ModuleType("fricjam.slide")
    fake.sliding_curve = sliding_curve
    monkeypatch.setitem(sys.modules, "fricjam.slide", fake)
    output = tmp_path / "c.csv"
    assert main(["slide", "--model", "ga", "--mu", "0.3", "--Na", "16", "--pair", "small-large",
                 "--overlap", "1e-5", "--n-points", "11", "-o", str(output)]) == 0
    assert calls == [("ga", "small-large", 0.3, 16, 1e-5, 11, "similar")]
    out = capsys.readouterr().out
    assert out.startswith("max |f_t/f_n| = 0.75 ")
    rows = list(csv.reader(output.open()))
    assert rows[0] == ["u_t", "ratio"] and len(rows) == 12
    assert float(rows[6][0]) == 0.5 and float(rows[6][1]) == -0.75
    assert os.listdir(tmp_path) == ["c.csv"]


def test_the_readme_names_every_verb():
    """README's command list has a line for every verb the parser knows."""
    from fricjam.cli import build_parser

    from helpers import ROOT

    parser = build_parser()
    verbs = next(a for a in parser._actions if a.dest == "verb").choices
    readme = (ROOT / "README.md").read_text()
    missing = [verb for verb in verbs if f"`fricjam {verb}" not in readme]
    assert not missing, missing


def test_write_stage_blames_the_argument_writes_and_logs(tmp_path, capsys):
    """The verbs' shared end: a stage's ValueError is the one-line error naming the
    argument, and nothing is written; otherwise the dataset is written and one line says so."""
    import xarray as xr

    from fricjam.cli._common import CLIError, write_stage, wrote

    out = tmp_path / "out.nc"

    def refuse():
        raise ValueError("files of two models")

    with pytest.raises(CLIError, match="^argument INPUT: files of two models$"):
        write_stage("aggregate", str(out), refuse, blame="INPUT")
    assert not out.exists()
    ds = xr.Dataset({"phi": ("packing", np.array([0.84]))}, attrs={"fricjam_schema": 1})
    write_stage("aggregate", str(out), lambda: ds, lambda d: f"{d.sizes['packing']} packings")
    assert xr.open_dataset(out)["phi"].values.tolist() == [0.84]
    line = capsys.readouterr().err.strip()
    assert line.startswith(f"fricjam aggregate: wrote {out}: 1 packings, ")
    wrote("claims", ["a.csv", "b.html"], "61 claims")
    assert capsys.readouterr().err == "fricjam claims: wrote a.csv and b.html: 61 claims\n"
