"""Capture-point stepping in the walk engine: a push read from the sensors moves the swing foot in flight.

Each cycle :class:`CaptureStepper` estimates the capture point's error from the attitude and the velocity,
decides whether a push is on, and where one is, the landing that captures it and the swing's re-plan toward
it; :class:`StepAdjustSettings` holds the gait file's knobs. The math is in the parts it runs, each on plain
numbers:

* :mod:`~gaitforge.engine.capture_point`: the error e = z_c·(sin θ, −sin φ) + (v_m − v_n)/ω
  (:class:`~gaitforge.engine.capture_point.CaptureError`), the push detector's hysteresis
  (:class:`~gaitforge.engine.capture_point.PushDetector`) and the landing's move Δ = e·e^{ω·t_left}
  (:func:`~gaitforge.engine.capture_point.capture_landing`), which the stepper weights per axis, bounds
  in time (Δ = gain·e·e^{ω·min(t_left, horizon)}) and clamps to the step limits (reach, never crossing
  the legs) in the support foot's frame;
* :mod:`~gaitforge.engine.swing_replan`: the swing's C² shift toward Δ
  (:class:`~gaitforge.engine.swing_replan.SwingShift`), the quick step
  (:class:`~gaitforge.engine.swing_replan.SwingWarp`, :func:`~gaitforge.engine.swing_replan.quick_segment`),
  the foot's levelling (:func:`~gaitforge.engine.swing_replan.level_correction`) and the hip's crouch
  (:class:`~gaitforge.engine.swing_replan.Crouch`).

Their names are importable from here as well, as before the split.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from gaitforge.engine.capture_point import CaptureError, PushDetector, capture_landing
from gaitforge.engine.extra_keys import Choice, Number, check_settings, is_number, read_settings
from gaitforge.engine.footsteps import Pose2
from gaitforge.engine.swing_replan import (
    LEVEL_DEADBAND,
    Crouch,
    SwingShift,
    SwingWarp,
    level_correction,
    quick_segment,
)
from gaitforge.errors import GaitforgeError

if TYPE_CHECKING:
    from gaitforge.engine.recovery import TwoStep, UsualError

__all__ = [
    "AXES", "CROUCH_DOWN", "CROUCH_UP", "GAIN", "GAIN_BACK", "HORIZON", "LEVEL_DEADBAND", "MAX_SPEEDUP",
    "MIN_TIME_LEFT", "QUICK_LEVEL", "QUICK_TIME", "RELEASE", "REPLAN_TOLERANCE", "THRESHOLD",
    "CaptureError", "CaptureStepper", "Crouch", "PushDetector", "StepAdjustSettings", "SwingShift", "SwingWarp",
    "capture_landing", "level_correction", "quick_segment",
]  # fmt: skip

#: Default push threshold: semi-axes (m) of the capture-point error ellipse, heading frame (forward, sideways).
THRESHOLD = (0.04, 0.025)
#: The push is over when the error is back inside this fraction of the threshold.
RELEASE = 0.6
#: No re-plan closer than this (s) to the heel strike: the foot would be jerked into the ground.
MIN_TIME_LEFT = 0.06
#: A wanted landing closer than this (m) to the current one is not worth re-solving the step's IK.
REPLAN_TOLERANCE = 0.004
#: Δ = GAIN·e·e^{ω·min(t_left, HORIZON)}, per heading-frame axis AXES: chosen on ``nao`` in MuJoCo (docs/balance.md):
#: the full pendulum prediction (HORIZON = ∞, GAIN = 1) and sideways steps made it fall more often than none.
GAIN = 0.5
HORIZON = 0.0
AXES = (1.0, 0.0)
#: A gait's ``step_gain_back`` (Δ's gain for a push from the front): 1.0 on nao-omni.json in MuJoCo, where the
#: stiff robot absorbs much of a push from behind but not of one from the front (docs/balance.md, 2026-12-24).
GAIN_BACK = 1.0
#: A push QUICK_LEVEL thresholds strong lands the swing QUICK_TIME s after it is seen (if that is earlier).
QUICK_LEVEL = 2.0
QUICK_TIME = 0.2
#: ... but the swing's rest plays at most this many times faster than planned (the joints' speed grows as much).
MAX_SPEEDUP = 2.5
#: A crouch's times (s): lowering the hip when a push is seen, raising it once the push is over.
CROUCH_DOWN, CROUCH_UP = 0.15, 0.6


@dataclass(frozen=True)
class StepAdjustSettings:
    """The step adjustment's parameters (module docstring): ``threshold`` (m, forward, sideways),
    ``release`` (fraction), ``min_time_left`` (s), ``replan_tolerance`` (m); Δ = ``gain``·e·e^{ω·min(t_left,
    ``horizon``)} on the heading-frame axes weighted by ``axes``; ``recover``: the step after a moved
    landing drops its hip's toe-off keys (:meth:`~gaitforge.engine.pattern.PatternGenerator.plan_step`)."""

    threshold: tuple[float, float] = THRESHOLD
    release: float = RELEASE
    min_time_left: float = MIN_TIME_LEFT
    replan_tolerance: float = REPLAN_TOLERANCE
    gain: float = GAIN
    horizon: float = HORIZON
    axes: tuple[float, float] = AXES  # per heading-frame axis (forward, sideways): 0 leaves it alone
    recover: bool = True
    level_gain: float = 1.0  # the swing foot's levelling (level_correction), 0: off
    level_deadband: float = LEVEL_DEADBAND
    quick_level: float = QUICK_LEVEL  # a push this many thresholds strong lands the swing early (SwingWarp)
    quick_time: float = QUICK_TIME  # s from the decision to the quick step's heel strike
    max_speedup: float = MAX_SPEEDUP  # the quick step's largest φ′ (SwingWarp), > 1
    reach_gain: float = 0.0  # the swing foot planned onto the floor of a tipped body (tipped.reach_ground), 0: off
    reach_deadband: float = LEVEL_DEADBAND  # ... for the tilt beyond this (rad)
    reach_pitch: bool = True  # ... pitch and roll, or (False) the roll alone
    crouch: float = 0.0  # the hip lowered by this much (m) while a push is on (Crouch), 0: off
    crouch_down: float = CROUCH_DOWN  # s to lower it
    crouch_up: float = CROUCH_UP  # s to raise it again once the push is over
    gain_back: float | None = None  # ``gain`` for a push from the front (its error backwards as it is
    # detected, heading frame), None: ``gain``
    outward_only: bool = False  # a landing never moves sideways toward the stance foot
    cross_quick_level: float | None = None  # pushed toward the stance foot's side: quick steps from this level
    cross_quick_time: float | None = None  # ... landing this soon (s), None: ``quick_time``
    cross_reach: float | None = None  # ... and no farther ahead of the stance ankle than this (m), as narrow as
    # the limits allow: the shortest safe step, so that the next one, by the pushed side's foot, comes soon

    def __post_init__(self) -> None:
        check_settings(self, KEYS, WHERE)
        values = (self.release, self.min_time_left, self.replan_tolerance)  # not gait-file keys
        if not all(is_number(v) and math.isfinite(v) for v in values):
            raise GaitforgeError(f"{WHERE}: settings must be finite numbers, got {values}")
        if not 0 < self.release <= 1 or self.min_time_left < 0:
            raise GaitforgeError(f"{WHERE}: need 0 < release <= 1, min_time_left >= 0; got release {self.release}, "
                                 f"min_time_left {self.min_time_left}")  # fmt: skip

    @classmethod
    def from_extra(cls, extra: dict) -> StepAdjustSettings:
        """Settings from a gait file's ``extra`` (the keys of :data:`KEYS`), else the defaults; a value of the
        wrong type or range is an error naming the key and the value."""
        return read_settings(cls, extra, KEYS, WHERE)


WHERE = "step adjustment"
#: The gait file's keys (``extra``) and the fields they set: each a finite number in its range, 0/1 for a switch.
KEYS = (
    Number("step_threshold_x", "threshold", 0.0, closed=False, index=0),
    Number("step_threshold_y", "threshold", 0.0, closed=False, index=1),
    Number("step_gain", "gain", 0.0),
    Number("step_horizon", "horizon", infinite=True),  # inf: the full pendulum prediction
    Number("step_axis_x", "axes", index=0),
    Number("step_axis_y", "axes", index=1),
    Choice("step_recover", "recover"),
    Number("step_level_gain", "level_gain", 0.0),
    Number("step_level_deadband", "level_deadband", 0.0),
    Number("step_quick_level", "quick_level", infinite=True),  # inf: no quick step
    Number("step_quick_time", "quick_time", 0.0, closed=False),
    Number("step_max_speedup", "max_speedup", 1.0, closed=False),
    Number("step_reach", "reach_gain", 0.0),
    Number("step_reach_deadband", "reach_deadband", 0.0),
    Choice("step_reach_pitch", "reach_pitch"),
    Number("step_gain_back", "gain_back", 0.0),
    Number("step_crouch", "crouch", 0.0),
    Number("step_crouch_down", "crouch_down", 0.0, closed=False),
    Number("step_crouch_up", "crouch_up", 0.0, closed=False),
    Choice("step_outward_only", "outward_only"),
    Number("step_cross_quick_level", "cross_quick_level", 0.0),
    Number("step_cross_quick_time", "cross_quick_time", 0.0, closed=False),
    Number("step_cross_reach", "cross_reach", 0.0),
)


class CaptureStepper:
    """The three parts together for one walk: the error every cycle, the push's state, the swing's shift.

    ``z_c``: the pendulum height (m); ``limits``: a
    :class:`~gaitforge.stability.capture.StepLimits` (where a foot may land relative to the stance foot,
    in its frame); ``settings``: :class:`StepAdjustSettings`.

    Two optional parts of :mod:`~gaitforge.engine.recovery`, None unless the gait asks for them (the engine
    attaches them after construction, :meth:`~gaitforge.engine.capture_stepping.CaptureStepping._capture_stepper`);
    :meth:`reset` resets them with the stepper:

    * :attr:`recovery`: a :class:`~gaitforge.engine.recovery.TwoStep`, which swings are the two-step
      recovery's and each swing's sideways weight;
    * :attr:`usual`: a :class:`~gaitforge.engine.recovery.UsualError`, the error an unpushed walk has at
      each point of its step, which the engine passes to :meth:`observe` to be taken off what the
      detector sees.
    """

    def __init__(self, z_c: float, limits, settings: StepAdjustSettings | None = None) -> None:
        self.settings = settings or StepAdjustSettings()
        self.estimate = CaptureError(z_c)
        self.limits = limits
        self.detector = PushDetector(self.settings.threshold, self.settings.release)
        self.recovery: TwoStep | None = None
        self.usual: UsualError | None = None
        self.reset()

    def reset(self) -> None:
        """Forget the push and the shift (a new walk)."""
        self.detector.active = False
        self.error = np.zeros(2)  # the last error, engine frame
        self.raw = np.zeros(2)  # the last error, heading frame, before the usual one is taken off
        self.shift: SwingShift | None = None
        self.owner: object | None = None  # the swing the shift belongs to
        self.replans = 0
        self.level = 0.0
        self.backward = False  # the push now on came from the front: its error pointed backwards when detected
        self.heading_error = np.zeros(2)  # the last error, heading frame, before the axes' weights
        for part in (self.recovery, self.usual):
            if part is not None:
                part.reset()
        self.yaw = 0.0  # the planned heading it was read in

    def observe(self, pitch: float, roll: float, velocity, planned_velocity, planned_yaw: float,
                usual: np.ndarray | None = None) -> bool:  # fmt: skip
        """This cycle's error (kept in :attr:`error`, engine frame, and :attr:`raw`, heading frame); whether a push
        is on. ``usual``: the error an unpushed walk has at this point of its step (heading frame,
        :class:`~gaitforge.engine.recovery.UsualError`), taken off what the detector sees (and :attr:`level`)."""
        e = self.raw = self.estimate.heading_frame(pitch, roll, velocity, planned_velocity, planned_yaw)
        self.error = self.estimate.world(e * np.asarray(self.settings.axes), planned_yaw)
        self.heading_error, self.yaw = e, planned_yaw
        seen = e if usual is None else e - usual
        self.level = self.detector.level(seen)
        was = self.detector.active
        on = self.detector.update(seen)
        if on and not was:  # the push's direction is its error's as it is detected, for as long as it lasts
            self.backward = bool(e[0] < 0.0)
        return on

    def crossing(self, foot: str) -> bool:
        """Whether the push drives the body toward the stance foot's side (away from the swing ``foot``), its
        sideways error beyond the sideways threshold and, in units of the thresholds, beyond the forward one: a
        capture step there would cross the legs."""
        side = 1.0 if foot == "L" else -1.0
        tx, ty = self.settings.threshold
        ex, ey = float(self.heading_error[0]) / tx, float(self.heading_error[1]) / ty
        return side * ey < -max(1.0, abs(ex))

    def quick_strike(self, now: float, t_strike: float, foot: str | None = None) -> float | None:
        """The earlier heel strike of a quick step when the push is at least ``quick_level`` thresholds strong:
        ``quick_time`` from now, but no earlier than the swing's top speed-up allows (φ′ ≤ 1 + 1.875·δ/D ≤
        ``max_speedup``, :class:`SwingWarp`: t_new ≥ (now + c·t_strike)/(1 + c), c = 1.875/(max_speedup − 1)),
        and only when that is earlier than ``t_strike`` by 30 ms; else None."""
        s = self.settings
        level, soon = s.quick_level, s.quick_time
        if s.cross_quick_level is not None and foot is not None and self.crossing(foot):
            level = s.cross_quick_level
            soon = s.cross_quick_time if s.cross_quick_time is not None else soon
        if self.level < level:
            return None
        c = 1.875 / max(s.max_speedup - 1.0, 1e-9)
        t_new = max(now + soon, (now + c * t_strike) / (1.0 + c))
        return t_new if t_new < t_strike - 0.03 else None

    def target(self, now: float, t_strike: float, support, landing, foot: str, side: float | None = None,
               near: float | None = None) -> np.ndarray:  # fmt: skip
        """The landing's offset (world, m) that captures :attr:`error` at ``t_strike``, within the limits.

        ``support`` / ``landing``: the stance foot's and the planned landing's :class:`Pose2`; ``side``: the
        sideways axis' weight for this swing instead of ``axes[1]`` (:mod:`~gaitforge.engine.recovery`);
        ``near``: land no farther ahead of the stance ankle than this (m) and as narrow as the limits allow."""
        t_left = min(t_strike - now, self.settings.horizon)
        s = self.settings
        gain = s.gain_back if s.gain_back is not None and self.backward else s.gain
        error = self.error if side is None else self.estimate.world(self.heading_error * (s.axes[0], side), self.yaw)
        want = capture_landing(error, t_left, self.estimate.omega, gain)
        local = support.relative(Pose2(landing.x + want[0], landing.y + want[1], support.yaw))
        x, y = local.x, local.y
        if near is not None:
            x, y = min(x, near), 0.0
        elif s.cross_reach is not None and self.crossing(foot):
            x, y = min(x, s.cross_reach), 0.0  # the clamp below makes it the narrowest step
        elif s.outward_only:
            planned = support.relative(landing).y
            y = max(y, planned) if foot == "L" else min(y, planned)
        x, y = self.limits.clamp((0.0, 0.0), (x, y), foot)
        moved = support.compose(Pose2(x, y, 0.0))
        return np.array([moved.x - landing.x, moved.y - landing.y])

    def replan(self, now: float, t_strike: float, owner: object, target: np.ndarray,
               force: bool = False, t_from: float | None = None) -> SwingShift | None:  # fmt: skip
        """The new shift of ``owner``'s swing toward ``target``, or None when the current one is close enough
        (unless ``force``: the heel strike moved) or too little time is left; ``t_from``: the shift starts no
        earlier than this (a foot still on its toe moves from its toe-off on)."""
        if t_strike - max(now, now if t_from is None else t_from) < self.settings.min_time_left:
            return None  # too little time from the shift's start (a later toe-off's, with t_from)
        if self.owner is not owner or self.shift is None:
            self.owner, self.shift = owner, None
            start = (np.zeros(2), np.zeros(2), np.zeros(2))
            if float(np.hypot(*target)) < self.settings.replan_tolerance:
                return None
        else:
            if not force and float(np.hypot(*(target - self.shift.target))) < self.settings.replan_tolerance:
                return None
            start = self.shift.state(now)
        if t_from is not None and t_from > now:
            self.shift = SwingShift(min(t_from, t_strike - 1e-3), t_strike, start, target, rest_before=True)
        else:
            self.shift = SwingShift(now, t_strike, start, target)
        self.replans += 1
        return self.shift
