"""Judging a gait: the ZMP from the link masses, the support margin, and the thesis' objective J."""

from gaitforge.stability.cycle import cycle_score, cycle_times
from gaitforge.stability.cycle_evaluator import CycleEvaluator, evaluate_batch
from gaitforge.stability.judge import WalkJudgement, judge_plan, judge_trajectory
from gaitforge.stability.link_models import MultibodyModel, SevenLinkModel, link_model
from gaitforge.stability.margin import signed_margin
from gaitforge.stability.objective import ALPHA, BETA, StabilityScore, outside_intervals, score_stability
from gaitforge.stability.zmp import G, ZmpResult, centre_of_mass, plan_zmp, trajectory_zmp, zmp_from_masses

__all__ = [
    "ALPHA",
    "BETA",
    "CycleEvaluator",
    "G",
    "MultibodyModel",
    "SevenLinkModel",
    "StabilityScore",
    "WalkJudgement",
    "ZmpResult",
    "centre_of_mass",
    "cycle_score",
    "cycle_times",
    "evaluate_batch",
    "judge_plan",
    "judge_trajectory",
    "link_model",
    "outside_intervals",
    "plan_zmp",
    "score_stability",
    "signed_margin",
    "trajectory_zmp",
    "zmp_from_masses",
]
