"""The arm swing stage (engine/arm_swing.py): the shoulders' pitch against the feet's fore-aft spread."""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest

from gaitforge.engine import WalkCommand, WalkEngine
from gaitforge.engine.arm_swing import ArmSwing, ArmSwingSettings, shoulder_pitch_joints
from gaitforge.engine.frame import PatternFrame
from gaitforge.errors import GaitParamsError
from gaitforge.plan.params import default_params
from gaitforge.robot import load_robot


def _frame(dx: np.ndarray, yaw: float = 0.0) -> PatternFrame:
    """A frame whose left ankle is ``dx`` ahead of the right one along the heading ``yaw``."""
    n = dx.size
    c, s = np.cos(yaw), np.sin(yaw)
    left = np.column_stack((0.5 * dx * c - 0.05 * s, 0.5 * dx * s + 0.05 * c, np.zeros(n)))
    right = np.column_stack((-0.5 * dx * c + 0.05 * s, -0.5 * dx * s - 0.05 * c, np.zeros(n)))
    zeros, flat = np.zeros(n), np.full(n, "F")
    return PatternFrame(np.arange(n) * 0.02, np.zeros((n, 3)), np.full(n, yaw), left, right, zeros, zeros, zeros,
                        zeros, flat, flat)  # fmt: skip


def test_the_settings_default_off_and_a_bad_value_is_named():
    assert ArmSwingSettings.from_extra({}) == ArmSwingSettings(gain=0.0, max_offset=0.6)
    with pytest.raises(GaitParamsError, match=re.escape("arm_swing must be")):
        ArmSwingSettings.from_extra({"arm_swing": -1.0})
    with pytest.raises(GaitParamsError, match="arm_swing_max .*got 2.0"):
        ArmSwingSettings.from_extra({"arm_swing": 5, "arm_swing_max": 2.0})


def test_the_shoulder_pitch_joints_are_found_by_name_or_their_absence_named():
    assert shoulder_pitch_joints(load_robot("nao-simspark")) == ("LShoulderPitch", "RShoulderPitch")
    assert shoulder_pitch_joints(load_robot("K1")) == ("ALeft_Shoulder_Pitch", "ARight_Shoulder_Pitch")
    with pytest.raises(GaitParamsError, match="robot 'nao-thesis', found \\[\\] and \\[\\]"):
        shoulder_pitch_joints(load_robot("nao-thesis"))


@pytest.mark.parametrize("yaw", [0.0, 1.2])
def test_the_left_arm_goes_back_as_the_left_foot_goes_ahead_by_k_half_the_spread(yaw):
    robot = load_robot("nao-simspark")
    arms = ArmSwing(robot, ArmSwingSettings(gain=8.0, max_offset=0.5))
    dx = np.array([0.0, 0.05, -0.05, 0.2, -0.2])
    q = arms.angles(_frame(dx, yaw))
    rest = np.pi / 2  # the arms hang down; the pitch axis is +y, so + is back
    np.testing.assert_allclose(q[:, 0] - rest, [0.0, 0.2, -0.2, 0.5, -0.5], atol=1e-12)  # bounded by 0.5
    np.testing.assert_allclose(q[:, 1] - rest, -(q[:, 0] - rest), atol=1e-12)


def test_an_axis_along_minus_y_turns_the_sense():
    robot = load_robot("nao-simspark")
    joints = tuple(dataclasses.replace(j, axis=(0.0, -1.0, 0.0)) if j.name == "LShoulderPitch" else j
                   for j in robot.joints)  # fmt: skip
    arms = ArmSwing(dataclasses.replace(robot, joints=joints), ArmSwingSettings(gain=8.0))
    q = arms.angles(_frame(np.array([0.05])))
    assert q[0, 0] == pytest.approx(np.pi / 2 - 0.2) and q[0, 1] == pytest.approx(np.pi / 2 - 0.2)


def _walk(extra: dict, seconds: float = 3.0):
    robot = load_robot("nao-simspark")
    params = dataclasses.replace(default_params(robot), extra=extra)
    engine = WalkEngine(robot, params)
    out = [engine.step(0.02, WalkCommand(0.15, 0.0, 0.0)) for _ in range(int(seconds / 0.02))]
    return engine, out


def test_off_the_engine_drives_the_legs_alone_and_on_the_legs_are_the_same_to_the_bit():
    off, plain = _walk({})
    on, swung = _walk({"arm_swing": 10.0})
    assert off.names == tuple(load_robot("nao-simspark").leg_joint_names)
    assert on.names == off.names + ("LShoulderPitch", "RShoulderPitch")
    n = len(off.names)
    for a, b in zip(plain, swung):
        assert np.array_equal(a.angles, b.angles[:n]) and np.array_equal(a.velocities, b.velocities[:n])
    assert on.stand_angles().shape == (n + 2,)


def test_on_the_arms_swing_in_antiphase_with_rates_that_match_their_angles():
    engine, out = _walk({"arm_swing": 10.0})
    arms = np.array([t.angles[-2:] for t in out])
    rates = np.array([t.velocities[-2:] for t in out])
    offset = arms - np.pi / 2
    assert offset[:, 0].max() > 0.2 and offset[:, 0].min() < -0.2  # it swings both ways
    np.testing.assert_allclose(offset[:, 1], -offset[:, 0], atol=1e-12)
    inner = slice(60, 140)  # away from the start, where a step's table begins
    np.testing.assert_allclose(rates[inner, 0], np.gradient(arms[:, 0], 0.02)[inner], atol=0.5)


def test_a_gaits_joint_speed_limit_re_times_the_arms_as_it_does_the_swing_leg():
    _, free = _walk({"arm_swing": 8.0}, seconds=5.0)
    _, capped = _walk({"arm_swing": 8.0, "max_joint_speed": 1.5}, seconds=5.0)
    _, legs_alone = _walk({"max_joint_speed": 1.5}, seconds=5.0)

    def arm_rates(out):
        arms = np.array([t.angles[-2:] for t in out])[50:]  # past the start
        return np.abs(np.diff(arms, axis=0)).max() / 0.02, np.abs(arms - np.pi / 2).max()

    (fast, swing), (slow, kept) = arm_rates(free), arm_rates(capped)
    assert fast > 2.0 and slow <= 1.5 + 1e-9  # 2.47 rad/s unlimited
    assert kept == pytest.approx(swing, rel=0.01)  # the same swing, played within the limit
    n = len(legs_alone[0].angles)
    assert all(np.array_equal(a.angles, b.angles[:n]) for a, b in zip(legs_alone, capped))  # the legs as before
