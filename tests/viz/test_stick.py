"""The stick figure (viz/stick.py) is the robot's forward kinematics: its joints sit where the plan put them."""

from __future__ import annotations

import numpy as np
import pytest

from gaitforge.kinematics import joint_trajectory
from gaitforge.plan import default_params, plan_walk
from gaitforge.robot import load_robot
from gaitforge.viz.stick import key_times_figure, robot_height, skeleton


@pytest.fixture(scope="module", params=["nao-thesis", "nao"])
def walk(request):
    robot = load_robot(request.param)
    plan = plan_walk(robot, default_params(robot, steps=3))
    return plan, joint_trajectory(plan)


def test_the_legs_pass_through_the_planned_hips_knees_and_ankles(walk):
    plan, joints = walk
    index = np.arange(0, len(joints), 7)
    skel = skeleton(plan, joints, index)
    traj = plan.sample()
    for side in ("l", "r"):
        leg = skel.chains[f"{'left' if side == 'l' else 'right'} leg"]  # hip, knee, ankle, sole link, sole point
        assert leg.shape == (index.size, 5, 3)
        for k, point in ((0, "hip"), (2, "ankle")):
            planned = traj.point(f"{side}{point}")[index]
            assert np.abs(leg[:, k] - planned).max() < 1e-9, (side, point)
        # the knee where the legs' links put it: thigh and shank long, as the planner's geometry
        g = plan.geometry
        assert np.linalg.norm(leg[:, 1] - leg[:, 0], axis=1) == pytest.approx(np.full(index.size, g.thigh), abs=1e-9)
        assert np.linalg.norm(leg[:, 2] - leg[:, 1], axis=1) == pytest.approx(np.full(index.size, g.shank), abs=1e-9)


def test_the_soles_are_closed_rectangles_on_the_floor_when_flat(walk):
    plan, joints = walk
    skel = skeleton(plan, joints, np.array([0]))  # standing: both feet flat
    foot = plan.robot.foot
    for side in ("left", "right"):
        sole = skel.chains[f"{side} sole"][0]
        assert sole.shape == (5, 3)
        assert sole[0] == pytest.approx(sole[-1])  # closed
        assert sole[:, 2] == pytest.approx(np.zeros(5), abs=1e-9)
        assert np.ptp(sole[:, 0]) == pytest.approx(foot.heel + foot.toe, abs=1e-9)
        assert np.ptp(sole[:, 1]) == pytest.approx(foot.width, abs=1e-9)
    assert set(skel.colors) == set(skel.chains)


def test_the_trunk_stands_on_the_hip_centre_and_the_figure_is_taller_than_the_hips(walk):
    plan, joints = walk
    skel = skeleton(plan, joints)
    traj = plan.sample()
    assert skel.chains["trunk"][:, 0] == pytest.approx(traj.hip)
    assert robot_height(plan, skel) > plan.params.hip_height
    assert skel.com.shape == (len(joints), 3)


def test_the_key_times_figure_has_seven_panels_named_t0_to_t6(walk):
    plan, joints = walk
    fig = key_times_figure(plan, joints)
    titles = [ax.get_title() for ax in fig.axes]
    assert len(titles) == 7
    assert [t.split(" ")[0] for t in titles] == [f"t{i}" for i in range(7)]
