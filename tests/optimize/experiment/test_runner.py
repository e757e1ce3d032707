"""The experiment from start to end on a short walk: tables, per-variant folders, the summary."""

from __future__ import annotations

import json

import pytest

from gaitforge.optimize.experiment import ExperimentConfig, run_experiment
from gaitforge.plan import default_params
from gaitforge.robot import load_robot


def test_a_short_experiment_writes_its_tables_and_summary(tmp_path):
    robot = load_robot("nao")
    config = ExperimentConfig(duration=1.5, seed=0, variants=("taiji-reconstruction", "splines+closed-loop"),
                              progress=False)
    summary = run_experiment("nao", default_params(robot), tmp_path, config)
    assert set(summary["variants"]) == {"taiji-reconstruction", "splines+closed-loop"} and summary["pso"] is None
    assert summary["variants"]["splines+closed-loop"]["closed_loop"] is True
    assert summary["thesis_table_5_2"] == {"taiji-reconstruction": {"row": "no splines, no PSO", "steps": 163,
                                                                     "falls": 25, "time_s": 300.0}}
    assert summary["results_md"] == (tmp_path / "results.md").read_text()
    on_disk = json.loads((tmp_path / "summary.json").read_text())
    assert "results_md" not in on_disk and on_disk["files"] == sorted(
        ["results.csv", "results.md", "summary.json", "taiji-reconstruction/", "splines+closed-loop/"])
    for variant in summary["variants"]:
        assert json.loads((tmp_path / variant / "summary.json").read_text())["time_s"] == pytest.approx(1.5)
