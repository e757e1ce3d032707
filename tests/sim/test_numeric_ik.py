"""Numerical leg IK on MuJoCo's Jacobians: FK(IK) = target on K1 and the simulated Nao."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

from gaitforge.errors import GaitParamsError
from gaitforge.kinematics import forward_kinematics
from gaitforge.kinematics.foot_pitch import fit_foot_pitch
from gaitforge.kinematics.ik import root_from_hip, trajectory_ik
from gaitforge.kinematics.leg_angles import METHODS, LegAngles, closed_form_legs, joint_ranges, solve_legs
from gaitforge.kinematics.rotations import foot_rotation
from gaitforge.plan import default_params, plan_walk
from gaitforge.robot import load_robot
from gaitforge.sim.numeric_ik import (
    IK_METHODS,
    WalkAngles,
    has_closed_form,
    legs_ik_numeric,
    mujoco_legs,
    trajectory_ik_numeric,
    walk_angles,
)

needs_rcsssmj = pytest.mark.skipif(
    not importlib.util.find_spec("rcsssmj"), reason="rcsssmj (Booster K1) is not installed"
)


def fk_errors(robot, traj, angles):
    """Largest ankle-point (m) and foot-rotation errors of gaitforge's own FK of ``angles``."""
    poses = forward_kinematics(robot, {n: angles[:, i] for i, n in enumerate(robot.leg_joint_names)},
                               root_position=root_from_hip(robot, traj.hip))
    pos = rot = 0.0
    for side, ankle, pitch in (("left", traj.lankle, traj.lfoot_pitch), ("right", traj.rankle, traj.rfoot_pitch)):
        chain = robot.legs[side]
        foot = robot.joint(chain[-1]).child
        point = robot.joint_anchor(chain[4]) - robot.joint_anchor(chain[5])
        pos = max(pos, float(np.abs(poses.point(foot, point) - ankle).max()))
        rot = max(rot, float(np.abs(poses.rotation[foot] - foot_rotation(pitch)).max()))
    return pos, rot


@needs_rcsssmj
def test_fk_of_ik_is_the_target_on_k1_over_a_short_walk():
    robot = fit_foot_pitch(load_robot("K1"))  # hip pitch → roll → yaw with offsets: no closed form
    traj = plan_walk(robot, default_params(robot, steps=4)).sample()
    result = trajectory_ik_numeric(robot, traj)
    assert result.max_error < 1e-9
    assert result.iterations[1:].max() <= 10  # warm-started samples converge in a few steps
    pos, rot = fk_errors(robot, traj, result.angles)
    assert pos < 1e-9 and rot < 1e-9


def test_fk_of_ik_is_the_target_on_the_simulated_nao_and_matches_the_closed_form():
    robot = load_robot("nao-simspark")
    # Small foot pitches: π/20 with the lateral sway needs HipYawPitch beyond its +1° limit.
    traj = plan_walk(robot, default_params(robot, steps=4, toe_off_pitch=0.02, heel_strike_pitch=0.02)).sample()
    result = trajectory_ik_numeric(robot, traj)
    pos, rot = fk_errors(robot, traj, result.angles)
    assert pos < 1e-9 and rot < 1e-9
    np.testing.assert_allclose(result.angles, trajectory_ik(robot, traj), atol=1e-8)


def test_shared_hip_yaw_pitch_keeps_both_at_zero_and_the_sole_flat():
    robot = load_robot("nao")
    traj = plan_walk(robot, default_params(robot, steps=4)).sample()
    solved = walk_angles(robot, traj, "shared")
    assert solved.method == "shared" and solved.clipped == 0
    names = robot.leg_joint_names
    assert np.abs(solved.angles[:, [names.index("LHipYawPitch"), names.index("RHipYawPitch")]]).max() == 0.0
    poses = forward_kinematics(robot, {n: solved.angles[:, i] for i, n in enumerate(names)},
                               root_position=root_from_hip(robot, traj.hip))
    foot = robot.joint(robot.legs["left"][-1]).child
    point = robot.joint_anchor(robot.legs["left"][4]) - robot.joint_anchor(robot.legs["left"][5])
    np.testing.assert_allclose(poses.point(foot, point), traj.lankle, atol=1e-9)
    sole_normal = poses.rotation[foot][:, :, 2]  # pitch and roll exact: the normal is the planned one
    np.testing.assert_allclose(sole_normal, foot_rotation(traj.lfoot_pitch)[:, :, 2], atol=1e-9)
    assert 0 < solved.foot_yaw < 0.1


def test_an_unreachable_target_is_a_one_line_error():
    robot = load_robot("nao-simspark")
    far = np.array([[0.0, 0.055, -1.0]])
    with pytest.raises(GaitParamsError, match="left leg cannot reach its foot target at t = 0.000 s"):
        legs_ik_numeric(robot, np.zeros((1, 3)), far, np.eye(3)[None], far * [1, -1, 1], np.eye(3)[None],
                        times=np.zeros(1))


def _one_path(robot, method):
    """walk_angles is :func:`solve_legs` with MuJoCo's solver, bit for bit, and within 1e-9 rad of the
    kinematics' own solver of the same method."""
    traj = plan_walk(robot, default_params(robot, steps=4)).sample()
    played = walk_angles(robot, traj)
    assert played.method == method and played.clipped == 0 and played.max_error < 1e-9
    exact = solve_legs(robot, traj, numeric=mujoco_legs)
    assert np.array_equal(played.angles, exact.angles) and played.foot_yaw == exact.foot_yaw
    own = solve_legs(robot, traj)
    assert own.method == method
    np.testing.assert_allclose(played.angles, own.angles, atol=1e-9)
    assert abs(played.foot_yaw - own.foot_yaw) < 1e-9


def test_the_playback_angles_are_the_one_paths_on_the_nao():
    """The Nao's shared method: MuJoCo's solver and the closed form held at 0 solve one problem; ``analytic``
    is joint_trajectory's IK clipped to the ranges; the old names are the one path's."""
    assert (WalkAngles, IK_METHODS, has_closed_form) == (LegAngles, METHODS, closed_form_legs)
    _one_path(load_robot("nao"), "shared")
    robot = load_robot("nao-simspark")
    traj = plan_walk(robot, default_params(robot, steps=4)).sample()
    analytic = walk_angles(robot, traj, "analytic")
    assert analytic.clipped > 0  # its HipYawPitch range (−90°..1°) cuts the free legs' solution
    assert np.array_equal(analytic.angles, np.clip(trajectory_ik(robot, traj), *joint_ranges(robot)))


@needs_rcsssmj
def test_the_playback_angles_are_the_one_paths_on_k1():
    """K1 (no closed form): MuJoCo's solver and Newton's, its foot pitch fitted to its ankle range."""
    _one_path(fit_foot_pitch(load_robot("K1")), "numeric")
