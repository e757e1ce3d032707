"""The generated MuJoCo model: one source of numbers with the robot description."""

from __future__ import annotations

import importlib.util

import mujoco
import numpy as np
import pytest

from gaitforge.kinematics import centres_of_mass, forward_kinematics
from gaitforge.robot import load_robot
from gaitforge.sim.model import (
    INERTIA_FLOOR,
    MASS_FLOOR,
    build_mjcf,
    foot_links,
    grounded_geoms,
    load_model,
    servo_gains,
    sole_box,
    standing_height,
)

PRESETS = ["nao-thesis", "nao", "nao-simspark"]
ROBOTS = PRESETS + (["K1", "T1"] if importlib.util.find_spec("rcsssmj") else [])


@pytest.fixture(scope="module", params=ROBOTS)
def robot_model(request):
    robot = load_robot(request.param)
    return robot, load_model(robot)


def test_the_model_compiles_with_one_body_per_link_and_one_servo_per_joint(robot_model):
    robot, model = robot_model
    assert model.nbody == len(robot.links) + 1  # + the world
    assert model.nu == len(robot.joints) and model.njnt == len(robot.joints) + 1  # + the free root
    assert model.opt.timestep == pytest.approx(0.002)
    for joint in robot.joints:
        j = model.joint(joint.name)
        np.testing.assert_allclose(model.jnt_axis[j.id], joint.axis, atol=1e-12)
        np.testing.assert_allclose(model.jnt_range[j.id], joint.range, atol=1e-12)
        a = model.actuator(joint.name)
        np.testing.assert_allclose(model.actuator_forcerange[a.id], [-joint.max_torque, joint.max_torque])


def test_total_mass_is_the_descriptions(robot_model):
    robot, model = robot_model
    massless = sum(1 for link in robot.links if link.mass <= 0)
    assert float(model.body_mass.sum()) == pytest.approx(robot.total_mass, abs=massless * MASS_FLOOR + 1e-12)


@pytest.mark.parametrize("posed", [False, True])
def test_body_centres_of_mass_equal_gaitforges_forward_kinematics(robot_model, posed):
    """One source: MuJoCo's link CoMs (mj_forward) are the planner's FK CoMs, at q = 0 and posed."""
    robot, model = robot_model
    data = mujoco.MjData(model)
    rng = np.random.default_rng(3)
    angles = {j.name: np.array([rng.uniform(*j.range) if posed else 0.0]) for j in robot.joints}
    for name, q in angles.items():
        data.qpos[model.jnt_qposadr[model.joint(name).id]] = q[0]
    mujoco.mj_forward(model, data)
    root = data.qpos[:3].copy()
    coms = centres_of_mass(robot, forward_kinematics(robot, angles, root_position=root[None, :]))
    assert coms
    for link, com in coms.items():
        np.testing.assert_allclose(data.xipos[model.body(link).id], com[0], atol=1e-9, err_msg=link)


def test_inertias_are_the_descriptions_with_a_documented_floor(robot_model):
    robot, model = robot_model
    for link in robot.links:
        b = model.body(link.name).id
        ixx, iyy, izz, ixy, ixz, iyz = link.inertia
        tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, model.body_iquat[b])
        rot = rot.reshape(3, 3)
        compiled = rot @ np.diag(model.body_inertia[b]) @ rot.T
        floor = max(0.0, INERTIA_FLOOR - float(np.linalg.eigvalsh(tensor).min()))
        # MuJoCo stores principal axes from its iterative eigen-solver (mju_eig3): ~1e-6 relative.
        scale = max(float(np.abs(tensor).max()), INERTIA_FLOOR)
        np.testing.assert_allclose(compiled, tensor + floor * np.eye(3), atol=2e-6 * scale + 1e-15, err_msg=link.name)


def test_the_soles_are_the_descriptions_foot_standing_on_the_floor(robot_model):
    robot, model = robot_model
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    foot = robot.foot
    for side, link in foot_links(robot).items():
        g = model.geom(f"{side}_sole").id
        assert model.geom_bodyid[g] == model.body(link).id
        centre, half = sole_box(robot, side)
        np.testing.assert_allclose(model.geom_size[g], half, atol=1e-12)
        # In the ankle frame (the ankle pitch anchor): heel behind, toe ahead, bottom L_an below.
        ankle = robot.joint_anchor(robot.legs[side][4]) + [0, 0, standing_height(robot)]
        world = data.geom_xpos[g]
        assert world[0] - half[0] - ankle[0] == pytest.approx(-foot.heel, abs=1e-12)
        assert world[0] + half[0] - ankle[0] == pytest.approx(foot.toe, abs=1e-12)
        assert 2 * half[1] == pytest.approx(foot.width)
        sign = 1 if side == "left" else -1
        assert sign * (world[1] - ankle[1]) == pytest.approx(foot.lateral_offset, abs=1e-12)
        assert world[2] - half[2] == pytest.approx(0.0, abs=1e-12)  # standing on the floor at q = 0
        assert ankle[2] - (world[2] - half[2]) == pytest.approx(foot.ankle_height, abs=1e-12)


def test_nao_hip_yaw_pitch_joints_are_shared():
    robot = load_robot("nao")
    model = load_model(robot)
    assert model.neq == 1
    data = mujoco.MjData(model)
    data.ctrl[model.actuator("LHipYawPitch").id] = -0.3
    data.ctrl[model.actuator("RHipYawPitch").id] = -0.3
    for _ in range(300):
        mujoco.mj_step(model, data)
    left = data.qpos[model.jnt_qposadr[model.joint("LHipYawPitch").id]]
    right = data.qpos[model.jnt_qposadr[model.joint("RHipYawPitch").id]]
    assert left < -0.1 and right == pytest.approx(left, abs=1e-3)


@pytest.mark.skipif(not importlib.util.find_spec("rcsssmj"), reason="rcsssmj (Booster K1 MJCF) is not installed")
def test_robots_without_the_nao_joints_have_no_shared_joint():
    assert load_model(load_robot("K1")).neq == 0


def test_shapes_that_would_stand_in_the_floor_do_not_collide():
    """The thesis Nao's shank capsules end 2 mm below its sole: kept for the picture, no contacts."""
    robot = load_robot("nao-thesis")
    assert grounded_geoms(robot) == ["l_shank_geom0", "r_shank_geom0"]
    model = load_model(robot)
    assert model.geom_conaffinity[model.geom("l_shank_geom0").id] == 0
    assert model.geom_conaffinity[model.geom("l_thigh_geom0").id] == 1
    assert grounded_geoms(load_robot("nao")) == []


def test_servo_gains_follow_the_documented_rule_and_overrides():
    robot = load_robot("nao")
    gains = servo_gains(robot)
    knee = robot.joint("LKneePitch")
    assert gains["LKneePitch"].kp == pytest.approx(knee.max_torque / 0.05)
    assert gains["LKneePitch"].kv == pytest.approx(2 * gains["LKneePitch"].kp / 100)
    assert gains["LKneePitch"].armature == pytest.approx(gains["LKneePitch"].kp / 100**2)
    assert servo_gains(robot, kp=10.0)["LKneePitch"].kp == 10.0
    hip_roll_kp = servo_gains(robot, kp={"LKneePitch": 5.0})["LHipRoll"].kp
    assert hip_roll_kp == pytest.approx(robot.joint("LHipRoll").max_torque / 0.05)


def test_the_model_has_imu_touch_force_sensors_and_a_tracking_camera():
    model = load_model(load_robot("nao-simspark"))
    names = {model.sensor(i).name for i in range(model.nsensor)}
    assert {"imu_gyro", "imu_acc", "imu_quat", "left_touch", "right_touch", "left_force", "right_torque"} <= names
    assert model.camera("track").id >= 0
    xml = build_mjcf(load_robot("nao-simspark"))
    assert 'mode="trackcom"' in xml and "implicitfast" in xml
