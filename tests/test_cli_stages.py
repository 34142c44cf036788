"""The validate, contacts, aggregate and figure verbs: round trips and one-line errors."""

import os

import numpy as np
import pytest

from fricjam import io
from fricjam.stages import contacts, validate
from fricjam.cli import main

from helpers import run, write_file


def error_of(capsys, *args):
    """Exit status and the stderr of ``fricjam ARGS`` run in this process."""
    status = main([str(a) for a in args])
    return status, capsys.readouterr().err


@pytest.fixture(scope="module")
def tree(tmp_path_factory):
    """Packing files: ga (seed 0), the same point with another seed, and cs."""
    d = tmp_path_factory.mktemp("stages")
    files = {"ga": d / "packings" / "ga.nc", "ga_seed": d / "packings" / "ga_seed.nc",
             "cs": d / "packings" / "cs.nc"}
    os.makedirs(d / "packings")
    write_file(files["ga"], "ga", 8, 0.3, 16, seeds=(0, 1))
    write_file(files["ga_seed"], "ga", 8, 0.3, 16, seeds=(3, 4), seed_attr=1)
    write_file(files["cs"], "cs", 8, 0.3, 0, seeds=(0, 1))
    return d, files


@pytest.fixture(scope="module")
def pipeline(tree):
    """validate then contacts through the command line (subprocesses)."""
    d, files = tree
    st = d / "stability" / "ga.nc"
    ct = d / "contacts" / "ga.nc"
    validated = run("validate", files["ga"], "-o", st)
    counted = run("contacts", files["ga"], st, "--xi-split", "0.4", "-o", ct)
    return st, ct, validated, counted


def test_validate_and_contacts_round_trip(tree, pipeline):
    _, files = tree
    st_path, ct_path, validated, counted = pipeline
    assert validated.returncode == 0, validated.stderr
    assert "fricjam validate: wrote" in validated.stderr and "mechanically stable" in \
        validated.stderr
    assert counted.returncode == 0, counted.stderr
    packings = io.read_packings(files["ga"])
    st = io.read_packings(st_path)
    expected = validate.validate_packings(packings)
    for name in expected.data_vars:
        np.testing.assert_array_equal(st[name].values, expected[name].values)
    assert st.attrs["stage"] == "stability" and st.attrs["rattler_rule"] == "constraints"
    assert st.attrs["history"].splitlines()[0].endswith(
        f"fricjam validate {files['ga']} -o {st_path}")
    assert st.attrs["config_hash"] == packings.attrs["config_hash"]
    ct = io.read_packings(ct_path)
    expected = contacts.contact_dataset(packings, expected, xi_split=0.4)
    assert ct.attrs["xi_split"] == 0.4 and ct.attrs["stage"] == "contacts"
    for name in expected.data_vars:
        np.testing.assert_array_equal(ct[name].values, expected[name].values)
    assert len(ct.attrs["history"].splitlines()) == len(packings.attrs["history"].splitlines()) + 2


def test_validate_options(tree, tmp_path, capsys):
    _, files = tree
    out = tmp_path / "deep" / "st.nc"
    status, err = error_of(capsys, "validate", files["cs"], "--rattler-rule", "paper",
                           "--eigen-tolerance", "1e-10", "-o", out)
    assert status == 0, err
    st = io.read_packings(out)
    assert st.attrs["rattler_rule"] == "paper" and st.attrs["eigen_tolerance"] == 1e-10
    np.testing.assert_array_equal(st["rattler"].values, st["rattler_paper"].values)
    assert np.isfinite(st["force_residual"].values).all()


@pytest.mark.parametrize("args, message", [
    (["validate", "{missing}", "-o", "{out}"], "argument PACKINGS: no such file: "),
    (["validate", "{foreign}", "-o", "{out}"], "argument PACKINGS: "),
    (["validate", "{st}", "-o", "{out}"], "argument PACKINGS: {st} is a stability file, "
                                         "not a packing file"),
    (["validate", "{ga}", "--eigen-tolerance", "0", "-o", "{out}"],
     "argument --eigen-tolerance: eigen_tolerance must lie in (0, 1), got 0"),
    (["validate", "{ga}", "--rattler-rule", "core", "-o", "{out}"], "argument --rattler-rule"),
    (["validate", "{ga}"], "-o/--output"),
    (["contacts", "{missing}", "{st}", "-o", "{out}"], "argument PACKINGS: no such file: "),
    (["contacts", "{ga}", "{missing}", "-o", "{out}"], "argument STABILITY: no such file: "),
    (["contacts", "{ga}", "{ga}", "-o", "{out}"],
     "argument STABILITY: {ga} is a packing file, not a stability file"),
    (["contacts", "{ga_seed}", "{st}", "-o", "{out}"],
     "argument STABILITY: {st} does not belong to {ga_seed}: seed differs: 0 in the "
     "stability file, 1 in the packing file"),
    (["contacts", "{cs}", "{st}", "-o", "{out}"],
     "argument STABILITY: {st} does not belong to {cs}: model differs"),
    (["contacts", "{ga}", "{st}", "--xi-split", "nan", "-o", "{out}"],
     "argument --xi-split: xi_split must be a positive finite number"),
    (["aggregate", "{missing}", "-o", "{out}"], "argument INPUT: no such file: "),
    (["aggregate", "{st}", "-o", "{out}"],
     "argument INPUT: {st} is a stability file, not a contacts file"),
    (["modes", "{missing}", "{st}", "-o", "{out}"], "argument PACKINGS: no such file: "),
    (["modes", "{ga_seed}", "{st}", "-o", "{out}"],
     "argument STABILITY: {st} does not belong to {ga_seed}: seed differs"),
    (["response", "{ga}", "{st}", "--steps", "0", "-o", "{out}"],
     "argument --steps: steps must be >= 1, got 0"),
    (["response", "{ga}", "{st}", "--total", "-1", "-o", "{out}"],
     "argument --total: total must be a positive number"),
    (["response", "{ga}", "{ct}", "-o", "{out}"],
     "argument STABILITY: {ct} is a contacts file, not a stability file"),
    (["aggregate", "{ct}", "--xi-bins", "0", "-o", "{out}"],
     "argument --xi-bins: must be >= 1, got 0"),
    (["figure", "fig9", "{ct}", "-o", "{out}"], "argument FIGURE: invalid choice: 'fig9'"),
    (["figure", "fig2", "{missing}", "-o", "{out}"], "argument AGGREGATE: no such file: "),
    (["figure", "fig2", "{ct}", "-o", "{out}"],
     "argument AGGREGATE: {ct} is not a fricjam aggregate file"),
])
def test_bad_input_is_one_line_exit_2(tree, pipeline, tmp_path, capsys, args, message):
    d, files = tree
    st, ct, validated, counted = pipeline
    assert validated.returncode == 0 and counted.returncode == 0
    foreign = tmp_path / "foreign.nc"
    foreign.write_text("not netCDF\n")
    names = {"missing": tmp_path / "missing.nc", "foreign": foreign, "st": st, "ct": ct,
             "out": tmp_path / "out.nc", **files}
    args = [a.format(**names) for a in args]
    status, err = error_of(capsys, *args)
    assert status == 2
    assert err.count("\n") == 1 and err.startswith("fricjam: error: "), err
    assert message.format(**names) in err
    assert not (tmp_path / "out.nc").exists()


def test_mismatched_stability_in_a_subprocess(tree, pipeline):
    _, files = tree
    st = pipeline[0]
    result = run("contacts", files["ga_seed"], st, "-o", st.parent / "never.nc")
    assert result.returncode == 2 and result.stdout == ""
    assert result.stderr.strip().splitlines() == [
        f"fricjam: error: argument STABILITY: {st} does not belong to {files['ga_seed']}: "
        "seed differs: 0 in the stability file, 1 in the packing file"]
    assert not (st.parent / "never.nc").exists()


def test_help_of_every_new_verb():
    for verb in ("validate", "contacts", "modes", "response", "aggregate", "figure"):
        result = run(verb, "--help")
        assert result.returncode == 0 and f"fricjam {verb}" in result.stdout, verb


def test_aggregate_verb_calls_the_aggregate_module(pipeline, tmp_path, capsys):
    from fricjam.stages.aggregate import aggregate

    st, ct, _, _ = pipeline
    out = tmp_path / "agg" / "ga.nc"
    status, err = error_of(capsys, "aggregate", ct, "--xi-bins", "10", "-o", out)
    assert status == 0, err
    import xarray as xr

    direct = aggregate([io.read_packings(ct)], xi_bins=10)
    with xr.open_dataset(out) as ds:
        assert ds.sizes["xi"] == 10
        for name in direct.data_vars:
            np.testing.assert_array_equal(ds[name].values, direct[name].values)


def test_modes_response_and_their_aggregate_round_trip(tree, pipeline, tmp_path, capsys):
    from fricjam.stages.aggregate_modes import aggregate_modes, frequency_edges
    from fricjam.stages.modes import mode_dataset
    from fricjam.stages.response import ResponseParameters, response_dataset

    _, files = tree
    st = pipeline[0]
    modes, response, agg = tmp_path / "m.nc", tmp_path / "r.nc", tmp_path / "a.nc"
    assert error_of(capsys, "modes", files["ga"], st, "-o", modes)[0] == 0
    status, err = error_of(capsys, "response", files["ga"], st, "--steps", "2", "-o", response)
    assert status == 0 and "fricjam response: wrote" in err
    status, err = error_of(capsys, "aggregate", modes, response, "--omega-bins", "30",
                           "-o", agg)
    assert status == 0, err
    packings, stab = io.read_packings(files["ga"]), io.read_packings(st)
    direct_modes = mode_dataset(packings, stab)
    direct_response = response_dataset(packings, stab, ResponseParameters(steps=2))
    direct = aggregate_modes([direct_modes], [direct_response],
                             frequency_edges(1e-4, 1e2, 30))
    for path, expected in ((modes, direct_modes), (response, direct_response), (agg, direct)):
        written = io.read_packings(path)
        for name in expected.data_vars:
            np.testing.assert_array_equal(written[name].values, expected[name].values, name)
    status, err = error_of(capsys, "aggregate", modes, "--omega-min", "10", "--omega-max",
                           "1", "-o", tmp_path / "bad.nc")
    assert status == 2 and "argument --omega-min/--omega-max/--omega-bins" in err
    assert not (tmp_path / "bad.nc").exists()
