"""The capture-point step adjustment (``step_adjust``): a measured velocity error moves the next footstep."""

from __future__ import annotations

import numpy as np
import pytest

from gaitforge.engine import Sensors, WalkCommand, WalkEngine
from gaitforge.plan import default_params
from gaitforge.robot import load_robot

ROBOT = load_robot("nao")
PARAMS = default_params(ROBOT)
GO = WalkCommand(2 * PARAMS.step_length / PARAMS.period, 0.0, 0.0)


def _walk(push: tuple[float, float], step_adjust: bool, seconds: float = 4.0):
    """Step an engine whose body moves exactly as planned, plus ``push`` (m/s, robot frame) from 2 s on."""
    engine = WalkEngine(ROBOT, PARAMS, step_adjust=step_adjust)
    dt, last = 0.02, None
    for k in range(int(seconds / dt)):
        velocity = (0.0, 0.0, 0.0)
        if last is not None:
            hip = engine.frame.hip[0, :2]
            planned = (hip - last) / dt
            extra = push if k * dt >= 2.0 else (0.0, 0.0)
            velocity = (planned[0] + extra[0], planned[1] + extra[1], 0.0)  # straight walk: robot = world axes
        if k:
            last = engine.frame.hip[0, :2].copy()
        engine.step(dt, GO, Sensors(velocity=velocity))
    return engine


def _landings(engine) -> np.ndarray:
    return np.array([[s.end.x, s.end.y] for _, s in engine.step_log])


@pytest.mark.parametrize("push, axis, sign", [((0.5, 0.0), 0, 1.0), ((-0.5, 0.0), 0, -1.0), ((0.0, 0.5), 1, 1.0)])
def test_a_velocity_error_moves_the_next_step_its_way(push, axis, sign):
    plain = _landings(_walk(push, step_adjust=False))
    moved_engine = _walk(push, step_adjust=True)
    moved = _landings(moved_engine)
    assert moved_engine.report.steps_adjusted >= 1
    first = int(np.flatnonzero(np.abs(moved - plain).max(axis=1) > 1e-9)[0])
    assert sign * (moved[first, axis] - plain[first, axis]) > 0.01  # the foot goes where the body is pushed


def test_no_error_no_adjustment_and_no_velocity_no_adjustment():
    assert _walk((0.0, 0.0), step_adjust=True).report.steps_adjusted == 0
    engine = WalkEngine(ROBOT, PARAMS, step_adjust=True)
    for _ in range(200):
        engine.step(0.02, GO)  # no velocity sensor: nothing to adjust from
    assert engine.report.steps_adjusted == 0
