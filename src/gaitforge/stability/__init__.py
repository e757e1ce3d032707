"""Judging a gait: the ZMP from the link masses, the support margin, the thesis' objective J, and the
pendulum's capture bound.

The names below are imported from their home modules on first use, so a command that needs one
constant (``zmp --help``: the acceleration modes) does not load SciPy and shapely.
"""

from __future__ import annotations

from gaitforge.lazy import lazy_exports

#: Public name → the module it lives in (imported on first use).
_HOMES = {
    "CaptureBound": "gaitforge.stability.capturability",
    "capture_bound": "gaitforge.stability.capturability",
    "cycle_score": "gaitforge.stability.cycle",
    "cycle_times": "gaitforge.stability.cycle",
    "CycleEvaluator": "gaitforge.stability.cycle_evaluator",
    "evaluate_batch": "gaitforge.stability.cycle_evaluator",
    "WalkJudgement": "gaitforge.stability.judge",
    "judge_plan": "gaitforge.stability.judge",
    "judge_trajectory": "gaitforge.stability.judge",
    "MultibodyModel": "gaitforge.stability.link_models",
    "SevenLinkModel": "gaitforge.stability.link_models",
    "link_model": "gaitforge.stability.link_models",
    "signed_margin": "gaitforge.stability.margin",
    "ALPHA": "gaitforge.stability.objective",
    "BETA": "gaitforge.stability.objective",
    "StabilityScore": "gaitforge.stability.objective",
    "outside_intervals": "gaitforge.stability.objective",
    "score_stability": "gaitforge.stability.objective",
    "G": "gaitforge.stability.zmp",
    "ZmpResult": "gaitforge.stability.zmp",
    "centre_of_mass": "gaitforge.stability.zmp",
    "plan_zmp": "gaitforge.stability.zmp",
    "trajectory_zmp": "gaitforge.stability.zmp",
    "zmp_from_masses": "gaitforge.stability.zmp",
}

__getattr__, __dir__, __all__ = lazy_exports(__name__, _HOMES, globals())
