"""A cadence that follows the speed: slower steps when the walk is slow.

The thesis' gait has one period T. A gait tuned for speed in a server has a
short T (``nao-simspark-rcssserver3d-c1.json``: 0.395 s, five steps a
second), and that cadence does not carry a slow walk: in rcssserver3d that
gait falls twice a minute at 0.3 m/s, and its stops (which pass through
such speeds) fall one in three, while the same gait with the thesis-like
T = 0.547 s walks 0.3 m/s without a fall. So each step's period follows the
commanded forward speed, as people's do::

    f  = min(1, |v_x| / v_gait),      v_gait = 2·Ds / T   (the gait's own speed)
    T_step = T_slow + (T − T_slow)·f                      (T at the gait's speed and above)

with T_slow the gait file's ``extra["slow_period"]`` (s). The footstep's
advance is then v·T_step/2, so a slower cadence at the same speed takes
longer steps; the walk limits (m/s, and per step) hold as before. Below
the gait's speed T_step is rounded to :data:`QUANTUM` so that a ramped
command reuses a few periods' plans instead of planning a new one each step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from gaitforge.errors import GaitParamsError
from gaitforge.plan.params import GaitParams

#: The step period's rounding below the gait's speed (s).
QUANTUM = 0.002
#: The longest slow period, as a multiple of the gait's own.
MAX_SLOW_RATIO = 4.0


@dataclass(frozen=True)
class Cadence:
    """The gait cycle of a step by its commanded forward speed (see the module docstring)."""

    period: float
    slow_period: float
    speed: float

    @classmethod
    def from_params(cls, params: GaitParams) -> Cadence | None:
        """The gait's cadence, or None where its file names no ``slow_period`` (one period, the thesis')."""
        slow = params.extra.get("slow_period")
        if slow is None:
            return None
        slow = float(slow)
        period = params.period
        if not math.isfinite(slow) or not period <= slow <= MAX_SLOW_RATIO * period:
            raise GaitParamsError(
                f"extra.slow_period must lie between the period {period:g} s and {MAX_SLOW_RATIO:g} times it, "
                f"got {slow!r}"
            )
        if params.step_length <= 0:
            raise GaitParamsError(f"extra.slow_period needs a step length > 0, got {params.step_length!r}")
        return cls(period, slow, 2 * params.step_length / period)

    def period_for(self, vx: float) -> float:
        """T_step (s) for the forward command ``vx`` (m/s)."""
        fraction = min(1.0, abs(vx) / self.speed)
        if fraction >= 1.0:
            return self.period
        value = self.slow_period + (self.period - self.slow_period) * fraction
        return max(self.period, round(value / QUANTUM) * QUANTUM)
