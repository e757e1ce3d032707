"""The PSO of the +pso variants: the best hip parameters in the box (4.11), its files, deterministic."""

from __future__ import annotations

import json

import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.optimize.experiment.hip_pso import optimise_hip
from gaitforge.plan import default_params
from gaitforge.robot import load_robot


def test_the_pso_searches_the_box_and_writes_the_best_gait(tmp_path):
    robot = load_robot("nao")
    params = default_params(robot)
    report = optimise_hip(robot, params, seed=1, budget=80, out=tmp_path / "pso")
    assert report["evaluations"] == 80 and report["seed"] == 1
    box = report["bounds"]
    for name, value in report["after"]["hip"].items():  # the swarm starts at random in the box (4.11), not at the
        k = box["names"].index(name)                     # default gait, so two generations need not beat it
        assert box["low"][k] <= value <= box["high"][k]
    assert report["after"]["score"] > -1e3 and report["before"]["hip"] == dict(zip(box["names"], params.hip_vector))
    assert report["params"].hip_vector == tuple(report["after"]["hip"].values())
    saved = json.loads((tmp_path / "pso" / "summary.json").read_text())
    assert saved["command"] == "experiment.pso" and "params" not in saved
    assert (tmp_path / "pso" / "best_gait.json").exists()
    again = optimise_hip(robot, params, seed=1, budget=80)
    assert again["after"] == report["after"]


def test_a_budget_below_one_swarm_is_refused():
    robot = load_robot("nao-thesis")
    with pytest.raises(GaitforgeError, match="budget 20 is smaller than one population of 40"):
        optimise_hip(robot, default_params(robot), seed=0, budget=20)
