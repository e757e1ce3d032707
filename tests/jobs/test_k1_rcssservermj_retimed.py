"""The shipped K1 rcssservermj gait with the swing re-timed (gaits/K1-rcssservermj-retimed.json, docs/rcss.md):
what it is built of, and that the engine plays its joints within the file's speed limit."""

from __future__ import annotations

import json

import numpy as np
import pytest

from gaitforge.engine import STOP, WalkCommand, WalkEngine
from gaitforge.gaits import BEST_SERVER_GAITS, SERVER_GAITS, gait_path
from gaitforge.plan.params import resolve_params
from gaitforge.robot import load_robot

NAME = "K1-rcssservermj-retimed.json"


def _params():
    robot = load_robot("K1")
    return robot, resolve_params(robot, gait_path(NAME))


def test_the_retimed_gait_is_faster_than_the_default_and_says_what_it_measured():
    robot, params = _params()
    default = resolve_params(robot, gait_path("K1-rcssservermj.json"))
    assert 2 * params.step_length / params.period > 2 * default.step_length / default.period
    assert params.extra["max_joint_speed"] == 7.0
    assert params.period < params.extra["slow_period"] < 1.3 * params.period
    assert (params.extra["limit_max_start_step"], params.extra["limit_max_step_change_x"]) == (0.03, 0.02)
    notes = json.loads(gait_path(NAME).read_text())["notes"]
    assert "300 s" in notes and "0.4707 m/s" in notes and "0 falls" in notes
    # the agent's default stays the file CI's 60 s walk and the other docs name; the best row is the fastest clean walk
    assert SERVER_GAITS[("rcssservermj", "K1")] == "K1-rcssservermj.json"
    assert BEST_SERVER_GAITS[("rcssservermj", "K1")] == "K1-rcssservermj-preview.json"


def _peak_joint_speed(robot, params, seconds: float = 8.0, dt: float = 0.02) -> float:
    """The largest joint speed (rad/s) between successive targets of a straight walk at the gait's own speed,
    after its first 2 s (the start's short steps)."""
    engine = WalkEngine(robot, params)
    command = WalkCommand(2 * params.step_length / params.period, 0.0, 0.0)
    angles = np.array([engine.step(dt, command).angles for _ in range(int(round(seconds / dt)))])
    speed = np.abs(np.diff(angles, axis=0)) / dt
    return float(speed[int(round(2.0 / dt)):].max())


def test_the_engine_keeps_the_retimed_swing_within_its_joint_speed():
    robot, params = _params()
    assert _peak_joint_speed(robot, params) == pytest.approx(7.0, abs=1e-6)
    unlimited = params.replace(extra={k: v for k, v in params.extra.items() if k != "max_joint_speed"})
    assert _peak_joint_speed(robot, unlimited) > 7.1  # the same plan without the re-timing outruns it


def test_the_second_search_gait_is_faster_still_with_a_slower_stop_and_the_same_cap():
    robot = load_robot("K1")
    fast = resolve_params(robot, gait_path("K1-rcssservermj-retimed-fast.json"))
    retimed = _params()[1]
    assert 2 * fast.step_length / fast.period > 2 * retimed.step_length / retimed.period
    assert fast.extra["stop_ramp"] == 4 and fast.extra["max_joint_speed"] == 7.0
    notes = json.loads(gait_path("K1-rcssservermj-retimed-fast.json").read_text())["notes"]
    assert "300 s" in notes and "0.498 m/s" in notes and "0 falls" in notes
    assert _peak_joint_speed(robot, fast) <= 7.0 + 1e-6


def test_the_third_search_gait_is_faster_again_within_the_cap_and_stops_slower():
    robot = load_robot("K1")
    faster = resolve_params(robot, gait_path("K1-rcssservermj-retimed-faster.json"))
    fast = resolve_params(robot, gait_path("K1-rcssservermj-retimed-fast.json"))
    assert 2 * faster.step_length / faster.period > 2 * fast.step_length / fast.period
    assert faster.extra["stop_ramp"] == 6 and faster.extra["max_joint_speed"] == 7.0
    notes = json.loads(gait_path("K1-rcssservermj-retimed-faster.json").read_text())["notes"]
    assert "300 s" in notes and "0.540 m/s" in notes and "0 falls" in notes and "0.6 m/s" in notes
    assert _peak_joint_speed(robot, faster) <= 7.0 + 1e-6


def test_the_preview_gait_is_the_best_row_faster_again_and_within_the_cap_when_it_stops():
    """K1-rcssservermj-preview.json (session 13): the hip from ZMP preview control, no cadence (it needs the
    splines), the swing re-timed within 7 rad/s, and the engine keeps that cap through a stop asked mid-step
    (a mid-step re-plan used to drop the re-timing: 12.5 rad/s in the stop; engine/preview_pattern.py)."""
    robot = load_robot("K1")
    name = "K1-rcssservermj-preview.json"
    preview = resolve_params(robot, gait_path(name))
    faster = resolve_params(robot, gait_path("K1-rcssservermj-retimed-faster.json"))
    assert WalkEngine(robot, preview).pattern_name == "preview" and "slow_period" not in preview.extra
    assert 2 * preview.step_length / preview.period > 2 * faster.step_length / faster.period
    assert preview.extra["max_joint_speed"] == 7.0 and preview.extra["stop_ramp"] == 6
    notes = json.loads(gait_path(name).read_text())["notes"]
    assert "300 s" in notes and "0.6257" in notes and "0, 0, 0 falls" in notes and "preview" in notes
    assert BEST_SERVER_GAITS[("rcssservermj", "K1")] == name
    engine, dt = WalkEngine(robot, preview), 0.02
    command = WalkCommand(2 * preview.step_length / preview.period, 0.0, 0.0)
    angles = np.array([engine.step(dt, command if k * dt < 6.05 else STOP).angles for k in range(int(10 / dt))])
    speed = np.abs(np.diff(angles, axis=0)) / dt
    assert speed[int(round(2.0 / dt)) :].max() < 7.5  # walking and stopping
