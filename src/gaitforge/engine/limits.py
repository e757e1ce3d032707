"""The walk limits of a robot and gait: scaled from the gait, the sideways limit from the legs' reach.

:func:`walk_limits` is what every :class:`~gaitforge.engine.walk.WalkEngine` clamps its commands to
(:class:`~gaitforge.engine.command.WalkLimits`); the gait file's ``extra["limit_*"]`` override it.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from gaitforge.engine.command import WalkLimits
from gaitforge.engine.footsteps import Footstep, Pose2
from gaitforge.engine.pattern import PatternFrame, PatternGenerator
from gaitforge.plan.params import GaitParams
from gaitforge.robot.schema import Foot, Robot


def walk_limits(robot: Robot, params: GaitParams) -> WalkLimits:
    """The robot's walk limits: scaled from the gait and the legs' reach, then the gait file's ``limit_*``.

    Kept per robot (frozen) and gait (by its repr, which an edited ``extra`` changes): every engine asks, and
    the legs' geometry and its repr cost ≈ 0.25 ms; the limits are a frozen record, shared."""
    key = (id(robot), repr(params))
    kept = _LIMITS_CACHE.get(key)
    if kept is not None and kept[0] is robot:
        return kept[1]
    limits = _walk_limits(robot, params)
    if len(_LIMITS_CACHE) > 64:
        _LIMITS_CACHE.clear()
    _LIMITS_CACHE[key] = (robot, limits)
    return limits


_LIMITS_CACHE: dict[tuple[int, str], tuple[Robot, WalkLimits]] = {}  # the robot kept, so its id stays its


def _walk_limits(robot: Robot, params: GaitParams) -> WalkLimits:
    geometry = robot.leg_geometry()
    width = params.step_width or geometry.hip_width
    limits = WalkLimits.for_gait(params.step_length, params.period, width)
    half = params.period / 2
    side_step = _lateral_reach(robot, params, width)
    limits = dataclasses.replace(limits, max_vy=min(limits.max_vy, side_step / half),
                                 max_step_change_y=min(limits.max_step_change_y, side_step / 2))  # fmt: skip
    from_gait = {k: v for k, v in params.extra.items() if str(k).startswith("limit_")}
    if from_gait:
        limits = limits.with_overrides(from_gait, "gait file extra")
    return limits


def _lateral_reach(robot: Robot, params: GaitParams, width: float, margin: float = 0.8) -> float:
    """The largest sideways advance per step (m) the legs reach: a side step opens the feet from W to
    W + 2·a and closes them again, the hip swaying about the point between the feet as it moves
    (:func:`side_step_legs` plans it). Through such a walk each leg's
    frontal roll φ (hip point → ankle; the hip roll is φ, the ankle roll −φ with an upright trunk and a
    flat foot) must stay within ``margin`` (80 %: the rest is the stabiliser's) of its hip and ankle
    roll ranges on that side, and its hip-to-ankle distance within 97 % of its length; ``a`` is found
    by bisection to 0.1 mm (cached per robot and gait)."""
    from gaitforge.engine.stabiliser import feedback_joints  # noqa: PLC0415

    geometry = robot.leg_geometry()
    leg = 0.97 * geometry.leg_length
    bounds = {}
    feedback = feedback_joints(robot)
    for side, key in (("L", "left"), ("R", "right")):
        joints = feedback[key]
        hip, hip_sign = joints["hip_roll"]
        ankle, ankle_sign = joints["ankle_roll"]
        # φ ≤ hip max and −φ ≥ ankle min (and the mirror): φ within the smaller of the two on each side.
        hip_low, hip_high = sorted(hip_sign * v for v in robot.joint(hip).range)
        ankle_low, ankle_high = sorted(-ankle_sign * v for v in robot.joint(ankle).range)
        bounds[side] = (margin * max(hip_low, ankle_low), margin * min(hip_high, ankle_high))

    key = (repr(geometry), repr(bounds), repr(params), width, leg)
    if key in _REACH_CACHE:  # a bisection over planned walks (~0.2 s): once per robot and gait
        return _REACH_CACHE[key]

    def fits(advance: float) -> bool:
        legs = side_step_legs(params, geometry.foot, width, geometry.hip_width, advance)
        return all(
            bounds[side][0] <= roll.min() and roll.max() <= bounds[side][1] and reach.max() <= leg
            for side, (roll, reach) in legs.items()
        )

    low, high = 0.0, max(params.step_length, width)
    if not fits(low):
        high = 0.0
    while high - low > 1e-4:
        mid = (low + high) / 2
        low, high = (mid, high) if fits(mid) else (low, mid)
    if len(_REACH_CACHE) > 64:
        _REACH_CACHE.clear()
    _REACH_CACHE[key] = low
    return low


_REACH_CACHE: dict[tuple, float] = {}


def side_step_legs(params: GaitParams, foot: Foot, width: float, hip_width: float, advance: float,
                   steps: int = 5) -> dict[str, tuple[np.ndarray, np.ndarray]]:  # fmt: skip
    """Each leg's sideways roll (rad) and hip-to-ankle distance (m) over a side step to the left with
    the hip advance ``advance`` (m) per step, sampled through its last opening and closing steps.

    The walk starts from standing; the left foot opens the feet to W + 2a, the right closes them to W.
    A leg's roll is the angle of its hip point → ankle line in the frontal plane, + with the ankle to the
    left of the hip point: the hip roll of that leg (upright trunk, flat foot) and minus its ankle roll.
    """
    gen = PatternGenerator(params, foot, width)
    samples = []
    t0 = 0.0
    for k in range(steps):
        swing, support = ("L", "R") if k % 2 == 0 else ("R", "L")
        base = gen.feet[support].pose
        lateral = width + 2 * advance if swing == "L" else -width
        end = base.compose(Pose2(0.0, lateral, 0.0))
        step = Footstep(swing, gen.feet[swing].pose, end, base, (0.0, advance, 0.0), (0.0, advance, 0.0))
        gen.plan_step(t0, step, first=k == 0)
        duration = gen.segment.duration
        if k >= steps - 2:
            samples.append(gen.evaluate(t0 + np.linspace(0.0, duration, 41)))
        t0 += duration
    frame = PatternFrame.concat(samples)
    out = {}
    for side, ankle, sign in (("L", frame.lankle, 1.0), ("R", frame.rankle, -1.0)):
        hip_y = frame.hip[:, 1] + sign * hip_width / 2
        dy, dz = ankle[:, 1] - hip_y, frame.hip[:, 2] - ankle[:, 2]
        out[side] = (np.arctan2(dy, dz), np.hypot(dy, dz))
    return out
