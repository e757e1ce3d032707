"""The push test's walks (gaitforge.sim.push_walk): long enough, judged for the summary, the engine's pattern."""

from __future__ import annotations

import pytest

import gaitforge as gf
from gaitforge.engine import WalkEngine
from gaitforge.errors import GaitforgeError
from gaitforge.sim.push_test import TrialRunner
from gaitforge.sim.push_walk import engine_params, planned_walk_figures, steps_for


def test_walk_is_long_enough():
    params = gf.default_params(gf.load_robot("nao"))
    n = steps_for(params, 7.1)
    last_heel_off = params.start_time * params.period + (n - 1) * params.period / 2
    assert last_heel_off >= 8.1 and n >= 10


def test_the_planned_walk_is_judged_for_the_summary():
    robot = gf.load_robot("nao-thesis")
    params = gf.default_params(robot, steps=6)

    class Walk:
        plan = gf.plan_walk(robot, params)
        ik_method = "analytic"

    class Runner:
        walk = Walk()

    figures = planned_walk_figures(robot, params, "spline", Runner())
    assert figures["pattern"] == "spline" and figures["steps"] == 6 and figures["ik"] == "analytic"
    assert figures["min_margin_m"] < 0 < figures["outside_samples"]  # the thesis' splines leave the region
    assert figures["planned_speed_mps"] == pytest.approx(2 * params.step_length / params.period)
    assert "preview" not in figures


@pytest.mark.parametrize("pattern, planned", [("spline", "spline"), ("preview", "preview"), ("engine", "spline")])
def test_the_step_stabiliser_walks_the_engine_with_the_named_pattern(pattern, planned):
    """Stepping moves footsteps online: `--pattern spline|preview --stabiliser step` walks the engine."""
    robot = gf.load_robot("nao")
    params = gf.default_params(robot)
    runner = TrialRunner(robot, params, pattern, "step")
    assert runner.pattern == "engine" and runner.walk is None
    assert WalkEngine(robot, runner.params).pattern_name == planned
    figures = planned_walk_figures(robot, params, pattern, runner)
    assert figures["engine_pattern"] == planned and figures["ik"] == "engine"
    assert engine_params(params, "engine") is params
    with pytest.raises(GaitforgeError, match="pattern"):
        engine_params(params, "zigzag")
