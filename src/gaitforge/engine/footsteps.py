"""The online footstep planner: at each step boundary, the next footstep from the current command.

Poses are planar, ``(x, y, yaw)`` of an ankle in the world (the ankle point
projected on the floor, the foot's heading). A step's *advance* is the hip's
motion over one step, ``a = (vx, vy, vyaw)·T/2`` in the support foot's frame.
The swing foot lands, in the support foot's frame, at::

    x = a_x                                 (each foot travels 2·a_x: Ds behind → Ds ahead)
    y = ∓W + (2·a_y if the swing foot is on the side of the motion else 0)
    θ =       2·a_θ if the swing foot is on the side of the turn   else 0

so a side step or a turn opens the feet with the leading foot and closes
them with the other (a closing foot is never yawed inwards, so the toes
cannot cross), and the feet keep the nominal width ``W`` on average.
The landing position is rotated about the point between the feet, so a
turn in place pivots about the hip. Limits (:class:`~gaitforge.engine.command.WalkLimits`):
the advance changes by at most ``max_step_change_*`` per step (a walk's first step, and a forward
advance that slows, change by up to ``max_start_step``, by default the gait's own step Ds at once as
the thesis' start and stop do, so a switch to turning is quick). A forward advance that reverses
(forward to backward or back) changes by ``max_step_change_x`` a step all the way, as a step that speeds
up, unless ``max_reverse_step`` = r is set: then it shrinks by r a step until zero and speeds up by
d = ``max_step_change_x`` beyond it, a step from ``a`` toward a target of the other sign going to
``a − sign(a)·r`` while ``|a| ≥ r``, else to zero and on by ``d·(1 − |a|/r)`` (the rest of the step at
the other rate), so no step changes by more than ``max(r, d)``; full forward to full backward on
nao-simspark-rcssserver3d-omni with r = 0.02 m (its slowing limit), d = 0.01 m takes 12 steps instead of
18, but fell more under rcssserver3d's random commands (docs/rcss.md), so no gait sets it.
A step at the fraction f of the top forward speed turns at most (1 − f/2) of the turn limit, a step's
sideways and turning fractions add up to at most 1, and with ``xy_budget`` = p > 0 its forward and
sideways fractions too (``fx^p + fy^p ≤ 1``: the command scaled into the budget along its own direction,
then, while the forward advance is still ramping, the side step cut to what is left). The landing sole
keeps ``min_foot_gap`` from the support sole (checked on the two sole rectangles, the landing moved
outwards until it holds).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gaitforge.engine.command import WalkCommand, WalkLimits
from gaitforge.robot.schema import Foot


@dataclass(frozen=True)
class Pose2:
    """A planar pose: position (m) and heading (rad) in the world."""

    x: float
    y: float
    yaw: float

    def compose(self, local: Pose2) -> Pose2:
        """``local`` (in this pose's frame) in the world."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return Pose2(self.x + c * local.x - s * local.y, self.y + s * local.x + c * local.y, self.yaw + local.yaw)

    def relative(self, other: Pose2) -> Pose2:
        """``other`` (in the world) in this pose's frame."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        dx, dy = other.x - self.x, other.y - self.y
        return Pose2(c * dx + s * dy, -s * dx + c * dy, wrap(other.yaw - self.yaw))


#: The origin pose: standing at the start, facing +x.
ORIGIN = Pose2(0.0, 0.0, 0.0)


def clip(value: float, low: float, high: float) -> float:
    """``float(np.clip(value, low, high))`` for plain floats without NumPy's ≈ 5 µs per scalar call: max with low,
    then min with high, which is unambiguous but for a NaN or a zero met by a zero (whose sign NumPy picks by
    its own rule: those go to np.clip)."""
    if value != value or low != low or high != high or (value == 0.0 and (low == 0.0 or high == 0.0)) or (
            low == 0.0 and high == 0.0):  # fmt: skip
        return float(np.clip(value, low, high))
    value = value if value > low else low
    return float(value if value < high else high)


def ramp(current: float, target: float, speed_up: float, slow_down: float, reverse: float | None = None) -> float:
    """One step of the forward advance from ``current`` toward ``target``: by at most ``slow_down`` (m) while
    it shrinks, by at most ``speed_up`` while it grows. A reversal shrinks to zero by at most ``reverse`` (by
    default ``slow_down``) a step; a step that gets there with the fraction 1 − |current|/reverse of it left
    goes on by that fraction of ``speed_up``."""
    if current * target >= 0.0:  # one side of zero (or at it)
        step = slow_down if abs(target) < abs(current) else speed_up
        return clip(target, current - step, current + step)
    reverse = slow_down if reverse is None else reverse
    if abs(current) >= reverse:
        return current - math.copysign(reverse, current)
    # equal limits: the same as one clip by them, to the bit (r − |a| is exact as −(|a| − r))
    beyond = reverse - abs(current) if speed_up == reverse else speed_up * (1.0 - abs(current) / reverse)
    return math.copysign(min(abs(target), beyond), target)


def norm_p(a: float, b: float, p: float) -> float:
    """``(a^p + b^p)^(1/p)`` of two non-negative numbers (p = 1, 2 without the powers)."""
    if p == 1.0:
        return a + b
    if p == 2.0:
        return math.hypot(a, b)
    return (a**p + b**p) ** (1.0 / p)


def wrap(angle: float) -> float:
    """An angle in (−π, π]."""
    return math.atan2(math.sin(angle), math.cos(angle))


@dataclass(frozen=True)
class Footstep:
    """One planned step: ``foot`` ('L' or 'R') swings from ``start`` to ``end`` while the other supports.

    ``advance`` is the step's hip advance (x, y, yaw) in the support frame, after the limits and
    with the heading feedback's turn; ``planned`` the same without that turn (what was commanded).
    """

    foot: str
    start: Pose2
    end: Pose2
    support: Pose2
    advance: tuple[float, float, float]
    planned: tuple[float, float, float] = (0.0, 0.0, 0.0)


def sole_corners(foot: Foot, pose: Pose2, side: str) -> np.ndarray:
    """The sole rectangle's four corners (4, 2) in the world, for the ``side`` ('L'/'R') foot at ``pose``."""
    return np.array(corner_list(foot, pose, side))


def corner_list(foot: Foot, pose: Pose2, side: str) -> list[tuple[float, float]]:
    """:func:`sole_corners` as four (x, y) float pairs: heel-inner, heel-outer, toe-outer, toe-inner
    for the left foot (mirrored on the right); plain floats, since the engine checks a few hundred soles
    a turning step and NumPy's overhead on a 4 × 2 array is most of the work."""
    out = foot.lateral_offset if side == "L" else -foot.lateral_offset
    heel, toe = -foot.heel, foot.toe
    inner, outer = out - foot.width / 2, out + foot.width / 2
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    x, y = pose.x, pose.y
    return [(lx * c - ly * s + x, lx * s + ly * c + y) for lx, ly in ((heel, inner), (heel, outer), (toe, outer),
                                                                      (toe, inner))]  # fmt: skip


def sole_gap(a, b) -> float:
    """Signed separation of two convex quadrilaterals (separating-axis test): > 0 apart, ≤ 0 overlapping.

    ``a``, ``b``: four corners each, in order ((4, 2) arrays or (x, y) pairs). For each edge's unit
    normal n the gap along n is min(b·n) − max(a·n) (or the other way round); the largest over the
    eight edges is the separation (negative: the smallest overlap)."""
    a = a.tolist() if isinstance(a, np.ndarray) else a
    b = b.tolist() if isinstance(b, np.ndarray) else b
    (a0x, a0y), (a1x, a1y), (a2x, a2y), (a3x, a3y) = a
    (b0x, b0y), (b1x, b1y), (b2x, b2y), (b3x, b3y) = b
    best = -math.inf
    for poly in (a, b):
        for i in range(4):
            (x0, y0), (x1, y1) = poly[i], poly[(i + 1) % 4]
            ex, ey = x1 - x0, y1 - y0
            norm = math.hypot(ex, ey)
            nx, ny = -ey / norm, ex / norm
            pa0, pa1, pa2, pa3 = a0x * nx + a0y * ny, a1x * nx + a1y * ny, a2x * nx + a2y * ny, a3x * nx + a3y * ny
            pb0, pb1, pb2, pb3 = b0x * nx + b0y * ny, b1x * nx + b1y * ny, b2x * nx + b2y * ny, b3x * nx + b3y * ny
            best = max(best, min(pb0, pb1, pb2, pb3) - max(pa0, pa1, pa2, pa3),
                       min(pa0, pa1, pa2, pa3) - max(pb0, pb1, pb2, pb3))  # fmt: skip
    return best


class FootstepPlanner:
    """Chooses each next footstep from the command, within the limits; remembers the last advance."""

    def __init__(
        self, foot: Foot, width: float, half_period: float, limits: WalkLimits, start_step: float = 0.0
    ) -> None:
        self.foot = foot
        self.start_step = float(start_step)  # m: how far a walk's first step may go at once
        self.width = float(width)
        self.half_period = float(half_period)
        self.limits = limits
        self.advance = (0.0, 0.0, 0.0)

    def reset(self) -> None:
        """Forget the last advance (standing)."""
        self.advance = (0.0, 0.0, 0.0)

    def _limited_advance(self, command: WalkCommand, scale: float, first: bool = False) -> tuple[float, float, float]:
        lim = self.limits
        target = (command.vx * self.half_period * scale, command.vy * self.half_period * scale,
                  command.vyaw * self.half_period * scale)  # fmt: skip
        if lim.xy_budget:
            target = self._into_xy_budget(target)
        start = self.start_step if lim.max_start_step is None else lim.max_start_step
        slow = max(lim.max_step_change_x, start)  # the thesis' start (and stop): from standing to its step at once
        reverse = lim.max_step_change_x if lim.max_reverse_step is None else lim.max_reverse_step
        fast = slow if first else lim.max_step_change_x
        ax = ramp(self.advance[0], target[0], fast, slow, slow if first else reverse)
        ay = clip(target[1], self.advance[1] - lim.max_step_change_y, self.advance[1] + lim.max_step_change_y)
        ayaw = clip(target[2], self.advance[2] - lim.max_step_change_yaw, self.advance[2] + lim.max_step_change_yaw)
        # Turning while walking fast: the turn per step may use 1 − ½·(forward fraction) of its limit, since a
        # full-speed step that also turns at the full rate needs more ankle roll than the Nao has.
        top_x = (lim.max_vx if ax >= 0 else lim.max_vx_back) * self.half_period
        fx = min(1.0, abs(ax) / top_x) if top_x > 0 else 0.0
        top_y = lim.max_vy * self.half_period
        if lim.xy_budget and top_y > 0:  # the forward advance ramps at its own rate: the side step takes what is left
            room = top_y * (1.0 - fx**lim.xy_budget) ** (1.0 / lim.xy_budget)
            ay = clip(ay, -room, room)
        top_yaw = (1.0 - 0.5 * fx) * lim.max_vyaw * self.half_period
        ayaw = clip(ayaw, -top_yaw, top_yaw)
        # A side step and a turn share the hip's roll: their fractions of the limits add up to at most 1.
        fy = abs(ay) / top_y if top_y > 0 else 0.0
        fyaw = abs(ayaw) / (lim.max_vyaw * self.half_period) if lim.max_vyaw > 0 else 0.0
        if fy + fyaw > 1.0:
            ay, ayaw = ay / (fy + fyaw), ayaw / (fy + fyaw)
        return ax, ay, ayaw

    def _into_xy_budget(self, target: tuple[float, float, float]) -> tuple[float, float, float]:
        """The target's forward and sideways advance scaled by one factor (its direction kept) into
        ``fx^p + fy^p ≤ 1`` (p = ``xy_budget``, f each axis' fraction of its top step)."""
        lim = self.limits
        top_x = (lim.max_vx if target[0] >= 0 else lim.max_vx_back) * self.half_period
        top_y = lim.max_vy * self.half_period
        if top_x <= 0 or top_y <= 0:
            return target
        size = norm_p(abs(target[0]) / top_x, abs(target[1]) / top_y, lim.xy_budget)
        return target if size <= 1.0 else (target[0] / size, target[1] / size, target[2])

    def preview_advance(self, command: WalkCommand, first: bool = False) -> tuple[float, float, float]:
        """The advance :meth:`next_step` would give the next step for ``command`` (within the limits, from the
        last advance), without taking it (0 for a stop)."""
        return (0.0, 0.0, 0.0) if command.stop else self._limited_advance(command, 1.0, first)

    def next_step(self, swing: str, support: Pose2, swing_start: Pose2, command: WalkCommand, scale: float = 1.0,
                  extra_turn: float = 0.0, first: bool = False) -> Footstep:  # fmt: skip
        """The footstep of ``swing`` ('L' or 'R') from ``swing_start``, given the support foot's pose.

        ``scale`` < 1 shortens the step; a stop command brings the swing foot beside the
        support. ``extra_turn`` (rad) is added to the step's turn (the heading feedback's) after
        the change limit, within the turn limit; :attr:`advance` keeps the step without it.
        """
        if command.stop:
            advance = (0.0, 0.0, 0.0)
        else:
            advance = self._limited_advance(command, scale, first)
        self.advance = advance
        top = self.limits.max_vyaw * self.half_period
        ax, ay = advance[0], advance[1]
        ayaw = clip(advance[2] + extra_turn, -top, top) if not command.stop else 0.0
        advance = (ax, ay, ayaw)
        side = 1.0 if swing == "L" else -1.0
        lateral = 2.0 * ay if ay * side > 0 else 0.0
        turn = 2.0 * ayaw if ayaw * side > 0 else 0.0
        # Rotate the landing about the point between the feet, so a turn in place pivots about the hip.
        half = side * self.width / 2
        landing = Pose2(ax - math.sin(turn) * half, half + lateral + math.cos(turn) * half, turn)
        end = self.keep_apart(swing, support, support.compose(landing), side)
        return Footstep(swing, swing_start, end, support, advance, self.advance)

    def keep_apart(self, swing: str, support: Pose2, end: Pose2, side: float) -> Pose2:
        """Move the landing outwards (in the support frame) until the soles are ``min_foot_gap`` apart."""
        other = "R" if swing == "L" else "L"
        support_sole = corner_list(self.foot, support, other)
        c, s = math.cos(support.yaw), math.sin(support.yaw)
        ox, oy = -s * side, c * side
        for _ in range(50):
            gap = sole_gap(support_sole, corner_list(self.foot, end, swing))
            if gap >= self.limits.min_foot_gap - 1e-9:
                return end
            push = self.limits.min_foot_gap - gap + 1e-4
            end = Pose2(end.x + ox * push, end.y + oy * push, end.yaw)
        return end  # pragma: no cover - 50 pushes always separate two rectangles
