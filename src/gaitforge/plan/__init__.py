"""The planner: gait parameters → footsteps → Cartesian tracks (thesis Chapter 3).

The names are imported from their home modules on first use, so importing one module of
the planner (``gaitforge.plan.trajectory``) does not load SciPy's splines.
"""

from __future__ import annotations

from gaitforge.lazy import lazy_exports

#: Public name → the module it lives in (imported on first use).
_HOMES = {
    "Footstep": "gaitforge.plan.footsteps",
    "straight_walk": "gaitforge.plan.footsteps",
    "GaitParams": "gaitforge.plan.params",
    "default_params": "gaitforge.plan.params",
    "load_gait": "gaitforge.plan.params",
    "params_from_dict": "gaitforge.plan.params",
    "resolve_params": "gaitforge.plan.params",
    "save_gait": "gaitforge.plan.params",
    "CSV_COLUMNS": "gaitforge.plan.trajectory",
    "CartesianTrajectory": "gaitforge.plan.trajectory",
    "read_cartesian_csv": "gaitforge.plan.trajectory",
    "GaitPlan": "gaitforge.plan.walk",
    "PlanState": "gaitforge.plan.state",
    "plan_walk": "gaitforge.plan.walk",
}

__getattr__, __dir__, __all__ = lazy_exports(__name__, _HOMES, globals())
