"""Steps: touch-downs counted from the soles' contact with the floor.

Once per control tick the simulator sums the normal force of each sole's
floor contacts; a foot is *down* while that force is above
:data:`CONTACT_FRACTION` of the robot's weight. A foot touches down when it
is down after at least :data:`MIN_AIR` s off the ground
(:class:`StepCounter`); shorter flights are bounces, not steps.
"""

from __future__ import annotations

import numpy as np

CONTACT_FRACTION = 0.05  # of the robot's weight: a foot touches the ground above this normal force
MIN_AIR = 0.1  # s off the ground before a new contact counts as a touch-down (a swing lasts 0.4 T)




class StepCounter:
    """Touch-downs from per-foot contact flags given once per control tick.

    A foot touches down when it is in contact after at least ``min_air_ticks``
    ticks without. :meth:`reset` sets the feet's state without counting (after
    the robot is put down).
    """

    def __init__(self, min_air_ticks: int = 2) -> None:
        self.min_air = max(1, int(min_air_ticks))
        self.air = [0, 0]
        self.down = [True, True]

    def reset(self, left: bool = True, right: bool = True) -> None:
        self.down = [bool(left), bool(right)]
        self.air = [0 if left else self.min_air, 0 if right else self.min_air]

    def idle(self, left: bool, right: bool) -> bool:
        """True when :meth:`update` would change nothing: both feet down, as before (the loop's shortcut)."""
        return left and right and self.down[0] and self.down[1]

    def update(self, left: bool, right: bool) -> list[int]:
        """Feet (0 left, 1 right) that touch down at this tick."""
        events = []
        for k, now in enumerate((left, right)):
            if now:
                if not self.down[k] and self.air[k] >= self.min_air:
                    events.append(k)  # (a shorter flight is a bounce, not a step)
                self.down[k] = True
                self.air[k] = 0
            else:
                self.down[k] = False
                self.air[k] += 1
        return events


def count_touchdowns(contacts: np.ndarray, min_air_ticks: int = 2) -> list[tuple[int, int]]:
    """(tick, foot) of every touch-down in a contact sequence (n, 2) of booleans, feet down at the start."""
    counter = StepCounter(min_air_ticks)
    out = []
    for i, (left, right) in enumerate(np.asarray(contacts, dtype=bool)):
        out.extend((i, k) for k in counter.update(bool(left), bool(right)))
    return out
