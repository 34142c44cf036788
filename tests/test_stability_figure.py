"""figs/stability.pdf: the per-packing table, its summary and the figure from real packings."""

import numpy as np
import pytest

from fricjam.stages import validate
from fricjam.plots import stability as sfig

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
    return packings, stab, sfig.packing_table(packings, stab)


def test_table_rows_and_categories(table):
    packings, stab, rows = table
    assert len(rows) == sum(ds.sizes["packing"] for ds in packings)
    for row in rows:
        assert row["category"] in sfig.CATEGORIES
    ga_ok = [r for r in rows if r["model"] == "ga" and r["category"] == "ok"]
    assert ga_ok and all(r["condition_number"] > 1 for r in ga_ok)
    groups = sfig.summary(rows)
    assert sum(g["count"] for g in groups.values()) == len(rows)


def test_table_refuses_mismatched_files(table):
    packings, stab, _ = table
    with pytest.raises(ValueError, match="packing files but"):
        sfig.packing_table(packings, stab[:1])
    with pytest.raises(ValueError, match="stability file of"):
        sfig.packing_table(packings[:1], stab[1:2])


def test_figure_renders(table, tmp_path):
    _, _, rows = table
    friction = sfig.friction_rows(16, [0.1, 1.0])
    assert {r["pair"] for r in friction} == {"small-small", "small-large", "large-large"}
    small = [r["measured"] for r in friction if r["pair"] == "small-small"]
    assert np.allclose(small, [0.1, 1.0], rtol=5e-3)
    fig = sfig.draw(rows, friction)
    out = tmp_path / "stability.pdf"
    fig.savefig(out)
    assert out.read_bytes().startswith(b"%PDF")
