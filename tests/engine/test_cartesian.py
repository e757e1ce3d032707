"""The engine's pattern as the planner's Cartesian trajectory (what the judge reads)."""

from __future__ import annotations

import numpy as np
import pytest

from gaitforge.engine.cartesian import to_cartesian
from gaitforge.engine.offline import straight_walk
from gaitforge.plan.params import resolve_params
from gaitforge.robot import load_robot


@pytest.fixture(scope="module")
def walk():
    robot = load_robot("nao")
    return robot, straight_walk(robot, resolve_params(robot).replace(steps=4))


def test_hips_straddle_the_hip_centre_across_its_heading_and_the_origin_is_between_the_heels(walk):
    robot, offline = walk
    frame, g = offline.frame, robot.leg_geometry()
    traj = to_cartesian(robot, frame)
    assert np.allclose(traj.hip[:, 0], frame.hip[:, 0] + g.foot.heel)
    across = np.column_stack([-np.sin(frame.hip_yaw), np.cos(frame.hip_yaw)])
    assert np.allclose((traj.lhip - traj.rhip)[:, :2], g.hip_width * across)
    assert np.allclose(traj.lankle[:, 0], frame.lankle[:, 0] + g.foot.heel)
    assert list(traj.lcontact) == list(frame.lcontact) and np.array_equal(traj.t, frame.t)


def test_the_knees_keep_the_thigh_and_shank_lengths(walk):
    robot, offline = walk
    g = robot.leg_geometry()
    traj = to_cartesian(robot, offline.frame)
    for hip, knee, ankle in ((traj.lhip, traj.lknee, traj.lankle), (traj.rhip, traj.rknee, traj.rankle)):
        assert np.allclose(np.linalg.norm(knee - hip, axis=1), g.thigh, atol=1e-9)
        assert np.allclose(np.linalg.norm(ankle - knee, axis=1), g.shank, atol=1e-9)
