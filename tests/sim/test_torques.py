"""Inverse dynamics of a plan (gaitforge.sim.torques): statics against gravity, the base wrench on the feet."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from gaitforge.plan import default_params
from gaitforge.sim.playback import make_walk_program
from gaitforge.sim.torques import InverseDynamics, planned_torques


@pytest.fixture(scope="module")
def inv(nao):
    return InverseDynamics(nao)


def _standing(inv, knee=0.3):
    """A crouched standing pose (nv velocities and accelerations zero)."""
    angles = np.zeros((1, len(inv.names)))
    for side in "LR":
        angles[0, inv.act_index[f"{side}HipPitch"]] = -knee / 2
        angles[0, inv.act_index[f"{side}KneePitch"]] = knee
        angles[0, inv.act_index[f"{side}AnklePitch"]] = -knee / 2
        angles[0, inv.act_index[f"{side}ShoulderPitch"]] = np.pi / 2
    qpos = inv.coordinates(np.array([[0.01, 0.0, 0.3]]), angles)[0]
    zero = np.zeros(inv.model.nv)
    return qpos, zero


def test_a_static_pose_needs_exactly_the_gravity_torques_qfrc_bias(inv):
    qpos, zero = _standing(inv)
    free = inv.free(qpos, zero, zero)
    d = inv.data
    mujoco.mj_forward(inv.model, d)  # qfrc_bias at rest is gravity alone
    np.testing.assert_allclose(free, d.qfrc_bias, atol=1e-12)
    assert abs(free[2]) == pytest.approx(inv.model.body_subtreemass[1] * 9.81, rel=1e-9)  # the base holds the weight


def _gravity_moment(inv, joint: int, bodies) -> float:
    """axis · Σ (c_b − anchor) × m_b g over ``bodies``: an independent statics computation."""
    m, d = inv.model, inv.data
    anchor, axis = d.xanchor[joint], d.xaxis[joint]
    g = np.array([0.0, 0.0, -9.81])
    return float(sum(axis @ np.cross(d.xipos[b] - anchor, m.body_mass[b] * g) for b in bodies))


def _subtree(m, body: int) -> set[int]:
    out = {body}
    for b in range(m.nbody):
        parent = b
        while parent > 0:
            if parent == body:
                out.add(b)
                break
            parent = m.body_parentid[parent]
    return out


def test_standing_on_the_left_foot_the_legs_carry_gravity_as_statics_says(inv):
    qpos, zero = _standing(inv)
    torques, wrenches, weights, residual = inv.supported(qpos, zero, zero, feet=(True, False))
    m = inv.model
    assert residual < 1e-9 and weights.tolist() == [1.0, 0.0] and not wrenches[1].any()
    assert wrenches[0][2] == pytest.approx(m.body_subtreemass[1] * 9.81, rel=1e-9)  # the sole carries the weight
    d = inv.data
    robot_bodies = set(range(1, m.nbody))
    for i, name in enumerate(inv.names):
        joint = int(m.actuator_trnid[i, 0])
        child = int(m.jnt_bodyid[joint])
        below = _subtree(m, child)
        if name.startswith("L") and name[1:] in ("HipYawPitch", "HipRoll", "HipPitch", "KneePitch", "AnklePitch",
                                                  "AnkleRoll"):
            # Stance leg: the joint holds up everything on the torso's side of it.
            expected = _gravity_moment(inv, joint, robot_bodies - below)
        else:
            # Swing leg, arms, head: the joint holds what hangs from it: −(its gravity moment) = qfrc_bias.
            expected = -_gravity_moment(inv, joint, below)
            assert torques[i] == pytest.approx(d.qfrc_bias[m.jnt_dofadr[joint]], abs=1e-9)
        assert torques[i] == pytest.approx(expected, abs=1e-9), name


def test_double_support_splits_the_load_by_the_zmp_between_the_soles(inv):
    qpos, zero = _standing(inv)
    torques, wrenches, weights, residual = inv.supported(qpos, zero, zero, feet=(True, True))
    assert residual < 1e-9
    assert weights == pytest.approx([0.5, 0.5], abs=0.02)  # a symmetric stance
    assert wrenches[0][2] == pytest.approx(wrenches[1][2], rel=0.05)
    assert wrenches[:, 2].sum() == pytest.approx(inv.model.body_subtreemass[1] * 9.81, rel=1e-6)


@pytest.mark.slow
def test_planned_torques_of_the_spline_walk_are_within_the_servo_limits_and_the_linear_ones_not(nao):
    params = default_params(nao)
    spline = planned_torques(nao, make_walk_program(nao, params))
    assert spline.base_residual < 1e-8 and np.isfinite(spline.torques).all()
    assert spline.over_limit == [] and 0.5 < max(spline.ratio.values()) < 1.0
    assert set(spline.weights.sum(axis=1).round(12)) == {1.0}
    start, end = make_walk_program(nao, params).program.loop
    assert spline.t[0] == 0.0 and end - spline.h < spline.t[-1] <= end  # the start and one gait cycle
    summary = spline.summary()
    assert {"planned_torque_peak", "over_limit", "planned_torque_ratio"} <= set(summary)
    # The straight-line reconstruction's velocity jumps need several times the servo limits at its knots.
    linear = planned_torques(nao, make_walk_program(nao, params, planner="linear"))
    assert "LAnkleRoll" in linear.over_limit and max(linear.ratio.values()) > 2.0
