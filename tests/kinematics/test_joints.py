"""Joint trajectories and their limits (kinematics/joints.py), on synthetic angle tracks."""

from __future__ import annotations

import numpy as np
import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.gaits import gait_path
from gaitforge.kinematics.joints import (
    JointLimitError,
    JointTrajectory,
    check_joint_limits,
    clamp_to_limits,
    joint_summary,
    joint_trajectory,
    read_joint_csv,
    sampled_velocities,
)
from gaitforge.plan import plan_walk
from gaitforge.plan.params import resolve_params
from gaitforge.robot import load_robot

DT = 0.01


@pytest.fixture(scope="module")
def robot():
    return load_robot("nao-thesis")


def track(robot, n=101):
    """Every leg joint at the middle of its range, not moving."""
    mid = np.array([sum(robot.joint(j).range) / 2 for j in robot.leg_joint_names])
    return np.arange(n) * DT, np.tile(mid, (n, 1))


def test_a_track_inside_every_limit_has_no_violations(robot):
    t, q = track(robot)
    assert check_joint_limits(robot, t, q, sampled_velocities(t, q)) == []


def test_an_angle_beyond_its_range_is_one_episode_named_by_joint_time_and_peak(robot):
    t, q = track(robot)
    knee = robot.leg_joint_names.index("LKneePitch")
    high = robot.joint("LKneePitch").range[1]
    q[20:31, knee] = high + np.concatenate([np.linspace(0.01, 0.05, 6), np.linspace(0.04, 0.01, 5)])
    (v,) = check_joint_limits(robot, t, q)
    assert (v.joint, v.kind) == ("LKneePitch", "upper")
    assert v.start == pytest.approx(0.20) and v.end == pytest.approx(0.30)
    assert v.t == pytest.approx(0.25) and v.value == pytest.approx(high + 0.05)
    assert v.limit == high
    assert v.message() == (f"LKneePitch reaches {high + 0.05:.3f} rad at t = 0.250 s, "
                           f"above its upper limit {high:.3f} rad")
    assert v.to_dict()["message"] == v.message()


def test_two_episodes_and_a_lower_limit_come_in_time_order(robot):
    t, q = track(robot)
    roll = robot.leg_joint_names.index("RAnkleRoll")
    low = robot.joint("RAnkleRoll").range[0]
    q[60:63, roll] = low - 0.02
    q[10:12, roll] = low - 0.01
    found = check_joint_limits(robot, t, q)
    assert [(v.joint, v.kind, round(v.start, 6)) for v in found] == [("RAnkleRoll", "lower", 0.10),
                                                                      ("RAnkleRoll", "lower", 0.60)]
    assert "below its lower limit" in found[0].message()


def test_a_joint_too_fast_is_a_speed_violation(robot):
    t, q = track(robot)
    pitch = robot.leg_joint_names.index("RHipPitch")
    limit = robot.joint("RHipPitch").max_speed
    v = np.zeros_like(q)
    v[40:45, pitch] = -1.5 * limit  # |velocity| counts, either direction
    (found,) = check_joint_limits(robot, t, q, v)
    assert (found.joint, found.kind) == ("RHipPitch", "speed")
    assert found.value == pytest.approx(1.5 * limit) and found.limit == limit
    assert "above its speed limit" in found.message()


def test_the_error_is_one_line_with_the_first_violation_the_count_and_the_way_out(robot):
    t, q = track(robot)
    for name, offset in (("LHipYawPitch", 0.3), ("RKneePitch", 0.2)):
        j = robot.leg_joint_names.index(name)
        q[50:52, j] = robot.joint(name).range[1] + offset
    error = JointLimitError(check_joint_limits(robot, t, q))
    text = str(error)
    assert "\n" not in text and len(error.violations) == 2
    assert text.startswith("LHipYawPitch reaches")
    assert "(and 1 more violation)" in text
    assert "clamp_joints" in text and "hip_yaw_pitch 'zero'" in text  # a HipYawPitch range violation


def test_clamping_keeps_the_range_and_the_speed_limit(robot):
    t, q = track(robot)
    knee = robot.leg_joint_names.index("LKneePitch")
    low, high = robot.joint("LKneePitch").range
    q[:, knee] = np.where(np.arange(len(t)) < 50, low - 0.1, high + 0.1)  # out of range, and a jump
    out = clamp_to_limits(robot, t, q)
    assert out[:, knee].min() >= low and out[:, knee].max() <= high
    speeds = np.abs(np.diff(out, axis=0)) / DT
    limits = np.array([robot.joint(j).max_speed for j in robot.leg_joint_names])
    assert np.all(speeds <= limits * (1 + 1e-9))
    assert out[-1, knee] == pytest.approx(high)  # it catches up with the target after lagging
    assert check_joint_limits(robot, t, out, sampled_velocities(t, out, edge_order=1)) == []


def test_trajectory_accessors_summary_and_csv_round_trip(robot, tmp_path):
    t, q = track(robot, n=21)
    q[:, 3] += np.sin(t)
    joints = JointTrajectory(t, robot.leg_joint_names, q, sampled_velocities(t, q))
    assert len(joints) == 21
    assert joints.angle("LKneePitch") == pytest.approx(q[:, 3])
    assert joints.velocity("LKneePitch") == pytest.approx(np.cos(t), abs=1e-3)
    assert set(joints.as_dict()) == set(robot.leg_joint_names)
    with pytest.raises(GaitforgeError, match="no joint 'Elbow'"):
        joints.angle("Elbow")
    summary = joint_summary(robot, joints)
    assert summary["joint_limit_violations"] == [] and summary["joints_clamped"] is False
    assert summary["max_joint_speed"]["LKneePitch"]["max_rad_s"] == pytest.approx(1.0, abs=1e-3)
    assert summary["max_joint_speed_fraction"] == pytest.approx(1.0 / robot.joint("LKneePitch").max_speed, rel=1e-3)
    back = read_joint_csv(joints.write_csv(tmp_path / "joints.csv"), robot)
    assert back.names == robot.leg_joint_names
    assert back.angles == pytest.approx(q, abs=1e-11) and back.t == pytest.approx(t)


def test_auto_on_legs_that_cannot_hold_hip_yaw_pitch_raises_the_exact_iks_violations():
    """K1's legs have no Nao HipYawPitch to hold: a gait too fast for them is a speed violation ("auto" tried
    free, then could not try shared or zero), not an error about the Nao's leg structure."""
    k1 = load_robot("K1")
    params = resolve_params(k1, str(gait_path("K1-rcssservermj.json")))
    with pytest.raises(JointLimitError, match="speed limit"):
        joint_trajectory(plan_walk(k1, params), hip_yaw_pitch="auto")
    clamped = joint_trajectory(plan_walk(k1, params), clamp=True, hip_yaw_pitch="auto")
    assert clamped.clamped and clamped.violations
