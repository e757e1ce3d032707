"""Capture-point stepping in the walk engine: a push read from the sensors moves the swing foot in flight.

Three parts, each on plain numbers (a :class:`~gaitforge.engine.sensors.Sensors`
record's attitude and velocity, the pattern's planned hip), no simulator types:

**1. The capture-point error** (:class:`CaptureError`). The pattern keeps the
trunk upright and its hip on the plan, so what a push changes is seen as the
whole body tipping about the stance foot and moving faster than planned. With
the linear inverted pendulum of height z_c, ω = √(g/z_c), the divergent
component of motion (the capture point, Pratt et al. 2006; Englsberger et al.
2015) is ξ = x + ẋ/ω, and its deviation from the plan's is estimated as::

    e = z_c·(sin θ, −sin φ) + (v_m − v_n)/ω                      (in the heading frame)

θ, φ the torso's pitch and roll (0 in the plan), v_m the torso's measured
horizontal velocity (the body's velocimeter, turned out of the torso's tilt into
the heading frame), v_n the planned hip velocity there; e is turned into the
engine's frame by the planned heading. (z_c is the gait's hip height: a Nao's
CoM stands ~3 cm higher, so the estimate is ~13 % low.) On ``nao`` in MuJoCo it
follows the true capture point's deviation within ~2 cm while a 2.5–3 N·s push
drives it to 8–15 cm; walking unpushed it sways by ±1.5 cm forward, ±0.6 cm sideways.

**2. Push detection** (:class:`PushDetector`): a push is on while the error leaves
the ellipse of semi-axes ``threshold`` (heading frame: forward, sideways), and
over when it is back inside ``release`` times it (hysteresis), so an unpushed
walk's sway never fires it.

**3. The landing** (:func:`capture_landing`): with the centre of pressure held at
the stance foot the error grows as e(t) = e·e^{ωt} (Englsberger 2015), so a swing
foot that lands ``t_left`` from now keeps the plan's DCM offset from the new
capture point when it lands at the plan's landing moved by::

    Δ = e·e^{ω·t_left}

(the :class:`~gaitforge.stability.capture.StepAdjuster`'s rule, Khadiv et al. 2016),
clamped to the step limits (reach, never crossing the legs) in the support foot's frame.

**4. The swing re-planned in flight** (:class:`SwingShift`): the foot's planned
path gets a horizontal offset that moves from its current value, rate and
acceleration (p₀, v₀, a₀) to (Δ, 0, 0) at the heel strike by a quintic in time,

    s(t) = p₀ + v₀τ + a₀τ²/2 + c₃τ³ + c₄τ⁴ + c₅τ⁵,  τ = t − t_r,

with c₃..c₅ from the end conditions, and holds Δ after; re-planned again from
its own state whenever the wanted landing moves, the foot's path stays C²
(no jump in position, velocity or acceleration, so none in the joints).
Multi-step recovery follows: the next step is planned from where this foot
landed, and the push is still on if the error is, so that swing moves too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.polynomial import polynomial as P

from gaitforge.engine.footsteps import Pose2
from gaitforge.errors import GaitforgeError
from gaitforge.stability.capture import G, lipm_omega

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
#: Torso tilt (rad) the swing foot's levelling leaves alone: an unpushed walk's trunk pitches and rolls by ±0.03.
LEVEL_DEADBAND = 0.05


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
        values = (*self.threshold, self.release, self.min_time_left, self.replan_tolerance, self.gain)
        if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in values):
            raise GaitforgeError(f"step adjustment: settings must be finite numbers, got {values}")
        if min(self.threshold) <= 0 or not 0 < self.release <= 1 or self.gain < 0 or self.min_time_left < 0:
            raise GaitforgeError(
                f"step adjustment: need threshold > 0, 0 < release <= 1, gain >= 0, min_time_left >= 0; got "
                f"threshold {self.threshold}, release {self.release}, gain {self.gain}, "
                f"min_time_left {self.min_time_left}"
            )
        self._check_knobs()

    def _check_knobs(self) -> None:
        """The gait file's optional knobs: each a finite number in its range, else a one-line error naming it."""
        above = {"step_max_speedup": (self.max_speedup, 1.0), "step_quick_time": (self.quick_time, 0.0),
                 "step_crouch_down": (self.crouch_down, 0.0), "step_crouch_up": (self.crouch_up, 0.0),
                 "step_cross_quick_time": (self.cross_quick_time, 0.0)}  # key: (value, it must exceed)
        at_least = {"step_level_gain": self.level_gain, "step_level_deadband": self.level_deadband,
                    "step_reach": self.reach_gain, "step_reach_deadband": self.reach_deadband,
                    "step_crouch": self.crouch, "step_gain_back": self.gain_back,
                    "step_cross_quick_level": self.cross_quick_level, "step_cross_reach": self.cross_reach}  # >= 0
        checks = [(key, value, low, ">") for key, (value, low) in above.items()]
        checks += [(key, value, 0.0, ">=") for key, value in at_least.items()]
        for key, value, low, relation in checks:
            if value is None:
                continue
            finite = isinstance(value, (int, float)) and math.isfinite(value)
            if not (finite and (value > low if relation == ">" else value >= low)):
                raise GaitforgeError(f"step adjustment: {key} must be a finite number {relation} {low:g}, "
                                     f"got {value!r}")  # fmt: skip

    @classmethod
    def from_extra(cls, extra: dict) -> StepAdjustSettings:
        """Settings from a gait file's ``extra`` (``step_threshold_x``/``_y``, ``step_gain``, ``step_horizon``,
        ``step_axis_x``/``_y``, ``step_recover``), else the defaults."""
        tx = float(extra.get("step_threshold_x", THRESHOLD[0]))
        ty = float(extra.get("step_threshold_y", THRESHOLD[1]))
        return cls(threshold=(tx, ty), gain=float(extra.get("step_gain", GAIN)),
                   horizon=float(extra.get("step_horizon", HORIZON)),
                   axes=(float(extra.get("step_axis_x", AXES[0])), float(extra.get("step_axis_y", AXES[1]))),
                   recover=bool(extra.get("step_recover", 1)),
                   level_gain=float(extra.get("step_level_gain", 1.0)),
                   level_deadband=float(extra.get("step_level_deadband", LEVEL_DEADBAND)),
                   quick_level=float(extra.get("step_quick_level", QUICK_LEVEL)),
                   quick_time=float(extra.get("step_quick_time", QUICK_TIME)),
                   max_speedup=float(extra.get("step_max_speedup", MAX_SPEEDUP)),
                   reach_gain=float(extra.get("step_reach", 0.0)),
                   reach_deadband=float(extra.get("step_reach_deadband", LEVEL_DEADBAND)),
                   reach_pitch=bool(extra.get("step_reach_pitch", 1)),
                   gain_back=_optional(extra, "step_gain_back"),
                   crouch=float(extra.get("step_crouch", 0.0)),
                   crouch_down=float(extra.get("step_crouch_down", CROUCH_DOWN)),
                   crouch_up=float(extra.get("step_crouch_up", CROUCH_UP)),
                   outward_only=bool(extra.get("step_outward_only", 0)),
                   cross_quick_level=_optional(extra, "step_cross_quick_level"),
                   cross_quick_time=_optional(extra, "step_cross_quick_time"),
                   cross_reach=_optional(extra, "step_cross_reach"))


def _optional(extra: dict, key: str) -> float | None:
    return None if extra.get(key) is None else float(extra[key])


def _rotate(v: np.ndarray, yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


class CaptureError:
    """The capture point's deviation from the plan's, from the attitude and the velocity (module docstring, 1)."""

    def __init__(self, z_c: float, g: float = G) -> None:
        self.omega = lipm_omega(z_c, g)  # checks z_c (a one-line error)
        self.z_c = float(z_c)

    def heading_frame(self, pitch: float, roll: float, velocity, planned_velocity, planned_yaw: float) -> np.ndarray:
        """e (forward, sideways) in the heading frame; ``velocity`` (3,) in the torso frame, ``planned_velocity``
        (2,) in the engine's frame; without a velocity the tilt term alone."""
        sp, cp, sr, cr = math.sin(pitch), math.cos(pitch), math.sin(roll), math.cos(roll)
        e = self.z_c * np.array([sp, -sr])
        if velocity is not None:
            vx, vy, vz = (float(v) for v in velocity)
            # the torso frame's velocity in the heading frame: R_y(θ)·R_x(φ)·v, horizontal rows
            measured = np.array([cp * vx + sp * sr * vy + sp * cr * vz, cr * vy - sr * vz])
            e = e + (measured - _rotate(np.asarray(planned_velocity, dtype=float), -planned_yaw)) / self.omega
        return e

    def world(self, e_heading: np.ndarray, planned_yaw: float) -> np.ndarray:
        """``e`` turned from the heading frame into the engine's frame."""
        return _rotate(e_heading, planned_yaw)


class PushDetector:
    """On while the error leaves the ``threshold`` ellipse, off once back inside ``release`` of it."""

    def __init__(self, threshold: tuple[float, float], release: float) -> None:
        self.threshold = (float(threshold[0]), float(threshold[1]))
        self.release = float(release)
        self.active = False
        self.pushes = 0

    def level(self, e_heading: np.ndarray) -> float:
        """|e| in units of the threshold (1 on the ellipse)."""
        return math.hypot(e_heading[0] / self.threshold[0], e_heading[1] / self.threshold[1])

    def update(self, e_heading: np.ndarray) -> bool:
        """Whether a push is on after this cycle's error."""
        level = self.level(e_heading)
        if not self.active and level > 1.0:
            self.active = True
            self.pushes += 1
        elif self.active and level < self.release:
            self.active = False
        return self.active


def capture_landing(error: np.ndarray, t_left: float, omega: float, gain: float = 1.0) -> np.ndarray:
    """Δ = gain·e·e^{ω·t_left}: how far the landing moves (module docstring, 3)."""
    return gain * np.asarray(error, dtype=float) * math.exp(omega * max(0.0, t_left))


def _quintic(p0: float, v0: float, a0: float, p1: float, duration: float) -> np.ndarray:
    """Coefficients c0..c5 of the quintic from (p0, v0, a0) to (p1, 0, 0) over ``duration``."""
    T = duration
    c0, c1, c2 = p0, v0, a0 / 2.0
    # the end conditions s(T) = p1, s'(T) = 0, s''(T) = 0 for c3, c4, c5
    A = np.array([[T**3, T**4, T**5], [3 * T**2, 4 * T**3, 5 * T**4], [6 * T, 12 * T**2, 20 * T**3]])
    b = np.array([p1 - (c0 + c1 * T + c2 * T**2), -(c1 + 2 * c2 * T), -2 * c2])
    return np.concatenate([[c0, c1, c2], np.linalg.solve(A, b)])


class SwingShift:
    """A horizontal offset (world, m) added to a swing foot's path: quintic from ``t0`` to ``t1``, then held.

    Built from the state it starts in (:meth:`state`), so a re-plan keeps it C² (module docstring, 4).
    """

    def __init__(self, t0: float, t1: float, start: tuple[np.ndarray, np.ndarray, np.ndarray],
                 target: np.ndarray, rest_before: bool = False) -> None:  # fmt: skip
        if not t1 > t0:
            raise GaitforgeError(f"step adjustment: a swing shift needs t1 > t0, got {t0}, {t1}")
        self.t0, self.t1 = float(t0), float(t1)
        self.rest_before = rest_before  # before t0 the offset is 0 (a shift planned to start at a later toe-off)
        p, v, a = (np.asarray(s, dtype=float) for s in start)
        self.target = np.asarray(target, dtype=float)
        self.coef = np.array([_quintic(p[i], v[i], a[i], self.target[i], self.t1 - self.t0) for i in range(2)])

    @staticmethod
    def zero(t: float) -> SwingShift:
        """No offset at all."""
        return SwingShift(t, t + 1.0, (np.zeros(2), np.zeros(2), np.zeros(2)), np.zeros(2))

    def _eval(self, t: np.ndarray, nu: int) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        # before t0 the quintic continues the state it started from (to second order: what the IK's
        # one sample before "now" needs); after t1 the target is held
        tau = np.minimum(t - self.t0, self.t1 - self.t0)
        out = np.stack([P.polyval(tau, P.polyder(self.coef[i], nu)) for i in range(2)], axis=-1)
        if nu:
            out = np.where((t >= self.t1)[..., None], 0.0, out)
        if self.rest_before:
            out = np.where((t < self.t0)[..., None], 0.0, out)
        return out

    def __call__(self, t: np.ndarray) -> np.ndarray:
        """The offsets (n, 2) at times ``t``."""
        return self._eval(np.atleast_1d(t), 0)

    def state(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(offset, rate, acceleration) at ``t``."""
        return tuple(self._eval(np.array([t]), nu)[0] for nu in range(3))  # type: ignore[return-value]


class CaptureStepper:
    """The three parts together for one walk: the error every cycle, the push's state, the swing's shift.

    ``z_c``: the pendulum height (m); ``limits``: a
    :class:`~gaitforge.stability.capture.StepLimits` (where a foot may land relative to the stance foot,
    in its frame); ``settings``: :class:`StepAdjustSettings`.
    """

    def __init__(self, z_c: float, limits, settings: StepAdjustSettings | None = None) -> None:
        self.settings = settings or StepAdjustSettings()
        self.estimate = CaptureError(z_c)
        self.limits = limits
        self.detector = PushDetector(self.settings.threshold, self.settings.release)
        self.reset()

    def reset(self) -> None:
        """Forget the push and the shift (a new walk)."""
        self.detector.active = False
        self.error = np.zeros(2)  # the last error, engine frame
        self.shift: SwingShift | None = None
        self.owner: object | None = None  # the swing the shift belongs to
        self.replans = 0
        self.level = 0.0
        self.backward = False  # the push now on came from the front: its error pointed backwards when detected
        self.heading_error = np.zeros(2)  # the last error, heading frame, before the axes' weights
        for part in (getattr(self, "recovery", None), getattr(self, "usual", None)):  # engine.recovery's, if asked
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


def level_correction(tilt: float, deadband: float = LEVEL_DEADBAND) -> float:
    """The part of a torso tilt (pitch or roll, rad) beyond ``deadband``, continuous in the tilt: what a
    swing foot turns back by to land flat.

    A push tips the whole robot about its stance toe (measured on ``nao``: trunk and feet 0.2–0.4 rad
    toe-down after a 2 N·s push from behind); a swing foot that keeps its planned angles to the shank
    lands tipped as much, on its toe, and the walk goes on from the toes until it falls. Turning the
    swing ankle by −tilt (pitch and roll, by the joint axes' signs) lands it flat on the floor, from
    where the stance leg's planned, upright angles turn the body back.
    """
    excess = abs(tilt) - deadband
    return math.copysign(excess, tilt) if excess > 0 else 0.0


class SwingWarp:
    """A quick step: the swing's remaining profile played faster so that it lands ``advance`` s earlier.

    Real time t maps to the profile's time φ(t) = t + δ·s((t − t₀)/(t₁ − t₀)), δ = ``advance``,
    s = smoothstep5 (s, s′, s″ = 0 at 0 and s = 1, s′ = s″ = 0 at 1): φ′ = 1 and φ″ = 0 at both ends,
    so the foot's path stays C² (its speed grows by at most 1 + 1.875·δ/(t₁ − t₀) in between), and after
    t₁ the profile runs δ ahead of the clock: its heel strike, planned at t₁ + δ, comes at t₁.
    """

    def __init__(self, t0: float, t1: float, advance: float) -> None:
        if not (t1 > t0 and advance >= 0):
            raise GaitforgeError(f"step adjustment: a swing warp needs t1 > t0 and advance >= 0, got {t0}, {t1}, "
                                 f"{advance}")  # fmt: skip
        self.t0, self.t1, self.advance = float(t0), float(t1), float(advance)

    def __call__(self, t: np.ndarray) -> np.ndarray:
        from gaitforge.plan.splines import smoothstep5  # noqa: PLC0415

        t = np.asarray(t, dtype=float)
        return t + self.advance * smoothstep5((t - self.t0) / (self.t1 - self.t0))


def quick_segment(segment, now: float, t_end: float):
    """The hip of the current step (a :class:`~gaitforge.engine.pattern.HipSegment`) re-planned to end at
    ``t_end`` instead: from its position, velocity and acceleration at ``now`` to its planned end state,
    one C² cubic per axis (:func:`~gaitforge.engine.fastspline.c2_spline`), in the same support frame."""
    from gaitforge.engine.fastspline import c2_spline  # noqa: PLC0415
    from gaitforge.engine.hip_track import HipSegment  # noqa: PLC0415

    tau, end, duration = now - segment.t0, segment.duration, t_end - now
    tracks = []
    for spline in (segment.x, segment.y):
        start = [float(spline(tau, nu)) for nu in range(3)]
        stop = [float(spline(end, nu)) for nu in range(3)]
        tracks.append(c2_spline([0.0, duration], [start[0], stop[0]], (start[1], stop[1]), (start[2], stop[2])))
    return HipSegment(now, duration, segment.frame, tracks[0], tracks[1], segment.yaw)


class Crouch:
    """The hip lowered by ``depth`` (m) over ``down`` s when a push is detected, raised again over ``up`` s once it
    is over: a :class:`SwingShift` (its first axis) from the drop's current state each time, so the hip's height
    stays C² (a push over while the hip is still going down: it goes on a few mm before it rises). A lower hip
    gives the legs more reach for the capture steps (Koolen et al. 2012: the capture region grows with the
    step's reach), at a faster pendulum (ω = √(g/z))."""

    def __init__(self, depth: float, down: float, up: float) -> None:
        if not (math.isfinite(depth) and depth >= 0 and down > 0 and up > 0):
            raise GaitforgeError(f"step adjustment: a crouch needs depth >= 0 and positive times, got {depth}, "
                                 f"{down}, {up}")  # fmt: skip
        self.depth, self.down, self.up = float(depth), float(down), float(up)
        self.reset()

    def reset(self) -> None:
        self.low = False
        self.shift: SwingShift | None = None

    def update(self, now: float, pushed: bool) -> bool:
        """Lower or raise the hip from ``now`` as the push comes or goes; True when the drop was re-planned."""
        if pushed == self.low:
            return False
        self.low = pushed
        start = self.shift.state(now) if self.shift is not None else (np.zeros(2), np.zeros(2), np.zeros(2))
        duration = self.down if pushed else self.up
        self.shift = SwingShift(now, now + duration, start, np.array([self.depth if pushed else 0.0, 0.0]))
        return True

    def __call__(self, t: np.ndarray) -> np.ndarray:
        """The drop (m, ≥ 0 down) at times ``t``."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        return np.zeros(t.shape) if self.shift is None else self.shift(t)[:, 0]
