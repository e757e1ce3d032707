"""The plan's state record: what the planner evaluates, and all the judges need to import."""

from __future__ import annotations

import subprocess
import sys

import numpy as np

from gaitforge.plan import default_params, plan_walk
from gaitforge.plan.state import PlanState
from gaitforge.robot import load_robot


def test_the_planner_evaluates_to_a_plan_state():
    plan = plan_walk(load_robot("nao-thesis"), default_params(load_robot("nao-thesis"), steps=4))
    t = np.linspace(0.0, 1.0, 5)
    state = plan.evaluate(t)
    assert isinstance(state, PlanState)
    assert state.hip.shape == state.lankle.shape == state.rankle.shape == (5, 3)
    assert state.lfoot_pitch.shape == state.rfoot_pitch.shape == (5,)


def test_the_record_loads_without_scipy():
    code = "import sys, gaitforge.plan.state; print('scipy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"
