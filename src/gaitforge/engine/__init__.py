"""The walk engine: one motion core for every body (bitbots' quintic walk is the model).

request → :mod:`~gaitforge.engine.footsteps` → :mod:`~gaitforge.engine.pattern`
→ :mod:`~gaitforge.engine.stabiliser` → :mod:`~gaitforge.engine.leg_ik` → joint targets,
each a small stage with one contract; :class:`WalkEngine` runs them.
"""

from gaitforge.engine.command import STOP, CommandClamp, WalkCommand, WalkLimits
from gaitforge.engine.footsteps import Footstep, FootstepPlanner, Pose2
from gaitforge.engine.leg_ik import LegIK, NaoLegIK, NewtonLegIK, leg_ik_for
from gaitforge.engine.pattern import PatternFrame, PatternGenerator
from gaitforge.engine.sensors import NO_SENSORS, SensorGuard, Sensors
from gaitforge.engine.stabiliser import DEFAULT_GAINS, BalanceGains, Stabiliser
from gaitforge.engine.walk import EngineReport, JointTargets, WalkEngine, walk_limits

__all__ = [
    "STOP", "CommandClamp", "WalkCommand", "WalkLimits", "Footstep", "FootstepPlanner", "Pose2",
    "LegIK", "NaoLegIK", "NewtonLegIK", "leg_ik_for", "PatternFrame", "PatternGenerator",
    "NO_SENSORS", "SensorGuard", "Sensors", "DEFAULT_GAINS", "BalanceGains", "Stabiliser",
    "EngineReport", "JointTargets", "WalkEngine", "walk_limits",
]  # fmt: skip
