"""The hip strategy (engine/hip_strategy.py): the lean's profile is bounded and C¹, off changes nothing to the bit,
on turns the torso toward where the push drives the capture point, and the gait file's keys are checked."""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest

from gaitforge.engine import Sensors, WalkCommand, WalkEngine
from gaitforge.engine.hip_strategy import HipSettings, HipStrategy, bang_bang, hip_offsets
from gaitforge.engine.stabiliser import load_shares
from gaitforge.errors import GaitforgeError
from gaitforge.gaits import gait_path
from gaitforge.plan.params import resolve_params
from gaitforge.robot import load_robot

ROBOT = load_robot("nao")
PUSH_GAIT = resolve_params(ROBOT, gait_path("nao-push.json"))
GO = WalkCommand(2 * PUSH_GAIT.step_length / PUSH_GAIT.period, 0.0, 0.0)
ON = {"hip_strategy": 1, "hip_strategy_only": 0}


def _strategy(**settings) -> HipStrategy:
    return HipStrategy(HipSettings(on=True, **settings))


def test_the_bang_bang_turn_is_c1_with_bounded_acceleration():
    u = np.linspace(-0.2, 1.2, 14001)
    s, ds = np.array([bang_bang(x) for x in u]).T
    assert s.min() == 0.0 and s.max() == 1.0 and np.all(np.diff(s) >= 0.0)
    assert ds[0] == ds[-1] == 0.0 and bang_bang(0.5) == (0.5, 2.0)
    step = u[1] - u[0]
    assert np.abs(np.gradient(s, step) - ds).max() < 1e-2  # s′ is s's slope
    assert np.abs(np.diff(ds)).max() <= 4.0 * step + 1e-12  # |s″| ≤ 4: no jump in the rate anywhere


def test_the_lean_is_bounded_smooth_and_returns_to_the_plan():
    hip = _strategy(only=0, gain=10.0, max=0.15, time=0.1, hold=0.05, back=0.3)
    assert hip.update(1.0, 1, True, 2.0, (0.03, 0.04), False)
    amplitude = math.hypot(*hip.amplitude)
    assert amplitude == pytest.approx(0.15)  # 10 rad/m × 5 cm, held at the bound
    dt = 1e-4
    times = np.arange(0.9, 1.6, dt)
    lean = np.array([hip.lean(t) for t in times])
    size = np.hypot(lean[:, 0], lean[:, 1])
    assert size.max() == pytest.approx(0.15) and size.max() <= 0.15 + 1e-12
    assert np.all(lean[times < 1.0] == 0.0) and np.all(lean[times >= 1.45 + 1e-9] == 0.0)
    # C¹: the angle and its rate without jumps; the rate is the angle's slope; the acceleration within 4A/T²
    assert np.abs(np.diff(lean[:, :2], axis=0)).max() <= 2 * amplitude / 0.1 * dt + 1e-9
    assert np.abs(np.diff(lean[:, 2:], axis=0)).max() <= 4 * amplitude / 0.1**2 * dt + 1e-9
    assert np.abs(np.gradient(lean[:, 0], dt) - lean[:, 2]).max() < 1e-2
    assert np.hypot(lean[:, 2], lean[:, 3]).max() == pytest.approx(2 * 0.15 / 0.1, rel=1e-3)  # 2A/T mid-turn


def test_one_lean_per_push_and_only_where_a_step_cannot_catch_it():
    hip = _strategy()  # only: the crossing case and pushes from the front
    assert not hip.update(0.0, 1, True, 2.0, (0.05, 0.0), False)  # from behind, not crossing: the step's job
    assert not hip.update(0.0, 1, False, 2.0, (-0.05, 0.0), False)  # no push on
    assert not hip.update(0.0, 1, True, 0.5, (-0.05, 0.0), False)  # below the level
    assert hip.update(0.0, 1, True, 2.0, (-0.05, 0.0), False)  # from the front
    assert not hip.update(0.6, 1, True, 2.0, (-0.05, 0.0), False)  # the same push again: no second lean
    assert not hip.update(0.3, 2, True, 2.0, (-0.05, 0.0), False)  # a new push while the lean goes on ...
    assert not hip.update(0.6, 2, True, 2.0, (-0.05, 0.0), False)  # ... is the error swinging back: none after it
    assert not hip.update(1.5, 3, True, 2.0, (0.0, 0.04), True)  # 0.9 s after the detector was last on: the same
    assert not hip.update(1.6, 3, False, 0.2, (0.0, 0.0), False)
    assert hip.update(3.0, 4, True, 2.0, (0.0, 0.04), True)  # a new push toward the stance foot, after 1.4 s quiet
    assert hip.leans == 2
    hip.reset()
    assert hip.lean(3.05) == (0.0, 0.0, 0.0, 0.0) and hip.leans == 0
    crossing_only = _strategy(only=2)
    assert not crossing_only.update(0.0, 1, True, 2.0, (-0.05, 0.0), False)  # from the front: not with only 2
    not_front = _strategy(only=3)
    assert not not_front.update(0.0, 1, True, 2.0, (-0.01, 0.04), True)  # crossing, but from the front too
    assert not_front.update(0.01, 1, True, 2.0, (0.01, 0.04), True)
    next_step = _strategy(only=2)
    assert not next_step.update(0.0, 1, True, 2.0, (0.0, 0.04), False, step=5)  # toward the swing side: a step's
    assert not next_step.update(0.3, 1, True, 2.0, (0.0, 0.04), True, step=6)  # the next step's crossing: not a lean
    late = _strategy(only=2, within=0.2)
    assert not late.update(0.1, 1, True, 2.0, (-0.05, 0.04), True, into_step=0.25)  # too late in the step
    assert late.update(0.11, 1, True, 2.0, (-0.05, 0.04), True, into_step=0.05)
    assert crossing_only.update(0.1, 1, True, 2.0, (-0.05, 0.04), True)


@pytest.mark.parametrize("degrees", range(0, 360, 45))
def test_the_lean_turns_toward_where_the_push_drives_the_capture_point(degrees):
    """Pushed toward d, ξ runs toward d: the torso's top turns toward d (Pratt et al. 2006's flywheel torque),
    pitch > 0 forward and roll < 0 to the left; with the stance leg's joints turned, the torso's rotation
    −Σ δ·axis (a foot on the floor) points that way too."""
    angle = math.radians(degrees)
    error = 0.05 * np.array([math.cos(angle), math.sin(angle)])
    hip = _strategy(only=0)
    assert hip.update(0.0, 1, True, 2.0, error, False)
    pitch, roll, _, _ = hip.lean(0.2)
    assert np.allclose([pitch, -roll], 0.2 * np.array([math.cos(angle), math.sin(angle)]), atol=1e-12)
    engine = WalkEngine(ROBOT, PUSH_GAIT, step_adjust=True)
    offsets = hip_offsets(hip.lean(0.2), engine.stabiliser, (1.0, 0.0), swing=1.0)
    turn = np.zeros(3)  # the torso's rotation vector (world ≈ torso frame here) over the left (stance) leg
    for name, delta in zip(engine.names, offsets):
        if name in ROBOT.legs["left"]:
            turn -= delta * np.asarray(ROBOT.joint(name).axis, dtype=float)
    top = np.cross(turn, [0.0, 0.0, 1.0])  # where the torso's top moves: ω × e_z
    assert top[:2] @ np.array([math.cos(angle), math.sin(angle)]) > 0.9 * np.hypot(*top[:2])


def test_the_swing_leg_keeps_its_attitude_and_the_feedback_its_reference():
    engine = WalkEngine(ROBOT, PUSH_GAIT, step_adjust=True)
    st = engine.stabiliser
    lean = (0.1, -0.05, 0.4, -0.2)
    offsets = hip_offsets(lean, st, (1.0, 0.0), swing=1.0)
    for target, value, rate in (("hip_pitch", 0.1, 0.4), ("hip_roll", -0.05, -0.2)):
        left, right = st.index[target]
        stance = -st.sign[target][0] * ((1.0 + st.kp[target]) * value + st.kd[target] * rate)
        assert offsets[left] == pytest.approx(stance)
        assert offsets[right] == pytest.approx(-st.sign[target][1] * value)  # turned back against the torso
    left, right = st.index["ankle_pitch"]
    assert offsets[left] == pytest.approx(-st.sign["ankle_pitch"][0] * (st.kp["ankle_pitch"] * 0.1 + st.kd[
        "ankle_pitch"] * 0.4))  # fmt: skip
    assert offsets[right] == 0.0
    free = hip_offsets(lean, st, (1.0, 0.0), swing=0.0)
    assert free[st.index["hip_pitch"][1]] == 0.0  # the swing leg turns with the torso
    # the legs' shares are the stabiliser's: measured (negatives as 0), else as planned; None with no load
    assert load_shares(Sensors(foot_force=(30.0, -2.0)), (0.5, 0.5)) == (1.0, 0.0)
    assert load_shares(Sensors(), (1.0, 1.0)) == (0.5, 0.5)
    assert load_shares(Sensors(foot_force=(0.0, 0.0)), (1.0, 0.0)) is None


def _walk(extra: dict, push: tuple[float, float] | None, at: float = 2.03, seconds: float = 3.0):
    """Step an engine on ``nao-push.json`` (``extra`` added) whose body moves as planned, plus ``push`` (m/s,
    world = robot frame, straight walk) from ``at`` s on, with the feet's loads as planned; every cycle's
    targets."""
    params = dataclasses.replace(PUSH_GAIT, extra={**PUSH_GAIT.extra, **extra})
    engine = WalkEngine(ROBOT, params, step_adjust=True)
    dt, last, angles = 0.01, None, []
    for k in range(int(seconds / dt)):
        velocity = (0.0, 0.0, 0.0)
        if last is not None:
            planned = (engine.frame.hip[0, :2] - last) / dt
            extra_v = push if push is not None and k * dt >= at else (0.0, 0.0)
            velocity = (planned[0] + extra_v[0], planned[1] + extra_v[1], 0.0)
        if k:
            last = engine.frame.hip[0, :2].copy()
        angles.append(engine.step(dt, GO, Sensors(velocity=velocity, orientation=(1.0, 0.0, 0.0, 0.0))).angles)
    return engine, np.array(angles)


@pytest.mark.parametrize("push", [None, (0.0, 0.3), (-0.3, 0.0)])
def test_off_the_targets_are_the_same_to_the_bit(push):
    _, plain = _walk({}, push)
    keys = {"hip_strategy": 0, "hip_strategy_gain": 9.0, "hip_strategy_max": 0.3, "hip_strategy_only": 0}
    off_engine, off = _walk(keys, push)
    assert off_engine._hip is None
    assert np.array_equal(off, plain)


def test_unpushed_on_changes_nothing():
    _, plain = _walk({}, None)
    engine, on = _walk(ON, None)
    assert engine._hip.leans == 0 and np.array_equal(on, plain)


@pytest.mark.parametrize("degrees", [0, 90, 180, 270])
def test_in_the_engine_a_push_leans_the_stance_hips_toward_it(degrees):
    angle = math.radians(degrees)
    push = (0.3 * math.cos(angle), 0.3 * math.sin(angle))
    _, plain = _walk({}, push)
    engine, on = _walk(ON, push)
    hip = engine._hip
    assert hip.leans >= 1
    pitch, roll = hip.amplitude
    assert pitch * math.cos(angle) - roll * math.sin(angle) > 0.9 * math.hypot(pitch, roll)
    k = int(round((hip.start + 0.05) / 0.01))  # half-way up the first lean's turn
    st, foot = engine.stabiliser, next(s.foot for t, s in reversed(engine.step_log) if t <= hip.start + 0.05)
    stance = 0 if foot == "R" else 1  # the index of the stance (left = 0) leg in the stabiliser's pairs
    for target, value in (("hip_pitch", pitch), ("hip_roll", roll)):
        if abs(value) < 0.05:
            continue
        j = st.index[target][stance]
        assert -st.sign[target][stance] * (on[k, j] - plain[k, j]) * value > 0.0  # the torso turns by +λ


BAD = [("hip_strategy", 2), ("hip_strategy", True), ("hip_strategy_only", 0.5), ("hip_strategy_only", 4),
       ("hip_strategy_gain", math.inf), ("hip_strategy_gain", "5"), ("hip_strategy_max", 0.0),
       ("hip_strategy_max", 0.8), ("hip_strategy_time", 0.0), ("hip_strategy_back", math.inf),
       ("hip_strategy_hold", -0.1), ("hip_strategy_level", math.nan), ("hip_strategy_swing", True),
       ("hip_strategy_quiet", -1), ("hip_strategy_within", 0), ("hip_strategy_within", -math.inf),
       ("hip_strategy_pitch", -0.5)]  # fmt: skip


@pytest.mark.parametrize(("key", "value"), BAD)
def test_a_bad_key_is_an_error_naming_it_and_its_value(key, value):
    with pytest.raises(GaitforgeError, match=rf"{key}\b.*{re.escape(repr(value))}"):
        HipSettings.from_extra({"hip_strategy": 1, key: value})
    params = dataclasses.replace(PUSH_GAIT, extra={**PUSH_GAIT.extra, "hip_strategy": 1, key: value})
    with pytest.raises(GaitforgeError, match=key):
        WalkEngine(ROBOT, params, step_adjust=True)


def test_a_misspelt_hip_strategy_key_is_named_not_ignored():
    with pytest.raises(GaitforgeError, match="unknown hip_strategy\\* key 'hip_strategy_gian'"):
        HipSettings.from_extra({"hip_strategy": 1, "hip_strategy_gian": 3.0})
    params = dataclasses.replace(PUSH_GAIT, extra={**PUSH_GAIT.extra, "hip_strategy_onyl": 2})
    with pytest.raises(GaitforgeError, match="hip_strategy_onyl"):
        WalkEngine(ROBOT, params, step_adjust=True)
    assert HipSettings.from_extra({"hip_width": 0.1, "hip_strategy": 0}) == HipSettings()  # another prefix


def test_the_defaults_are_off_and_the_settings_read_every_key():
    assert HipSettings.from_extra({}) == HipSettings() and not HipSettings().on
    settings = HipSettings.from_extra({"hip_strategy": 1, "hip_strategy_only": 0, "hip_strategy_gain": 3,
                                       "hip_strategy_max": 0.1, "hip_strategy_time": 0.05, "hip_strategy_hold": 0,
                                       "hip_strategy_back": 0.4, "hip_strategy_level": 1.5,
                                       "hip_strategy_swing": 0.5, "hip_strategy_quiet": 2,
                                       "hip_strategy_within": 0.25, "hip_strategy_pitch": 0})  # fmt: skip
    assert settings == HipSettings(True, 0, 3.0, 0.1, 0.05, 0.0, 0.4, 1.5, 0.5, 2.0, 0.25, 0.0)
    sideways = HipStrategy(settings)
    assert sideways.update(0.0, 1, True, 2.0, (0.03, 0.01), False)
    assert sideways.amplitude == (0.0, -0.03)  # the pitch part weighted 0: a sideways lean only
