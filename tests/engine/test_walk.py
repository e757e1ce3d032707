"""The walk engine (engine/walk.py): the cycle's contract, standing, stop, clamping, sensors, determinism."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from gaitforge.engine import (
    DEFAULT_GAINS,
    STOP,
    JointTargets,
    Sensors,
    WalkCommand,
    WalkEngine,
    walk_limits,
)
from gaitforge.engine.stabiliser import up_from_quaternion
from gaitforge.errors import GaitforgeError
from gaitforge.plan import default_params
from gaitforge.robot import load_robot

DT = 0.02


@pytest.fixture(scope="module")
def nao():
    return load_robot("nao")


@pytest.fixture(scope="module")
def params(nao):
    return default_params(nao)


def _yaw_quat(yaw: float, pitch: float = 0.0) -> tuple[float, float, float, float]:
    """(w, x, y, z) of Rz(yaw)·Ry(pitch)."""
    cy, sy, cp, sp = math.cos(yaw / 2), math.sin(yaw / 2), math.cos(pitch / 2), math.sin(pitch / 2)
    return (cy * cp, -sy * sp, cy * sp, sy * cp)


@pytest.mark.parametrize("name", ["nao", "nao-simspark", "K1"])
def test_step_returns_the_leg_joints_with_finite_targets(name):
    robot = load_robot(name)
    engine = WalkEngine(robot, default_params(robot))
    for _ in range(100):
        targets = engine.step(DT, WalkCommand(0.1, 0.0, 0.1))
        assert isinstance(targets, JointTargets)
        assert targets.names == tuple(robot.leg_joint_names)
        assert targets.angles.shape == targets.velocities.shape == (12,)
        assert np.isfinite(targets.angles).all() and np.isfinite(targets.velocities).all()
    assert set(targets.as_dict()) == set(robot.leg_joint_names)
    assert engine.time == pytest.approx(100 * DT)
    assert engine.walking and engine.report.steps >= 2


def test_standing_until_a_moving_command(nao, params):
    engine = WalkEngine(nao, params)
    stand = engine.stand_angles()
    for command in (None, WalkCommand(), STOP, WalkCommand(0.0, 0.0, 0.0)):
        for _ in range(20):
            targets = engine.step(DT, command)
            assert not engine.walking and engine.standing
            assert np.allclose(targets.angles, stand, atol=1e-12)
            assert not targets.velocities.any()
    assert engine.report.steps == 0
    engine.step(DT, WalkCommand(0.05, 0.0, 0.0))
    assert engine.walking and engine.report.steps == 1
    # None keeps the last command: still walking
    for _ in range(100):
        engine.step(DT)
    assert engine.walking and engine.report.steps > 2


@pytest.mark.parametrize("command, first", [((0.1, 0.0, 0.0), "R"), ((0.0, 0.02, 0.0), "L"), ((0.0, -0.02, 0.0), "R"),
                                            ((0.0, 0.0, 0.2), "L"), ((0.0, 0.0, -0.2), "R")])  # fmt: skip
def test_the_first_step_is_by_the_leading_foot(nao, params, command, first):
    engine = WalkEngine(nao, params)
    engine.step(DT, WalkCommand(*command))
    assert engine.step_log[0][1].foot == first


def test_stop_walks_to_standing(nao, params):
    engine = WalkEngine(nao, params)
    for _ in range(200):
        engine.step(DT, WalkCommand(engine.limits.max_vx, 0.0, 0.2))
    steps = engine.report.steps
    t_stop = engine.time
    while engine.walking:
        engine.step(DT, STOP)
        assert engine.time < t_stop + 10.0, "no standing 10 s after the stop"
    # Slowed within the change limits first, then the stop step: more than one step after the stop.
    assert engine.report.steps - steps >= 2
    stand = engine.step(DT, STOP)
    again = engine.step(DT, STOP)
    assert np.array_equal(stand.angles, again.angles) and not again.velocities.any()
    # A new moving command walks again from there.
    engine.step(DT, WalkCommand(0.05, 0.0, 0.0))
    assert engine.walking


def test_command_beyond_the_limits_is_clamped_and_reported_once(nao, params):
    engine = WalkEngine(nao, params)
    lim = engine.limits
    for _ in range(100):
        engine.step(DT, WalkCommand(10.0, 0.0, 0.0))
    assert engine.command.vx == pytest.approx(lim.max_vx)
    report = engine.report.to_dict()
    assert report["clamped_commands"] == 100
    assert len(report["clamp_reports"]) == 1 and "vx=10" in report["clamp_reports"][0]
    # The walk never goes faster than the limit: the steps' advance at most max_vx·T/2.
    assert max(step.advance[0] for _, step in engine.step_log) <= lim.max_vx * params.period / 2 + 1e-12
    # Another axis beyond later: one more report; a NaN command is no motion, not an exception.
    engine.step(DT, WalkCommand(0.0, 0.0, -50.0))
    engine.step(DT, WalkCommand(math.nan, 0.0, 0.0))
    assert engine.command.vx == 0.0
    assert len(engine.report.clamp_reports) == 2
    assert np.isfinite(engine.step(DT).angles).all()


def test_nan_and_missing_sensors_are_held_and_counted(nao, params):
    engine = WalkEngine(nao, params, gains=DEFAULT_GAINS)
    good = Sensors(
        gyro=(0.0, 0.0, 0.0), accel=(0.0, 0.0, 9.81), orientation=(1.0, 0.0, 0.0, 0.0), foot_force=(10.0, 10.0)
    )
    bad = dataclasses.replace(good, gyro=(math.nan, 0.0, 0.0), orientation=None)
    n_bad = 0
    for k in range(150):
        sensors = bad if k % 5 == 4 else good
        n_bad += sensors is bad
        targets = engine.step(DT, WalkCommand(0.1, 0.0, 0.0), sensors)
        assert np.isfinite(targets.angles).all()
    report = engine.report.to_dict()
    assert report["sensors_held"] == {"gyro": n_bad, "orientation": n_bad}
    assert report["sensors_held_total"] == 2 * n_bad


SCHEDULE = (WalkCommand(0.15, 0.0, 0.0), WalkCommand(0.0, 0.03, 0.2), WalkCommand(-0.05, -0.02, -0.3), STOP)


def _inputs(k: int) -> tuple[WalkCommand, Sensors]:
    command = SCHEDULE[(k // 90) % 4]
    pitch = 0.05 * math.sin(0.3 * k)
    sensors = Sensors(
        gyro=(0.01 * math.cos(0.2 * k), 0.1 * math.cos(0.3 * k), 0.02),
        orientation=_yaw_quat(0.001 * k, pitch),
        foot_force=(20.0 + 10 * math.sin(0.1 * k), 20.0 - 10 * math.sin(0.1 * k)),
    )
    return command, sensors


def test_deterministic_two_engines_same_inputs_identical_outputs(nao, params):
    a = WalkEngine(nao, params, gains=DEFAULT_GAINS)
    b = WalkEngine(nao, params, gains=DEFAULT_GAINS)
    for k in range(400):
        command, sensors = _inputs(k)
        ta, tb = a.step(DT, command, sensors), b.step(DT, command, sensors)
        assert np.array_equal(ta.angles, tb.angles) and np.array_equal(ta.velocities, tb.velocities), k
    assert a.report.to_dict() == b.report.to_dict()
    # ... and a reset engine replays the same walk.
    a.reset()
    first = [a.step(DT, *_inputs(k)).angles for k in range(100)]
    c = WalkEngine(nao, params, gains=DEFAULT_GAINS)
    assert all(np.array_equal(x, c.step(DT, *_inputs(k)).angles) for k, x in enumerate(first))


def test_closed_loop_corrects_a_tilt_and_open_loop_ignores_it(nao, params):
    tilt = Sensors(orientation=_yaw_quat(0.0, 0.1), foot_force=(20.0, 20.0))
    upright = Sensors(orientation=_yaw_quat(0.0, 0.0), foot_force=(20.0, 20.0))
    assert up_from_quaternion(tilt.orientation)[0] < 0  # pitched forward
    open_loop = WalkEngine(nao, params)
    assert np.array_equal(open_loop.step(DT, None, tilt).angles, WalkEngine(nao, params).step(DT, None, upright).angles)
    closed = WalkEngine(nao, params, gains=DEFAULT_GAINS)
    straight = WalkEngine(nao, params, gains=DEFAULT_GAINS).step(DT, None, upright).angles
    diff = closed.step(DT, None, tilt).angles - straight
    names = nao.leg_joint_names
    for joint in ("LAnklePitch", "RAnklePitch", "LHipPitch", "RHipPitch"):
        assert diff[names.index(joint)] > 0, joint  # +pitch on these axes turns the torso back
    assert np.abs(diff[[names.index("LKneePitch"), names.index("RKneePitch")]]).max() == 0.0


def test_heading_feedback_turns_against_a_drift(nao, params):
    """A straight command while the body drifts to the left: the planned steps turn right."""
    engine = WalkEngine(nao, params)  # heading gain 1 by default
    for k in range(300):
        engine.step(DT, WalkCommand(0.1, 0.0, 0.0), Sensors(orientation=_yaw_quat(min(0.2, 0.002 * k))))
    turns = [step.advance[2] for _, step in engine.step_log[2:]]
    assert all(t <= 1e-12 for t in turns) and min(turns) < -0.01
    assert all(step.planned[2] == 0.0 for _, step in engine.step_log)  # the command itself asked no turn
    # Without the feedback nothing turns.
    plain = WalkEngine(nao, params, heading_gain=0.0)
    for k in range(300):
        plain.step(DT, WalkCommand(0.1, 0.0, 0.0), Sensors(orientation=_yaw_quat(min(0.2, 0.002 * k))))
    assert all(step.advance[2] == 0.0 for _, step in plain.step_log)


def test_the_heading_cap_bounds_the_feedback_turn(nao, params):
    """A large drift: each step's feedback turn is at its cap, a share ``heading_cap`` of the gait's turn rate."""
    turns = {}
    for cap in (None, 1.0):
        gait = params if cap is None else params.replace(extra={**params.extra, "heading_cap": cap})
        engine = WalkEngine(nao, gait)
        for k in range(300):
            engine.step(DT, WalkCommand(0.1, 0.0, 0.0), Sensors(orientation=_yaw_quat(min(0.6, 0.01 * k))))
        top = min(engine.limits.max_vyaw, engine.gait_turn_rate) * engine.half_period
        turns[cap] = (max(-step.advance[2] for _, step in engine.step_log), top)
    assert turns[None][0] == pytest.approx(turns[None][1] / 3)
    assert turns[1.0][0] == pytest.approx(turns[1.0][1]) and turns[1.0][0] > 2.5 * turns[None][0]
    message = r"extra: heading_cap must be a share of the gait's turn rate, a finite number >= 0 and <= 1, got 2.0"
    with pytest.raises(GaitforgeError, match=message):
        WalkEngine(nao, params.replace(extra={"heading_cap": 2.0}))


def test_the_heading_integral_grows_the_feedback_turn_within_the_cap_and_resets_on_a_turn(nao, params):
    """A heading held 0.05 rad left: P alone turns the same each step; with extra.heading_ki the turns grow
    step by step (the integral) up to the cap; a commanded turn forgets the integral; a bad k_i is named."""

    def turns(gait, commands):
        engine = WalkEngine(nao, gait)
        for k, command in enumerate(commands):
            engine.step(DT, command, Sensors(orientation=_yaw_quat(0.0 if k == 0 else 0.05)))
        return engine, [step.advance[2] - step.planned[2] for _, step in engine.step_log[1:]]

    straight = [WalkCommand(0.1, 0.0, 0.0)] * 400
    _, plain = turns(params, straight)
    assert plain == pytest.approx([plain[0]] * len(plain)) and plain[0] < 0
    gait = params.replace(extra={**params.extra, "heading_ki": 0.5})
    engine, pi = turns(gait, straight)
    top = min(engine.limits.max_vyaw, engine.gait_turn_rate) / 3  # rad/s
    assert pi[0] == pytest.approx(plain[0] - 0.5 * 0.05 * engine.half_period**2)
    assert all(b < a for a, b in zip(pi[:3], pi[1:4])) and pi[-1] == pytest.approx(-top * engine.half_period)
    assert engine.stabiliser.heading_integral == pytest.approx(-top / 0.5)  # the anti-windup bound
    engine, _ = turns(gait, straight + [WalkCommand(0.1, 0.0, 0.3)] * 50)
    assert engine.stabiliser.heading_integral == 0.0
    for bad in (-0.5, math.inf):
        message = rf"extra: heading_ki must be a gain .*, a finite number >= 0, got {bad}"
        with pytest.raises(GaitforgeError, match=message):
            WalkEngine(nao, params.replace(extra={"heading_ki": bad}))


def test_the_control_period_may_change(nao, params):
    engine = WalkEngine(nao, params)
    for _ in range(50):
        engine.step(0.02, WalkCommand(0.1, 0.0, 0.0))
    before = engine.frame.hip[0].copy()
    t = engine.step(0.01, WalkCommand(0.1, 0.0, 0.0))
    assert np.isfinite(t.angles).all()
    assert np.linalg.norm(engine.frame.hip[0] - before) < 0.01
    assert engine.time == pytest.approx(50 * 0.02 + 0.01)


def test_walk_limits_from_the_gait_file(nao, params):
    limits = walk_limits(nao, params)
    custom = dataclasses.replace(params, extra={**params.extra, "limit_max_vx": 0.05, "limit_max_vyaw": 0.1})
    engine = WalkEngine(nao, custom)
    assert engine.limits.max_vx == 0.05 and engine.limits.max_vyaw == 0.1
    assert engine.limits.max_vy == limits.max_vy
    engine.step(DT, WalkCommand(0.2, 0.0, 0.0))
    assert engine.command.vx == 0.05
    bad = dataclasses.replace(params, extra={**params.extra, "limit_max_speed": 0.05})
    with pytest.raises(GaitforgeError, match="limit_max_speed"):
        WalkEngine(nao, bad)
    # The gait's own speed is within the limits of every body.
    for name in ("nao", "nao-simspark", "nao-thesis", "K1"):
        robot = load_robot(name)
        p = default_params(robot)
        assert 2 * p.step_length / p.period < walk_limits(robot, p).max_vx
