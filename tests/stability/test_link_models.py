"""Link models (gaitforge.stability.link_models): the seven links of the thesis and the multibody tree."""

import numpy as np
import pytest

from gaitforge.plan import default_params, plan_walk
from gaitforge.plan.knee import knee_positions
from gaitforge.plan.state import PlanState
from gaitforge.robot import load_robot
from gaitforge.stability.link_models import (
    MultibodyModel,
    SevenLinkModel,
    knee_unchecked,
    link_model,
    multibody_frames,
    plan_state_leg_angles,
    rigid_body_momentum_rate,
)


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


def test_the_description_picks_the_model():
    assert isinstance(link_model(load_robot("nao-thesis")), SevenLinkModel)
    model = link_model(load_robot("nao"))
    assert isinstance(model, MultibodyModel)
    assert model.pose == dict(load_robot("nao").rest_pose)  # the robot's rest pose: arms hanging down
    assert model.pose["LShoulderPitch"] == pytest.approx(1.5707963267948966)
    assert model.masses.sum() == pytest.approx(load_robot("nao").total_mass)


def test_a_custom_leg_ik_is_used_for_the_multibody_frames():
    robot = load_robot("nao")
    plan = plan_walk(robot, default_params(robot, steps=4))
    state = plan.evaluate(plan.times()[::20])
    calls = []

    def leg_ik(robot, state):
        calls.append(state.hip.shape)
        return plan_state_leg_angles(robot, state)

    custom = MultibodyModel(robot, leg_ik).frames(state).com
    np.testing.assert_array_equal(custom, MultibodyModel(robot).frames(state).com)
    assert calls == [state.hip.shape]


def test_momentum_rate_of_a_steady_spin_is_the_derivative_of_the_angular_momentum():
    # a body spinning at ω about world z, tilted by R0: L(t) = R I Rᵀ ω with R = Rz(ωt) R0. About a
    # principal axis L̇ = 0; tilted, L precesses and L̇ = dL/dt ≠ 0 with no angular acceleration.
    omega, inertia = 2.0, np.diag([1.0, 2.0, 3.0])
    hat = np.array([[0, -omega, 0], [omega, 0, 0], [0, 0, 0]])

    def rz(a):
        return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])

    for tilt, moving in ((np.eye(3), False), (np.array([[1, 0, 0], [0, 0.8, -0.6], [0, 0.6, 0.8]]), True)):
        def momentum(t, tilt=tilt):
            r = rz(omega * t) @ tilt
            return r @ inertia @ r.T @ np.array([0, 0, omega])

        r = rz(omega * 0.3) @ tilt
        frames = [m[None, None] for m in (r, hat @ r, hat @ hat @ r)]  # R, Ṙ = ω̂ R, R̈ = ω̂² R
        ldot = rigid_body_momentum_rate(*frames, inertia[None])
        expected = (momentum(0.3 + 1e-6) - momentum(0.3 - 1e-6)) / 2e-6
        np.testing.assert_allclose(ldot[0, 0], expected, atol=1e-6)
        assert (np.abs(expected).max() > 0.1) == moving
