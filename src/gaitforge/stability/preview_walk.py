"""The preview-control walk corrected by the judged multibody ZMP, and the walk patterns by name.

:class:`~gaitforge.plan.preview_plan.PreviewGaitPlan` plans the hip from a ZMP
reference and corrects it by a ZMP it is handed (Kajita et al. 2003's second
stage). Here it is handed the ZMP that judges the walk: the robot's link
model (:func:`~gaitforge.stability.link_models.link_model`, built once per
plan) with exact accelerations (:func:`~gaitforge.stability.zmp.plan_zmp`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from gaitforge.errors import GaitParamsError
from gaitforge.plan.footsteps import Footstep
from gaitforge.plan.params import GaitParams
from gaitforge.plan.preview_plan import PreviewGaitPlan
from gaitforge.plan.walk import GaitPlan, plan_walk
from gaitforge.robot.schema import Robot
from gaitforge.stability.link_models import link_model
from gaitforge.stability.zmp import plan_zmp

PATTERNS = ("spline", "preview")


class JudgedZmp:
    """The multibody (or seven-link) ZMP and CoM of a plan, as a :data:`~gaitforge.plan.preview_plan.PlanZmp`."""

    def __init__(self, robot: Robot) -> None:
        self.model = link_model(robot)

    def __call__(self, plan: GaitPlan, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """ZMP (n, 2) and CoM (n, 3) of ``plan`` at times ``t``, exact accelerations."""
        result = plan_zmp(plan, t, model=self.model)
        return result.zmp, result.com


def preview_gait_plan(
    robot: Robot, params: GaitParams, footsteps: tuple[Footstep, ...] | None = None, **options: Any
) -> PreviewGaitPlan:
    """A :class:`PreviewGaitPlan` corrected by the judged ZMP (options: the plan's keywords)."""
    return PreviewGaitPlan(robot, params, footsteps, plan_zmp=JudgedZmp(robot), **options)


def plan_walk_preview(robot: Robot, params: GaitParams, **options: Any) -> PreviewGaitPlan:
    """Plan a straight walk with the preview-control hip (options: :class:`PreviewGaitPlan`'s).

    The same checks as :func:`gaitforge.plan.plan_walk`: a hip height the straight legs reach,
    and every sample within the legs' reach (raises :class:`~gaitforge.errors.GaitParamsError`).
    """
    plan_walk(robot, params)  # the hip-height check, on the spline plan
    plan = preview_gait_plan(robot, params, **options)
    plan.sample()  # raises if any sample is out of the legs' reach
    return plan


def plan_pattern(robot: Robot, params: GaitParams, pattern: str = "spline", **options: Any) -> GaitPlan:
    """``pattern`` "spline" (the thesis' hip splines, :func:`~gaitforge.plan.plan_walk`) or "preview"."""
    if pattern == "spline":
        return plan_walk(robot, params)
    if pattern == "preview":
        return plan_walk_preview(robot, params, **options)
    raise GaitParamsError(f"unknown pattern {pattern!r} (choose from {', '.join(PATTERNS)})")
