"""Rotation helpers (gaitforge.kinematics.rotations): conventions, composition, angle and vector between."""

import numpy as np
import pytest

from gaitforge.kinematics.fk import axis_rotation
from gaitforge.kinematics.rotations import (
    foot_rotation,
    nearest_zero,
    rot_x,
    rot_y,
    rot_z,
    rotation_angle_between,
    rotation_vector_between,
    transposed,
    wrap_angle,
)

ANGLES = np.linspace(-3.0, 3.0, 13)


@pytest.mark.parametrize("rot, axis", [(rot_x, 0), (rot_y, 1), (rot_z, 2)])
def test_elementary_rotations_are_proper_and_agree_with_fk(rot, axis):
    r = rot(ANGLES)
    assert r.shape == (ANGLES.size, 3, 3)
    np.testing.assert_allclose(r @ transposed(r), np.tile(np.eye(3), (ANGLES.size, 1, 1)), atol=1e-15)
    np.testing.assert_allclose(np.linalg.det(r), 1.0)
    np.testing.assert_allclose(r, axis_rotation(np.eye(3)[axis], ANGLES), atol=1e-15)
    np.testing.assert_allclose(r[:, axis, axis], 1.0)  # the axis itself stays


def test_positive_pitch_is_toe_down():
    x = rot_y(np.array([0.3]))[0] @ np.array([1.0, 0.0, 0.0])
    assert x[2] < 0 and x[0] > 0


def test_foot_rotation_is_yaw_pitch_roll():
    pitch, roll, yaw = np.array([0.2, -0.1]), np.array([0.05, 0.3]), np.array([1.0, -2.0])
    np.testing.assert_allclose(foot_rotation(pitch, roll, yaw), rot_z(yaw) @ rot_y(pitch) @ rot_x(roll), atol=1e-15)
    np.testing.assert_array_equal(foot_rotation(pitch), rot_y(pitch))
    assert foot_rotation(0.4).shape == (1, 3, 3)  # a scalar pitch is one sample


def test_wrap_and_nearest_zero():
    wrapped = wrap_angle(np.array([np.pi + 0.1, -np.pi - 0.1, 7.0, 0.5]))
    np.testing.assert_allclose(wrapped, [-np.pi + 0.1, np.pi - 0.1, 7.0 - 2 * np.pi, 0.5])
    assert np.all((wrapped >= -np.pi) & (wrapped < np.pi))
    np.testing.assert_array_equal(nearest_zero(np.array([0.1, -2.0, 1.0]), np.array([-0.2, 1.0, -1.0])),
                                  [0.1, 1.0, 1.0])


def test_angle_and_vector_between_recover_an_axis_angle_turn():
    rng = np.random.default_rng(3)
    n = 200
    axes = rng.normal(size=(n, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = rng.uniform(0.0, 3.0, n)
    angles[:3] = [0.0, 1e-9, 1e-5]  # the small-angle end, where acos of the trace would lose digits
    current = foot_rotation(rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), rng.uniform(-3, 3, n))
    turn = np.stack([axis_rotation(a, np.array([t]))[0] for a, t in zip(axes, angles)])
    target = turn @ current  # a world-frame turn applied to current
    np.testing.assert_allclose(rotation_angle_between(current, target), angles, atol=1e-12)
    np.testing.assert_allclose(rotation_vector_between(target, current), axes * angles[:, None], atol=1e-12)
