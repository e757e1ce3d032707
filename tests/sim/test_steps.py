"""Touch-downs from contact flags: steps, bounces and resets."""

from __future__ import annotations

import numpy as np

from gaitforge.sim.steps import CONTACT_FRACTION, MIN_AIR, StepCounter, count_touchdowns


def test_steps_are_counted_on_a_scripted_contact_sequence():
    both, left, right, air = (1, 1), (1, 0), (0, 1), (0, 0)
    script = ([both] * 5 + [left] * 10 + [both] * 3 + [right] * 10 + [both] * 2 + [left] * 1 + [both] + [air] * 3
              + [both])
    events = count_touchdowns(np.array(script, dtype=bool), min_air_ticks=2)
    # right lands at 15, left at 28; the one-tick lift at 30 is a bounce; both land at 35 after a flight.
    assert events == [(15, 1), (28, 0), (35, 0), (35, 1)]
    counter = StepCounter(2)
    counter.reset(True, False)
    assert counter.update(False, False) == [] and counter.update(True, True) == [1]




def test_a_flight_shorter_than_the_minimum_is_a_bounce_and_idle_means_nothing_changes():
    counter = StepCounter(3)
    assert counter.idle(True, True)  # both feet down, as they start
    assert counter.update(True, False) == [] and not counter.idle(True, False)
    assert counter.update(True, False) == [] and counter.update(True, True) == []  # 2 ticks up: a bounce
    for _ in range(3):
        counter.update(True, False)
    assert counter.update(True, True) == [1]  # 3 ticks up: a step
    assert StepCounter(0).min_air == 1  # at least one tick off the ground


def test_the_thresholds_are_documented_fractions():
    assert 0 < CONTACT_FRACTION < 0.2 and 0 < MIN_AIR < 0.4  # a swing lasts 0.4 T, T ≥ 1 s for the presets
    assert count_touchdowns(np.ones((20, 2), dtype=bool)) == []  # standing: no steps
