"""figs/stability.pdf: the per-packing table, its summary and the figure from real packings."""

import numpy as np
import pytest

from fricjam.stages import validate
from fricjam.plots import stability as sfig
from fricjam.stages import stability_study as study

from helpers import write_file


@pytest.fixture(scope="module")
def table(tmp_path_factory):
    d = tmp_path_factory.mktemp("stabfig")
    packings, stab = [], []
    for model, n, mu, na in (("ga", 6, 0.1, 16), ("ga", 8, 1.0, 16), ("cs", 6, 0.1, 0),
                             ("cs", 6, 1.0, 0)):
        ds, _ = write_file(d / f"{model}{n}.nc", model, n, mu, na, seeds=(0, 1))
        packings.append(ds)
        stab.append(validate.validate_packings(ds))
    return packings, stab, study.packing_table(packings, stab)


def test_table_rows_and_categories(table):
    packings, stab, rows = table
    assert len(rows) == sum(ds.sizes["packing"] for ds in packings)
    for row in rows:
        assert row["category"] in study.CATEGORIES
    ga_ok = [r for r in rows if r["model"] == "ga" and r["category"] == "ok"]
    assert ga_ok and all(r["condition_number"] > 1 for r in ga_ok)
    groups = study.summary(rows)
    assert sum(g["count"] for g in groups.values()) == len(rows)


def test_table_refuses_mismatched_files(table):
    packings, stab, _ = table
    with pytest.raises(ValueError, match="packing files but"):
        study.packing_table(packings, stab[:1])
    with pytest.raises(ValueError, match="stability file of"):
        study.packing_table(packings[:1], stab[1:2])


def test_figure_renders(table, tmp_path):
    _, _, rows = table
    friction = study.friction_rows(16, [0.1, 1.0])
    assert {r["pair"] for r in friction} == {"small-small", "small-large", "large-large"}
    small = [r["measured"] for r in friction if r["pair"] == "small-small"]
    assert np.allclose(small, [0.1, 1.0], rtol=5e-3)
    fig = sfig.draw(rows, friction)
    out = tmp_path / "stability.pdf"
    fig.savefig(out)
    assert out.read_bytes().startswith(b"%PDF")


def test_stability_study_verbs_write_the_table_and_the_figure(table, tmp_path):
    from fricjam import io
    from fricjam.cli import main

    packings, stab, rows = table
    paths = {"packings": [], "stability": []}
    for k, (pk, st) in enumerate(zip(packings, stab)):
        for kind, ds in (("packings", pk), ("stability", st)):
            path = tmp_path / f"{kind}{k}.nc"
            io.write_dataset(path, ds)
            paths[kind].append(str(path))
    friction = tmp_path / "friction.csv"
    assert main(["stability-study", "friction", "--Na", "16", "--mu", "0.1", "1",
                 "-o", str(friction)]) == 0
    assert study.read_friction(friction) == study.friction_rows(16, [0.1, 1.0])
    figure, listing = tmp_path / "stability.pdf", tmp_path / "packings.csv"
    assert main(["stability-study", "figure", "--packings", *paths["packings"],
                 "--stability", *paths["stability"], "--friction", str(friction),
                 "--table", str(listing), "-o", str(figure)]) == 0
    assert figure.read_bytes().startswith(b"%PDF")
    assert listing.read_text().count("\n") == len(rows) + 1
    # with the speed-accuracy table: one more row of lost shares
    from fricjam.stages.speed_accuracy import COLUMNS

    lost = {"model": "ga", "N": 48, "Na": 16, "mu": 0.1, "setting": "fast",
            "kind": "protocol", "arm_model": "ga", "arm_Na": 16,
            "observable": "lost_fraction", "packings": 64, "reference_packings": 128,
            "mean": 0.125, "reference_mean": 0.0}
    ensemble = tmp_path / "ensemble.csv"
    io.write_rows(ensemble, [{c: lost.get(c, float("nan")) for c in COLUMNS}], COLUMNS)
    assert main(["stability-study", "figure", "--packings", *paths["packings"],
                 "--stability", *paths["stability"], "--ensemble", str(ensemble),
                 "-o", str(figure)]) == 0
    assert figure.read_bytes().startswith(b"%PDF")


@pytest.mark.parametrize("args,message", [
    (["friction", "--Na", "2", "--mu", "1"], "argument --Na: must be >= 3, got 2"),
    (["friction", "--Na", "16", "--mu", "1", "-1"], "argument --mu: must be positive"),
    (["figure", "--packings", "a.nc", "b.nc", "--stability", "a.nc"],
     "argument --stability: 1 files for 2 packing files"),
])
def test_stability_study_bad_input_is_one_line(tmp_path, capsys, args, message):
    from fricjam.cli import main

    assert main(["stability-study", *args, "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err
