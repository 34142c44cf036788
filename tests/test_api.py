"""The Python interface (fricjam.api): the CLI's datasets, the CLI's checks, open_study, and
the examples of docs/api.md."""

import doctest

import numpy as np
import pytest

import fricjam
from fricjam import io
from fricjam.cli import main

from helpers import ROOT


def test_the_examples_of_docs_api_run():
    result = doctest.testfile(str(ROOT / "docs" / "api.md"), module_relative=False,
                              optionflags=doctest.ELLIPSIS)
    assert result.attempted > 20 and result.failed == 0


def test_pack_returns_what_the_cli_writes(tmp_path):
    path = tmp_path / "p.nc"
    assert main(["pack", "--model", "cs", "--N", "6", "--mu", "0.5", "--seed", "3",
                 "--count", "2", "--dphi", "0.001", "-o", str(path)]) == 0
    written = io.read_packings(path)
    made = fricjam.pack("cs", 6, mu=0.5, seed=3, count=2, dphi=0.001)
    for name, var in written.data_vars.items():
        if not name.endswith("_time_s"):
            np.testing.assert_array_equal(made[name].values, var.values, err_msg=name)
    assert made.attrs["config_hash"] == written.attrs["config_hash"]
    stability = fricjam.validate(path)  # a path works as well as a dataset
    assert stability.attrs["stage"] == "stability"
    assert fricjam.contacts(path, stability).attrs["stage"] == "contacts"


@pytest.mark.parametrize("call, message", [
    (lambda: fricjam.pack("ga", 12, mu=-1, Na=16), "mu must be a positive"),
    (lambda: fricjam.pack("disks", 12), "unknown model"),
    (lambda: fricjam.pack("frictionless", 12, count=0), "count must be an integer >= 1"),
    (lambda: fricjam.pack("frictionless", 12, start="middle"), "start must be one of"),
    (lambda: fricjam.validate("missing.nc"), "packings: no such file: missing.nc"),
    (lambda: fricjam.contacts(fricjam.pack("frictionless", 6), fricjam.pack("frictionless", 6)),
     "stability: a packing dataset, not a stability dataset"),
    (lambda: fricjam.contacts(fricjam.pack("frictionless", 6),
                              fricjam.validate(fricjam.pack("frictionless", 6)), xi_split=-1),
     "xi_split must be a positive"),
    (lambda: fricjam.finite_size([], [], seed=-1), "seed must be an integer >= 0"),
    (lambda: fricjam.finite_size(["missing.nc"], []), "0 files for 1 packing files"),
    (lambda: fricjam.speed_accuracy({}, xi_bins=0), "xi_bins must be an integer >= 1"),
    (lambda: fricjam.speed_accuracy({"points": []}), "KeyError"),
    (lambda: fricjam.stability_study(["missing.nc"], []), "packings: no such file"),
])
def test_bad_parameters_raise_value_errors_naming_them(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_open_study_indexes_aggregates_by_model_n_na_mu(tmp_path):
    ga = fricjam.aggregate([fricjam.contacts(p, fricjam.validate(p)) for p in (
        fricjam.pack("ga", 6, mu=mu, Na=16, count=2) for mu in (0.1, 1.0))])
    smooth = fricjam.pack("frictionless", 6, count=2)
    frictionless = fricjam.aggregate([fricjam.contacts(smooth, fricjam.validate(smooth))])
    for model, name, ds in (("ga", "N6_Na16.nc", ga), ("frictionless", "N6_Na0.nc",
                                                        frictionless)):
        (tmp_path / "results" / "aggregate" / model).mkdir(parents=True)
        io.write_dataset(tmp_path / "results" / "aggregate" / model / name, ds)
    (tmp_path / "results" / "claims.csv").write_text("claim,verdict\nx,agrees\n")
    study = fricjam.open_study(tmp_path)
    assert study.points() == [("frictionless", 6, 0, 0.0), ("ga", 6, 16, 0.1),
                              ("ga", 6, 16, 1.0)]
    phi = study.aggregates["phi_mean"]
    assert float(phi.sel(model="ga", N=6, Na=16, mu=1.0)) == float(ga["phi_mean"].sel(mu=1.0))
    assert np.isnan(float(phi.sel(model="frictionless", N=6, Na=16, mu=0.1)))
    assert list(study.claims["verdict"]) == ["agrees"]
    assert fricjam.open_study(tmp_path / "results").points() == study.points()  # either folder
    with pytest.raises(ValueError, match="path: no results folder"):
        fricjam.open_study(tmp_path / "nowhere")


def test_import_fricjam_is_light_and_names_the_api():
    import subprocess
    import sys

    code = "import sys, fricjam; print('numba' in sys.modules, 'xarray' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["False", "False"]
    assert set(fricjam.API) <= set(dir(fricjam))
    with pytest.raises(AttributeError):
        fricjam.nonexistent
