"""The swing re-planned in flight, and the hip with it: each change C², so none jumps in the joints.

The pieces the capture-point stepper (:mod:`~gaitforge.engine.step_adjust`) applies to the step under way,
each on plain numbers:

* **the swing's shift** (:class:`SwingShift`): the foot's planned path gets a horizontal offset that moves
  from its current value, rate and acceleration (p₀, v₀, a₀) to (Δ, 0, 0) at the heel strike by a quintic
  in time,

      s(t) = p₀ + v₀τ + a₀τ²/2 + c₃τ³ + c₄τ⁴ + c₅τ⁵,  τ = t − t_r,

  with c₃..c₅ from the end conditions, and holds Δ after; re-planned again from its own state whenever the
  wanted landing (Δ, :func:`~gaitforge.engine.capture_point.capture_landing`) moves, the foot's path stays
  C² (no jump in position, velocity or acceleration, so none in the joints). Multi-step recovery follows:
  the next step is planned from where this foot landed, and the push is still on if the error is, so that
  swing moves too;
* **a quick step** (:class:`SwingWarp`): the swing's rest played faster, to land earlier, and the step's
  hip re-planned to end then (:func:`quick_segment`);
* **the swing foot levelled** on a tipped body (:func:`level_correction`);
* **the hip lowered** while a push is on (:class:`Crouch`, a :class:`SwingShift` on its height).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.polynomial import polynomial as P

from gaitforge.errors import GaitforgeError

__all__ = ["LEVEL_DEADBAND", "Crouch", "SwingShift", "SwingWarp", "level_correction", "quick_segment"]

#: Torso tilt (rad) the swing foot's levelling leaves alone: an unpushed walk's trunk pitches and rolls by ±0.03.
LEVEL_DEADBAND = 0.05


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

    Built from the state it starts in (:meth:`state`), so a re-plan keeps it C² (module docstring: the swing's shift).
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
