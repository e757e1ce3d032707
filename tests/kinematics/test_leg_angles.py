"""The one path from a planned walk to leg angles (kinematics/leg_angles.py): the method choice per robot,
the clipping, the entry points that ride on it giving its angles to the last bit."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

import gaitforge.robot as robots
from gaitforge.errors import GaitforgeError, UnknownChoiceError
from gaitforge.kinematics import foot_rotation, forward_kinematics, joint_trajectory, trajectory_ik
from gaitforge.kinematics.ik import leg_targets, root_from_hip
from gaitforge.kinematics.leg_angles import (
    HIP_YAW_PITCH,
    clip_to_ranges,
    closed_form_legs,
    foot_yaw,
    hip_yaw_pitch_pair,
    joint_ranges,
    leg_method,
    solve_legs,
)
from gaitforge.plan import default_params, plan_walk
from gaitforge.robot import load_robot

booster = pytest.mark.skipif(not importlib.util.find_spec("rcsssmj"), reason="rcsssmj (K1, T1) is not installed")


def _walk(name: str, steps: int = 4):
    robot = load_robot(name)
    return robot, plan_walk(robot, default_params(robot, steps=steps)).sample()


@pytest.mark.parametrize(("name", "method"), [("nao", "shared"), ("nao-simspark", "shared"), ("nao-thesis", "shared"),
                                              pytest.param("K1", "numeric", marks=booster),
                                              pytest.param("T1", "numeric", marks=booster)])
def test_auto_picks_the_method_the_legs_allow(name, method):
    robot = load_robot(name)
    assert leg_method(robot) == method
    assert closed_form_legs(robot) == (method == "shared")
    assert hip_yaw_pitch_pair(robot) == (method == "shared")


def test_closed_form_legs_without_the_hip_yaw_pitch_pair_are_analytic(tmp_path):
    preset = Path(robots.__file__).parent / "presets" / "nao-thesis.json"
    renamed = tmp_path / "renamed.json"
    renamed.write_text(preset.read_text().replace("HipYawPitch", "HipYaw"))
    robot = load_robot(str(renamed))
    assert closed_form_legs(robot) and not hip_yaw_pitch_pair(robot)
    assert leg_method(robot) == "analytic"
    with pytest.raises(GaitforgeError, match="has no shared joints LHipYawPitch and RHipYawPitch"):
        leg_method(robot, "shared")


def test_a_bad_method_or_hold_is_a_one_line_error():
    robot, traj = _walk("nao-thesis", 2)
    with pytest.raises(UnknownChoiceError, match="unknown IK method 'closed' .choose from auto, analytic"):
        solve_legs(robot, traj, "closed")
    with pytest.raises(GaitforgeError, match="hip_yaw_pitch 'zero' applies to the analytic IK method, not 'shared'"):
        solve_legs(robot, traj, "auto", hip_yaw_pitch="zero")


@pytest.mark.parametrize("mode", ["free", "shared", "zero", 0.01])
def test_joint_trajectory_is_the_analytic_method_to_the_last_bit(mode):
    robot, traj = _walk("nao-thesis")
    solved = solve_legs(robot, traj, "analytic", hip_yaw_pitch=mode, clip=False)
    joints = joint_trajectory(traj, robot, hip_yaw_pitch=mode)
    assert solved.method == "analytic" and solved.clipped == 0 and solved.max_error == 0.0
    assert np.array_equal(joints.angles, solved.angles)
    assert np.array_equal(trajectory_ik(robot, traj, mode), solved.angles)


def test_clipping_clips_counts_and_reports_the_largest_excess():
    robot = load_robot("nao-simspark")
    low, high = joint_ranges(robot)
    angles = np.tile((low + high) / 2, (4, 1))
    angles[1, 0] = high[0] + 0.05  # LHipYawPitch 0.05 rad above its +1° limit
    angles[2, 3] = low[3] - 0.02
    angles[3, 4] = high[4] + 1e-10  # within the tolerance: clipped, not counted
    within, clipped, excess = clip_to_ranges(robot, angles)
    assert clipped == 2 and excess == pytest.approx(0.05)
    assert within[1, 0] == high[0] and within[2, 3] == low[3] and within[3, 4] == high[4]
    assert np.array_equal(within[0], angles[0])


def test_simspark_nao_free_legs_are_clipped_and_counted():
    """SimSpark's Nao allows HipYawPitch −90°..1°: the exact free IK of its gait leaves the range, clipped."""
    robot, traj = _walk("nao-simspark")
    raw = solve_legs(robot, traj, "analytic", clip=False)
    clipped = solve_legs(robot, traj, "analytic")
    low, high = joint_ranges(robot)
    assert clipped.clipped == raw.clipped > 0
    assert np.array_equal(clipped.angles, np.clip(raw.angles, low, high))
    assert (raw.angles > high + 1e-3).any()


def test_shared_holds_the_pair_at_zero_and_meets_the_sole_normal():
    robot, traj = _walk("nao")
    solved = solve_legs(robot, traj)  # auto: shared; this package's solver, the closed form held at 0
    names = robot.leg_joint_names
    assert solved.method == "shared"
    assert np.abs(solved.angles[:, [names.index(n) for n in HIP_YAW_PITCH]]).max() == 0.0
    assert np.array_equal(solved.angles, trajectory_ik(robot, traj, "zero"))
    poses = forward_kinematics(robot, {n: solved.angles[:, i] for i, n in enumerate(names)},
                               root_position=root_from_hip(robot, traj.hip))  # fmt: skip
    for side, pitch in (("left", traj.lfoot_pitch), ("right", traj.rfoot_pitch)):
        foot = robot.joint(robot.legs[side][-1]).child
        np.testing.assert_allclose(poses.rotation[foot][:, :, 2], foot_rotation(pitch)[:, :, 2], atol=1e-12)
    assert 0.01 < solved.foot_yaw < 0.1
    assert solved.foot_yaw == foot_yaw(robot, solved.angles)
    assert solve_legs(robot, traj, "analytic").foot_yaw == 0.0  # free legs: the foot's yaw is exact


def test_numeric_without_a_solver_is_newton_and_meets_the_closed_form():
    robot, traj = _walk("nao-thesis")
    numeric = solve_legs(robot, traj, "numeric")
    assert numeric.method == "numeric"
    np.testing.assert_allclose(numeric.angles, solve_legs(robot, traj, "analytic").angles, atol=1e-9)


def test_a_numeric_solver_gets_the_targets_and_the_locked_pair():
    robot, traj = _walk("nao-thesis", 2)
    calls = []

    def solver(robot, targets, *, locked, free_yaw):
        calls.append((locked, free_yaw))
        np.testing.assert_array_equal(targets.root, root_from_hip(robot, traj.hip))
        np.testing.assert_array_equal(targets.lankle, traj.lankle)
        return trajectory_ik(robot, traj, "zero" if locked else "free"), 1e-12, 3

    shared = solve_legs(robot, traj, "shared", numeric=solver)
    free = solve_legs(robot, traj, "numeric", numeric=solver)
    assert calls == [(dict.fromkeys(HIP_YAW_PITCH, 0.0), True), (None, False)]
    assert (shared.max_error, shared.clipped, free.clipped) == (1e-12, 3, 3)
    assert shared.foot_yaw > 0 and free.foot_yaw == 0.0
    assert solve_legs(robot, traj, "analytic", numeric=solver).clipped == 0  # analytic never asks it
    assert len(calls) == 2


def test_a_planner_state_without_times_has_the_same_targets():
    """leg_targets reads any record with the tracks (a PlanState has no ``t``): the same angles."""
    robot = load_robot("nao-thesis")
    plan = plan_walk(robot, default_params(robot, steps=2))
    traj = plan.sample()
    state = plan.evaluate(traj.t)
    aim = leg_targets(robot, state)
    assert aim.t is None and np.array_equal(aim.root, leg_targets(robot, traj).root)
    assert np.array_equal(trajectory_ik(robot, state), trajectory_ik(robot, traj))
