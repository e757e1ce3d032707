"""A cadence that follows the speed: slower steps when the walk is slow.

The thesis' gait has one period T. A gait tuned for speed in a server has a
short T (``nao-simspark-rcssserver3d-c1.json``: 0.395 s, five steps a
second), and that cadence does not carry a slow walk: in rcssserver3d that
gait falls twice a minute at 0.3 m/s, and its stops (which pass through
such speeds) fall one in three, while the same gait with the thesis-like
T = 0.547 s walks 0.3 m/s without a fall. So each step's period follows the
step's forward advance, as people's cadence follows their speed::

    f  = min(1, |a_x| / Ds),          a_x = the step's forward advance at the gait's T
    T_step = T_slow + (T − T_slow)·f                      (T at the gait's speed and above)

with T_slow the gait file's ``extra["slow_period"]`` (s) and a_x what the
footstep planner would give the step at the gait's own period: v_x·T/2
within the limits, so a walk's first steps and its slowing steps, short
because the advance may change only so much a step, are slow too. The
footstep's advance is then v·T_step/2 (within the same limits), so a slower
cadence at the same speed takes longer steps. Below a full step, T_step is
rounded to :data:`QUANTUM`, so that a ramped command reuses a few periods'
plans instead of planning a new one each step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from gaitforge.engine.extra_keys import Number
from gaitforge.errors import GaitParamsError
from gaitforge.plan.params import GaitParams

#: The step period's rounding below a full step (s).
QUANTUM = 0.002
#: The longest slow period, as a multiple of the gait's own.
MAX_SLOW_RATIO = 4.0
#: The gait file's key (``extra``), a number; its range is the gait's period's (:meth:`Cadence.from_params`).
KEYS = (Number("slow_period", "slow_period"),)


@dataclass(frozen=True)
class Cadence:
    """The gait cycle of a step by its forward advance (see the module docstring)."""

    period: float
    slow_period: float

    @classmethod
    def from_params(cls, params: GaitParams) -> Cadence | None:
        """The gait's cadence, or None where its file names no ``slow_period`` (one period, the thesis')."""
        slow = KEYS[0].read(params.extra, "cadence: extra")
        if slow is None:
            return None
        period = params.period
        if not math.isfinite(slow) or not period <= slow <= MAX_SLOW_RATIO * period:
            raise GaitParamsError(
                f"extra.slow_period must lie between the period {period:g} s and {MAX_SLOW_RATIO:g} times it, "
                f"got {slow!r}"
            )
        if params.step_length <= 0:
            raise GaitParamsError(f"extra.slow_period needs a step length > 0, got {params.step_length!r}")
        return cls(period, slow)

    def period_for(self, advance: float, step_length: float) -> float:
        """T_step (s) for a step whose forward advance would be ``advance`` (m) at the gait's own period, with
        the gait's step ``step_length`` (its advance at full speed): f = |advance| / Ds."""
        fraction = min(1.0, abs(advance) / step_length)
        if fraction >= 1.0:
            return self.period
        value = self.slow_period + (self.period - self.slow_period) * fraction
        return max(self.period, round(value / QUANTUM) * QUANTUM)
