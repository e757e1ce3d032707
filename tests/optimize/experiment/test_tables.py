"""The experiment's tables: rows from the summaries, Table 5-2 beside the thesis', falls per condition."""

from __future__ import annotations

import csv
import math

import pytest

from gaitforge.optimize.experiment.config import ExperimentConfig
from gaitforge.optimize.experiment.runs import Job
from gaitforge.optimize.experiment.tables import (
    RESULT_COLUMNS,
    fmt,
    result_row,
    results_markdown,
    robustness_markdown,
    robustness_row,
    robustness_totals,
    write_csv,
)
from gaitforge.plan import default_params
from gaitforge.plan.params import HIP_PARAMETERS
from gaitforge.robot import load_robot

SUMMARY = {"time_s": 300.0, "steps": 250, "falls": 3, "distance_m": 12.5, "speed_mps": 12.5 / 300, "path_m": 13.0,
           "heading_drift_rad": 0.2, "torso_pitch_rms_rad": 0.05, "torso_roll_rms_rad": 0.04,
           "planned_torque_ratio": {"LKneePitch": 0.7, "RKneePitch": 1.2}, "over_limit": ["RKneePitch"],
           "closed_loop": False}


def _row(variant: str = "splines"):
    robot = load_robot("nao")
    return result_row(variant, SUMMARY, default_params(robot))


def test_a_result_row_carries_the_summary_the_torque_peak_and_the_hip_parameters():
    row = _row()
    assert row["steps"] == 250 and row["planned_torque_ratio_max"] == 1.2 and row["planned_over_limit"] == 1
    assert row["planner"] == "spline" and row["closed_loop"] is False and set(HIP_PARAMETERS) <= set(row)
    assert row["energy_j"] is None  # not in the summary: an empty cell, not a made-up number


def test_a_server_trials_heading_drift_in_degrees_fills_the_radians_column():
    params = default_params(load_robot("nao"))
    row = result_row("best", {"steps": 10, "heading_drift_deg": 9.0}, params)
    assert row["heading_drift_rad"] == pytest.approx(math.radians(9.0))
    assert result_row("best", {"steps": 10}, params)["heading_drift_rad"] is None


def test_table_5_2_puts_the_thesis_numbers_beside_the_measured_ones(tmp_path):
    config = ExperimentConfig(duration=300.0, seed=2, variants=("splines", "splines+closed-loop"))
    table = results_markdown("nao", config, [_row(), _row("splines+closed-loop")], None)
    assert table.startswith("# Table 5-2 in MuJoCo: nao, 300 s per variant, seed 2")
    assert "| splines | 250 | 3 | 12.50 | 0.042 | 13.0 | 0.20 | 0.050 / 0.040 | 1.20 | splines | 234 | 17 |" in table
    assert "| splines+closed-loop | 250 | 3 |" in table and "| — | — | — |" in table  # no thesis row
    assert "flat floor, no pushes, nominal model" in table
    write_csv(tmp_path / "results.csv", RESULT_COLUMNS, [_row()])
    with (tmp_path / "results.csv").open() as handle:
        (written,) = csv.DictReader(handle)
    assert written["steps"] == "250" and written["energy_j"] == ""


def test_robustness_totals_sum_the_falls_per_variant_and_condition():
    job = Job("splines", "pushes", 0, "nao", {}, "x", 10.0, "spline", 20.0, 1.0, 1.0)
    rows = [robustness_row(job, {**SUMMARY, "falls": f, "pushes": [1, 2]}) for f in (2, 0, 5)]
    rows.append(robustness_row(Job("splines", "mass x0.9", 0, "nao", {}, "y", 10.0, "spline", 0.0, 0.9, 1.0),
                               {**SUMMARY, "falls": 1}))
    assert rows[0]["pushes"] == 2 and rows[-1]["mass_scale"] == 0.9
    totals = robustness_totals(rows)
    assert totals == {"splines": {"pushes": {"falls": 7, "runs": 3, "per_seed": [2, 0, 5]},
                                  "mass x0.9": {"falls": 1, "runs": 1, "per_seed": [1]}}}
    config = ExperimentConfig(duration=10.0, seeds=3, variants=("splines",))
    table = robustness_markdown("nao", config, rows, [{"variant": "splines", "falls": 4}])
    assert "| splines | 4 | 7 (2, 0, 5) | 1 |" in table and "push seeds 0..2" in table


def test_cells_are_dashes_for_nothing_and_words_for_booleans():
    assert [fmt(None), fmt(True), fmt(False), fmt(0.12345), fmt(0.12345, 1), fmt(7)] == \
        ["—", "yes", "no", "0.123", "0.1", "7"]
