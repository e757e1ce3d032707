"""The walks the push test plays (:mod:`gaitforge.sim.push_test`): a planned straight walk played once
(:func:`gaitforge.sim.program.program_from_plan`), the walk engine's gait for a pattern, and the judged plan
for the summary."""

from __future__ import annotations

import math
from typing import Any

from gaitforge.errors import UnknownChoiceError

PATTERNS = ("spline", "preview", "engine")


def steps_for(params: Any, duration: float) -> int:
    """Steps of a straight walk whose last heel-off comes after ``duration`` + 1 s (at least 10)."""
    half = params.period / 2
    return max(10, int(math.ceil((duration + 1.0 - params.start_time * params.period) / half)) + 1)


def walk_for(robot: Any, params: Any, pattern: str, duration: float, *, ik: str = "auto",
             handover: str = "deepest") -> Any:
    """The :class:`WalkProgram` of a ``pattern`` walk ("spline" or "preview") lasting past ``duration`` s
    (``handover``: the preview reference's double-support rule, :func:`gaitforge.plan.zmp_reference.zmp_reference`)."""
    import dataclasses  # noqa: PLC0415

    from gaitforge.sim.program import program_from_plan  # noqa: PLC0415
    from gaitforge.stability.preview_walk import plan_pattern  # noqa: PLC0415

    if pattern not in PATTERNS:
        raise UnknownChoiceError("pattern", pattern, PATTERNS)
    params = dataclasses.replace(params, steps=max(params.steps, steps_for(params, duration)))
    options = {"handover": handover} if pattern == "preview" else {}
    return program_from_plan(robot, plan_pattern(robot, params, pattern, **options), ik=ik)


def engine_params(params: Any, pattern: str) -> Any:
    """The gait ``params`` for the walk engine planning ``pattern`` ("spline" or "preview"; "engine": the
    gait file's own choice)."""
    if pattern == "engine":
        return params
    if pattern not in PATTERNS:
        raise UnknownChoiceError("pattern", pattern, PATTERNS)
    from gaitforge.plan.params import EXTRA_CHOICES  # noqa: PLC0415

    return params.replace(extra={**params.extra, "pattern": float(EXTRA_CHOICES["pattern"].index(pattern))})


def planned_walk_figures(robot: Any, params: Any, pattern: str, runner: Any) -> dict[str, Any]:
    """The judged plan of the walk the trials play: its pattern, ZMP margin and planned speed (``plan``).

    The walk engine's pattern is judged by its open-loop straight walk (the same pattern, online), from the
    joint angles it plays (:mod:`gaitforge.stability.posed_walk`)."""
    from gaitforge.stability.judge import judge_plan  # noqa: PLC0415

    if runner.walk is None:
        from gaitforge.engine.offline import judge_walk, straight_walk  # noqa: PLC0415
        from gaitforge.engine.walk import pattern_choice  # noqa: PLC0415

        params = runner.params
        walk = straight_walk(robot, params.replace(steps=steps_for(params, runner.duration)))
        judged = judge_walk(robot, walk)
        planned = pattern_choice(None, params)
        return {"pattern": pattern, "engine_pattern": planned, "min_margin_m": float(judged.walk.min_margin),
                "outside_samples": int(judged.walk.outside_samples),
                "planned_speed_mps": 2 * params.step_length / params.period, "ik": "engine"}  # fmt: skip
    plan = runner.walk.plan
    judged = judge_plan(plan)
    return {
        "pattern": pattern,
        "steps": plan.params.steps,
        "duration_s": plan.duration,
        "min_margin_m": float(judged.walk.min_margin),
        "outside_samples": int(judged.walk.outside_samples),
        "planned_speed_mps": 2 * plan.params.step_length / plan.params.period,
        "ik": runner.walk.ik_method,
        **({"preview": plan.summary()} if hasattr(plan, "summary") else {}),
    }
