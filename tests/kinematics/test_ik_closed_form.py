"""The closed-form leg IK (gaitforge.kinematics.ik_closed_form): exact round trips, held HipYawPitch, refusals."""

import json
from importlib import resources

import numpy as np
import pytest

from gaitforge.errors import GaitforgeError, GaitParamsError
from gaitforge.kinematics.fk import forward_kinematics
from gaitforge.kinematics.ik import ankle_poses
from gaitforge.kinematics.ik_closed_form import closed_leg_ik, held_leg_ik
from gaitforge.kinematics.rotations import foot_rotation
from gaitforge.robot import load_robot
from gaitforge.robot.schema import robot_from_dict


def _random_leg_poses(robot, side, n, seed):
    """Random leg angles in range (knee bent forward), a random root pose, and the FK targets."""
    rng = np.random.default_rng(seed)
    names = robot.legs[side]
    low = np.array([robot.joint(j).range[0] for j in names])
    high = np.array([robot.joint(j).range[1] for j in names])
    low[3] = max(low[3], 0.05)
    angles = rng.uniform(low, high, size=(n, 6))
    root_p = rng.normal(scale=0.3, size=(n, 3))
    root_r = foot_rotation(rng.uniform(-0.3, 0.3, n), rng.uniform(-0.3, 0.3, n), rng.uniform(-3, 3, n))
    poses = forward_kinematics(robot, dict(zip(names, angles.T)), root_p, root_r)
    ankle, rot = ankle_poses(robot, poses)[side]
    return angles, root_p, root_r, ankle, rot


@pytest.mark.parametrize("side", ["left", "right"])
def test_closed_form_returns_the_angles_that_made_the_target(side):
    robot = load_robot("nao")
    angles, root_p, root_r, ankle, rot = _random_leg_poses(robot, side, 500, seed=11)
    back = closed_leg_ik(robot, side, ankle, rot, root_p, root_r)
    np.testing.assert_allclose(back, angles, atol=1e-9)


def test_closed_form_without_a_root_rotation_is_the_identity_case():
    robot = load_robot("nao-thesis")
    angles, root_p, _, _, _ = _random_leg_poses(robot, "left", 100, seed=5)
    poses = forward_kinematics(robot, dict(zip(robot.legs["left"], angles.T)), root_p)
    ankle, rot = ankle_poses(robot, poses)["left"]
    np.testing.assert_allclose(closed_leg_ik(robot, "left", ankle, rot, root_p), angles, atol=1e-9)
    np.testing.assert_allclose(closed_leg_ik(robot, "left", ankle, rot, root_p, np.eye(3)), angles, atol=1e-9)


@pytest.mark.parametrize("held", [0.0, -0.2, 0.1])
def test_held_hip_yaw_pitch_meets_the_ankle_point_and_the_sole_normal(held):
    robot = load_robot("nao")
    _, root_p, root_r, ankle, rot = _random_leg_poses(robot, "right", 300, seed=2)
    # targets a held leg can meet: take the free solution's targets with HipYawPitch replaced by `held`
    free = closed_leg_ik(robot, "right", ankle, rot, root_p, root_r)
    free[:, 0] = held
    poses = forward_kinematics(robot, dict(zip(robot.legs["right"], free.T)), root_p, root_r)
    ankle, rot = ankle_poses(robot, poses)["right"]
    tilted = rot @ foot_rotation(np.zeros(len(rot)), 0.0, 0.3)  # the same sole normal, yawed about it
    angles = held_leg_ik(robot, "right", ankle, tilted, root_p, held, root_r)
    np.testing.assert_allclose(angles[:, 0], held)
    poses = forward_kinematics(robot, dict(zip(robot.legs["right"], angles.T)), root_p, root_r)
    got_ankle, got_rot = ankle_poses(robot, poses)["right"]
    np.testing.assert_allclose(got_ankle, ankle, atol=1e-9)
    np.testing.assert_allclose(got_rot[:, :, 2], rot[:, :, 2], atol=1e-9)
    np.testing.assert_allclose(angles, free, atol=1e-8)  # it gives the yaw up: the untilted solution


def test_out_of_reach_names_the_time_and_the_leg():
    robot = load_robot("nao")
    ankle = np.array([[0.0, 0.05, 0.0], [0.0, 0.05, -0.5]])
    with pytest.raises(GaitParamsError, match=r"nao: the left leg cannot reach .* at t = 1\.250 s"):
        closed_leg_ik(robot, "left", ankle, np.tile(np.eye(3), (2, 1, 1)), np.zeros((2, 3)),
                      times=np.array([1.0, 1.25]))


def test_a_leg_without_the_nao_structure_is_refused():
    data = json.loads(resources.files("gaitforge.robot").joinpath("presets", "nao.json").read_text())
    for joint in data["joints"]:
        if joint["name"] in ("LHipRoll", "RHipRoll"):
            joint["origin"] = [0.0, 0.01 if joint["name"][0] == "L" else -0.01, -0.01]
    robot = robot_from_dict(data)
    with pytest.raises(GaitforgeError, match="does not fit the closed-form"):
        closed_leg_ik(robot, "left", np.zeros((1, 3)), np.eye(3)[None], np.zeros((1, 3)))
    with pytest.raises(GaitforgeError, match="can only be held on Nao-structure legs"):
        held_leg_ik(robot, "left", np.zeros((1, 3)), np.eye(3)[None], np.zeros((1, 3)), 0.0)
