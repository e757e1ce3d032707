"""One MuJoCo :class:`~gaitforge.sim.runner.Simulator` per process and robot, built on first use.

Building a simulator compiles the robot's model (tens of ms); a worker of an
evaluation backend plays thousands of roll-outs of the same robot, so it keeps
one per key (a hash of the robot and its servo options) for its lifetime.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from gaitforge.robot.schema import Robot
from gaitforge.sim.runner import Simulator

__all__ = ["simulator_for"]

#: Simulators per process, keyed by robot and servo options (built once per worker).
_SIMULATORS: dict[str, Any] = {}


def simulator_for(key: str, robot: Robot, options: Mapping[str, Any]) -> Simulator:
    """The process's :class:`~gaitforge.sim.runner.Simulator` for ``key`` (robot and servo options), built once."""
    sim = _SIMULATORS.get(key)
    if sim is None:
        sim = _SIMULATORS[key] = Simulator(robot, **dict(options))
    return sim


