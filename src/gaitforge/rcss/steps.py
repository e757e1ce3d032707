"""Counting steps: from foot contact where the server reports it, else from the program's planned swings.

A step is a foot landing (SimSpark's ``FRP`` ``lf``/``rf`` present, or a
``TCH`` of that name that reads 1) after at least ``min_swing_cycles`` cycles
in the air. Once any contact has been seen the counter uses contact only;
before that (K1 has no foot sensors) every planned swing that ends is a step.
"""

from __future__ import annotations

from gaitforge.rcss.perception import Perception

FEET = ("lf", "rf")


class StepCounter:
    """Steps per cycle for :class:`~gaitforge.rcss.agent.Agent`; :attr:`contact_seen` says which source counts."""

    def __init__(self, min_swing_cycles: int) -> None:
        self.min_swing_cycles = min_swing_cycles
        self.contact_seen = False
        self._air = dict.fromkeys(FEET, 0)

    def count(self, p: Perception, planned_step: bool) -> int:
        """The steps completed in this cycle (0, 1, or 2 when both feet land) given ``p`` and the plan."""
        feet = p.force_resistance
        touch = p.touch
        if feet or touch:
            self.contact_seen = True
        if not self.contact_seen:
            return 1 if planned_step else 0
        steps = 0
        for foot in FEET:
            if foot in feet or bool(touch.get(foot)):
                if self._air[foot] >= self.min_swing_cycles:
                    steps += 1
                self._air[foot] = 0
            else:
                self._air[foot] += 1
        return steps
