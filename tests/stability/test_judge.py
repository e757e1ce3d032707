"""A whole walk judged (gaitforge.stability.judge): the walk's and the cycle's figures, a sampled trajectory."""

import json

import numpy as np
import pytest

from gaitforge.plan import default_params, plan_walk
from gaitforge.robot import load_robot
from gaitforge.stability.cycle import cycle_score, cycle_times
from gaitforge.stability.judge import judge_plan, judge_trajectory
from gaitforge.stability.zmp import plan_zmp


@pytest.fixture(scope="module")
def thesis_plan():
    robot = load_robot("nao-thesis")
    return plan_walk(robot, default_params(robot, steps=6))


def test_a_plan_is_judged_over_every_sample_and_its_cycle(thesis_plan):
    plan = thesis_plan
    judged = judge_plan(plan)
    assert len(judged.margin) == len(judged.traj) == plan.times().size
    assert judged.cycle is not None and judged.objective is judged.cycle
    assert judged.cycle.J == pytest.approx(cycle_score(plan.robot, plan.params).J)
    t = cycle_times(plan.params)
    assert judged.cycle_window == (pytest.approx(t[0]), pytest.approx(t[-1] + plan.params.dt))
    assert judged.walk.min_margin == pytest.approx(float(np.min(judged.margin)))
    for a, b in judged.outside:  # every reported interval is a run of samples outside
        inside = (judged.traj.t >= a - 1e-12) & (judged.traj.t <= b + 1e-12)
        assert (judged.margin[inside] < 0).all()
    summary = judged.summary()
    json.dumps(summary)  # plain numbers
    assert summary["J_window"] == "cycle" and summary["model"] == "seven-link"
    assert summary["J"] == pytest.approx(judged.cycle.J)
    assert summary["violations"]["outside_samples"] == judged.walk.outside_samples


def test_a_short_walk_reports_j_over_the_walk():
    robot = load_robot("nao-thesis")
    judged = judge_plan(plan_walk(robot, default_params(robot, steps=4)))
    assert judged.cycle is None and judged.cycle_window is None and judged.objective is judged.walk
    assert judged.summary()["J_window"] == "walk" and "cycle" not in judged.summary()


def test_a_sampled_trajectory_is_judged_with_the_thesis_differences(thesis_plan):
    plan = thesis_plan
    traj = plan.sample()
    judged = judge_trajectory(plan.robot, traj)
    assert judged.cycle is None and judged.zmp.accel == "three-point"
    reference = plan_zmp(plan, traj.t, accel="three-point")
    np.testing.assert_allclose(judged.zmp.zmp, reference.zmp, atol=1e-9)  # the file's knees are the planner's
    whole = judge_trajectory(plan.robot, traj, edge_contact=False)
    assert whole.walk.min_margin > judged.walk.min_margin  # whole soles: a wider region
