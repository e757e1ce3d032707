"""The walk engine's capture-point stepping (engine/capture_stepping.py): on a body that moves as planned plus
a push, the swing moves in flight, lands early, levels on a tipped body, the hip crouches; unpushed nothing
changes."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from gaitforge.engine import Sensors, WalkCommand, WalkEngine
from gaitforge.errors import GaitforgeError
from gaitforge.plan import default_params
from gaitforge.robot import load_robot

ROBOT = load_robot("nao")
PARAMS = default_params(ROBOT)
GO = WalkCommand(2 * PARAMS.step_length / PARAMS.period, 0.0, 0.0)


def _walk(push: tuple[float, float], step_adjust: bool, seconds: float = 4.0, at: float = 2.0,
          pitch: float = 0.0, params=PARAMS):  # fmt: skip
    """Step an engine whose body moves exactly as planned, plus ``push`` (m/s, robot frame) and a forward
    ``pitch`` (rad) from ``at`` s on; returns the engine and the joint targets of every cycle."""
    engine = WalkEngine(ROBOT, params, step_adjust=step_adjust)
    dt, last, angles = 0.01, None, []
    quat = (math.cos(pitch / 2), 0.0, math.sin(pitch / 2), 0.0)
    for k in range(int(seconds / dt)):
        velocity = (0.0, 0.0, 0.0)
        pushed = k * dt >= at
        if last is not None:
            hip = engine.frame.hip[0, :2]
            planned = (hip - last) / dt
            extra = push if pushed else (0.0, 0.0)
            velocity = (planned[0] + extra[0], planned[1] + extra[1], 0.0)  # straight walk: robot = world axes
        if k:
            last = engine.frame.hip[0, :2].copy()
        orientation = quat if pushed else (1.0, 0.0, 0.0, 0.0)
        angles.append(engine.step(dt, GO, Sensors(velocity=velocity, orientation=orientation)).angles)
    return engine, np.array(angles)


def _landings(engine) -> np.ndarray:
    return np.array([[s.end.x, s.end.y] for _, s in engine.step_log])


def test_unpushed_the_step_stabiliser_changes_nothing():
    plain, plain_angles = _walk((0.0, 0.0), step_adjust=False)
    stepped, angles = _walk((0.0, 0.0), step_adjust=True)
    assert stepped.report.pushes_detected == 0 and stepped.report.steps_adjusted == 0
    assert _landings(stepped) == pytest.approx(_landings(plain), abs=1e-12)
    assert angles == pytest.approx(plain_angles, abs=1e-12)
    engine = WalkEngine(ROBOT, PARAMS, step_adjust=True)
    for _ in range(300):
        engine.step(0.01, GO)  # no sensors at all: nothing to adjust from
    assert engine.report.pushes_detected == 0


@pytest.mark.parametrize("at", [2.05, 2.3])
def test_a_forward_push_moves_the_swing_in_flight_smoothly(at):
    plain = _landings(_walk((0.0, 0.0), step_adjust=False)[0])
    engine, angles = _walk((0.3, 0.0), step_adjust=True, at=at, seconds=3.0)
    moved = _landings(engine)
    assert engine.report.pushes_detected == 1 and engine.report.steps_adjusted >= 1
    changed = np.flatnonzero(np.abs(moved - plain[: len(moved)]).max(axis=1) > 1e-9)
    assert moved[changed[0], 0] > plain[changed[0], 0] + 0.005  # the foot goes where the body is pushed
    # re-planned in flight, not at a boundary: that step had begun before the push
    t_step = engine.step_log[changed[0]][0]
    assert t_step < at
    # no joint jumps: the largest change per 10 ms cycle stays that of the plan's own swing
    plain_angles = _walk((0.0, 0.0), step_adjust=False, seconds=3.0)[1]
    assert np.abs(np.diff(angles, axis=0)).max() < 1.5 * np.abs(np.diff(plain_angles, axis=0)).max()


def test_a_strong_push_lands_the_swing_early_and_moves_it():
    engine, angles = _walk((1.0, 0.0), step_adjust=True, at=2.05, seconds=3.0)
    assert engine.report.quick_steps >= 1
    starts = np.array([t for t, _ in engine.step_log])
    half = PARAMS.period / 2
    assert np.diff(starts).min() < half - 0.05  # a step shorter than T/2
    # continuous joints: the swing's rest plays at most 2.5 times faster (max_speedup) while it also moves,
    # so a joint may turn ~3.5 times as fast as the plan's fastest, but never jumps
    plain_angles = _walk((0.0, 0.0), step_adjust=False, seconds=3.0)[1]
    assert np.abs(np.diff(angles, axis=0)).max() < 4.0 * np.abs(np.diff(plain_angles, axis=0)).max()
    assert np.abs(np.diff(angles, n=2, axis=0)).max() < 0.1  # no step in the joints' rates either


def test_a_tipped_body_levels_the_swing_foot_only():
    # the steps themselves left alone (no shift, no quick step), to see the levelling alone
    params = PARAMS.replace(extra={**PARAMS.extra, "step_gain": 0.0, "step_quick_level": 1e9})
    plain = _walk((0.0, 0.0), step_adjust=False, seconds=2.5, pitch=0.2, at=2.2, params=params)[1]
    engine, level = _walk((0.0, 0.0), step_adjust=True, seconds=2.5, pitch=0.2, at=2.2, params=params)
    assert engine.report.pushes_detected == 1 and engine.report.steps_adjusted == 0
    diff = np.abs(level - plain)[-1]  # at 2.5 s the left foot is in the air (no foot forces: planned load)
    names = ROBOT.leg_joint_names
    assert {names[i] for i in np.flatnonzero(diff > 1e-6)} == {"LAnklePitch"}
    assert diff.max() == pytest.approx(0.15, abs=1e-9)  # the tilt beyond the 0.05 rad dead band


def test_a_tipped_body_plans_the_swing_foot_onto_the_floor():
    # as above, with step_reach: the swing leg's other joints move too (its foot lower, toward the tilt), the
    # stance leg's not at all
    base = {**PARAMS.extra, "step_gain": 0.0, "step_quick_level": 1e9}
    level = _walk((0.0, 0.0), step_adjust=True, seconds=2.5, pitch=0.2, at=2.2,
                  params=PARAMS.replace(extra=base))[1]  # fmt: skip
    engine, reach = _walk((0.0, 0.0), step_adjust=True, seconds=2.5, pitch=0.2, at=2.2,
                          params=PARAMS.replace(extra={**base, "step_reach": 1.0}))  # fmt: skip
    diff = np.abs(reach - level)[-1]
    names = ROBOT.leg_joint_names
    moved = {names[i] for i in np.flatnonzero(diff > 1e-4)}
    assert moved and all(n.startswith("L") for n in moved) and "LKneePitch" in moved
    assert engine.report.ik_failures == 0
    unpushed = _walk(
        (0.0, 0.0), step_adjust=True, seconds=2.5, params=PARAMS.replace(extra={**base, "step_reach": 1.0})
    )
    assert unpushed[1] == pytest.approx(_walk((0.0, 0.0), step_adjust=False, seconds=2.5)[1], abs=1e-12)


def test_a_push_lowers_the_hip_and_unpushed_it_stays():
    params = PARAMS.replace(extra={**PARAMS.extra, "step_crouch": 0.02})
    engine, angles = _walk((0.3, 0.0), step_adjust=True, at=2.05, seconds=2.6, params=params)
    assert engine.frame.hip[0, 2] == pytest.approx(PARAMS.hip_height - 0.02, abs=1e-9)
    plain = _walk((0.3, 0.0), step_adjust=True, at=2.05, seconds=2.6)[1]
    names = ROBOT.leg_joint_names
    knees = [names.index(n) for n in ("LKneePitch", "RKneePitch")]
    assert (angles[-1, knees] > plain[-1, knees] + 0.02).all()  # both knees bent further
    assert np.abs(np.diff(angles, n=2, axis=0)).max() < 0.1  # no step in the joints' rates
    unpushed = _walk((0.0, 0.0), step_adjust=True, seconds=2.5, params=params)[1]
    assert unpushed == pytest.approx(_walk((0.0, 0.0), step_adjust=False, seconds=2.5)[1], abs=1e-12)


SIDE = {**PARAMS.extra, "step_axis_y": 1.0}


def _side_landings(extra: dict, push=(0.0, 0.4), at=2.05):
    """The engine and, per step (foot, start), its landing's y relative to the previous landing's (the width)."""
    engine = _walk(push, step_adjust=True, at=at, seconds=3.2, params=PARAMS.replace(extra=extra))[0]
    log = engine.step_log
    return engine, {(s.foot, round(t, 6)): s.end.y - log[i - 1][1].end.y for i, (t, s) in enumerate(log) if i}


def test_the_side_gate_steps_out_only_with_the_swing_on_the_push_side():
    forward_only = _side_landings({**PARAMS.extra})[1]
    engine, gated = _side_landings({**SIDE, "step_side_gate": 1})
    ungated = _side_landings(SIDE)[1]
    assert engine.report.pushes_detected >= 1 and gated.keys() == forward_only.keys()
    wider = {k: abs(gated[k]) - abs(forward_only[k]) for k in gated}
    # pushed to the left: a right swing is never narrowed toward the stance foot, a left one only widened
    assert all(abs(d) < 1e-9 for (foot, _), d in wider.items() if foot == "R")
    assert all(d > -1e-9 for d in wider.values()) and max(wider.values()) > 0.005
    # without the gate the right swing is narrowed (to the soles' gap)
    assert any(abs(ungated[k]) < abs(forward_only[k]) - 1e-3 for k in ungated if k[0] == "R")


def test_two_steps_for_a_push_toward_the_stance_foot():
    plain = _walk((0.0, 0.0), step_adjust=False, seconds=3.2)
    extra = {**SIDE, "step_side_gate": 1, "step_two_step": 1}
    # the right foot swings from 2.03 s (left stance): pushed to the left it cannot step out
    engine, angles = _walk((0.0, 0.5), step_adjust=True, at=2.1, seconds=3.2, params=PARAMS.replace(extra=extra))
    two = engine._stepper.recovery
    assert (two.near_steps, two.out_steps) == (1, 1)
    starts = np.array([t for t, _ in engine.step_log])
    assert np.diff(starts).min() < PARAMS.period / 2 - 0.05  # landed early
    feet = [s.foot for _, s in engine.step_log]
    out = next(i for i in range(1, len(feet)) if feet[i] == "L" and starts[i] > 2.1)
    assert engine.step_log[out][1].end.y > plain[0].step_log[out][1].end.y + 0.005  # the next one steps out
    assert np.abs(np.diff(angles, n=2, axis=0)).max() < 0.1  # C²: no step in the joints' rates
    unpushed = _walk((0.0, 0.0), step_adjust=True, seconds=2.5, params=PARAMS.replace(extra=extra))[1]
    assert unpushed == pytest.approx(_walk((0.0, 0.0), step_adjust=False, seconds=2.5)[1], abs=1e-12)


def _sway_walk(extra: dict, sway: float, push_at: float | None = None, seconds: float = 8.0):
    """The engine on a body whose sideways velocity is the plan's plus ``sway``·sin(2πt/T) (m/s) — a sway the
    plan does not have, as side-stepping bodies show — plus a 0.5 m/s push to the left from ``push_at`` for 0.1 s."""
    engine = WalkEngine(ROBOT, PARAMS.replace(extra={**PARAMS.extra, **extra}), step_adjust=True)
    dt, last = 0.01, None
    for k in range(int(seconds / dt)):
        t, velocity = k * dt, (0.0, 0.0, 0.0)
        if last is not None:
            planned = (engine.frame.hip[0, :2] - last) / dt
            extra_y = sway * math.sin(2 * math.pi * t / PARAMS.period)
            if push_at is not None and push_at <= t < push_at + 0.1:
                extra_y += 0.5
            velocity = (planned[0], planned[1] + extra_y, 0.0)
        if k:
            last = engine.frame.hip[0, :2].copy()
        engine.step(dt, GO, Sensors(velocity=velocity, orientation=(1.0, 0.0, 0.0, 0.0)))
    return engine


def test_the_learned_usual_error_quiets_the_detector_but_not_for_a_push():
    assert _sway_walk({}, 0.2).report.pushes_detected >= 14  # the sway alone sets it off about every step
    learned = _sway_walk({"step_detect_learn": 0.3}, 0.2)
    assert learned.report.pushes_detected <= 4  # the walk's first steps, before it is learned
    assert _sway_walk({"step_detect_learn": 0.3}, 0.2, push_at=6.3).report.pushes_detected \
        == learned.report.pushes_detected + 1
    plain = _walk((0.0, 0.0), step_adjust=True, seconds=2.5)[1]
    quiet = _walk((0.0, 0.0), step_adjust=True, seconds=2.5,
                  params=PARAMS.replace(extra={**PARAMS.extra, "step_detect_learn": 0.3}))[1]  # fmt: skip
    assert quiet == pytest.approx(plain, abs=1e-12)  # a body that walks as planned: nothing to learn


def test_a_misspelt_step_key_is_named_where_the_stepper_runs():
    params = dataclasses.replace(PARAMS, extra={**PARAMS.extra, "step_gian": 0.7})
    with pytest.raises(GaitforgeError, match="unknown step_\\* key 'step_gian'"):
        WalkEngine(ROBOT, params, step_adjust=True)
    WalkEngine(ROBOT, params, step_adjust=False)  # without the stepper its keys are not read
    known = {**PARAMS.extra, "step_adjust": 1, "step_gain": 0.7, "step_two_step": 1, "step_detect_learn": 0.2}
    assert WalkEngine(ROBOT, dataclasses.replace(PARAMS, extra=known))._stepper is not None
