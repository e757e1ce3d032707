"""The ZMP against closed forms: static poses, the linear inverted pendulum, a spinning body, symmetry."""

import copy
import json
from importlib import resources

import numpy as np
import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.plan import default_params, plan_walk
from gaitforge.plan.knee import knee_positions
from gaitforge.plan.walk import GaitPlan, PlanState
from gaitforge.robot import load_robot
from gaitforge.robot.schema import robot_from_dict
from gaitforge.stability import cycle_times, plan_zmp, zmp_from_masses
from gaitforge.stability.zmp import (
    JET_STEP,
    G,
    MultibodyModel,
    SevenLinkModel,
    _jet_state,
    centre_of_mass,
    jet_derivatives,
    knee_unchecked,
    multibody_frames,
    rigid_body_momentum_rate,
    three_point_derivatives,
)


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


def test_three_point_differences_are_exact_on_a_parabola():
    t = np.cumsum(np.r_[0.0, np.random.default_rng(0).uniform(0.01, 0.02, 30)])
    first, second = three_point_derivatives(3 * t**2 - t + 1, t)
    np.testing.assert_allclose(second, 6.0, rtol=1e-9)
    np.testing.assert_allclose(first[1:-1], 6 * t[1:-1] - 1, rtol=1e-9)


def test_spline_and_three_point_accelerations_agree_closely():
    robot = load_robot("nao-thesis")
    plan = plan_walk(robot, default_params(robot, steps=6))
    exact = plan_zmp(plan)
    thesis = plan_zmp(plan, accel="three-point")
    assert np.abs(exact.zmp - thesis.zmp).max() < 3e-3  # O(dt²) differences on the dt = 0.01 s samples
    upper = np.abs(exact.links[:, 0] - thesis.links[:, 0]).max()
    assert upper == 0.0  # same positions; only the accelerations differ


def test_jet_accelerations_are_exact():
    robot = load_robot("nao-thesis")
    plan = GaitPlan(robot, default_params(robot, steps=6))
    model = SevenLinkModel(robot)
    t = plan.times()[::7]
    states = [plan.evaluate(t, nu) for nu in range(3)]
    long = [PlanState(*(np.asarray(getattr(s, f), dtype=np.longdouble) for f in
                        ("hip", "lankle", "rankle", "lfoot_pitch", "rfoot_pitch"))) for s in states]
    h = np.longdouble(1e-4)

    def com(tau):
        return model.frames(_jet_state(*long, tau)).com

    reference = (-com(2 * h) + 16 * com(h) - 30 * com(0.0) + 16 * com(-h) - com(-2 * h)) / (12 * h * h)
    _, _, second = jet_derivatives(model, *states)
    assert float(np.abs(second.com - reference).max()) < 5e-8  # m/s², against an 80-bit reference
    # the upper body moves with the hip: its acceleration is the spline's, to rounding
    np.testing.assert_allclose(second.com[:, 0], states[2].hip, atol=2e-9)
    assert JET_STEP == 1e-3


def test_knee_without_the_reach_check_matches_the_planner():
    rng = np.random.default_rng(5)
    hip = np.column_stack([rng.uniform(-0.05, 0.05, 500), rng.uniform(-0.05, 0.05, 500), np.full(500, 0.24)])
    ankle = np.column_stack([rng.uniform(-0.1, 0.1, 500), rng.uniform(-0.05, 0.05, 500), rng.uniform(0.04, 0.08, 500)])
    knee, ok = knee_unchecked(hip, ankle, 0.14, 0.11)
    assert ok.sum() > 400
    np.testing.assert_allclose(knee[ok], knee_positions(hip[ok], ankle[ok], 0.14, 0.11), atol=1e-14)
    far = ankle.copy()
    far[:, 2] = -0.5
    assert not knee_unchecked(hip, far, 0.14, 0.11)[1].any()


def test_foot_com_lies_on_the_sole_normal_behind_a_toe_down_ankle():
    robot = load_robot("nao-thesis")
    model = SevenLinkModel(robot)
    q = np.array([0.0, np.pi / 20, -np.pi / 20])
    ankle = np.tile([0.2, 0.05, 0.05], (3, 1))
    state = PlanState(np.tile([0.2, 0.0, 0.24], (3, 1)), ankle, ankle * [1, -1, 1], q, q)
    foot = model.frames(state).com[:, 3]
    np.testing.assert_allclose(foot[:, 0], 0.2 - 0.02 * np.sin(q), atol=1e-15)
    np.testing.assert_allclose(foot[:, 2], 0.05 - 0.02 * np.cos(q), atol=1e-15)


def test_seven_link_masses_are_table_3_3():
    model = SevenLinkModel(load_robot("nao-thesis"))
    np.testing.assert_allclose(model.masses, [2.118, 0.533, 0.423, 0.158, 0.533, 0.423, 0.158], atol=1e-12)
    np.testing.assert_allclose(model.upper_offset, [0, 0, 0.14])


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


def test_multibody_frames_from_made_up_angles():
    robot = load_robot("nao-thesis")
    n = 4
    knee = np.linspace(0, 1.0, n)
    names, frames = multibody_frames(robot, {"LKneePitch": knee}, np.tile([0.1, 0.0, 0.3], (n, 1)))
    assert names == ["upper_body", "l_thigh", "l_shank", "l_foot", "r_thigh", "r_shank", "r_foot"]
    shank = frames.com[:, names.index("l_shank")]
    # shank hangs from the knee at (0.1, 0.05, 0.16) and swings back by the knee angle
    np.testing.assert_allclose(shank, np.column_stack([0.1 - 0.055 * np.sin(knee), np.full(n, 0.05),
                                                       0.16 - 0.055 * np.cos(knee)]), atol=1e-15)
    np.testing.assert_allclose(frames.com[:, 0], np.tile([0.1, 0, 0.44], (n, 1)), atol=1e-15)


def test_multibody_and_seven_link_models_agree_on_the_thesis_robot_with_flat_feet():
    # the multibody path (IK → FK of the whole tree) on nao-thesis places the same link CoMs as the
    # seven-link formulas wherever the feet are flat; with a pitched foot and a rolled leg the 6-joint
    # leg has to yaw (LHipYawPitch) and its knee leaves the planner's tilted leg plane by ~1 mm
    robot = load_robot("nao-thesis")
    plan = plan_walk(robot, default_params(robot, steps=4))
    t = plan.times()
    state = plan.evaluate(t)
    flat = (state.lfoot_pitch == 0) & (state.rfoot_pitch == 0)
    seven = SevenLinkModel(robot).frames(state).com
    multi = MultibodyModel(robot, pose={}).frames(state).com
    assert flat.sum() > 100
    np.testing.assert_allclose(multi[flat], seven[flat], atol=1e-12)
    assert np.abs(multi - seven).max() < 3e-3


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
    with pytest.raises(GaitforgeError, match="accel must be one of"):
        plan_zmp(plan, accel="five-point")
    massless = copy.copy(robot)
    object.__setattr__(massless, "links", tuple(type(link)(link.name, 0.0) for link in robot.links))
    with pytest.raises(GaitforgeError, match="no link masses"):
        SevenLinkModel(massless)


def test_multibody_leg_chains_match_the_full_tree_fk():
    robot = load_robot("nao")
    plan = plan_walk(robot, default_params(robot, steps=5))
    state = plan.evaluate(plan.times()[::5])
    model = MultibodyModel(robot)
    assert model.legs_only
    fast = model.frames(state)
    full = MultibodyModel(robot)
    full.legs_only = False
    slow = full.frames(state)
    np.testing.assert_allclose(fast.com, slow.com, atol=1e-14)
    np.testing.assert_allclose(fast.rotation, slow.rotation, atol=1e-14)
