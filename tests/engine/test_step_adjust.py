"""Capture-point stepping (engine.step_adjust): the error estimate, the push detector, the swing re-planned
in flight (C², within the limits), the quick step, the foot levelling (the engine using them:
test_capture_stepping.py)."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from gaitforge.engine import WalkCommand, WalkEngine
from gaitforge.engine.footsteps import Pose2
from gaitforge.engine.step_adjust import (
    GAIN_BACK,
    CaptureError,
    CaptureStepper,
    Crouch,
    PushDetector,
    StepAdjustSettings,
    SwingShift,
    SwingWarp,
    capture_landing,
    level_correction,
    quick_segment,
)
from gaitforge.errors import GaitforgeError
from gaitforge.plan import default_params
from gaitforge.robot import load_robot
from gaitforge.stability.capture import StepLimits

ROBOT = load_robot("nao")
PARAMS = default_params(ROBOT)
GO = WalkCommand(2 * PARAMS.step_length / PARAMS.period, 0.0, 0.0)
Z_C = 0.25
LIMITS = StepLimits(forward=0.15, backward=0.08, min_width=0.09, max_width=0.18, min_time=0.1, max_time=0.5)


# -- the pieces on numbers -----------------------------------------------------------------


def test_capture_error_from_tilt_and_velocity():
    est = CaptureError(Z_C)
    w = math.sqrt(9.81 / Z_C)
    assert est.omega == pytest.approx(w)
    # pitched forward by 0.1 rad, rolled by 0.05 rad (the body's y toward −z: leaning right)
    e = est.heading_frame(0.1, 0.05, None, (0.0, 0.0), 0.0)
    assert e == pytest.approx([Z_C * math.sin(0.1), -Z_C * math.sin(0.05)])
    # upright, 0.3 m/s faster forwards than planned and 0.1 m/s to the left
    e = est.heading_frame(0.0, 0.0, (0.45, 0.1, 0.0), (0.15, 0.0), 0.0)
    assert e == pytest.approx([0.3 / w, 0.1 / w])
    # the planned velocity is turned into the heading frame, the error back into the engine's
    yaw = math.pi / 2
    e = est.heading_frame(0.0, 0.0, (0.45, 0.0, 0.0), (0.0, 0.15), yaw)
    assert e == pytest.approx([0.3 / w, 0.0], abs=1e-12)
    assert est.world(e, yaw) == pytest.approx([0.0, 0.3 / w], abs=1e-12)
    with pytest.raises(GaitforgeError, match="z_c"):
        CaptureError(0.0)


def test_push_detector_has_hysteresis_and_counts_pushes():
    det = PushDetector((0.04, 0.02), release=0.5)
    assert det.level(np.array([0.04, 0.0])) == pytest.approx(1.0)
    assert det.level(np.array([0.0, 0.02])) == pytest.approx(1.0)
    assert not det.update(np.array([0.03, 0.0]))
    assert det.update(np.array([0.05, 0.0]))
    assert det.update(np.array([0.03, 0.0]))  # still on inside the threshold ...
    assert not det.update(np.array([0.01, 0.0]))  # ... off inside half of it
    assert det.update(np.array([0.0, -0.03])) and det.pushes == 2


def test_capture_landing_is_the_pendulums_growth():
    w = math.sqrt(9.81 / Z_C)
    assert capture_landing(np.array([0.02, -0.01]), 0.2, w) == pytest.approx([0.02 * math.exp(0.2 * w),
                                                                              -0.01 * math.exp(0.2 * w)])  # fmt: skip
    assert capture_landing(np.array([0.02, 0.0]), -1.0, w, gain=0.5) == pytest.approx([0.01, 0.0])


def test_swing_shift_is_c2_at_a_replan_and_holds_its_target():
    first = SwingShift(1.0, 1.4, (np.zeros(2), np.zeros(2), np.zeros(2)), np.array([0.05, -0.02]))
    assert first(np.array([1.0]))[0] == pytest.approx([0.0, 0.0])
    assert first(np.array([1.4, 2.0])) == pytest.approx(np.array([[0.05, -0.02], [0.05, -0.02]]))
    p, v, a = first.state(1.4)
    assert v == pytest.approx([0, 0], abs=1e-12) and a == pytest.approx([0, 0], abs=1e-9)
    # re-planned in the middle toward a new target: position, rate and acceleration continue
    start = first.state(1.2)
    second = SwingShift(1.2, 1.4, start, np.array([0.08, 0.0]))
    for old, new in zip(start, second.state(1.2)):
        assert new == pytest.approx(old, abs=1e-12)
    assert second(np.array([1.4]))[0] == pytest.approx([0.08, 0.0])
    with pytest.raises(GaitforgeError, match="t1 > t0"):
        SwingShift(1.0, 1.0, start, np.zeros(2))


def test_swing_warp_lands_earlier_and_is_smooth():
    warp = SwingWarp(1.0, 1.2, 0.15)
    t = np.linspace(0.9, 1.4, 501)
    phi = warp(t)
    assert phi[0] == pytest.approx(0.9) and warp(np.array([1.0]))[0] == pytest.approx(1.0)
    assert warp(np.array([1.2]))[0] == pytest.approx(1.35)  # the heel strike planned at 1.35 comes at 1.2
    assert warp(np.array([1.3]))[0] == pytest.approx(1.45)
    rate = np.gradient(phi, t)
    assert rate.min() > 0.99 and rate.max() < 1 + 1.875 * 0.15 / 0.2 + 0.01  # monotone, bounded speed-up
    assert rate[t < 1.0] == pytest.approx(1.0) and rate[t > 1.2 + 1e-3] == pytest.approx(1.0)
    with pytest.raises(GaitforgeError, match="warp"):
        SwingWarp(1.0, 0.9, 0.1)


def test_level_correction_has_a_continuous_dead_band():
    assert level_correction(0.04) == 0.0 and level_correction(-0.05) == 0.0
    assert level_correction(0.2) == pytest.approx(0.15) and level_correction(-0.2) == pytest.approx(-0.15)
    assert level_correction(0.0501) == pytest.approx(0.0001)


def test_settings_check_their_values_and_read_the_gait_file():
    with pytest.raises(GaitforgeError, match="threshold"):
        StepAdjustSettings(threshold=(0.0, 0.02))
    with pytest.raises(GaitforgeError, match="finite"):
        StepAdjustSettings(gain=math.nan)
    s = StepAdjustSettings.from_extra({"step_threshold_x": 0.05, "step_gain": 0.7, "step_quick_level": 3})
    assert s.threshold[0] == 0.05 and s.gain == 0.7 and s.quick_level == 3.0
    assert s.gain_back is None and s.reach_gain == 0.0 and s.cross_reach is None and not s.outward_only
    s = StepAdjustSettings.from_extra({"step_gain_back": 0.5, "step_reach": 1, "step_reach_pitch": 0,
                                       "step_cross_quick_level": 1, "step_cross_quick_time": 0.08,
                                       "step_cross_reach": 0.02, "step_outward_only": 1})  # fmt: skip
    assert (s.gain_back, s.reach_gain, s.reach_pitch, s.cross_quick_level, s.cross_quick_time, s.cross_reach,
            s.outward_only) == (0.5, 1.0, False, 1.0, 0.08, 0.02, True)  # fmt: skip
    s = StepAdjustSettings.from_extra({"step_crouch": 0.02, "step_crouch_down": 0.1, "step_max_speedup": 4})
    assert (s.crouch, s.crouch_down, s.crouch_up, s.max_speedup) == (0.02, 0.1, 0.6, 4.0)


@pytest.mark.parametrize("key, value, message", [
    ("step_max_speedup", 1.0, "step_max_speedup must be a finite number > 1, got 1.0"),
    ("step_gain_back", -0.5, "step_gain_back must be a finite number >= 0, got -0.5"),
    ("step_reach", math.nan, "step_reach must be a finite number >= 0, got nan"),
    ("step_cross_quick_time", 0.0, "step_cross_quick_time must be a finite number > 0, got 0.0"),
    ("step_crouch_up", -1, "step_crouch_up must be a finite number > 0, got -1.0"),
])  # fmt: skip
def test_a_knob_out_of_range_in_a_gait_file_is_named(key, value, message):
    with pytest.raises(GaitforgeError, match=re.escape(message)):
        StepAdjustSettings.from_extra({key: value})


def test_crouch_lowers_and_raises_the_hip_smoothly():
    crouch = Crouch(0.03, 0.15, 0.6)
    assert crouch(np.array([0.0, 1.0])) == pytest.approx([0.0, 0.0])  # nothing before a push
    assert crouch.update(1.0, True) and not crouch.update(1.05, True)  # a re-plan only when the push comes or goes
    assert crouch(np.array([1.0, 1.15, 2.0])) == pytest.approx([0.0, 0.03, 0.03])
    t = np.linspace(1.0, 1.8, 801)
    before = crouch(t)
    assert crouch.update(1.1, False)  # over before the hip was down: raised from where it is, at its rate
    drop = np.where(t < 1.1, before, crouch(t))  # each plan from its start on
    assert drop[-1] == pytest.approx(0.0, abs=1e-12) and drop.max() < 0.035  # a few mm on while it turns
    rate = np.diff(drop) / np.diff(t)
    assert np.abs(np.diff(rate)).max() < 0.01  # no jump in the rate at the re-plan (C²: SwingShift's quintic)
    with pytest.raises(GaitforgeError, match="crouch"):
        Crouch(-0.01, 0.1, 0.1)


def test_a_backward_error_moves_the_landing_by_its_own_gain():
    stepper = CaptureStepper(Z_C, LIMITS, StepAdjustSettings(gain=0.5, gain_back=GAIN_BACK))
    support, landing = Pose2(0.0, -0.05, 0.0), Pose2(0.04, 0.05, 0.0)
    for pitch, gain in ((0.2, 0.5), (-0.12, 0.5), (0.0, 0.5), (-0.2, 1.0), (0.12, 1.0)):
        # pushed from behind (tipped forward: detected), the error then swings back within the same push (still
        # 0.5); released, a push from the front (1.0), which its swing forward does not turn into one from behind
        stepper.observe(pitch, 0.0, (0.0, 0.0, 0.0), (0.0, 0.0), 0.0)
        offset = stepper.target(0.0, 0.2, support, landing, "L")
        assert offset == pytest.approx([gain * Z_C * math.sin(pitch), 0.0])  # horizon 0: Δ = gain·e
    assert stepper.detector.pushes == 2


def test_a_push_toward_the_stance_side_is_a_crossing_one():
    stepper = CaptureStepper(Z_C, LIMITS, StepAdjustSettings(axes=(1.0, 1.0)))
    stepper.observe(0.0, 0.2, None, (0.0, 0.0), 0.0)  # rolled to the right: e_y = −z_c·sin φ < 0, 5 cm
    assert stepper.crossing("L") and not stepper.crossing("R")
    stepper.observe(0.5, 0.2, None, (0.0, 0.0), 0.0)  # mostly forward (3 thresholds, 2 sideways): not sideways
    assert not stepper.crossing("L")
    stepper.observe(0.0, 0.05, None, (0.0, 0.0), 0.0)  # 1.2 cm sideways: inside the 2.5 cm threshold
    assert not stepper.crossing("L")


def test_a_crossing_push_lands_the_swing_soon_short_and_narrow():
    settings = StepAdjustSettings(axes=(1.0, 1.0), gain=1.0, cross_quick_level=1.0, cross_quick_time=0.08,
                                  cross_reach=0.02)  # fmt: skip
    stepper = CaptureStepper(Z_C, LIMITS, settings)
    stepper.observe(0.0, 0.15, None, (0.0, 0.0), 0.0)  # level ≈ 1.5: below the quick_level 2 of other pushes
    support, landing = Pose2(0.0, -0.05, 0.0), Pose2(0.08, 0.05, 0.0)
    assert stepper.quick_strike(1.0, 1.25, "L") == pytest.approx(max(1.08, (1.0 + 1.25 * 1.25) / 2.25))
    assert stepper.quick_strike(1.0, 1.25, "R") is None and stepper.quick_strike(1.0, 1.25) is None
    moved = np.array([landing.x, landing.y]) + stepper.target(1.0, 1.2, support, landing, "L")
    assert moved == pytest.approx([0.02, -0.05 + LIMITS.min_width])
    # the pushed side's foot (the right one, after the left has landed) steps wide as before
    wide = stepper.target(1.0, 1.2, Pose2(0.0, 0.05, 0.0), Pose2(0.08, -0.05, 0.0), "R")
    assert wide[1] < -0.03


def test_outward_only_never_moves_a_landing_toward_the_stance_foot():
    settings = StepAdjustSettings(axes=(1.0, 1.0), gain=1.0, outward_only=True)
    stepper = CaptureStepper(Z_C, LIMITS, settings)
    support, landing = Pose2(0.0, -0.05, 0.0), Pose2(0.08, 0.05, 0.0)
    stepper.error = np.array([0.0, -0.03])
    assert stepper.target(0.0, 0.2, support, landing, "L") == pytest.approx([0.0, 0.0])
    stepper.error = np.array([0.0, 0.03])
    assert stepper.target(0.0, 0.2, support, landing, "L") == pytest.approx([0.0, 0.03])


def test_stepper_target_stays_in_the_limits_and_never_crosses():
    stepper = CaptureStepper(Z_C, LIMITS, StepAdjustSettings(gain=1.0, axes=(1.0, 1.0), horizon=math.inf))
    support = Pose2(0.0, -0.05, 0.0)  # the right foot supports, the left one lands 0.08 ahead
    landing = Pose2(0.08, 0.05, 0.0)
    stepper.error = np.array([0.5, 0.0])  # far forward: the landing goes to the forward limit
    moved = np.array([landing.x, landing.y]) + stepper.target(0.0, 0.2, support, landing, "L")
    assert moved[0] == pytest.approx(LIMITS.forward) and moved[1] == pytest.approx(0.05)
    stepper.error = np.array([0.0, -0.5])  # far to the right: the left foot stops min_width left of the right
    moved = np.array([landing.x, landing.y]) + stepper.target(0.0, 0.2, support, landing, "L")
    assert moved[1] - support.y == pytest.approx(LIMITS.min_width)
    stepper.error = np.array([0.01, 0.0])
    small = stepper.target(0.0, 0.2, support, landing, "L")
    assert small == pytest.approx([0.01 * math.exp(0.2 * stepper.estimate.omega), 0.0])


def test_quick_segment_starts_where_the_hip_is_and_ends_as_planned():
    engine = WalkEngine(ROBOT, PARAMS, step_adjust=True)
    for _ in range(150):
        engine.step(0.01, GO)
    seg = engine.pattern.segment
    now = engine.time
    quick = quick_segment(seg, now, now + 0.1)
    for nu in range(3):
        a = np.array(seg.evaluate(np.array([now]), nu))[:2, 0]
        b = np.array(quick.evaluate(np.array([now]), nu))[:2, 0]
        assert b == pytest.approx(a, abs=1e-9)
        assert np.array(quick.evaluate(np.array([now + 0.1]), nu))[:2, 0] == pytest.approx(
            np.array(seg.evaluate(np.array([seg.t1]), nu))[:2, 0], abs=1e-9)  # fmt: skip
    assert quick.t1 == pytest.approx(now + 0.1)


def test_a_swing_sideways_weight_and_a_near_landing_per_call():
    stepper = CaptureStepper(Z_C, LIMITS, StepAdjustSettings(gain=1.0))  # the gait's axes: forward only
    stepper.observe(0.0, -0.2, None, (0.0, 0.0), 0.0)  # rolled left: e_y = z_c·sin 0.2 ≈ 5 cm to the left
    support, landing = Pose2(0.0, -0.05, 0.0), Pose2(0.04, 0.05, 0.0)
    assert stepper.target(0.0, 0.2, support, landing, "L") == pytest.approx([0.0, 0.0])
    wide = stepper.target(0.0, 0.2, support, landing, "L", side=1.0)
    assert wide == pytest.approx([0.0, Z_C * math.sin(0.2)])
    wider = stepper.target(0.0, 0.2, support, landing, "L", side=2.0)  # clamped to the widest step
    assert wider == pytest.approx([0.0, support.y + LIMITS.max_width - landing.y])
    near = np.array([landing.x, landing.y]) + stepper.target(0.0, 0.2, support, landing, "L", near=0.01)
    assert near == pytest.approx([0.01, support.y + LIMITS.min_width])  # short and as narrow as allowed


def test_a_swing_shift_that_starts_later_is_zero_until_then():
    shift = SwingShift(1.0, 1.2, (np.zeros(2), np.zeros(2), np.zeros(2)), np.array([0.03, 0.0]), rest_before=True)
    t = np.array([0.9, 0.99, 1.0, 1.1, 1.3])
    assert shift(t)[:3] == pytest.approx(np.zeros((3, 2)))
    assert shift(t)[-1] == pytest.approx([0.03, 0.0])
    assert all(np.allclose(v, 0.0) for v in shift.state(0.95))
    plain = SwingShift(1.0, 1.2, (np.zeros(2), np.zeros(2), np.zeros(2)), np.array([0.03, 0.0]))
    assert abs(plain(np.array([0.9]))[0, 0]) > 1e-4  # without it the quintic runs on before t0
    stepper = CaptureStepper(Z_C, LIMITS)
    later = stepper.replan(1.0, 1.25, "swing", np.array([0.02, 0.0]), t_from=1.1)
    assert later.t0 == pytest.approx(1.1) and later(np.array([1.05]))[0] == pytest.approx([0.0, 0.0])


def test_a_later_shift_needs_its_time_from_where_it_starts():
    """``min_time_left`` counts from the shift's start: a shift from a toe-off too close to the heel strike is
    not planned (it would move the foot within a few ms), though from now there would be time."""
    stepper = CaptureStepper(Z_C, LIMITS)
    need = stepper.settings.min_time_left
    t_strike = 1.0 + 3 * need
    assert stepper.replan(1.0, t_strike, "swing", np.array([0.02, 0.0]), t_from=t_strike - 0.5 * need) is None
    assert stepper.replan(1.0, t_strike, "swing", np.array([0.02, 0.0]), t_from=t_strike - 1.5 * need) is not None
