"""engine.step_adjust: the stepper's settings from a gait file, its landing (per-axis gains, within the limits,
never crossing), the crossing push, the quick strike, its re-plans, its recovery parts (the pieces it runs:
test_capture_point.py, test_swing_replan.py; the engine using it: test_capture_stepping.py)."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from gaitforge.engine import capture_point, step_adjust, swing_replan
from gaitforge.engine.footsteps import Pose2
from gaitforge.engine.recovery import RecoverySettings, TwoStep, UsualError
from gaitforge.engine.step_adjust import GAIN_BACK, CaptureStepper, StepAdjustSettings
from gaitforge.errors import GaitforgeError
from gaitforge.stability.capture import StepLimits

Z_C = 0.25
LIMITS = StepLimits(forward=0.15, backward=0.08, min_width=0.09, max_width=0.18, min_time=0.1, max_time=0.5)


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


@pytest.mark.parametrize("key, value, message", [
    ("step_recover", 2, "step_recover must be one of 0, 1, got 2"),
    ("step_outward_only", 0.5, "step_outward_only must be one of 0, 1, got 0.5"),
    ("step_reach_pitch", True, "step_reach_pitch must be one of 0, 1, got True"),
    ("step_gain", "0.7", "step_gain must be a number, got '0.7'"),
    ("step_axis_y", math.inf, "step_axis_y must be a finite number, got inf"),
    ("step_threshold_y", 0, "step_threshold_y must be a finite number > 0, got 0.0"),
    ("step_horizon", math.nan, "step_horizon must be a finite number (or inf), got nan"),
])  # fmt: skip
def test_a_switch_or_a_number_of_the_wrong_kind_is_named(key, value, message):
    with pytest.raises(GaitforgeError, match=re.escape(message)):
        StepAdjustSettings.from_extra({key: value})


def test_the_keys_set_their_fields_and_the_switches_read_as_bools():
    extra = {"step_threshold_y": 0.03, "step_axis_x": 0.5, "step_axis_y": 2, "step_horizon": math.inf,
             "step_recover": 0, "step_reach_pitch": 1.0}
    s = StepAdjustSettings.from_extra(extra)
    assert s.threshold == (0.04, 0.03) and s.axes == (0.5, 2.0) and s.horizon == math.inf
    assert s.recover is False and s.reach_pitch is True and StepAdjustSettings.from_extra({}) == StepAdjustSettings()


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


def test_a_replan_from_a_later_toe_off_starts_then():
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


def test_the_recovery_parts_are_declared_and_reset_with_the_stepper():
    """``recovery`` and ``usual`` are None until the engine attaches them; once attached, a reset forgets what they
    hold (a new walk), as the engine's reset relies on."""
    stepper = CaptureStepper(Z_C, LIMITS)
    assert stepper.recovery is None and stepper.usual is None
    stepper.reset()  # nothing attached: nothing to reset
    stepper.recovery = TwoStep(RecoverySettings(two_step=True), 1.0)
    stepper.usual = UsualError(0.5, stepper.settings.threshold)
    stepper.recovery.decide("swing", 3, 1, np.array([0.0, -0.05]), "L", 0.2, True)
    stepper.usual.update("L", 0.1, np.array([0.02, 0.01]))
    assert stepper.recovery.near_steps == 1 and stepper.usual.at("L", 0.1).any()
    stepper.reset()
    assert stepper.recovery.near_steps == 0 and stepper.recovery.plan is None
    assert not stepper.usual.at("L", 0.1).any()


def test_the_moved_names_are_importable_from_step_adjust_as_before():
    for module in (capture_point, swing_replan):
        for name in module.__all__:
            assert getattr(step_adjust, name) is getattr(module, name), name
            assert name in step_adjust.__all__, name
