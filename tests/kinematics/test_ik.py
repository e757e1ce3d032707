"""Inverse kinematics: FK(IK(x)) = x over whole walks, random poses back to their angles, limits."""

import dataclasses
import json
from importlib import resources

import numpy as np
import pytest

import gaitforge as gf
from gaitforge.errors import GaitforgeError, GaitParamsError
from gaitforge.kinematics import (
    JointLimitError,
    angles_by_name,
    ankle_poses,
    check_joint_limits,
    fk_residual,
    foot_rotation,
    forward_kinematics,
    joint_trajectory,
    leg_ik,
    leg_model,
    legs_ik,
    read_joint_csv,
    root_from_hip,
    trajectory_ik,
)
from gaitforge.kinematics.rotations import rotation_angle_between
from gaitforge.robot import load_robot, preset_names
from gaitforge.robot.schema import robot_from_dict

PRESETS = preset_names()


def _walk(name, **overrides):
    robot = load_robot(name)
    plan = gf.plan_walk(robot, gf.default_params(robot, **{"steps": 10, **overrides}))
    return robot, plan


def _limits(robot):
    names = robot.leg_joint_names
    low = np.array([robot.joint(n).range[0] for n in names])
    high = np.array([robot.joint(n).range[1] for n in names])
    return low, high


@pytest.mark.parametrize("name", PRESETS)
def test_fk_of_ik_is_the_planned_walk(name):
    robot, plan = _walk(name)
    traj = plan.sample()
    angles = trajectory_ik(robot, traj)
    assert angles.shape == (len(traj), 12)
    poses = forward_kinematics(robot, angles_by_name(robot, angles), root_from_hip(robot, traj.hip))
    got = ankle_poses(robot, poses)
    for side, ankle, pitch in (("left", traj.lankle, traj.lfoot_pitch), ("right", traj.rankle, traj.rfoot_pitch)):
        position, rotation = got[side]
        assert np.abs(position - ankle).max() < 1e-9
        assert rotation_angle_between(rotation, foot_rotation(pitch)).max() < 1e-9
    error_m, error_rad = fk_residual(robot, traj, angles)
    assert error_m < 1e-9 and error_rad < 1e-9
    # The hip points of the FK are the planner's hip joints (root placed from the hip centre).
    for side, hip in (("left", traj.lhip), ("right", traj.rhip)):
        thigh = leg_model(robot, side).links[2]
        assert np.abs(poses.position[thigh] - hip).max() < 1e-12


def test_thesis_knee_matches_the_planner_where_the_foot_is_flat():
    # The planner's knee (thesis 3.14-3.27) lies in the leg plane through the x axis. The Nao's leg
    # puts it there whenever HipYawPitch is 0, i.e. with the foot flat; a pitched foot on a rolled leg
    # needs HipYawPitch (a few hundredths of a rad) and the knee leaves that plane by a few mm.
    robot, plan = _walk("nao-thesis")
    traj = plan.sample()
    angles = trajectory_ik(robot, traj)
    poses = forward_kinematics(robot, angles_by_name(robot, angles), root_from_hip(robot, traj.hip))
    knee = poses.position[leg_model(robot, "left").links[3]]
    flat = np.abs(traj.lfoot_pitch) < 1e-12
    assert np.abs(angles[flat, 0]).max() < 1e-12
    assert np.abs(knee[flat] - traj.lknee[flat]).max() < 1e-9
    assert np.abs(knee - traj.lknee).max() < 0.005


@pytest.mark.parametrize("name", PRESETS)
def test_random_joint_angles_come_back(name):
    # Random angles within the ranges (knee bent forward, the branch the IK takes), random root
    # pose: FK gives foot targets with any HipYawPitch, the IK returns the same angles.
    robot = load_robot(name)
    rng = np.random.default_rng(7)
    n = 2000
    low, high = _limits(robot)
    low[[3, 9]] = np.maximum(low[[3, 9]], 0.05)
    angles = rng.uniform(low, high, size=(n, 12))
    root_p = rng.normal(scale=0.5, size=(n, 3))
    root_r = foot_rotation(rng.uniform(-0.4, 0.4, n), rng.uniform(-0.4, 0.4, n), rng.uniform(-3, 3, n))
    poses = forward_kinematics(robot, angles_by_name(robot, angles), root_p, root_r)
    got = ankle_poses(robot, poses)
    back = legs_ik(robot, root_p, *got["left"], *got["right"], root_r)
    assert np.abs(angles[:, [0, 6]]).max() > 0.5  # HipYawPitch far from 0
    np.testing.assert_allclose(back, angles, atol=1e-8)


def test_nonzero_hip_yaw_pitch_from_a_yawed_foot():
    robot = load_robot("nao")
    n = 50
    root = np.tile([0.0, 0.0, 0.31], (n, 1))
    yaw = np.linspace(-0.4, 0.4, n)
    ankle = np.column_stack([np.full(n, 0.01), np.full(n, 0.05), np.full(n, 0.045)])
    angles = leg_ik(robot, "left", ankle, foot_rotation(np.zeros(n), 0.0, yaw), root)
    assert np.abs(angles[:, 0]).max() > 0.3
    assert np.all(np.diff(angles[:, 0]) < 0) or np.all(np.diff(angles[:, 0]) > 0)  # monotonic in the yaw
    poses = forward_kinematics(robot, dict(zip(robot.legs["left"], angles.T)), root)
    position, rotation = ankle_poses(robot, poses)["left"]
    np.testing.assert_allclose(position, ankle, atol=1e-12)
    assert rotation_angle_between(rotation, foot_rotation(np.zeros(n), 0.0, yaw)).max() < 1e-12


@pytest.mark.parametrize("name", PRESETS)
@pytest.mark.parametrize("mode", ["zero", "shared", 0.03])
def test_held_hip_yaw_pitch_keeps_ankle_and_sole_normal_exact(name, mode):
    robot, plan = _walk(name, steps=6)
    traj = plan.sample()
    angles = trajectory_ik(robot, traj, hip_yaw_pitch=mode)
    free = trajectory_ik(robot, traj)
    expected = {"zero": 0.0, "shared": 0.5 * (free[:, 0] + free[:, 6]), 0.03: 0.03}[mode]
    np.testing.assert_allclose(angles[:, 0], expected, atol=1e-15)
    np.testing.assert_allclose(angles[:, 6], expected, atol=1e-15)
    poses = forward_kinematics(robot, angles_by_name(robot, angles), root_from_hip(robot, traj.hip))
    got = ankle_poses(robot, poses)
    for side, ankle, pitch in (("left", traj.lankle, traj.lfoot_pitch), ("right", traj.rankle, traj.rfoot_pitch)):
        position, rotation = got[side]
        assert np.abs(position - ankle).max() < 1e-9
        assert np.abs(rotation[:, :, 2] - foot_rotation(pitch)[:, :, 2]).max() < 1e-9  # sole normal
        # what is given up is a small yaw of the foot about its normal
        assert rotation_angle_between(rotation, foot_rotation(pitch)).max() < 0.1


def test_simspark_walk_fits_its_hip_yaw_pitch_range_when_held_at_zero():
    robot, plan = _walk("nao-simspark")
    with pytest.raises(JointLimitError, match="hip_yaw_pitch 'zero'"):
        joint_trajectory(plan)
    joints = joint_trajectory(plan, hip_yaw_pitch="zero")
    assert not joints.violations and joints.hip_yaw_pitch == "zero"


def test_newton_solver_agrees_with_the_closed_form():
    robot, plan = _walk("nao-simspark", steps=4)
    traj = plan.sample()
    root = root_from_hip(robot, traj.hip)
    closed = leg_ik(robot, "right", traj.rankle, foot_rotation(traj.rfoot_pitch), root, method="closed")
    newton = leg_ik(robot, "right", traj.rankle, foot_rotation(traj.rfoot_pitch), root, method="newton")
    np.testing.assert_allclose(newton, closed, atol=1e-10)


def test_a_leg_without_the_nao_structure_is_solved_by_newton():
    # A hip roll joint offset from the hip point (as on robots whose hip axes do not meet).
    data = json.loads(resources.files("gaitforge.robot").joinpath("presets", "nao.json").read_text())
    for joint in data["joints"]:
        if joint["name"] in ("LHipRoll", "RHipRoll"):
            joint["origin"] = [0.0, 0.01 if joint["name"][0] == "L" else -0.01, -0.01]
    robot = robot_from_dict(data)
    assert not leg_model(robot, "left").closed_form
    with pytest.raises(GaitforgeError, match="does not fit the closed-form"):
        leg_ik(robot, "left", np.zeros((1, 3)), np.eye(3)[None], np.zeros((1, 3)), method="closed")
    plan = gf.plan_walk(robot, gf.default_params(robot, steps=4))
    traj = plan.sample()
    angles = trajectory_ik(robot, traj)
    error_m, error_rad = fk_residual(robot, traj, angles)
    assert error_m < 1e-9 and error_rad < 1e-9


def test_out_of_reach_names_time_and_leg():
    robot = load_robot("nao-thesis")
    t = np.array([0.0, 0.5])
    ankle = np.array([[0.0, 0.05, -0.2], [0.0, 0.05, -0.4]])
    with pytest.raises(GaitParamsError, match=r"left leg cannot reach its foot target at t = 0\.500 s"):
        leg_ik(robot, "left", ankle, np.tile(np.eye(3), (2, 1, 1)), np.zeros((2, 3)), times=t)


# ---------------------------------------------------------------------------------------
# Joint trajectories and limits
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["nao-thesis", "nao"])
def test_default_gaits_are_within_the_limits(name):
    robot, plan = _walk(name)
    joints = joint_trajectory(plan)
    assert joints.names == robot.leg_joint_names
    assert not joints.violations and not joints.clamped
    low, high = _limits(robot)
    assert np.all(joints.angles >= low) and np.all(joints.angles <= high)


def test_plan_velocities_are_the_time_derivative():
    robot, plan = _walk("nao-thesis", steps=4)
    joints = joint_trajectory(plan)
    t = joints.t[1:-1]
    h = 1e-5
    ahead = trajectory_ik(robot, plan.sample(t + h))
    behind = trajectory_ik(robot, plan.sample(t - h))
    np.testing.assert_allclose(joints.velocities[1:-1], (ahead - behind) / (2 * h), atol=1e-5)


def test_angle_limit_violation_names_joint_time_and_value():
    robot, plan = _walk("nao-thesis", steps=4)
    joints = joint_trajectory(plan)
    knee = robot.leg_joint_names.index("LKneePitch")
    low, high = robot.joint("LKneePitch").range
    angles = joints.angles.copy()
    angles[100:110, knee] = high + 0.1 + np.arange(10) * 0.01  # peak high + 0.19 at sample 109
    found = check_joint_limits(robot, joints.t, angles)
    assert len(found) == 1
    v = found[0]
    assert (v.joint, v.kind) == ("LKneePitch", "upper")
    assert v.t == pytest.approx(joints.t[109]) and v.value == pytest.approx(high + 0.19)
    assert v.message() == (
        f"LKneePitch reaches {high + 0.19:.3f} rad at t = {joints.t[109]:.3f} s, above its upper limit {high:.3f} rad"
    )


def _tight(robot, **changes):
    """``robot`` with some joints' limits replaced: {name: dict(range=..., max_speed=...)}."""
    joints = tuple(dataclasses.replace(j, **changes.get(j.name, {})) for j in robot.joints)
    return dataclasses.replace(robot, joints=joints)


def test_violations_raise_one_line_errors_or_are_clamped_and_reported():
    base, plan = _walk("nao-thesis", steps=4)
    free = joint_trajectory(plan)
    knee_max = free.angle("LKneePitch").max()
    speed_max = np.abs(free.velocity("RHipPitch")).max()
    robot = _tight(
        base,
        LKneePitch={"range": (-0.1, knee_max - 0.1)},
        RHipPitch={"max_speed": speed_max * 0.5},
    )
    plan = gf.plan_walk(robot, plan.params)
    with pytest.raises(JointLimitError) as caught:
        joint_trajectory(plan)
    message = str(caught.value)
    assert "\n" not in message
    assert message.startswith("LKneePitch reaches ") or message.startswith("RHipPitch turns at ")
    assert "rad at t = " in message or "rad/s at t = " in message
    kinds = {(v.joint, v.kind) for v in caught.value.violations}
    assert kinds == {("LKneePitch", "upper"), ("RHipPitch", "speed")}
    speed = next(v for v in caught.value.violations if v.kind == "speed")
    assert f"above its speed limit {speed_max * 0.5:.3f} rad/s" in speed.message()

    clamped = joint_trajectory(plan, clamp=True)
    assert clamped.clamped and len(clamped.violations) == len(caught.value.violations)
    assert clamped.angle("LKneePitch").max() <= knee_max - 0.1 + 1e-12
    dt = np.diff(clamped.t)
    assert np.all(np.abs(np.diff(clamped.angle("RHipPitch"))) <= speed_max * 0.5 * dt + 1e-12)
    assert not check_joint_limits(robot, clamped.t, clamped.angles, clamped.velocities)


def test_joints_csv_round_trip_and_validation(tmp_path):
    robot, plan = _walk("nao", steps=4)
    joints = joint_trajectory(plan)
    path = joints.write_csv(tmp_path / "joints.csv")
    header = path.read_text().splitlines()[0].split(",")
    assert header == ["t", *robot.leg_joint_names]
    back = read_joint_csv(path, robot)
    np.testing.assert_allclose(back.angles, joints.angles, atol=1e-11)
    np.testing.assert_allclose(back.t, joints.t)
    assert back.velocities.shape == joints.angles.shape

    lines = path.read_text().splitlines()
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join([lines[0], lines[1], lines[2].replace(lines[2].split(",")[3], "x", 1), lines[3]]) + "\n")
    with pytest.raises(GaitforgeError, match=r"bad\.csv: row 3, column LHipPitch: not a number: 'x'"):
        read_joint_csv(bad)
    bad.write_text("\n".join([lines[0], lines[2], lines[1], lines[3]]) + "\n")
    with pytest.raises(GaitforgeError, match="row 3, column t: time must increase"):
        read_joint_csv(bad)
    bad.write_text(lines[0].replace("RAnkleRoll", "RToe") + "\n" + "\n".join(lines[1:5]) + "\n")
    with pytest.raises(GaitforgeError, match="missing columns RAnkleRoll"):
        read_joint_csv(bad, robot)
    bad.write_text("")
    with pytest.raises(GaitforgeError, match="file is empty"):
        read_joint_csv(bad)
    with pytest.raises(GaitforgeError, match="cannot read joint trajectory"):
        read_joint_csv(tmp_path / "missing.csv")


def test_cartesian_trajectory_needs_its_robot():
    robot, plan = _walk("nao-thesis", steps=3)
    with pytest.raises(GaitforgeError, match="needs its robot"):
        joint_trajectory(plan.sample())
    joints = joint_trajectory(plan.sample(), robot)
    np.testing.assert_allclose(joints.angles, joint_trajectory(plan).angles, atol=1e-12)
