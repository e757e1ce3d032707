"""The ZMP against closed forms: static poses, the linear inverted pendulum, a spinning body, symmetry."""

import copy
import json
from importlib import resources

import numpy as np
import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.plan import default_params, plan_walk
from gaitforge.robot import load_robot
from gaitforge.robot.schema import robot_from_dict
from gaitforge.stability import cycle_times, plan_zmp, zmp_from_masses
from gaitforge.stability.link_models import SevenLinkModel, rigid_body_momentum_rate
from gaitforge.stability.zmp import G, centre_of_mass


def thesis_dict() -> dict:
    text = resources.files("gaitforge.robot").joinpath("presets", "nao-thesis.json").read_text()
    return json.loads(text)


def test_static_pose_zmp_is_the_com_projection():
    rng = np.random.default_rng(3)
    masses = rng.uniform(0.1, 2.0, 7)
    positions = rng.uniform(-0.2, 0.3, (50, 7, 3))
    zmp, fz = zmp_from_masses(masses, positions, np.zeros_like(positions))
    np.testing.assert_allclose(zmp, centre_of_mass(masses, positions)[:, :2], atol=1e-15)
    np.testing.assert_allclose(fz, masses.sum() * G)


def test_standing_robot_zmp_is_its_com_projection():
    robot = load_robot("nao-thesis")
    plan = plan_walk(robot, default_params(robot, steps=4))
    res = plan_zmp(plan, np.array([0.0]))  # at rest: the C2 start transition has zero velocity and acceleration
    np.testing.assert_allclose(res.zmp[0], res.com[0, :2], atol=1e-9)
    assert res.com[0, 1] == pytest.approx(0.0, abs=1e-12)


def test_point_mass_on_a_linear_inverted_pendulum():
    t = np.linspace(0, 2, 201)
    z, a, w = 0.3, 0.05, 2.0
    x = a * np.sin(w * t)
    y = 0.02 * np.cos(3 * t)
    pos = np.column_stack([x, y, np.full_like(t, z)])[:, None, :]
    acc = np.column_stack([-a * w * w * np.sin(w * t), -0.18 * np.cos(3 * t), np.zeros_like(t)])[:, None, :]
    zmp, _ = zmp_from_masses(np.array([1.3]), pos, acc)
    np.testing.assert_allclose(zmp[:, 0], x - z * acc[:, 0, 0] / G, atol=1e-15)
    np.testing.assert_allclose(zmp[:, 1], y - z * acc[:, 0, 1] / G, atol=1e-15)


def test_a_robot_whose_mass_is_all_in_the_upper_body_is_a_linear_inverted_pendulum():
    data = thesis_dict()
    for link in data["links"]:
        if link["name"] != "upper_body":
            link["mass"] = 0.0
    robot = robot_from_dict(data)
    plan = plan_walk(robot, default_params(robot, steps=6))
    t = plan.times()
    res = plan_zmp(plan, t)
    hip, hip_acc = plan.evaluate(t, 0).hip, plan.evaluate(t, 2).hip
    height = hip[:, 2] + 0.14
    np.testing.assert_allclose(res.zmp[:, 0], hip[:, 0] - height * hip_acc[:, 0] / G, atol=1e-9)
    np.testing.assert_allclose(res.zmp[:, 1], hip[:, 1] - height * hip_acc[:, 1] / G, atol=1e-9)


def test_rotational_term_of_a_spinning_body():
    # one body at rest at the origin pitching with constant angular acceleration about +y
    alpha, iyy, mass = 3.0, 0.02, 1.5
    t = np.array([0.4])
    h = 1e-3
    rot = [np.array([[[np.cos(q), 0, np.sin(q)], [0, 1, 0], [-np.sin(q), 0, np.cos(q)]]])
           for q in 0.5 * alpha * (t + np.array([-h, 0, h])) ** 2]
    rdot = (rot[2] - rot[0]) / (2 * h)
    rddot = (rot[2] - 2 * rot[1] + rot[0]) / h**2
    inertia = np.diag([0.01, iyy, 0.015])[None]
    ldot = rigid_body_momentum_rate(rot[1][:, None], rdot[:, None], rddot[:, None], inertia)
    np.testing.assert_allclose(ldot[0, 0], [0.0, iyy * alpha, 0.0], atol=1e-6)
    zmp, _ = zmp_from_masses(np.array([mass]), np.zeros((1, 1, 3)), np.zeros((1, 1, 3)), angular_momentum_rate=ldot)
    # the ground must push behind the CoM to spin the body toe-down: x = −I θ̈ / (m g)
    assert zmp[0, 0] == pytest.approx(-iyy * alpha / (mass * G), rel=1e-6)


def test_flight_is_detected():
    pos = np.zeros((3, 1, 3))
    acc = np.zeros((3, 1, 3))
    acc[1, 0, 2] = -G  # free fall at the middle sample
    acc[2, 0, 2] = -2 * G
    zmp, fz = zmp_from_masses(np.array([1.0]), pos, acc)
    assert fz[0] > 0 and fz[1] == pytest.approx(0.0) and fz[2] < 0
    assert np.isnan(zmp[1:]).all()


def test_symmetric_gait_has_zero_mean_lateral_zmp_over_a_cycle():
    robot = load_robot("nao-thesis")
    params = default_params(robot, steps=6)
    plan = plan_walk(robot, params)
    t = cycle_times(params)
    assert t.size == 120
    res = plan_zmp(plan, t)
    assert abs(res.zmp[:, 1].mean()) < 1e-12
    np.testing.assert_allclose(res.zmp[60:, 1], -res.zmp[:60, 1], atol=1e-12)  # y(t + T/2) = −y(t)
    np.testing.assert_allclose(res.zmp[60:, 0] - res.zmp[:60, 0], params.step_length, atol=1e-12)


def test_multibody_nao_zmp():
    robot = load_robot("nao")
    params = default_params(robot, steps=6, period=1.2)
    plan = plan_walk(robot, params)
    res = plan_zmp(plan, cycle_times(params))
    assert res.no_flight
    assert len(res.names) == sum(1 for link in robot.links if link.mass > 0)
    assert abs(res.zmp[:, 1].mean()) < 1e-9  # symmetric robot and gait
    standing = plan_zmp(plan, np.array([0.0]))
    np.testing.assert_allclose(standing.zmp[0], standing.com[0, :2], atol=1e-9)


def test_bad_accel_mode_and_massless_robot():
    robot = load_robot("nao-thesis")
    plan = plan_walk(robot, default_params(robot, steps=4))
    with pytest.raises(GaitforgeError, match="unknown acceleration mode"):
        plan_zmp(plan, accel="five-point")
    massless = copy.copy(robot)
    object.__setattr__(massless, "links", tuple(type(link)(link.name, 0.0) for link in robot.links))
    with pytest.raises(GaitforgeError, match="no link masses"):
        SevenLinkModel(massless)
