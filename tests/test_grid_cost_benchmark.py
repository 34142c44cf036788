"""benchmarks/grid_cost.py: a study's CPU-hours are every point's mean CPU per packing
times its packings, with the standard error of those means; the record's line is the one
``fricjam.records`` puts beside the cluster's bound."""

import math
import sys

import pytest

from fricjam import cluster, records
from helpers import ROOT

sys.path.insert(0, str(ROOT / "benchmarks"))
import grid_cost  # noqa: E402

CONFIG = """packings_per_seed: 4
seeds: 3
protocol: {}
studies:
  - model: ga
    N: [6, 12]
    Na: [16]
    mu: [0.1, 1]
  - model: cs
    N: [6]
    mu: [1]
  - model: frictionless
    N: [6]
"""


@pytest.fixture
def config(tmp_path):
    path = tmp_path / "study.yaml"
    path.write_text(CONFIG)
    return path


def test_the_grid_is_every_point_with_every_seeds_packings(config):
    _, points = grid_cost.grid(config)
    assert points == {("ga", 6, 16, 0.1): 12, ("ga", 6, 16, 1.0): 12, ("ga", 12, 16, 0.1): 12,
                      ("ga", 12, 16, 1.0): 12, ("cs", 6, 0, 1.0): 12,
                      ("frictionless", 6, 0, 0.0): 12}
    _, small = grid_cost.grid(config, [12])
    assert set(small) == {("ga", 12, 16, 0.1), ("ga", 12, 16, 1.0)}
    with pytest.raises(SystemExit, match="no point"):
        grid_cost.grid(config, [7])


def test_hours_are_means_times_packings_with_the_means_errors():
    done = {("ga", 6, 16, 1.0): [(1.0, 10, "ok"), (3.0, 30, "ok")],
            ("cs", 6, 0, 1.0): [(2.0, 5, "ok"), (2.0, 7, "not_converged")]}
    costs = grid_cost.point_costs(done)
    assert costs[("ga", 6, 16, 1.0)] == (2.0, 1.0, 20.0, 0)
    assert costs[("cs", 6, 0, 1.0)] == (2.0, 0.0, 6.0, 1)
    points = {("ga", 6, 16, 1.0): 3600, ("cs", 6, 0, 1.0): 1800}
    total, error, by_model = grid_cost.grid_hours(points, costs)
    assert by_model == {"ga": 2.0, "cs": 1.0}
    assert total == 3.0 and error == pytest.approx(1.0)
    text = grid_cost.table_text("study.yaml", points, costs, 2)
    assert text.startswith("`study.yaml`: packings 0..1 of seed 0")
    bound = cluster.packing_seconds("ga", 6, 16, 1.0) / 2.0
    assert f"| ga N 6 Na 16 mu 1 | 2 +- 1 | 20 | 0 | {bound:.2f} |" in text
    assert "| cs N 6 mu 1 | 2 +- 0 | 6 | 1 |" in text
    assert f"{records.GRID_COST_LINE}3 +- 1 measured (cs 1, ga 2), 5,400 packings" in text


def test_the_documents_take_the_latest_run_of_the_whole_grid(tmp_path):
    points = {("ga", 6, 16, 1.0): 3600}
    costs = {("ga", 6, 16, 1.0): (2.0, 0.5, 20.0, 0)}
    assert records.measured_cost("study.yaml", tmp_path) == ""
    (tmp_path / records.RECORDS).mkdir(parents=True)
    sections = [("2026-12-01T10:00:00, commit aaaaaaa", grid_cost.table_text(
                    "study.yaml", points, costs, 4)),
                ("2026-12-02T10:00:00, commit bbbbbbb", grid_cost.table_text(
                    "study.yaml", points, {k: (1.0, 0.25, 10.0, 0) for k in costs}, 4)),
                ("2026-12-03T10:00:00, commit ccccccc", grid_cost.table_text(
                    "study.yaml", points, costs, 4, sizes=[6]))]
    (tmp_path / records.RECORDS / records.GRID_COST).write_text(
        "# Grid cost\n" + "".join(f"\n## {h}\n\n{body}" for h, body in sections))
    text = records.measured_cost("study.yaml", tmp_path)
    assert text == (" Measured at every point: 1 +- 0 CPU-hours (ga 1; "
                    "`benchmarks/results/grid_cost.md`, 2026-12-02T10:00:00, commit bbbbbbb).")
    assert records.measured_cost("other.yaml", tmp_path) == ""


def test_a_run_measures_every_point_of_the_config(config, capsys):
    _, points = grid_cost.grid(config, [6])
    done = grid_cost.measure(dict(list(points.items())[:2]), {}, 2, 1)
    assert all(len(rows) == 2 for rows in done.values())
    for rows in done.values():
        assert all(cpu > 0 and evaluations > 0 and status == "ok"
                   for cpu, evaluations, status in rows)
    assert "[2/2 points" in capsys.readouterr().err
    costs = grid_cost.point_costs(done)
    assert all(math.isfinite(error) for _, error, _, _ in costs.values())
