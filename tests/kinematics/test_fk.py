"""Forward kinematics against hand-computed poses."""

import numpy as np
import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.kinematics import axis_rotation, centres_of_mass, forward_kinematics
from gaitforge.robot import load_robot


def test_rotation_is_orthonormal_and_right_handed():
    rng = np.random.default_rng(0)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    r = axis_rotation(axis, rng.uniform(-3, 3, 50))
    np.testing.assert_allclose(r @ np.swapaxes(r, 1, 2), np.tile(np.eye(3), (50, 1, 1)), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(r), 1.0, atol=1e-12)
    turned = axis_rotation(np.array([0, 0, 1.0]), np.array([np.pi / 2]))[0] @ [1, 0, 0]
    np.testing.assert_allclose(turned, [0, 1, 0], atol=1e-12)


def test_zero_pose_of_the_thesis_nao():
    robot = load_robot("nao-thesis")
    poses = forward_kinematics(robot, {"LHipPitch": np.zeros(1)})
    np.testing.assert_allclose(poses.position["l_shank"][0], [0, 0.05, -0.14], atol=1e-12)
    np.testing.assert_allclose(poses.position["l_foot"][0], [0, 0.05, -0.25], atol=1e-12)


def test_knee_bend_moves_the_ankle_back_and_up():
    robot = load_robot("nao-thesis")
    q = np.array([0.0, np.pi / 2])
    poses = forward_kinematics(robot, {"LKneePitch": q})
    ankle = poses.position["l_foot"]
    np.testing.assert_allclose(ankle[1], [-0.11, 0.05, -0.14], atol=1e-12)  # positive knee = shank swings back


def test_centre_of_mass_of_standing_robot_is_on_the_midline():
    robot = load_robot("nao-thesis")
    com = centres_of_mass(robot, forward_kinematics(robot, {}))
    total = sum(robot.link(k).mass * v for k, v in com.items()) / robot.total_mass
    assert total[0, 1] == pytest.approx(0.0, abs=1e-12)


def test_unknown_joint_is_named():
    with pytest.raises(GaitforgeError, match="no joints LToe"):
        forward_kinematics(load_robot("nao-thesis"), {"LToe": np.zeros(2)})
