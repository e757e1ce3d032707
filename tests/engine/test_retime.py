"""A swing re-timed within the joints' speed limit (engine/retime.py) and the engine's use of it."""

from __future__ import annotations

import numpy as np
import pytest

from gaitforge.engine import WalkCommand, WalkEngine
from gaitforge.engine.retime import retime_span, retime_swing
from gaitforge.errors import GaitforgeError
from gaitforge.plan import default_params
from gaitforge.robot import load_robot

DT = 0.02


def _bump(n: int = 21, height: float = 1.0) -> np.ndarray:
    """One joint's smooth rise and fall (a swing's knee), and a second column that must not move."""
    s = np.linspace(0.0, 1.0, n)
    return np.column_stack([height * np.sin(np.pi * s) ** 2, np.full(n, 0.3)])


def test_a_path_within_the_limit_is_left_as_it_is():
    angles = _bump(height=0.05)
    assert np.array_equal(retime_span(angles, [0], 0, 20, 10.0, DT), angles)


def test_the_peak_speed_comes_down_to_the_limit_and_the_span_keeps_its_ends_and_path():
    angles = _bump(height=0.5)  # 2 x 0.5 rad in 0.4 s: mean 2.5 rad/s, peak 3.9 rad/s
    out = retime_span(angles, [0], 0, 20, 3.0, DT)
    speed = np.abs(np.diff(out[:, 0])) / DT
    assert np.abs(np.diff(angles[:, 0])).max() / DT > 3.5
    assert speed.max() <= 3.0 + 1e-6
    assert out[0, 0] == angles[0, 0] and out[-1, 0] == angles[-1, 0]
    assert out[:, 0].max() == pytest.approx(angles[:, 0].max(), abs=0.02)  # the same path, its top reached
    assert np.array_equal(out[:, 1], angles[:, 1])


def test_a_span_too_short_for_the_limit_runs_at_a_constant_speed():
    angles = _bump(height=1.0)  # mean 5 rad/s over 0.4 s, against a limit of 3
    out = retime_span(angles, [0], 0, 20, 3.0, DT)
    speed = np.abs(np.diff(out[:, 0])) / DT
    mean = np.abs(np.diff(angles[:, 0])).sum() / (20 * DT)
    assert speed.max() < 1.15 * mean < np.abs(np.diff(angles[:, 0])).max() / DT


def test_the_swing_span_is_read_off_the_contact_codes():
    angles = _bump(n=12, height=1.0)
    codes = np.array(["F", "F", "F"] + ["S"] * 7 + ["F", "F"])
    out = retime_swing(angles, codes, [0], 3.0, DT)
    assert np.array_equal(out[:2], angles[:2]) and np.array_equal(out[9:], angles[9:])
    assert not np.array_equal(out[2:10], angles[2:10])


def test_the_engine_caps_the_swing_legs_speed_and_refuses_a_bad_limit():
    robot = load_robot("nao-simspark")
    base = default_params(robot, period=0.5, step_length=0.1)
    peaks = []
    for extra in ({}, {"max_joint_speed": 6.14}):
        engine = WalkEngine(robot, base.replace(extra=extra))
        v = 2 * base.step_length / base.period
        q = np.array([engine.step(DT, WalkCommand(v, 0.0, 0.0)).angles for _ in range(300)])[50:]
        assert np.isfinite(q).all()
        peaks.append(np.abs(np.diff(q, axis=0)).max(axis=0) / DT)
    knee = list(robot.leg_joint_names).index("LKneePitch")
    assert peaks[1][knee] < peaks[0][knee]
    with pytest.raises(GaitforgeError, match="max_joint_speed.*got"):
        WalkEngine(robot, base.replace(extra={"max_joint_speed": -1.0}))
