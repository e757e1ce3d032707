"""What the walk is asked to do: a velocity command in the robot's frame, and the limits it is held to.

A :class:`WalkCommand` is ``(vx, vy, vyaw)`` in the robot's frame (m/s forward,
m/s to the left, rad/s counter-clockwise) or a stop. The engine turns it into
one footstep per half gait cycle (``T/2``), so a step of the hip is
``(vx, vy, vyaw)·T/2``.

:class:`WalkLimits` bounds what a robot may be asked: speeds per axis, and how
much a step's length, width and turn may change from one step to the next.
They come from :meth:`WalkLimits.for_gait`, which scales them from the gait's
own step (and :func:`~gaitforge.engine.walk.walk_limits` from the legs' reach), with the
gait file's ``params.extra["limit_*"]`` over them. A command beyond them is clamped, never an
exception mid-walk: :class:`CommandClamp` reports each axis once.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from typing import Any

from gaitforge.errors import GaitforgeError, UnknownChoiceError


@dataclass(frozen=True)
class WalkCommand:
    """A walking velocity in the robot's frame, or a stop (``stop=True``: finish the step and stand)."""

    vx: float = 0.0
    vy: float = 0.0
    vyaw: float = 0.0
    stop: bool = False

    @classmethod
    def parse(cls, text: str) -> WalkCommand:
        """``"VX,VY,VYAW"`` (m/s, m/s, rad/s) or ``"stop"``; anything else is a one-line error."""
        if text.strip().lower() == "stop":
            return cls(stop=True)
        parts = text.split(",")
        try:
            values = [float(p) for p in parts]
        except ValueError:
            values = []
        if len(values) != 3 or not all(math.isfinite(v) for v in values):
            raise GaitforgeError(f"--command must be VX,VY,VYAW (three finite numbers: m/s, m/s, rad/s), got {text!r}")
        return cls(*values)

    @property
    def moving(self) -> bool:
        """Whether the command asks for any motion."""
        return not self.stop and (self.vx != 0.0 or self.vy != 0.0 or self.vyaw != 0.0)

    def as_tuple(self) -> tuple[float, float, float]:
        return (self.vx, self.vy, self.vyaw)


STOP = WalkCommand(stop=True)


@dataclass(frozen=True)
class WalkLimits:
    """Speed limits (m/s, rad/s) and per-step change limits (m, rad per step) of a robot's walk.

    ``max_step_change_x/y/yaw``: how much the hip's advance per step may change
    from one step to the next (a walk accelerates over a few steps instead of
    jumping to full speed). ``min_foot_gap``: the least distance kept between
    the two soles when turning or side-stepping (m). ``max_start_step``: how far
    a walk's first step, and a step that slows down, may change the forward
    advance at once (m); None: the gait's own step, the thesis' start and stop
    (a fast gait falls less when it speeds up and slows down over a few steps).
    ``max_reverse_step``: how far a forward advance that reverses (forward to backward or back) may
    change toward zero in a step (m), beyond zero it speeds up at ``max_step_change_x``
    (:func:`~gaitforge.engine.footsteps.ramp`); None: ``max_step_change_x`` all the way, as a speeding-up
    step (the slowing limit there made rcssserver3d's random commands fall more: docs/rcss.md).

    ``xy_budget``: the norm p of a budget shared by the forward and sideways advance,
    ``fx^p + fy^p ≤ 1`` with f the fraction of each axis' top step (forward or back as the step goes):
    0 (the default) leaves the axes independent; 1 is the linear budget ``fx + fy ≤ 1``; 2 the ellipse
    ``fx² + fy² ≤ 1``, which leaves a step along one axis as it is and cuts a diagonal one by at most
    1/√2 (the linear one by 1/2), with no corner where the cut jumps. Any p ≥ 1 (a convex budget).
    """

    max_vx: float
    max_vx_back: float
    max_vy: float
    max_vyaw: float
    max_step_change_x: float
    max_step_change_y: float
    max_step_change_yaw: float
    min_foot_gap: float = 0.01
    max_start_step: float | None = None
    max_reverse_step: float | None = None
    xy_budget: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if value is None and f.name in ("max_start_step", "max_reverse_step"):
                continue
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise GaitforgeError(f"walk limit {f.name} must be a non-negative number, got {value!r}")
        if self.max_reverse_step == 0:  # a reversal would stop at zero for good
            raise GaitforgeError("walk limit max_reverse_step must be None or a positive number, got 0")
        # p < 1 is no norm: the budget is not convex and cuts a diagonal step more than p = 1 does
        if 0 < self.xy_budget < 1:
            raise GaitforgeError(f"walk limit xy_budget must be 0 (off) or a norm p >= 1 (1: fx + fy <= 1, "
                                 f"2: fx^2 + fy^2 <= 1), got {self.xy_budget!r}")  # fmt: skip

    @classmethod
    def for_gait(cls, step_length: float, period: float, hip_width: float) -> WalkLimits:
        """Limits scaled from a gait: forward up to 1.5× its own speed (2·Ds/T), backwards and
        sideways half of that (sideways further cut by the legs' reach, :func:`~gaitforge.engine.walk.walk_limits`),
        turning 0.15 rad per step (what the Nao turns under random commands without falling in MuJoCo);
        the forward advance may change by Ds/2 per step (a walk's first step goes from standing to Ds
        at once, the thesis' start, and its stop step back), sideways and turning by half their top step."""
        half = period / 2
        vx = 1.5 * step_length / half
        return cls(
            max_vx=vx,
            max_vx_back=0.5 * vx,
            max_vy=0.5 * vx,
            max_vyaw=0.15 / half,
            max_step_change_x=step_length / 2,
            max_step_change_y=0.5 * vx * half / 2,
            max_step_change_yaw=0.3 / 2,
            min_foot_gap=0.1 * hip_width,
        )

    def with_overrides(self, values: Mapping[str, Any], where: str) -> WalkLimits:
        """A copy with ``values`` (field names, with or without a ``limit_`` prefix) applied."""
        names = {f.name for f in fields(self)}
        changes: dict[str, float] = {}
        for key, value in values.items():
            name = key.removeprefix("limit_")
            if name not in names:
                raise UnknownChoiceError("walk limit", key, sorted(names), where)
            changes[name] = value
        return replace(self, **changes)

    def clamp(self, command: WalkCommand) -> WalkCommand:
        """The command within the speed limits (a stop is returned as is)."""
        if command.stop:
            return command
        return WalkCommand(
            _clip(command.vx, -self.max_vx_back, self.max_vx),
            _clip(command.vy, -self.max_vy, self.max_vy),
            _clip(command.vyaw, -self.max_vyaw, self.max_vyaw),
        )


def _clip(value: float, low: float, high: float) -> float:
    if not math.isfinite(value):
        return 0.0
    return min(max(value, low), high)


class CommandClamp:
    """Clamps commands to :class:`WalkLimits` and remembers, once per axis, what was clamped.

    ``reports`` lists one line per axis the first time a command exceeded it;
    ``clamped`` counts the commands that were changed.
    """

    def __init__(self, limits: WalkLimits) -> None:
        self.limits = limits
        self.reports: list[str] = []
        self.clamped = 0
        self._seen: set[str] = set()
        # (command, clamped, changed?, limits) of the last call: a caller that sees the same command again with
        # the same limits, unchanged, may take the clamped one from here without the call (the walk engine does)
        self.last: tuple[WalkCommand, WalkCommand, bool, WalkLimits] | None = None

    def __call__(self, command: WalkCommand) -> WalkCommand:
        last = self.last
        if last is not None and last[0] is command and last[3] is self.limits:  # a source repeats its (frozen) command
            if last[2]:
                self.clamped += 1
            return last[1]
        out = self.limits.clamp(command)
        changed = [a for a in ("vx", "vy", "vyaw") if not abs(getattr(command, a) - getattr(out, a)) <= 1e-9]
        self.last = (command, out, bool(changed), self.limits)
        if changed:
            self.clamped += 1
            for axis, unit in (("vx", "m/s"), ("vy", "m/s"), ("vyaw", "rad/s")):
                asked, got = getattr(command, axis), getattr(out, axis)
                if axis in changed and axis not in self._seen:
                    self._seen.add(axis)
                    self.reports.append(f"command {axis}={asked:.4g} {unit} is beyond the limit; clamped to {got:.4g}")
        return out
