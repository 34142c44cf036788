"""benchmarks/cs_tail.py: a packing's evaluations split into approach, long relaxations and
search add up to its total, the ratchet counts empty states at or above the latest jammed
density, and the table dissects the dearest packings."""

import sys

import numpy as np

from helpers import ROOT

sys.path.insert(0, str(ROOT / "benchmarks"))
import cs_tail  # noqa: E402


def test_ratchet_counts_empty_states_at_or_above_the_latest_jammed_density():
    # jammed at 1.0; empty below it (0.9), empty back at it (a ratchet step), empty above it
    # (another), jammed again at 1.2, empty below (0.8 < 1.2 - 0.25 * 0.4)
    phi = np.array([1.0, 0.9, 1.0, 1.1, 1.2, 0.8])
    jammed = np.array([True, False, False, False, True, False])
    assert cs_tail.ratchet_steps(phi, jammed) == 2


def test_ratchet_allows_a_quarter_of_the_last_step_below_the_jammed_density():
    phi = np.array([1.0, 0.96, 0.99])  # 0.99 >= 1.0 - 0.25 * 0.03 is false; 0.999 is not
    jammed = np.array([True, False, False])
    assert cs_tail.ratchet_steps(phi, jammed) == 0
    assert cs_tail.ratchet_steps(np.array([1.0, 0.96, 0.999]), jammed) == 1


def test_a_packings_parts_add_up_to_its_evaluations():
    row = cs_tail.dissect((12, 1.0, 0, {}))
    assert row["status"] == "ok"
    assert row["approach"] + row["long"] + row["search"] == row["evaluations"] > 0
    assert 0 <= row["ratchet"] <= row["search_relaxations"]


def test_the_row_dissects_the_dearest_packings():
    rows = [{"k": k, "status": "ok", "evaluations": 100.0, "approach": 60.0, "long": 0.0,
             "search": 40.0, "search_relaxations": 10, "ratchet": 0} for k in range(19)]
    rows.append({"k": 19, "status": "ok", "evaluations": 1100.0, "approach": 100.0,
                 "long": 700.0, "search": 300.0, "search_relaxations": 50, "ratchet": 20})
    cells = [c.strip() for c in cs_tail.table_row(1.0, rows).strip("|").split("|")]
    mean, median = 3000.0 / 20, 100.0
    assert cells[:5] == ["1", "20", f"{mean:.3g}", f"{median:.3g}", f"{mean / median:.2f}"]
    # one dearest packing (5% of 20): its share of all evaluations and how it spent them
    assert cells[5:10] == ["1", f"{1100 / 3000:.2f}", "0.09", "0.64", "0.27"]
    assert cells[10:] == ["1", "0", "50 (10)", "20 (0)"]
