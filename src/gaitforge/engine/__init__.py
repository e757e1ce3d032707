"""The walk engine: one motion core for every body (bitbots' quintic walk is the model).

request → :mod:`~gaitforge.engine.footsteps` → :mod:`~gaitforge.engine.pattern` (the thesis' splines)
or :mod:`~gaitforge.engine.preview_pattern` (ZMP preview control) → :mod:`~gaitforge.engine.stabiliser`
→ :mod:`~gaitforge.engine.leg_ik` → joint targets, each a small stage with one contract; :class:`WalkEngine` runs them.
Where a gait file asks for them: :mod:`~gaitforge.engine.stopping` (a stop ramped down),
:mod:`~gaitforge.engine.cadence` (the step's period by its advance), :mod:`~gaitforge.engine.modes` (other
pattern parameters for steps mainly sideways or backwards) and :mod:`~gaitforge.engine.retime` (the swing within the
joints' speed limit).

The names are imported from their home modules on first use, so a command that needs one
stage (the stabiliser's gains) does not load the pattern generator's SciPy splines.
"""

from __future__ import annotations

from gaitforge.lazy import lazy_exports

#: Public name → the module it lives in (imported on first use).
_HOMES = {
    "STOP": "gaitforge.engine.command",
    "CommandClamp": "gaitforge.engine.command",
    "WalkCommand": "gaitforge.engine.command",
    "WalkLimits": "gaitforge.engine.command",
    "Footstep": "gaitforge.engine.footsteps",
    "FootstepPlanner": "gaitforge.engine.footsteps",
    "Pose2": "gaitforge.engine.footsteps",
    "LegIK": "gaitforge.engine.leg_ik",
    "NaoLegIK": "gaitforge.engine.leg_ik",
    "NewtonLegIK": "gaitforge.engine.leg_ik",
    "leg_ik_for": "gaitforge.engine.leg_ik",
    "PatternFrame": "gaitforge.engine.frame",
    "PatternGenerator": "gaitforge.engine.pattern",
    "PreviewPattern": "gaitforge.engine.preview_pattern",
    "PATTERNS": "gaitforge.engine.walk",
    "NO_SENSORS": "gaitforge.engine.sensors",
    "SensorGuard": "gaitforge.engine.sensors",
    "Sensors": "gaitforge.engine.sensors",
    "DEFAULT_GAINS": "gaitforge.engine.stabiliser",
    "BalanceGains": "gaitforge.plan.feedback",
    "Stabiliser": "gaitforge.engine.stabiliser",
    "EngineReport": "gaitforge.engine.report",
    "JointTargets": "gaitforge.engine.walk",
    "WalkEngine": "gaitforge.engine.walk",
    "walk_limits": "gaitforge.engine.limits",
}

__getattr__, __dir__, __all__ = lazy_exports(__name__, _HOMES, globals())
