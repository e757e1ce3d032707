"""The capture point and one-step capture: where (and when) to put the next foot after a push.

Plain numbers in, plain numbers out, no simulator: a walk engine calls
:meth:`StepAdjuster.adjust` once per control cycle with what it measured.

The linear inverted pendulum (the CoM at constant height z_c over the ZMP p)
ẍ = ω² (x − p), ω = √(g / z_c), splits into a stable part and the divergent
component of motion, the **(instantaneous) capture point** (Pratt et al. 2006;
Englsberger et al. 2015):

    ξ = x + ẋ / ω,      ξ̇ = ω (ξ − p)

so with the centre of pressure held at the stance foot p, ξ runs away from it
exponentially (Englsberger et al. 2015):

    ξ(t + T) = p + (ξ(t) − p) e^{ωT}

and the CoM is brought to rest over a foot placed at ξ (a *one-step capture*,
Pratt 2006 / Koolen et al. 2012 "capturability", N = 1). A walk does not stop,
so the nominal gait keeps a **DCM offset** b between ξ at touch-down and the next
foot (Englsberger 2015; for steady walking with step length L, lateral
distance W and step time T, Khadiv et al. 2016):

    b_x = L / (e^{ωT} − 1),     b_y = ∓ W / (1 + e^{ωT})   (toward the midline)

**Step adjustment.** Given the measured CoM x_m, ẋ_m and the planned one x_n,
ẋ_n at the same instant, the predicted capture-point error at the nominal
touch-down, T from now, is Δ = (ξ_m − ξ_n) e^{ωT}. When the error now,
ξ_m − ξ_n, leaves a dead zone (``tolerance`` per axis), the next foot moves by
Δ — it then keeps the nominal offset b from the (new) capture point, so the
step after it is the nominal one again — and is clamped to the footstep
limits (:class:`StepLimits`: reach, no crossing of the legs). When clamping
leaves a residual, the **timing** is adapted (Khadiv et al. 2016): among
touch-down times in [min_time, max_time] the one whose clamped step leaves
the smallest residual |ξ_m(T') − b − f(T')| is chosen (ties: the nominal time).

Frame: any horizontal frame aligned with the walking direction (x forward,
y left), e.g. the robot's; the caller rotates world measurements by the
heading. Units SI.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from gaitforge.errors import GaitforgeError

G = 9.81
#: Default dead zone on the capture-point error, per axis (m).
TOLERANCE = 0.015
#: Candidate touch-down times of the timing adaptation.
TIMING_SAMPLES = 16

Point = tuple[float, float]


def _finite(name: str, *values: float) -> None:
    for v in values:
        if not (isinstance(v, (int, float)) and math.isfinite(v)):
            raise GaitforgeError(f"capture point: {name} must be finite numbers, got {v!r}")


def lipm_omega(z_c: float, g: float = G) -> float:
    """ω = √(g / z_c) (1/s) of a linear inverted pendulum of height ``z_c`` (m)."""
    if not (isinstance(z_c, (int, float)) and math.isfinite(z_c) and z_c > 0):
        raise GaitforgeError(f"capture point: the CoM height z_c must be a positive number, got {z_c!r}")
    return math.sqrt(g / z_c)


def capture_point(x: float, v: float, omega: float) -> float:
    """The instantaneous capture point ξ = x + ẋ/ω (one axis, m)."""
    return x + v / omega


def predict_capture_point(xi: float, cop: float, omega: float, t: float) -> float:
    """ξ after ``t`` s with the centre of pressure held at ``cop``: cop + (ξ − cop) e^{ωt}."""
    return cop + (xi - cop) * math.exp(omega * t)


def dcm_offset(step_length: float, step_width: float, step_time: float, omega: float, swing: str) -> Point:
    """The steady-walking DCM offset b = ξ(touch-down) − next foot (Khadiv et al. 2016).

    ``step_length`` L: next foot ahead of the stance foot; ``step_width`` W > 0: lateral distance
    between the feet; ``step_time`` T: one step's duration; ``swing`` 'L' or 'R' (the foot that
    lands): the offset points from it toward the midline.
    """
    e = math.exp(omega * step_time)
    inward = -1.0 if swing == "L" else 1.0
    return step_length / (e - 1.0), inward * step_width / (1.0 + e)


@dataclass(frozen=True)
class StepLimits:
    """Where the next foot may go, relative to the stance foot (m), and when (s from now).

    ``forward`` / ``backward``: the landing ankle at most this far ahead of / behind the stance
    ankle; ``min_width`` / ``max_width``: its lateral distance from the stance ankle, on the swing
    foot's own side (the legs never cross); ``min_time`` / ``max_time``: the time to touch-down.
    """

    forward: float
    backward: float
    min_width: float
    max_width: float
    min_time: float
    max_time: float

    def __post_init__(self) -> None:
        _finite("step limits", self.forward, self.backward, self.min_width, self.max_width, self.min_time,
                self.max_time)
        if not (self.forward >= 0 and self.backward >= 0):
            raise GaitforgeError(f"step limits: forward and backward must be >= 0, got {self.forward}, {self.backward}")
        if not (0 <= self.min_width <= self.max_width):
            raise GaitforgeError(
                f"step limits: need 0 <= min_width <= max_width, got {self.min_width}, {self.max_width}"
            )
        if not (0 < self.min_time <= self.max_time):
            raise GaitforgeError(f"step limits: need 0 < min_time <= max_time, got {self.min_time}, {self.max_time}")

    def clamp(self, stance: Point, place: Point, swing: str) -> Point:
        """``place`` moved into the limits around ``stance`` for the ``swing`` foot ('L' or 'R')."""
        x = min(max(place[0], stance[0] - self.backward), stance[0] + self.forward)
        side = 1.0 if swing == "L" else -1.0
        width = min(max(side * (place[1] - stance[1]), self.min_width), self.max_width)
        return x, stance[1] + side * width

    @classmethod
    def for_robot(cls, robot: Any, params: Any, *, reach_fraction: float = 0.8) -> StepLimits:
        """Limits from the legs and the gait: the ankle's sagittal reach r from below the hip at
        the gait's hip height, r = √(l² − (h − a)²) (l thigh + shank, a ankle height), times
        ``reach_fraction``; forward 2r (the hip midway), backward r; laterally from the soles
        touching plus 1 cm (foot width − twice the sole's outward offset + 0.01 m: each sole sits
        ``lateral_offset`` outward of its ankle) to the hip width plus r; touch-down from 0.1 T to
        0.5 T from now (T the gait period; a swing lasts 0.4 T)."""
        g = robot.leg_geometry()
        drop = params.hip_height - g.ankle_height
        r = reach_fraction * math.sqrt(max(g.leg_length**2 - drop**2, 0.0))
        narrow = g.foot.width - 2.0 * g.foot.lateral_offset + 0.01
        return cls(
            forward=2.0 * r,
            backward=r,
            min_width=narrow,
            max_width=max(narrow, g.hip_width + r),
            min_time=0.1 * params.period,
            max_time=0.5 * params.period,
        )


@dataclass(frozen=True)
class StepAdjustment:
    """What :meth:`StepAdjuster.adjust` decided.

    ``place`` (x, y): where the next foot should land; ``time_to_touchdown`` (s from now);
    ``adjusted``: the capture point left the dead zone (``place``/timing differ from the plan);
    ``clamped``: the limits cut the step; ``capture_point``: ξ measured now; ``error``: ξ_m − ξ_n
    now; ``residual``: the capture-point error the chosen step leaves at touch-down (m, 0 when the
    step could absorb it).
    """

    place: Point
    time_to_touchdown: float
    adjusted: bool
    clamped: bool
    capture_point: Point
    error: Point
    residual: float


class StepAdjuster:
    """Capture-point step adjustment (module docstring) for a CoM height ``z_c`` and ``limits``.

    ``tolerance`` (m, per axis, or one number for both): the dead zone on ξ_m − ξ_n;
    ``adjust_timing``: adapt the touch-down time when the limits leave a residual.
    """

    def __init__(
        self,
        z_c: float,
        limits: StepLimits,
        *,
        tolerance: float | Point = TOLERANCE,
        adjust_timing: bool = True,
        g: float = G,
    ) -> None:
        self.omega = lipm_omega(z_c, g)
        self.z_c = float(z_c)
        self.limits = limits
        tol = (tolerance, tolerance) if isinstance(tolerance, (int, float)) else tuple(tolerance)
        _finite("tolerance", *tol)
        if min(tol) < 0:
            raise GaitforgeError(f"capture point: tolerance must be >= 0, got {tolerance}")
        self.tolerance = (float(tol[0]), float(tol[1]))
        self.adjust_timing = bool(adjust_timing)

    def adjust(
        self,
        com: Point,
        com_velocity: Point,
        stance: Point,
        next_step: Point,
        time_to_touchdown: float,
        swing: str,
        *,
        nominal_com: Point | None = None,
        nominal_velocity: Point | None = None,
        cop: Point | None = None,
    ) -> StepAdjustment:
        """The next footstep for the measured CoM (``com``, ``com_velocity``).

        ``stance``: the stance ankle (x, y); ``next_step``: the planned landing ankle of the
        ``swing`` foot ('L' or 'R'), ``time_to_touchdown`` s from now; ``nominal_com`` /
        ``nominal_velocity``: the plan's CoM at this instant (default: the plan's capture point
        is taken to be the steady-walking one, ``next_step`` + :func:`dcm_offset` at touch-down);
        ``cop``: where the ZMP is held until touch-down (default ``stance``).
        """
        if swing not in ("L", "R"):
            raise GaitforgeError(f"capture point: swing must be 'L' or 'R', got {swing!r}")
        _finite("the CoM, its velocity, the stance foot and the next step", *com, *com_velocity, *stance, *next_step,
                time_to_touchdown)
        if not time_to_touchdown >= 0:
            raise GaitforgeError(f"capture point: time_to_touchdown must be >= 0, got {time_to_touchdown}")
        w = self.omega
        p = stance if cop is None else cop
        xi = (com[0] + com_velocity[0] / w, com[1] + com_velocity[1] / w)
        grow = math.exp(w * time_to_touchdown)
        if nominal_com is not None and nominal_velocity is not None:
            xi_n = (nominal_com[0] + nominal_velocity[0] / w, nominal_com[1] + nominal_velocity[1] / w)
            offset = tuple(p[i] + (xi_n[i] - p[i]) * grow - next_step[i] for i in range(2))
        else:
            # the plan's own step: steady walking (Khadiv 2016) with this step's length and width,
            # the step time being the time left (the best the caller told us)
            offset = dcm_offset(next_step[0] - stance[0], abs(next_step[1] - stance[1]), max(time_to_touchdown, 1e-3),
                                w, swing)
            xi_n = tuple(p[i] + (next_step[i] + offset[i] - p[i]) / grow for i in range(2))
        error = (xi[0] - xi_n[0], xi[1] - xi_n[1])
        if abs(error[0]) <= self.tolerance[0] and abs(error[1]) <= self.tolerance[1]:
            return StepAdjustment(tuple(next_step), float(time_to_touchdown), False, False, xi, error, 0.0)

        def step_for(t: float) -> tuple[Point, Point, float]:
            e = math.exp(w * t)
            want = (p[0] + (xi[0] - p[0]) * e - offset[0], p[1] + (xi[1] - p[1]) * e - offset[1])
            got = self.limits.clamp(stance, want, swing)
            return want, got, math.hypot(want[0] - got[0], want[1] - got[1])

        want, place, residual = step_for(time_to_touchdown)
        chosen = float(time_to_touchdown)
        if residual > 1e-12 and self.adjust_timing:
            lim = self.limits
            n = TIMING_SAMPLES
            for k in range(n):
                t = lim.min_time + (lim.max_time - lim.min_time) * k / (n - 1)
                _, got, res = step_for(t)
                if res < residual - 1e-9:
                    place, residual, chosen = got, res, t
        clamped = residual > 1e-12
        return StepAdjustment(place, chosen, True, clamped, xi, error, residual)
