"""engine.recovery: sideways steps only toward the swing side with time left, the two-step plan for a push toward
the stance foot, the quick step's bound, the warp's inverse, the gait file's keys."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitforge.engine.recovery import (
    RecoverySettings,
    TwoStep,
    UsualError,
    quick_time,
    real_time,
    side_allowed,
    toward_swing,
)
from gaitforge.engine.step_adjust import SwingWarp
from gaitforge.errors import GaitforgeError


def test_nothing_is_on_unless_the_gait_file_asks():
    assert not RecoverySettings.from_extra({}).active
    assert RecoverySettings.from_extra({"step_side_gate": 1, "step_axis_y": 1.0}).active
    assert RecoverySettings.from_extra({"step_two_step": 1}).active


@pytest.mark.parametrize("extra", [{"step_side_gate": 2}, {"step_side_gate": 1},
                                   {"step_two_second_time": 0}, {"step_two_max_speedup": 1},
                                   {"step_side_min_left": -0.1}, {"step_side_weight": float("nan")},
                                   {"step_side_ratio": -1}, {"step_side_ratio": "abc"}, {"step_detect_learn": True},
                                   {"step_two_first_time": [0.1]}, {"step_two_step": True},
                                   {"step_side_gate": 0.5}, {"step_two_first_reach": math.inf}])  # fmt: skip
def test_a_bad_key_is_an_error_naming_it(extra):
    with pytest.raises(GaitforgeError, match=next(iter(extra))):
        RecoverySettings.from_extra(extra)


def test_sideways_only_toward_the_swing_side_and_with_time_left():
    s = RecoverySettings(side_gate=True, side_min_left=0.05)
    left = np.array([0.0, 0.05])  # the error points left
    assert toward_swing(left, "L") == pytest.approx(0.05) and toward_swing(left, "R") == pytest.approx(-0.05)
    assert side_allowed(left, "L", 0.1, s)
    assert not side_allowed(left, "R", 0.1, s)  # toward the stance foot: it would cross
    assert not side_allowed(left, "L", 0.04, s)  # too late in the swing
    assert side_allowed(-left, "R", 0.1, s)


def test_a_push_mostly_from_behind_keeps_its_step_forward():
    s = RecoverySettings(side_gate=True)
    diagonal = np.array([-0.05, 0.04])  # more back than to the left
    assert not side_allowed(diagonal, "L", 0.2, s)
    assert side_allowed(diagonal, "L", 0.2, RecoverySettings(side_gate=True, side_ratio=0.5))
    assert side_allowed(diagonal, "L", 0.2, RecoverySettings(side_gate=True, side_ratio=0.0))


def test_the_gate_gives_each_swing_one_weight():
    two = TwoStep(RecoverySettings(side_gate=True), axis_y=2.0)
    swing_a, swing_b = object(), object()
    assert two.decide(swing_a, 5, 1, np.array([0.0, 0.05]), "L", 0.2, False) == TwoStep.Plan("plain", 2.0, False)
    # the same swing keeps its plan even when the error turns
    assert two.decide(swing_a, 5, 1, np.array([0.0, -0.05]), "L", 0.2, False).side == 2.0
    assert two.decide(swing_b, 6, 1, np.array([0.0, 0.05]), "R", 0.2, True).side == 0.0


def test_a_push_toward_the_stance_foot_is_two_steps_near_then_out():
    two = TwoStep(RecoverySettings(two_step=True), axis_y=2.0)
    push_left = np.array([0.0, 0.08])
    near = two.decide(object(), 7, 1, push_left, "R", 0.2, True)  # right swing, left stance, pushed left
    assert near == TwoStep.Plan("near", 0.0, True)
    out = two.decide(object(), 8, 1, push_left, "L", 0.3, False)  # the next step, the push's side's foot
    assert out == TwoStep.Plan("out", 2.0, True)
    # the same push does not start a second near step; a later step is plain
    assert two.decide(object(), 9, 1, push_left, "R", 0.3, True).kind == "plain"
    assert two.decide(object(), 10, 1, push_left, "L", 0.3, False).kind == "plain"
    assert (two.near_steps, two.out_steps) == (1, 1)


def test_the_out_step_needs_the_step_right_after_the_near_one():
    two = TwoStep(RecoverySettings(two_step=True), axis_y=1.0)
    two.decide(object(), 3, 1, np.array([0.0, 0.08]), "R", 0.2, True)
    assert two.decide(object(), 5, 1, np.array([0.0, 0.08]), "L", 0.3, False).kind == "plain"
    two.reset()
    assert two.near_index is None and two.near_steps == 0


@pytest.mark.parametrize("speedup", [2.5, 4.0])
def test_the_quick_step_stays_within_its_speedup(speedup):
    now, t_strike = 1.0, 1.25
    t_new = quick_time(now, t_strike, 0.01, speedup)
    assert now < t_new < t_strike
    warp = SwingWarp(now, t_new, t_strike - t_new)
    t = np.linspace(now, t_new, 2001)
    rate = np.gradient(warp(t), t)
    assert rate.max() == pytest.approx(speedup, rel=2e-3)
    assert quick_time(now, t_strike, 0.2, speedup) == pytest.approx(1.2)  # far enough: the asked time


def test_real_time_inverts_the_warp():
    warp = SwingWarp(0.0, 0.2, 0.1)
    t = real_time(warp, 0.15, 0.0, 0.2)
    assert float(warp(np.array([t]))[0]) == pytest.approx(0.15, abs=2e-4)
    assert real_time(warp, -1.0, 0.05, 0.2) == 0.05  # reached already
    assert real_time(warp, 9.0, 0.0, 0.2) == 0.2  # not by then


def test_the_usual_error_learns_each_point_of_the_step_and_holds_within_the_threshold():
    usual = UsualError(0.5, (0.04, 0.025))
    for _ in range(20):
        usual.update("L", 0.10, [0.0, 0.015])
        usual.update("L", 0.20, [0.0, -0.015])
    assert usual.at("L", 0.10) == pytest.approx([0.0, 0.015], abs=1e-5)
    assert usual.at("L", 0.201) == pytest.approx([0.0, -0.015], abs=1e-5)  # the same 10 ms bin
    assert usual.at("R", 0.10) == pytest.approx([0.0, 0.0])  # the other foot's steps apart
    usual.update("R", 0.3, [0.0, 0.1])  # a push of 4 thresholds moves it by α of one threshold only
    assert usual.at("R", 0.3)[1] == pytest.approx(0.5 * 0.025)
    for _ in range(50):
        usual.update("R", 0.3, [0.0, 0.1])  # and never beyond 0.8 of one
    assert usual.at("R", 0.3)[1] == pytest.approx(0.8 * 0.025)
    usual.reset()
    assert usual.at("L", 0.10) == pytest.approx([0.0, 0.0])
    with pytest.raises(GaitforgeError, match="rate"):
        UsualError(0.0, (0.04, 0.025))
    with pytest.raises(GaitforgeError, match="step_detect_learn"):
        RecoverySettings.from_extra({"step_detect_learn": 1.5})


def test_the_shipped_push_gait_turns_on_the_gate_and_the_learned_detector_only():
    from gaitforge.gaits import gait_path  # noqa: PLC0415
    from gaitforge.plan.params import resolve_params  # noqa: PLC0415
    from gaitforge.robot import load_robot  # noqa: PLC0415

    params = resolve_params(load_robot("nao"), gait_path("nao-push.json"))
    settings = RecoverySettings.from_extra(params.extra)
    assert settings.side_gate and not settings.two_step and settings.learn > 0
