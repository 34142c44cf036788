"""fricjam.cluster: the cost per packing is the bound benchmarks/scaling.py fits to its
recorded table, it lies above every point of that table, and the SLURM profile's time
limits are its job_minutes."""

import sys
from types import SimpleNamespace

import pytest
import yaml

from fricjam import cluster
from helpers import ROOT

sys.path.insert(0, str(ROOT / "benchmarks"))
import asperity_cost  # noqa: E402
import scaling  # noqa: E402

RECORD = ROOT / "benchmarks" / "results" / "scaling.md"
ASPERITY_RECORD = ROOT / "benchmarks" / "results" / "asperity_cost.md"
PROFILE = ROOT / "workflow" / "profiles" / "slurm" / "config.yaml"


def recorded_points():
    """The points of the scaling record's section that ``PACKING_COST`` is fitted to."""
    from fricjam.records import section

    _, body = section(RECORD.read_text(), cluster.PACKING_COST_RECORD)
    return scaling.recorded_points(body)


def test_packing_cost_is_the_bound_fitted_to_its_record():
    assert cluster.PACKING_COST == scaling.packing_cost_bound(recorded_points(), 96, 768)


def test_the_bound_lies_above_every_recorded_mean():
    for row in recorded_points():
        assert cluster.packing_seconds(row["model"], row["N"], 16, row["mu"]) >= (
            row["cpu_s_mean"]), row


def test_asperity_factors_are_those_of_their_record():
    from fricjam.records import section

    _, body = section(ASPERITY_RECORD.read_text(), cluster.ASPERITY_FACTOR_RECORD)
    assert cluster.ASPERITY_FACTOR == asperity_cost.recorded_factors(body)


def test_asperity_factors_are_the_rounded_up_cpu_ratios():
    table = {(16, 0.1): (2.0, 0, {}), (16, 1.0): (1.0, 0, {}), (32, 0.1): (3.0, 0, {}),
             (32, 1.0): (1.234, 0, {}), (8, 0.1): (1.0, 0, {}), (8, 1.0): (0.5, 0, {})}
    assert asperity_cost.asperity_factors(table) == {8: ((0.1, 0.5), (1.0, 0.5)),
                                                     32: ((0.1, 1.5), (1.0, 1.24))}
    text = asperity_cost.table_text(48, 2, table)
    assert asperity_cost.recorded_factors(text) == asperity_cost.asperity_factors(table)


def test_asperity_factor_interpolates_the_table(monkeypatch):
    monkeypatch.setattr(cluster, "ASPERITY_FACTOR", {8: ((0.01, 0.8), (1.0, 0.6)),
                                                     32: ((0.01, 3.0), (1.0, 1.4))})
    factor = cluster.asperity_factor
    assert factor("cs", 0, 0.01) == factor("frictionless", 0, 1.0) == 1.0
    assert factor("ga", 16, 0.01) == factor("ga", 16, 1.0) == 1.0
    assert factor("ga", 32, 0.01) == pytest.approx(3.0)
    assert factor("ga", 32, 0.1) == pytest.approx(2.2)  # halfway in log mu
    assert factor("ga", 32, 1e-4) == pytest.approx(3.0)  # the nearest measured mu
    assert factor("ga", 24, 1.0) == pytest.approx(1.2)  # between 16 and 32
    assert factor("ga", 64, 1.0) == pytest.approx(2.2)  # along the 16-32 segment
    assert factor("ga", 12, 1.0) == pytest.approx(0.8)
    assert factor("ga", 4, 1.0) == pytest.approx(0.6)  # never below the least factor


def test_a_bound_refitted_to_dearer_packings_is_higher():
    dearer = [row | {"cpu_s_mean": 2 * row["cpu_s_mean"]} if row["model"] == "cs" else row
              for row in recorded_points()]
    bound = scaling.packing_cost_bound(dearer, 96, 768)
    assert bound["cs"][0] > cluster.PACKING_COST["cs"][0]
    assert bound["ga"] == cluster.PACKING_COST["ga"]


def test_recorded_points_read_back_the_table_study_table_writes():
    points = recorded_points()
    again = scaling.recorded_points(scaling.study_table(points, 96, 768))
    assert again == points


def test_job_minutes_pays_start_up_and_twice_the_batch_and_doubles_on_retry():
    seconds = cluster.packing_seconds("cs", 96, 0, 1.0)
    assert cluster.job_minutes("cs", 96, 0, 1.0, 100) == 5 + int(2 * 100 * seconds / 60)
    assert cluster.job_minutes("cs", 96, 0, 1.0, 100, attempt=2) == 2 * cluster.job_minutes(
        "cs", 96, 0, 1.0, 100)


@pytest.mark.parametrize("rule", ["pack", "response"])
def test_the_slurm_profile_time_limit_is_job_minutes_of_the_paper_batch(rule):
    expression = yaml.safe_load(PROFILE.read_text())["set-resources"][rule]["runtime"]
    batch = yaml.safe_load((ROOT / "config" / "paper.yaml").read_text())["packings_per_seed"]
    for model, n, na in (("ga", 96, 32), ("cs", 48, 0), ("frictionless", 24, 0)):
        wildcards = SimpleNamespace(model=model, N=str(n), Na=str(na), mu="0.001", seed="0")
        for attempt in (1, 2):
            assert eval(expression, {"wildcards": wildcards, "attempt": attempt}) == (
                cluster.job_minutes(model, n, na, 0.001, batch, attempt))


def test_study_cost_sums_every_seed_of_every_point_at_its_bound():
    config = {"seeds": 3, "packings_per_seed": 4,
              "studies": [{"model": "ga", "N": [12, 24], "Na": [16], "mu": [0.1, 1]},
                          {"model": "cs", "N": [12], "mu": [1], "packings_per_seed": 2}]}
    cost = cluster.study_cost(config)
    seconds = 3 * (4 * sum(cluster.packing_seconds("ga", n, 16, mu)
                           for n in (12, 24) for mu in (0.1, 1))
                   + 2 * cluster.packing_seconds("cs", 12, 0, 1))
    assert cost == {"points": 5, "packings": 3 * (4 * 4 + 2),
                    "cpu_hours": pytest.approx(seconds / 3600)}


def test_remeasured_replaces_only_the_model_s_rows(monkeypatch):
    """scaling.py --remeasure: the model's rows take the means of fresh packings (here a
    stand-in cost), the other models' rows stay as recorded."""
    points = recorded_points()
    monkeypatch.setattr(scaling, "_packing_cost",
                        lambda job: (job[1] * (job[4] + 1), 10 * job[1], "ok"))
    fresh = scaling.remeasured(points, "cs", 2, workers=1)
    assert [r for r in fresh if r["model"] != "cs"] == [r for r in points if r["model"] != "cs"]
    cs = [r for r in fresh if r["model"] == "cs"]
    assert len(cs) == sum(r["model"] == "cs" for r in points)
    for row in cs:
        assert row["cpu_s_mean"] == 1.5 * row["N"] and row["force_evaluations_mean"] == 10 * row["N"]
