"""A stop ramped down: the walk slows to a stand over a few gait periods instead of one stop step.

The thesis stops in one step, which is right for its slow walk. A fast walk that stops so falls forward
(nao-simspark in rcssserver3d at 0.42 m/s: 15 of 16 stops; docs/rcss.md), so a stop asked while walking
becomes, in the engine's own commands::

    v(t) = (1 − (t − t_stop) / ramp) · v_last      for ramp seconds   (the last command, linearly to 0)
    0                                               for on_the_spot seconds once the steps are in place
    STOP                                            the stop step, then stand

A gait file sets both in gait periods (``extra["stop_ramp"]``, ``extra["stop_on_the_spot"]``); the
RoboCup agent stops so by default (2 and 0.5 periods); a gait that names neither stops in one step.

With ``extra["stop_scaled"]`` 1 both times scale with the command the stop comes from,
s = min(1, max(|v_x|/v_x,max (or v_x,back), |v_y|/v_y,max, |ω|/ω_max)): a stop from full speed is
as above, one from a slow walk (a waypoint navigator's, already slowed near its target) is as short as
its speed, so the robot does not creep on. K1 in MuJoCo crept about 5 cm past its waypoints with the
whole ramp (docs/engine_k1.md).
"""

from __future__ import annotations

from dataclasses import dataclass

from gaitforge.engine.command import STOP, WalkCommand, WalkLimits
from gaitforge.engine.extra_keys import Number
from gaitforge.plan.params import GaitParams

#: The RoboCup agent's stop when the gait names none (gait periods): ramp, then steps on the spot.
AGENT_STOP = (2.0, 0.5)
#: The gait file's keys (``extra``): (ramp, on the spot) in gait periods, each in [0, 20].
KEYS = (
    Number("stop_ramp", "ramp", 0.0, high=20.0, what="a number of gait periods"),
    Number("stop_on_the_spot", "on_the_spot", 0.0, high=20.0, what="a number of gait periods"),
)
WHERE = "stop: extra"


def stop_settings(params: GaitParams, default: tuple[float, float] | None = None) -> tuple[float, float] | None:
    """(ramp, on the spot) in gait periods from the gait's ``extra``, else ``default``; each in [0, 20]."""
    extra = params.extra
    if "stop_ramp" not in extra and "stop_on_the_spot" not in extra:
        return default
    base = default or AGENT_STOP
    out = []
    for spec, fallback in zip(KEYS, base):
        value = spec.value(extra, WHERE, float(fallback))
        spec.check(value, WHERE)  # the caller's default is held to the same range
        out.append(value)
    return out[0], out[1]


@dataclass
class StopRamp:
    """Turns a stop asked while walking into the ramp of the module docstring (times in seconds)."""

    ramp: float
    on_the_spot: float
    scale_by: WalkLimits | None = None  # extra.stop_scaled: the times scaled by the last command's share of these

    def __post_init__(self) -> None:
        self.reset()

    def share(self) -> float:
        """s of the module docstring for the last command (1 without ``scale_by``)."""
        limits = self.scale_by
        if limits is None:
            return 1.0
        vx, vy, vyaw = self._last
        pairs = ((vx, limits.max_vx if vx >= 0 else limits.max_vx_back), (vy, limits.max_vy), (vyaw, limits.max_vyaw))
        return min(1.0, max(abs(v) / top if top > 0 else float(v != 0) for v, top in pairs))

    def reset(self) -> None:
        self._last = (0.0, 0.0, 0.0)  # the last command before the stop
        self._t_stop: float | None = None
        self._t_zero: float | None = None
        self._scale = 1.0

    def __call__(self, command: WalkCommand, t: float, walking: bool, in_place: bool) -> WalkCommand:
        """The command in effect at time ``t`` for the asked ``command``; ``in_place``: the last step's
        advance is 0."""
        if not command.stop:
            self._t_stop = self._t_zero = None
            self._last = command.as_tuple()
            return command
        if not walking:
            self._t_stop = self._t_zero = None
            return command
        if self._t_stop is None:
            self._t_stop = t
            self._scale = self.share()
        ramp = self.ramp * self._scale
        left = 1.0 - (t - self._t_stop) / ramp if ramp > 0 else 0.0
        if left > 0.0:
            return WalkCommand(*(left * v for v in self._last))
        if self._t_zero is None and in_place:
            self._t_zero = t
        if self._t_zero is None or t - self._t_zero < self.on_the_spot * self._scale:
            return WalkCommand(0.0, 0.0, 0.0)
        return STOP
