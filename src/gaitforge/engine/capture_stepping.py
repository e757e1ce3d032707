"""The walk engine's capture-point stepping (``--stabiliser step``), beside the engine's other stages.

:class:`CaptureStepping` holds the :class:`~gaitforge.engine.walk.WalkEngine` methods that run the
stepper of :mod:`~gaitforge.engine.step_adjust` each cycle: observe the capture point, move (or land early)
the swing foot while a push is on, level a swing foot on a tipped body and, where the gait asks, plan it
onto the floor of that body; where the gait asks, the recovery stages of :mod:`~gaitforge.engine.recovery` (sideways
steps only where they help, two steps for a push toward the stance foot, the detector on the error less its usual
value). They read and write the engine's state (its pattern, footstep planner, IK,
stabiliser and report), so they are a part of the engine kept in its own module, not a stage of their own.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from gaitforge.engine.extra_keys import reject_unknown
from gaitforge.engine.footsteps import Pose2
from gaitforge.engine.frame import PatternFrame
from gaitforge.engine.sensors import Sensors
from gaitforge.errors import GaitforgeError

#: ``step_*`` keys of a gait file's ``extra`` that other parts read: the switch of the stepper itself (walk.py).
OTHER_STEP_KEYS = ("step_adjust",)


class CaptureStepping:
    """The capture-point stepping part of :class:`~gaitforge.engine.walk.WalkEngine` (see the module docstring)."""

    def _capture_stepper(self):
        """The capture-point stepper (``--stabiliser step``, :mod:`~gaitforge.engine.step_adjust`): the gait's
        hip height as the pendulum's, the step limits of the legs' reach (never crossing); a ``step_*`` key of
        ``extra`` that neither it nor the recovery reads is an error naming it."""
        from gaitforge.engine.recovery import KEYS as RECOVERY_KEYS  # noqa: PLC0415
        from gaitforge.engine.recovery import RecoverySettings, TwoStep, UsualError  # noqa: PLC0415
        from gaitforge.engine.step_adjust import KEYS as STEP_KEYS  # noqa: PLC0415
        from gaitforge.engine.step_adjust import CaptureStepper, StepAdjustSettings  # noqa: PLC0415
        from gaitforge.stability.capture import StepLimits  # noqa: PLC0415

        known = [spec.key for spec in (*STEP_KEYS, *RECOVERY_KEYS)] + list(OTHER_STEP_KEYS)
        reject_unknown(self.params.extra, "step_", known, "capture-point stepping")  # a typo: an error, not ignored
        limits = StepLimits.for_robot(self.robot, self.params)
        stepper = CaptureStepper(self.params.hip_height, limits, StepAdjustSettings.from_extra(self.params.extra))
        recovery = RecoverySettings.from_extra(self.params.extra)
        if recovery.active:
            stepper.recovery = TwoStep(recovery, stepper.settings.axes[1])
        if recovery.learn > 0.0:
            stepper.usual = UsualError(recovery.learn, stepper.settings.threshold)
        return stepper

    def _hip_strategy(self):
        """The hip strategy (:mod:`~gaitforge.engine.hip_strategy`) where the gait asks (``hip_strategy`` 1) and
        the stepper runs, else None."""
        from gaitforge.engine.hip_strategy import HipSettings, HipStrategy  # noqa: PLC0415

        settings = HipSettings.from_extra(self.params.extra)
        return HipStrategy(settings) if settings.on and self._stepper is not None else None

    def _attitude(self, share: float = 1.0) -> tuple[float, float]:
        """The torso's measured (pitch, roll) less ``share`` of the hip strategy's planned lean (it is not the body
        tipping): as measured without the strategy."""
        st, hip = self.stabiliser, self._hip
        if hip is None or hip.start is None:
            return st.pitch, st.roll
        pitch, roll, _, _ = hip.lean(self.time)
        return st.pitch - share * pitch, st.roll - share * roll

    def _hip_lean(self, sensors: Sensors, planned_load: tuple[float, float]) -> np.ndarray:
        """Offsets (n_leg_joints,) that turn the torso by the hip strategy's lean now
        (:func:`~gaitforge.engine.hip_strategy.hip_offsets`; zeros outside a lean)."""
        from gaitforge.engine.hip_strategy import hip_offsets  # noqa: PLC0415
        from gaitforge.engine.stabiliser import load_shares  # noqa: PLC0415

        lean = self._hip.lean(self.time)
        if lean == (0.0, 0.0, 0.0, 0.0):
            return np.zeros(len(self.leg_names))
        shares = load_shares(sensors, planned_load) or (0.0, 0.0)  # neither foot loaded: no lean on the legs
        return hip_offsets(lean, self.stabiliser, shares, self._hip.settings.swing)

    def _stepper_crouch(self):
        """The hip's drop while pushed (:class:`~gaitforge.engine.swing_replan.Crouch`), where the gait asks."""
        settings = self._stepper.settings if self._stepper is not None else None
        if settings is None or settings.crouch <= 0.0:
            return None
        from gaitforge.engine.swing_replan import Crouch  # noqa: PLC0415

        return Crouch(settings.crouch, settings.crouch_down, settings.crouch_up)

    def _adjust_swing(self, frame: PatternFrame, sensors: Sensors, dt: float) -> bool:
        """Capture-point stepping (:mod:`~gaitforge.engine.step_adjust`): the capture point's error from the
        attitude and the velocity every cycle; while a push is on and the step's swing foot is in the air,
        its remaining path is re-planned (C²) to land where it captures the error, within the step limits
        and the soles' gap. True when the swing changed (the step's IK is then solved again from now)."""
        hip = frame.hip[0, :2].copy()
        last, self._last_hip = self._last_hip, hip
        stepper = self._stepper
        if last is None or not self.walking or stepper is None:
            if self._catch is not None:  # standing (a walk stopped mid-push): the catch ends, the arms come down
                self._catch.update(self.time, False, stepper.heading_error)
            return False
        learned = stepper.usual  # not in a walk's first step, which waits at its start
        key = None
        if learned is not None and len(self.step_log) > 1:
            key = (self.step_log[-1][1].foot, self.time - self.step_log[-1][0])
        usual = learned.at(*key) if key is not None else None
        pitch, roll = self._attitude()
        pushed = stepper.observe(pitch, roll, sensors.velocity, (hip - last) / dt, float(frame.hip_yaw[0]),
                                 usual=usual)  # fmt: skip
        if key is not None:
            learned.update(*key, stepper.raw)
        if self._hip is not None and self.step_log:
            t0, step = self.step_log[-1]
            self._hip.update(self.time, stepper.detector.pushes, pushed, stepper.level, stepper.heading_error,
                             stepper.crossing(step.foot), self.time - t0, len(self.step_log))  # fmt: skip
        self.report.pushes_detected = stepper.detector.pushes
        if self._catch is not None:  # the arms thrown against a push (engine/arm_catch.py)
            self._catch.update(self.time, pushed, stepper.heading_error)
            self.report.arm_catches = self._catch.catches
        crouched = self._crouch is not None and self._crouch.update(self.time, pushed)
        return self._move_swing(stepper, pushed, frame) or crouched

    def _move_swing(self, stepper, pushed: bool, frame: PatternFrame) -> bool:
        """:meth:`_adjust_swing`'s swing: moved, or landed early, while a push is on."""
        if not pushed or self.stopping or not self.step_log:
            return False
        t0, step = self.step_log[-1]
        swing = self.pattern.feet[step.foot].swing
        contact = frame.lcontact[0] if step.foot == "L" else frame.rcontact[0]
        if swing is None:
            return False
        plan = self._recovery_plan(stepper, swing, step)
        if plan is not None and plan.quick:
            return self._recover_swing(stepper, plan, swing, t0, step, contact)
        if contact != "S":  # only a foot in the air moves (a toe on the floor would drag)
            return False
        t_strike = swing.t0 + swing.profile.timing.heel_strike
        quick = stepper.quick_strike(self.time, t_strike, step.foot) if swing.warp is None else None
        if quick is not None:  # land early: the swing's rest played faster, the step's hip ends then too
            self._warp_swing(swing, quick, t_strike)
        if swing.warp is not None:
            t_strike = swing.warp.t1
        side = plan.side if plan is not None else None
        return self._land(stepper, swing, t0, step, t_strike, quick is not None, side=side)

    def _warp_swing(self, swing, quick: float, t_strike: float) -> None:
        """A quick step (:class:`~gaitforge.engine.swing_replan.SwingWarp`) landing at ``quick``, not ``t_strike``."""
        from gaitforge.engine.swing_replan import SwingWarp, quick_segment  # noqa: PLC0415

        swing.warp = SwingWarp(self.time, quick, t_strike - quick)
        self.pattern.segment = quick_segment(self.pattern.segment, self.time, quick)
        self.report.quick_steps += 1
        self._landing_moved = self._stepper.settings.recover

    def _land(self, stepper, swing, t0: float, step, t_strike: float, force: bool, side: float | None = None,
              near: float | None = None, t_from: float | None = None) -> bool:  # fmt: skip
        """The swing's landing moved to capture the error (within the limits and the soles' gap), its path
        re-planned C² from now (or from ``t_from``); True when it changed, or when ``force`` (a quick step)."""
        planned = swing.step.end
        target = stepper.target(self.time, t_strike, step.support, planned, step.foot, side=side, near=near)
        sign = 1.0 if step.foot == "L" else -1.0
        landing = Pose2(planned.x + float(target[0]), planned.y + float(target[1]), planned.yaw)
        landing = self.planner.keep_apart(step.foot, step.support, landing, sign)
        first = stepper.owner is not swing
        offset = np.array([landing.x - planned.x, landing.y - planned.y])
        shift = stepper.replan(self.time, t_strike, swing, offset, force=force, t_from=t_from)
        if shift is None:
            return force
        self.pattern.shift_swing(step.foot, shift, landing)
        self._landing_moved = stepper.settings.recover
        self.step_log[-1] = (t0, dataclasses.replace(step, end=landing))
        self.report.steps_adjusted += int(first)
        self.report.swing_replans = stepper.replans
        return True

    def _recovery_plan(self, stepper, swing, step):
        """This swing's :class:`~gaitforge.engine.recovery.TwoStep` plan while a push is on, or None where the gait
        asks for no recovery (or nothing of it applies): the step is then moved as before."""
        recovery = stepper.recovery
        if recovery is None:
            return None
        t_strike = swing.warp.t1 if swing.warp is not None else swing.t0 + swing.profile.timing.heel_strike
        plan = recovery.decide(swing, len(self.step_log), stepper.detector.pushes, stepper.heading_error, step.foot,
                               t_strike - self.time, stepper.crossing(step.foot))  # fmt: skip
        return None if plan.kind == "plain" and plan.side is None else plan

    def _recover_swing(self, stepper, plan, swing, t0: float, step, contact: str) -> bool:
        """The two-step recovery's swing (:mod:`~gaitforge.engine.recovery`): a quick step from now — the near
        one ``first_time`` after the decision, the out one ``second_time`` after its step began — also from the
        toe phase (the foot's offset then starts at its toe-off), landing near (the first) or out (the second)."""
        from gaitforge.engine.recovery import quick_time, real_time  # noqa: PLC0415

        settings = stepper.recovery.settings
        t_strike = swing.t0 + swing.profile.timing.heel_strike
        if self.time >= (swing.warp.t1 if swing.warp is not None else t_strike):
            return False
        quick = None
        if swing.warp is None:
            soon = settings.first_time if plan.kind == "near" else t0 + settings.second_time - self.time
            quick = quick_time(self.time, t_strike, soon, settings.max_speedup)
            if quick < t_strike - 0.03:
                self._warp_swing(swing, quick, t_strike)
            else:
                quick = None
        if swing.warp is not None:
            t_strike = swing.warp.t1
        t_from = None
        if contact != "S":  # on its toe (or not yet off its heel): the offset waits for the toe-off
            toe_off = swing.t0 + swing.profile.timing.toe_off
            warp = swing.warp if swing.warp is not None else (lambda t: t)
            t_from = real_time(warp, toe_off, self.time, t_strike)
        near = settings.first_reach if plan.kind == "near" else None
        return self._land(stepper, swing, t0, step, t_strike, quick is not None, side=plan.side, near=near,
                          t_from=t_from)  # fmt: skip

    def _level_swing(self, sensors: Sensors, planned_load: tuple[float, float]) -> np.ndarray:
        """Offsets (n_leg_joints,) that land a swing foot flat on a tipped body
        (:func:`~gaitforge.engine.swing_replan.level_correction`): each ankle turns back by the torso's tilt
        beyond its dead band, weighted by how unloaded its foot is (measured, else planned), so the
        correction fades in as a foot lifts and out as it takes the weight; where the gait asks for it
        (``step_reach``), the foot is also planned onto the floor of the tipped body (:meth:`_reach_ground`)."""
        from gaitforge.engine.swing_replan import level_correction  # noqa: PLC0415

        st, settings = self.stabiliser, self._stepper.settings
        tilt = self._attitude(self._hip.settings.swing) if self._hip is not None else (st.pitch, st.roll)
        pitch, roll = (settings.level_gain * level_correction(v, settings.level_deadband) for v in tilt)
        reach = (0.0, 0.0)
        if settings.reach_gain > 0.0:
            gain, band = settings.reach_gain, settings.reach_deadband
            reach = (
                gain * level_correction(tilt[0], band) if settings.reach_pitch else 0.0,
                gain * level_correction(tilt[1], band),
            )
        out = np.zeros(len(self.leg_names))
        if pitch == 0.0 and roll == 0.0 and reach == (0.0, 0.0):
            return out
        force = sensors.foot_force
        loads = np.array([max(0.0, float(f)) for f in force] if force is not None else planned_load)
        if loads.sum() <= 1e-6:
            return out
        free = 1.0 - loads / loads.sum()
        for target, tilt in (("ankle_pitch", pitch), ("ankle_roll", roll)):
            out[st.index[target]] -= st.sign[target] * free * tilt
        if reach != (0.0, 0.0):
            out += self._reach_ground(*reach, free)
        return out

    def _reach_ground(self, pitch: float, roll: float, free: np.ndarray) -> np.ndarray:
        """Offsets (n_leg_joints,) that plan the less loaded foot's ankle where the body, tipped by (``pitch``,
        ``roll``) about the loaded sole's edge, puts it on its planned place
        (:func:`~gaitforge.engine.tipped.reach_ground`): the leg's IK solved for that point and for the
        planned one, the difference weighted by how unloaded the foot is (``free``, per foot)."""
        from gaitforge.engine.tipped import reach_ground, sole_pivot, tilt_rotation  # noqa: PLC0415

        frame = self.frame
        swing = "L" if free[0] > free[1] else "R"
        stance_ankle, stance_yaw = (
            (frame.rankle[0], frame.ryaw[0]) if swing == "L" else (frame.lankle[0], frame.lyaw[0])
        )
        pivot = sole_pivot(stance_ankle, float(stance_yaw), self.robot.leg_geometry().foot,
                           "R" if swing == "L" else "L", pitch, roll)  # fmt: skip
        rotation = tilt_rotation(pitch, roll, float(frame.hip_yaw[0]))
        both = PatternFrame.concat([frame, frame])
        ankles = both.lankle if swing == "L" else both.rankle
        ankles[1] = reach_ground(ankles[1], pivot, rotation)
        ik = self.ik
        counts = (getattr(ik, "clipped", 0), getattr(ik, "pulled_in", 0))
        try:
            solved = ik.solve(both)
        except GaitforgeError:
            return np.zeros(len(self.leg_names))
        finally:
            if hasattr(ik, "clipped"):
                ik.clipped, ik.pulled_in = counts
        n_left = len(self.robot.legs["left"])
        delta = solved[1] - solved[0]
        keep = slice(0, n_left) if swing == "L" else slice(n_left, len(self.leg_names))
        out = np.zeros(len(self.leg_names))
        out[keep] = delta[keep] * free[0 if swing == "L" else 1]
        return out
