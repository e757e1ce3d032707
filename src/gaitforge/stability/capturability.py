"""N-step capturability: the largest push that stepping could catch, by the linear inverted pendulum.

Koolen, de Boer, Rebula, Goswami and Pratt (2012), "Capturability-based analysis and control of legged
locomotion, Part 1", give closed forms for the linear inverted pendulum with a finite foot. The CoM at
height z_c, ω = √(g / z_c), the capture point ξ = x + ẋ/ω and the centre of pressure p:

    ξ̇ = ω (ξ − p).

Along one direction u, the CoP can go at most r (the sole's support function) from the stance ankle,
and the next ankle lands at most l from it (the step limits' support function), Δt after the last
step. The state is **N-step capturable** when the capture point lies within d_N of the stance ankle:

    d_0 = r,   d_N = r + (d_{N−1} + l − r)·e^{−ωΔt}      (Koolen et al. 2012: the finite-sized foot)

since during Δt with p held at r, ξ − r grows by e^{ωΔt}, and the step then takes l off. With feet that
alternate, r and l change with the stance foot (a push to the left while the left foot stands: the right
foot may not cross, so its step goes against the push, l < 0). Stopping is always allowed, so each
stage keeps at least its own 0-step radius r_k. As N → ∞ the radius converges (the geometric series).

**A push** of impulse J over τ s (force F = J/τ at the CoM, p held) moves ξ as ξ̇ = ω(ξ − p) + F/(mω).
At its end the capture point is where a free pendulum would be that started, at the push's start,
with the offset

    ξ_J = J/(mω) · (1 − e^{−ωτ})/(ωτ)       (τ → 0: the impulse's J/(mω))

so J is N-step capturable when ξ_J ≤ d_N, the step times counted from the push's start.

This is a bound in the model's sense, not a promise: the pendulum has no angular momentum (arms and hip
add some), its feet never tip (a CoP at the sole's edge rotates a real foot) and the steps land the
moment they are allowed, exactly at the limits. A stabiliser that reaches this bound uses the whole of
what the legs' reach and the step time allow; one far below it loses to something else. Units SI.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from gaitforge.errors import GaitforgeError
from gaitforge.stability.capture import StepLimits, dcm_offset, lipm_omega

#: Stages after which an "infinite" step sequence counts as converged: the series' tail after 60 steps, of order
#: l·x⁶⁰/(1 − x) with x = e^{−ωΔt}, is below 1e-7 m for any ωΔt > 0.3 (a step every 0.05 s at ω = 6 /s).
MAX_STEPS = 60

Point = tuple[float, float]


@dataclass(frozen=True)
class Stage:
    """One stance along a push direction: the CoP's reach ``cop`` (m) from its ankle, the next ankle's
    reach ``step`` (m, negative: the step must go against the push) and the time ``dt`` (s) to that step."""

    cop: float
    step: float
    dt: float


def capture_radius(stages: Sequence[Stage], omega: float) -> float:
    """d: how far along the push the capture point may lie from the first stance ankle and still be
    captured by the steps ``stages`` (the last stage's step is not taken), each stage at least its 0-step
    radius (module docstring)."""
    if not (math.isfinite(omega) and omega > 0):
        raise GaitforgeError(f"capture radius: omega must be a positive number of 1/s, got {omega}")
    if not stages:
        raise GaitforgeError("capture radius: needs at least one stance stage")
    radius = stages[-1].cop
    for stage in reversed(stages[:-1]):
        if not (math.isfinite(stage.dt) and stage.dt > 0):
            raise GaitforgeError(f"capture radius: each step time must be > 0 s, got {stage.dt}")
        radius = max(stage.cop, stage.cop + (radius + stage.step - stage.cop) * math.exp(-omega * stage.dt))
    return radius


def push_offset(impulse: float, mass: float, omega: float, duration: float) -> float:
    """ξ_J (m): the capture-point offset at the push's start that the push ``impulse`` (N·s) over
    ``duration`` (s) is equivalent to (module docstring)."""
    w = omega * duration
    spread = 1.0 if w == 0.0 else (1.0 - math.exp(-w)) / w
    return impulse / (mass * omega) * spread


def impulse_for_offset(offset: float, mass: float, omega: float, duration: float) -> float:
    """The impulse (N·s) over ``duration`` whose :func:`push_offset` is ``offset`` (m)."""
    return offset / push_offset(1.0, mass, omega, duration)


def support(points: Sequence[Point], direction: Point) -> float:
    """max over ``points`` of their projection on the unit ``direction``: a convex set's support function."""
    return max(p[0] * direction[0] + p[1] * direction[1] for p in points)


@dataclass(frozen=True)
class BipedReach:
    """What a biped's feet allow, in the stance ankle's frame (x forward, y left; m and s).

    ``sole_left``: the left sole's corners about its ankle (the right sole mirrors it); ``step_box`` the
    landing ankle's (x_min, x_max, y_min, y_max) for the left foot stepping about a right stance ankle
    (mirrored for the right foot); ``step_time`` the time from one landing to the next.
    """

    sole_left: tuple[Point, ...]
    step_box: tuple[float, float, float, float]
    step_time: float

    def stage(self, stance: str, direction: Point, dt: float | None = None) -> Stage:
        """The stage of a stance on foot ``stance`` ('L' or 'R') for a push along the unit ``direction``, its
        step ``dt`` s away (default: a whole :attr:`step_time`)."""
        mirror = _mirror(stance)
        sole = [(x, mirror * y) for x, y in self.sole_left]
        x0, x1, y0, y1 = self.step_box
        box = [(x, -mirror * y) for x in (x0, x1) for y in (y0, y1)]  # the swing foot is on the other side
        return Stage(support(sole, direction), support(box, direction), self.step_time if dt is None else dt)


def _mirror(stance: str) -> float:
    if stance not in ("L", "R"):
        raise GaitforgeError(f"capturability: the stance foot must be 'L' or 'R', got {stance!r}")
    return 1.0 if stance == "L" else -1.0


def _other(stance: str) -> str:
    return "R" if stance == "L" else "L"


def _unit(direction_deg: float) -> Point:
    a = math.radians(direction_deg)
    return math.cos(a), math.sin(a)


@dataclass(frozen=True)
class CaptureBound:
    """The pendulum's bound for one robot and gait (module docstring): ``z_c`` (m) the standing CoM height,
    ``mass`` (kg), the feet's :class:`BipedReach`, the push's ``push_duration`` (s), the walk's own ``step``
    and ``width`` (m; its capture point moves with its phase) and ``react_s``, the time from a push's start
    to the last moment a landing can still be moved (the push seen, then re-planned before heel strike)."""

    z_c: float
    mass: float
    reach: BipedReach
    push_duration: float
    step: float = 0.0
    width: float = 0.0
    react_s: float = 0.1

    @property
    def omega(self) -> float:
        return lipm_omega(self.z_c)

    def stages(self, direction_deg: float, stance: str, phase: float, steps: float = math.inf,
               adjust: bool = True) -> tuple[list[Stage], float]:
        """The stances that follow a push at ``phase`` ∈ [0, 1) of a ``stance`` foot's step, and the walk's own
        capture point along the push then (ξ₀·e^{ω·phase·T}, m from the ankle, ξ₀ = (L/(e^{ωT} − 1), −W/(e^{ωT} + 1))
        the steady walk's offset, :func:`~gaitforge.stability.capture.dcm_offset`). The swing lands (1 − phase)·T
        later, then one step every T; each step as far along the push as the limits allow (``adjust``) — the
        first only if it is at least ``react_s`` away, else where it was planned — or every one where the walk
        planned it (``adjust`` False: feedback alone)."""
        if not (steps >= 0):
            raise GaitforgeError(f"capture bound: steps must be >= 0, got {steps}")
        if not (0.0 <= phase < 1.0):
            raise GaitforgeError(f"capture bound: phase must be in [0, 1), got {phase}")
        T, u = self.reach.step_time, _unit(direction_deg)
        x0, y0 = dcm_offset(self.step, self.width, T, self.omega, "L")  # ξ at a left stance's start, about its ankle
        walk = (u[0] * x0 + u[1] * _mirror(stance) * y0) * math.exp(self.omega * phase * T)
        count = MAX_STEPS if math.isinf(steps) else int(steps)
        out, foot = [], stance
        for k in range(count + 1):
            stage = self.reach.stage(foot, u, (1.0 - phase) * T if k == 0 else T)
            planned = u[0] * self.step - u[1] * _mirror(foot) * self.width
            if not adjust or (k == 0 and stage.dt < self.react_s):
                stage = Stage(stage.cop, planned, stage.dt)
            out.append(stage)
            foot = _other(foot)
        return out, walk

    def impulse_at(self, direction_deg: float, stance: str, phase: float, steps: float = math.inf,
                   adjust: bool = True) -> float:
        """The largest impulse (N·s, ≥ 0) along ``direction_deg`` (0 = pushed forwards, 90 = to the left) that
        the steps of :meth:`stages` capture: ξ_J ≤ d − ξ_walk."""
        stages, walk = self.stages(direction_deg, stance, phase, steps, adjust)
        radius = capture_radius(stages, self.omega)
        return max(0.0, impulse_for_offset(radius - walk, self.mass, self.omega, self.push_duration))

    def impulse(self, direction_deg: float, steps: float = math.inf, *, adjust: bool = True,
                quantile: float = 0.1, phases: int = 40) -> float:
        """The impulse (N·s) captured at all but the ``quantile`` worst of the pushes that come at a random
        phase of either foot's step (``phases`` even phases a foot): the push test's ≥ 90 % rule."""
        if not (0.0 <= quantile < 1.0):
            raise GaitforgeError(f"capture bound: quantile must be in [0, 1), got {quantile}")
        if not (isinstance(phases, int) and phases >= 1):
            raise GaitforgeError(f"capture bound: phases must be a whole number >= 1, got {phases!r}")
        values = sorted(self.impulse_at(direction_deg, s, (k + 0.5) / phases, steps, adjust)
                        for s in ("L", "R") for k in range(phases))
        return values[int(math.floor(quantile * len(values)))]

    def table(self, directions_deg: Sequence[float], *, adjust: bool = True) -> dict[str, dict[str, float]]:
        """``{"0": {"1": J, "2": J, "inf": J}, ...}``: :meth:`impulse` per direction and step count, N·s
        rounded to 0.01."""
        steps = {"1": 1, "2": 2, "inf": math.inf}
        return {f"{d:g}": {k: round(self.impulse(d, n, adjust=adjust), 2) for k, n in steps.items()}
                for d in directions_deg}

    def summary(self, directions_deg: Sequence[float]) -> dict[str, Any]:
        """The bound as a push test's ``summary.json`` gives it: the model's figures, and per direction the
        impulse captured (≥ 90 % of phases) with the steps moved (``stepping_ns``) or as planned
        (``planned_steps_ns``), after 1, 2 and any number of steps."""
        return {
            "model": "linear inverted pendulum, finite feet, N-step capturability (Koolen et al. 2012)",
            "z_c_m": round(self.z_c, 4), "omega_per_s": round(self.omega, 3), "mass_kg": round(self.mass, 3),
            "step_time_s": self.reach.step_time, "react_s": self.react_s, "push_duration_s": self.push_duration,
            "step_box_m": [round(v, 4) for v in self.reach.step_box],
            "rule": "captured at >= 90 % of the phases of either foot's step",
            "stepping_ns": self.table(directions_deg),
            "planned_steps_ns": self.table(directions_deg, adjust=False),
        }


def capture_bound(robot: Any, params: Any, *, push_duration: float = 0.1, step_time: float | None = None,
                  reach_fraction: float = 0.8, react_s: float = 0.1) -> CaptureBound:
    """The bound for ``robot`` walking ``params`` straight: z_c the CoM height of the planned walk's first
    sample, standing at the gait's hip height (the multibody model, :func:`~gaitforge.stability.zmp.plan_zmp`),
    the sole from the robot's foot, the step limits the capture stepper's own
    (:meth:`~gaitforge.stability.capture.StepLimits.for_robot`), a step every half period (the gait's
    cadence) unless ``step_time`` is given, and the gait's step length and width."""
    from gaitforge.plan.walk import plan_walk  # noqa: PLC0415 - the planner and the link models, on use
    from gaitforge.stability.zmp import plan_zmp  # noqa: PLC0415

    geometry = robot.leg_geometry()
    foot, out = geometry.foot, geometry.foot.lateral_offset
    sole = tuple((x, y) for x in (-foot.heel, foot.toe) for y in (out - foot.width / 2, out + foot.width / 2))
    limits = StepLimits.for_robot(robot, params, reach_fraction=reach_fraction)
    box = (-limits.backward, limits.forward, limits.min_width, limits.max_width)
    dt = 0.5 * params.period if step_time is None else float(step_time)
    if not (math.isfinite(dt) and dt > 0):
        raise GaitforgeError(f"capture bound: step_time must be a positive number of s, got {dt}")
    for name, value in (("push_duration", push_duration), ("react_s", react_s)):
        if not (math.isfinite(value) and value >= 0):
            raise GaitforgeError(f"capture bound: {name} must be a number of s >= 0, got {value}")
    width = params.step_width or geometry.hip_width
    z_c = float(plan_zmp(plan_walk(robot, params), np.zeros(1)).com[0][2])
    return CaptureBound(z_c, float(robot.total_mass), BipedReach(sole, box, dt), float(push_duration),
                        float(params.step_length), float(width), float(react_s))
