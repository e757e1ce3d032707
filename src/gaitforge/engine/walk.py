"""The walk engine: command → footsteps → pattern → stabiliser → leg IK → joint targets.

One object drives every body (MuJoCo, both RoboCup agents, the optimisers'
roll-outs, offline ``plan``), so what is measured in one is what runs in
the others::

    engine = WalkEngine(robot, params)
    targets = engine.step(0.02, WalkCommand(0.1, 0.0, 0.0), sensors)   # every control cycle
    targets.angles, targets.velocities                                   # by targets.names

Each call returns the joint targets for the engine's current time and then
advances it by ``dt``. At each step boundary (every ``T/2``) the
:class:`~gaitforge.engine.footsteps.FootstepPlanner` chooses the next
footstep from the latest command (clamped to the limits, with the heading
feedback's turn added), the :class:`~gaitforge.engine.pattern.PatternGenerator`
re-plans the hip and the swing from the current state, and the whole step is
sampled at ``dt`` and solved by the leg IK in one vectorised batch, so a
cycle inside a step costs a table look-up and the stabiliser.

States: *standing* (the rest pose, hip over the ankles) until a moving
command comes; *walking*; on a stop command the walk slows within the
per-step limits (or first down a ramp, :mod:`~gaitforge.engine.stopping`, where
the gait has one), brings the feet together and comes to rest, then stands.
Where the gait file names a slow period, each step's period follows its
advance (:mod:`~gaitforge.engine.cadence`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gaitforge.engine.arm_catch import arm_catch
from gaitforge.engine.arm_swing import arm_swing
from gaitforge.engine.cadence import Cadence
from gaitforge.engine.capture_stepping import CaptureStepping
from gaitforge.engine.command import STOP, CommandClamp, WalkCommand, WalkLimits
from gaitforge.engine.extra_keys import Choice, Number
from gaitforge.engine.footsteps import ORIGIN, Footstep, FootstepPlanner, Pose2, clip
from gaitforge.engine.leg_ik import LegIK, NewtonLegIK, leg_ik_for
from gaitforge.engine.limits import walk_limits
from gaitforge.engine.modes import GaitModes
from gaitforge.engine.pattern import PatternFrame, PatternGenerator
from gaitforge.engine.report import EngineReport
from gaitforge.engine.sensors import NO_SENSORS, SensorGuard, Sensors
from gaitforge.engine.stabiliser import Stabiliser
from gaitforge.engine.stopping import StopRamp, stop_settings
from gaitforge.engine.trunk import trunk_offsets, trunk_pitch
from gaitforge.errors import GaitforgeError, UnknownChoiceError
from gaitforge.plan.feedback import BalanceGains
from gaitforge.plan.params import EXTRA_CHOICES, GaitParams, validate
from gaitforge.robot.schema import Robot

EPS = 1e-9
#: The heading feedback's largest turn, as a share of the gait's own turn rate (a gait's ``extra["heading_cap"]``).
HEADING_CAP = 1.0 / 3.0
_new = object.__new__
#: The pattern generators by name (``WalkEngine(..., pattern=...)``, a gait's ``extra["pattern"]``).
PATTERNS = EXTRA_CHOICES["pattern"]
#: The keys of a gait file's ``extra`` the engine reads itself (the pattern's name aside, :func:`pattern_choice`;
#: the stages' own in their modules): a bad value is a one-line error naming it.
KEYS = (
    Number("heading_kp", "heading_kp", 0.0, what="a gain (rad/s) per rad"),
    Number("heading_ki", "heading_ki", 0.0, what="a gain (rad/s) per rad·s"),
    Number("heading_cap", "heading_cap", 0.0, high=1.0, what="a share of the gait's turn rate"),
    Choice("stop_scaled", "stop_scaled"),
    Number("max_joint_speed", "max_joint_speed", 0.0, closed=False, what="a joint speed (rad/s)"),
    Choice("step_adjust", "step_adjust"),
)
_SPEC = {spec.key: spec for spec in KEYS}
WHERE = "walk engine: extra"


@dataclass(frozen=True)
class JointTargets:
    """Servo targets for one cycle: angles (rad) and velocities (rad/s) by ``names``; optional gains."""

    names: tuple[str, ...]
    angles: np.ndarray
    velocities: np.ndarray
    kp: np.ndarray | None = None
    kd: np.ndarray | None = None

    def as_dict(self) -> dict[str, float]:
        return {n: float(a) for n, a in zip(self.names, self.angles)}

    @classmethod
    def of(cls, names: tuple[str, ...], angles: np.ndarray, velocities: np.ndarray) -> JointTargets:
        """``JointTargets(names, angles, velocities)`` without the frozen dataclass' checked assignment of each
        field: the engine makes one every control cycle. ``kp`` and ``kd`` are left to their class defaults
        (None: the dataclass keeps each field's default as a class attribute), two stores fewer a cycle."""
        self = _new(cls)
        fields = self.__dict__
        fields["names"], fields["angles"], fields["velocities"] = names, angles, velocities
        return self


class WalkEngine(CaptureStepping):
    """The walk engine for one robot and gait (see the module docstring)."""

    def __init__(self, robot: Robot, params: GaitParams, *, gains: BalanceGains | None = None,
                 limits: WalkLimits | None = None, ik: LegIK | None = None, heading_gain: float | None = None,
                 step_adjust: bool | None = None, pattern: str | None = None,
                 stop: tuple[float, float] | None = None) -> None:  # fmt: skip
        self.robot = robot
        self.params = validate(params)
        geometry = robot.leg_geometry()
        self.width = params.step_width or geometry.hip_width
        self.half_period = params.period / 2
        self.limits = limits or walk_limits(robot, params)
        self.gait_turn_rate = WalkLimits.for_gait(params.step_length, params.period, self.width).max_vyaw
        self.clamp = CommandClamp(self.limits)
        self.planner = FootstepPlanner(geometry.foot, self.width, self.half_period, self.limits, params.step_length)
        self.pattern_name = pattern_choice(pattern, params)
        self.cadence = Cadence.from_params(self.params)
        self.modes = GaitModes.from_params(self.params)
        stop = stop if stop is not None else stop_settings(self.params)  # (ramp, on the spot) in periods, or None
        extra = params.extra
        scaled = _SPEC["stop_scaled"].value(extra, WHERE, False)
        self.stop_ramp = None if stop is None else StopRamp(stop[0] * params.period, stop[1] * params.period,
                                                            self.limits if scaled else None)  # fmt: skip
        self.max_joint_speed = _SPEC["max_joint_speed"].value(extra, WHERE)
        if (self.cadence is not None or self.modes is not None) and self.pattern_name != "spline":
            what = "extra.slow_period (a cadence that follows the speed)" if self.cadence else "a gait mode"
            raise GaitforgeError(f"{what} needs the spline pattern, not {self.pattern_name!r}")
        self.pattern = self._pattern_generator(geometry)
        self.ik = ik or leg_ik_for(robot)
        gains = gains if gains is not None else params.feedback
        heading = heading_gain if heading_gain is not None else _SPEC["heading_kp"].value(extra, WHERE, 1.0)
        ki = _SPEC["heading_ki"].value(extra, WHERE, 0.0)
        lean = trunk_pitch(extra)  # engine/trunk.py: the trunk pitched forward, the stabiliser holding it there
        self.stabiliser = Stabiliser(robot, gains, heading_gain=heading, heading_ki=ki, pitch_target=lean)
        self._lean = trunk_offsets(robot, lean)
        self.heading_cap = _SPEC["heading_cap"].value(extra, WHERE, HEADING_CAP)
        self.guard = SensorGuard()
        # The capture-point step adjustment (--stabiliser step): on where the gait file says so.
        self.step_adjust = _SPEC["step_adjust"].value(extra, WHERE, False) if step_adjust is None else step_adjust
        self._stepper = self._capture_stepper() if self.step_adjust else None
        self._crouch = self._stepper_crouch()
        self._hip = self._hip_strategy()  # the hip strategy (engine/hip_strategy.py), None unless the gait asks
        self.leg_names = tuple(robot.leg_joint_names)
        self._arms = arm_swing(robot, params)  # the shoulders against the legs (engine/arm_swing.py), or None
        self._catch = arm_catch(robot, params.extra) if self._stepper is not None else None  # engine/arm_catch.py
        arms = self._arms or self._catch
        self.names = self.leg_names + (arms.names if arms else ())  # what step() drives
        self.report = EngineReport(arm_catches=0 if self._catch is not None else None)
        self._holds_seen = -1  # the guard's hold count the report last copied
        self._frame: PatternFrame | None = None  # the last cycle's row of the table, once made (frame)
        self._frame_at: tuple[PatternFrame, int] | None = None
        self.reset()

    def _pattern_generator(self, geometry) -> PatternGenerator:
        """The thesis' splines, or ZMP preview control (``"preview"``: :mod:`~gaitforge.engine.preview_pattern`)."""
        if self.pattern_name == "spline":
            return PatternGenerator(self.params, geometry.foot, self.width, min_gap=self.limits.min_foot_gap)
        from gaitforge.engine.preview_pattern import PreviewPattern  # noqa: PLC0415 - the LPs only when asked for

        return PreviewPattern(self.robot, self.params, geometry.foot, self.width, min_gap=self.limits.min_foot_gap)

    # -- state ---------------------------------------------------------------------------
    def reset(self, pose: Pose2 = ORIGIN) -> None:
        """Stand at ``pose`` (the point between the ankles), time 0."""
        self.time = 0.0
        self.pattern.reset(pose)
        self.planner.reset()
        self.stabiliser.reset()
        self.next_foot = "R"
        self.stopping = False
        self.walking = False
        self._asked = self.command = WalkCommand()
        if self.stop_ramp is not None:
            self.stop_ramp.reset()
        self._reference = (0.0, 0.0, 0.0)  # (step start, heading reference then, the step's planned turn)
        self.step_log: list[tuple[float, Footstep]] = []
        self._table: tuple[float, float, PatternFrame, np.ndarray, np.ndarray] | None = None
        self._last_hip: np.ndarray | None = None
        self._landing_moved = False  # the step now landing was moved in flight: the next hip recovers
        if self._stepper is not None:
            self._stepper.reset()
        if self._crouch is not None:
            self._crouch.reset()
        if self._hip is not None:
            self._hip.reset()
        if self._catch is not None:
            self._catch.reset()
        self._last_angles: np.ndarray | None = None

    @property
    def standing(self) -> bool:
        return not self.walking

    def stand_angles(self) -> np.ndarray:
        """The angles of the standing pose (the pose a walk starts from), by :attr:`names`."""
        frame = self.pattern.evaluate(np.array([self.time]))
        legs = self.ik.solve(frame)[0]
        arms = self._arm_angles(frame)
        return legs if arms is None else np.concatenate((legs, arms[0]))

    def _arm_angles(self, frame: PatternFrame) -> np.ndarray | None:
        """(n, 2) shoulder pitch angles at the frame's instants: the arm swing's, the rest pose's where only the arm
        catch drives the shoulders, None where neither does."""
        if self._arms is not None:
            return self._arms.angles(frame)
        if self._catch is None:
            return None
        return np.tile(self._catch.joints.rest, (len(frame.t), 1))

    # -- the cycle -----------------------------------------------------------------------
    def step(self, dt: float, command: WalkCommand | None = None, sensors: Sensors = NO_SENSORS) -> JointTargets:
        """The joint targets now, then advance the engine's time by ``dt`` (s)."""
        guard, report = self.guard, self.report
        sensors = guard(sensors)
        if guard.holds != self._holds_seen:  # the report's copy only when a reading was held
            report.sensors_held = dict(guard.held)
            self._holds_seen = guard.holds
        self.stabiliser.observe(sensors, dt)
        if command is not None:
            clamp = self.clamp
            last = clamp.last
            if last is not None and last[0] is command and not last[2] and last[3] is clamp.limits:
                self._asked = self.command = last[1]  # a repeated command within the limits: nothing to count
            else:
                self._asked = self.command = clamp(command)
                report.clamped_commands = clamp.clamped
                if len(clamp.reports) != len(report.clamp_reports):
                    report.clamp_reports = list(clamp.reports)
        if self.stop_ramp is not None:  # a stop asked while walking, ramped down (engine/stopping.py)
            self.command = self.stop_ramp(self._asked, self.time, self.walking, not any(self.planner.advance))
        if not (self.walking and self.time < self.pattern.segment.t1 - EPS):  # else mid-step: spare the call
            self._boundary()
        if self.pattern_name == "preview" and self.walking and not self.stopping and self.pattern.follow(
                self.time, self.planner, self.step_log[-1][1], self.command, self._stop_from()):  # fmt: skip
            self._table = None  # a new command: the preview pattern re-planned the rest of the step
        table, i, angles, velocities, load = self._sample(dt)
        self._frame, self._frame_at = None, (table, i)
        if self._stepper is not None and self._adjust_swing(self.frame, sensors, dt):
            self._table = None  # the swing was re-planned from now: its IK too
            table, i, angles, velocities, load = self._sample(dt)
            self._frame, self._frame_at = None, (table, i)
        angles = self.stabiliser.corrected(angles, sensors, load)
        if self._lean is not None:
            angles = angles + self._lean
        if self._stepper is not None:
            angles = angles + self._level_swing(sensors, load)
            if self._hip is not None:
                angles = angles + self._hip_lean(sensors, load)
        if self._arms is not None or self._catch is not None:
            arm_angles, arm_speeds = self._arm_rows
            arms = arm_angles[i] if self._catch is None else self._catch.apply(self.time, arm_angles[i])
            angles, velocities = np.concatenate((angles, arms)), np.concatenate((velocities, arm_speeds[i]))
        self.time += dt
        return JointTargets.of(self.names, angles, velocities)

    @property
    def frame(self) -> PatternFrame:
        """The pattern of the last cycle (a one-sample frame), made from the step's table when first asked for
        (a control loop that does not look at it does not pay for it)."""
        if self._frame is None:
            if self._frame_at is None:
                raise AttributeError("the engine has no frame before its first step")
            table, i = self._frame_at
            self._frame = table.row(i)
        return self._frame

    @property
    def frame_at(self) -> tuple[PatternFrame, int]:
        """(the step's table, the row of the last cycle): :attr:`frame` without making it."""
        if self._frame_at is None:
            raise AttributeError("the engine has no frame before its first step")
        return self._frame_at

    def _heading_reference(self) -> float:
        """The heading the planned steps (without feedback) have turned by now, since the walk began."""
        t0, start, turn = self._reference
        seg = self.pattern.segment
        if not math.isfinite(seg.duration) or seg.duration <= 0:
            return start + turn
        return start + turn * min(1.0, max(0.0, (self.time - t0) / seg.duration))

    def _extra_turn(self) -> float:
        """The heading feedback's turn (rad) for the next step: k·(reference − heading)·T/2, at most a
        share ``extra["heading_cap"]`` (default a third) of the gait's own turn rate (:meth:`WalkLimits.
        for_gait`), so the feedback corrects drift but cannot drive the turn by itself — however far a gait
        file raises the turn limit (a sharper correction made the rcssserver3d gait fall walking straight;
        side-stepping there, ``-faster.json`` turns 0.28 rad/s by itself, past a third of its rate).

        It holds a heading: while the command turns (|vyaw| above a tenth of that rate) there is none
        to hold, the reference follows the measured heading, and it is held from where the turn ends.

        With ``extra["heading_ki"]`` k_i > 0 (default 0: P only) the rate is k_p·e + k_i·I, I the error's
        integral over the steps (each step's e times its T/2), bounded so that k_i·|I| stays within the cap,
        and forgotten where a walk starts or a commanded turn moves the reference
        (:meth:`~gaitforge.engine.stabiliser.Stabiliser.turn_correction`)."""
        if self.command.stop:
            return 0.0
        if abs(self.command.vyaw) > 0.1 * self.gait_turn_rate:
            self._reference = (self.time, self.stabiliser.heading, 0.0)
            self.stabiliser.reset_heading_integral()
            return 0.0
        rate_limit = min(self.limits.max_vyaw, self.gait_turn_rate)
        # the default's division by 3 as it always was (a product with 1/3 may differ in the last bit)
        top = rate_limit / 3 if self.heading_cap == HEADING_CAP else rate_limit * self.heading_cap
        rate = self.stabiliser.turn_correction(self._heading_reference(), self.half_period, top)
        return clip(rate, -top, top) * self.half_period  # np.clip's value, without its ≈ 5 µs a scalar

    def _boundary(self) -> None:
        """Start, re-plan or finish a step when the engine is at a step boundary."""
        seg = self.pattern.segment
        if not self.walking:
            if self.command.moving:
                self._start_walk()
            return
        if self.time < seg.t1 - EPS:
            return
        if self.stopping:
            self.pattern.finish_stop()
            self.walking = self.stopping = False
            self._table = None
            if self.command.moving:
                self._start_walk()
            return
        self._plan_next(seg.t1)

    def _start_walk(self) -> None:
        c = self.command
        self.next_foot = "L" if (c.vy > 0 or (c.vy == 0 and c.vyaw > 0)) else "R"
        self.walking = True
        self._reference = (self.time, self.stabiliser.heading, 0.0)
        self.stabiliser.reset_heading_integral()
        self._plan_next(self.time, first=True)

    def _plan_next(self, t0: float, first: bool = False) -> None:
        command = self.command
        stop = command.stop
        stop_from = self._stop_from()
        if stop and any(abs(a) > d + EPS for a, d in zip(self.planner.advance, stop_from)):
            stop, command = False, WalkCommand()  # slow down within the limits first  # fmt: skip
        if stop and first:
            self.walking = False
            return
        self._retime(STOP if stop else command, first)
        swing = self.next_foot
        support = "L" if swing == "R" else "R"
        feet = self.pattern.feet
        reference = self._heading_reference()
        extra = 0.0 if first else self._extra_turn()
        step = self.planner.next_step(swing, feet[support].pose, feet[swing].pose, STOP if stop else command,
                                      extra_turn=extra, first=first)  # fmt: skip
        self.pattern.plan_step(t0, step, first=first, last=stop, recover=self._landing_moved,
                               **self._preview_window(step, stop, stop_from, first))  # fmt: skip
        self._landing_moved = False
        if self._reference[0] != self.time or first or stop:
            self._reference = (t0, reference, step.planned[2] if not stop else 0.0)
        self.stopping = stop
        self.next_foot = support
        self.step_log.append((t0, step))
        self.report.steps += 1
        self._table = None

    def _retime(self, command: WalkCommand, first: bool) -> None:
        """The next step's period from the forward advance the footstep planner would give it at the gait's own
        period (:class:`~gaitforge.engine.cadence.Cadence`, where the gait has one), so a walk's first steps and
        its slowing steps, short by the limits, are slow too; or, for a step mainly sideways or backwards, its
        gait mode's parameters and period (:mod:`~gaitforge.engine.modes`). The pattern, the planner and the
        heading feedback then use the step's T/2."""
        if self.cadence is None and self.modes is None:
            return
        self.planner.half_period = self.params.period / 2
        advance = self.planner.preview_advance(command, first)
        base = self.params
        if self.modes is not None:
            base = self.modes.for_advance(advance, self.limits, self.params.period / 2)
        if base is not self.params:
            name = next(k for k, v in self.modes.modes.items() if v is base)
            self.report.mode_steps[name] = self.report.mode_steps.get(name, 0) + 1
            keep_cadence = name == "slow" and self.cadence is not None and not self.modes.names_period(name)
            period = self.cadence.period_for(advance[0], self.params.step_length) if keep_cadence else base.period
        elif self.cadence is not None:
            period = self.cadence.period_for(advance[0], self.params.step_length)
        else:
            period = self.params.period
        self.pattern.retime(period, base)
        self.half_period = self.planner.half_period = period / 2

    def _speed_limited(self, angles: np.ndarray, frame: PatternFrame, dt: float) -> np.ndarray:
        """The step's swing leg re-timed within ``extra["max_joint_speed"]``
        (:func:`~gaitforge.engine.retime.retime_swing`), for a table made at the step's start only (a swing
        re-planned in flight starts from where the joints are)."""
        if not self.walking or not self.step_log or self.time - self.pattern.segment.t0 >= dt - EPS:
            return angles
        from gaitforge.engine.retime import retime_swing  # noqa: PLC0415

        foot = self.step_log[-1][1].foot
        n_left = len(self.robot.legs["left"])
        columns = list(range(n_left)) if foot == "L" else list(range(n_left, len(self.leg_names)))
        codes = frame.lcontact if foot == "L" else frame.rcontact
        return retime_swing(angles, codes, columns, self.max_joint_speed, dt)

    def _arms_speed_limited(self, arms: np.ndarray, dt: float) -> np.ndarray:
        """The arm swing's path over the step re-timed within ``extra["max_joint_speed"]`` as the swing leg's is
        (:func:`~gaitforge.engine.retime.retime_span` over the step's table), for a table made at the step's
        start only; the arms keep their place in the step at its start and end."""
        if not self.walking or not self.step_log or self.time - self.pattern.segment.t0 >= dt - EPS:
            return arms
        from gaitforge.engine.retime import retime_span  # noqa: PLC0415

        return retime_span(arms, [0, 1], 0, len(arms) - 1, self.max_joint_speed, dt)

    def _stop_from(self) -> tuple[float, float, float]:
        """The largest advance a stop step may come from: the stop may come from the gait's own step at once
        (the thesis' stop mirrors its start); a faster walk slows within the limits first."""
        return (max(self.limits.max_step_change_x, self.planner.start_step), self.limits.max_step_change_y,
                self.limits.max_step_change_yaw)  # fmt: skip

    def _preview_window(self, step: Footstep, stop: bool, stop_from: tuple, first: bool) -> dict:
        """The preview pattern's footsteps after ``step`` at the current command (none for the splines)."""
        if self.pattern_name != "preview" or stop:
            return {}
        return {"upcoming": self.pattern.upcoming(self.planner, step, self.command, stop_from, first)}

    # -- sampling ------------------------------------------------------------------------
    def _sample(self, dt: float) -> tuple[PatternFrame, int, np.ndarray, np.ndarray, tuple[float, float]]:
        """The step's table frame and the row of now, the angles and velocities now (views), and the
        planned load of each foot now (1.0 unless it swings): from the step's table when on its grid."""
        table = self._table
        if table is None or abs(table[1] - dt) > EPS:
            table = self._tabulate(dt)
        t0, _, frame, _, _ = table
        rows, speeds, loads = self._rows
        i = int(round((self.time - t0) / dt))
        if i < 0 or i >= len(loads) or abs(t0 + i * dt - self.time) > 1e-6:
            t0, _, frame, _, _ = self._tabulate(dt)
            (rows, speeds, loads), i = self._rows, 0
        return frame, i, rows[i], speeds[i], loads[i]

    def _tabulate(self, dt: float) -> tuple[float, float, PatternFrame, np.ndarray, np.ndarray]:
        """Sample the current step from now to its end (one sample past) and solve its IK in one batch; beside
        it (:attr:`_rows`) its rows of angles and velocities as lists of views (made in one go, not one by one
        after each physics step) and the feet's planned loads per row (a foot in the air carries none)."""
        end = self.pattern.segment.t1
        n = 1 if not math.isfinite(end) else max(1, int(math.ceil((end - self.time) / dt - EPS)) + 1)
        n = min(n, 1000)
        times = self.time + dt * np.arange(-1, n + 1)
        frame = self.pattern.evaluate(times)
        if self._crouch is not None and self._crouch.shift is not None:
            frame.hip[:, 2] -= self._crouch(times)
        try:
            if isinstance(self.ik, NewtonLegIK):  # its warm start follows the step's phase
                angles = self.ik.solve(frame, start=self.pattern.segment.t0)
            else:
                angles = self.ik.solve(frame)
            self._last_angles = angles[-1]
        except GaitforgeError:  # never an exception mid-walk: hold the last pose, and count it
            self.report.ik_failures += 1
            held = self._last_angles if self._last_angles is not None else np.zeros(len(self.leg_names))
            angles = np.tile(held, (len(times), 1))
        self.report.ik_clipped_samples = getattr(self.ik, "clipped", 0)
        self.report.ik_pulled_in = getattr(self.ik, "pulled_in", 0)
        if self.max_joint_speed is not None:
            angles = self._speed_limited(angles, frame, dt)
        velocities = _rates(angles, dt)
        rows = _slice(frame, 1)
        loads = [np.not_equal(codes, "S").astype(float).tolist() for codes in (rows.lcontact, rows.rcontact)]
        self._rows = (list(angles[1:]), list(velocities), list(zip(*loads)))
        arms = self._arm_angles(frame)
        if arms is not None:
            if self.max_joint_speed is not None and self._arms is not None:
                arms = self._arms_speed_limited(arms, dt)
            self._arm_rows = (list(arms[1:]), list(_rates(arms, dt)))
        table = (self.time, dt, rows, angles[1:], velocities)
        self._table = table
        return table


def pattern_choice(pattern: str | None, params: GaitParams) -> str:
    """``pattern``, else the gait's ``extra["pattern"]``, else "spline": a name of :data:`PATTERNS` or its index
    0 / 1 (``extra`` keeps a gait file's ``"pattern": "preview"`` as its index); anything else is an
    :class:`UnknownChoiceError`."""
    value = pattern if pattern is not None else params.extra.get("pattern", "spline")
    if isinstance(value, str) and value in PATTERNS:
        return value
    if isinstance(value, (int, float)) and not isinstance(value, bool) and float(value) in (0.0, 1.0):
        return PATTERNS[int(value)]
    raise UnknownChoiceError("pattern", value, PATTERNS)


def _rates(angles: np.ndarray, dt: float) -> np.ndarray:
    """The rates of ``angles`` (n ≥ 3 rows, the first one sample before now) at rows 1…: np.gradient(angles, dt,
    axis=0)'s rows from 1 on, its operations written out, (q[k+1] − q[k−1]) / 2dt, the last one-sided
    (q[−1] − q[−2]) / dt."""
    rates = np.empty_like(angles[1:])
    rates[:-1] = (angles[2:] - angles[:-2]) / (2.0 * dt)
    rates[-1] = (angles[-1] - angles[-2]) / dt
    return rates


def _slice(frame: PatternFrame, start: int) -> PatternFrame:
    return PatternFrame(*(getattr(frame, f)[start:] for f in PatternFrame.__dataclass_fields__))
