"""Counting steps: a foot landing after a swing of at least min_swing_cycles, else the plan's swings."""

from __future__ import annotations

from gaitforge.rcss.perception import FRP, Perception
from gaitforge.rcss.steps import StepCounter

PRESS = FRP((0.0, 0.0, 0.0), (0.0, 0.0, 20.0))


def feet(*down: str) -> Perception:
    """SimSpark's FRP: sent only for a foot that touches."""
    return Perception(force_resistance={foot: PRESS for foot in down})


def test_without_foot_sensors_the_planned_swings_count() -> None:
    counter = StepCounter(min_swing_cycles=3)
    assert [counter.count(Perception(), planned) for planned in (False, True, False, True)] == [0, 1, 0, 1]
    assert not counter.contact_seen


def test_a_foot_landing_after_a_long_enough_swing_is_a_step() -> None:
    counter = StepCounter(min_swing_cycles=3)
    both, right = feet("lf", "rf"), feet("rf")
    cycles = [both, right, right, both, right, right, right, both]  # the left foot up 2 cycles, then 3
    assert [counter.count(p, planned_step=True) for p in cycles] == [0, 0, 0, 0, 0, 0, 0, 1]
    assert counter.contact_seen


def test_once_contact_was_seen_the_plan_no_longer_counts() -> None:
    counter = StepCounter(min_swing_cycles=1)
    counter.count(feet("lf", "rf"), planned_step=False)
    assert counter.count(Perception(), planned_step=True) == 0  # both feet in the air now, nothing landed
    assert counter.count(feet("lf", "rf"), planned_step=False) == 2  # both land in one cycle: two steps


def test_touch_sensors_count_like_foot_pressure() -> None:
    counter = StepCounter(min_swing_cycles=2)
    readings = [{"lf": True, "rf": True}, {"lf": False, "rf": True}, {"lf": False, "rf": True}, {"lf": True}]
    assert [counter.count(Perception(touch=t), planned_step=False) for t in readings] == [0, 0, 0, 1]
