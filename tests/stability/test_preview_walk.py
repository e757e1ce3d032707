"""The preview-control walk judged by the multibody ZMP (gaitforge.stability.preview_walk), on the three Naos."""

import numpy as np
import pytest

import gaitforge as gf
from gaitforge.errors import GaitParamsError
from gaitforge.plan.support_region import plan_regions
from gaitforge.stability.judge import judge_plan
from gaitforge.stability.margin import signed_margin
from gaitforge.stability.preview_walk import JudgedZmp, plan_pattern, plan_walk_preview, preview_gait_plan
from gaitforge.stability.zmp import plan_zmp

ROBOTS = ("nao", "nao-simspark", "nao-thesis")


@pytest.fixture(scope="module")
def plans():
    out = {}
    for name in ROBOTS:
        robot = gf.load_robot(name)
        params = gf.default_params(robot, steps=10)
        out[name] = (robot, params, plan_walk_preview(robot, params))
    return out


def test_plans_of_one_robot_share_their_gains(plans):
    robot, params, plan = plans["nao"]
    again = preview_gait_plan(robot, params, iterations=0)
    assert again.gains is plan.gains


@pytest.mark.parametrize("name", ROBOTS)
def test_planned_zmp_stays_inside_the_support_region_in_every_sample(plans, name):
    robot, params, plan = plans[name]
    judged = judge_plan(plan)
    assert judged.walk.outside_samples == 0
    assert judged.walk.min_margin > 0.010  # observed 15.8 (nao-thesis) … 17.9 mm (nao)
    spline = judge_plan(gf.plan_walk(robot, params))
    assert spline.walk.min_margin < 0  # the thesis' splines leave it (nao-thesis: −30.3 mm over the walk)
    # the same walk: the same footsteps, so the same speed
    assert plan.footsteps == spline_footsteps(robot, params)


def spline_footsteps(robot, params):
    return gf.plan_walk(robot, params).footsteps


@pytest.mark.parametrize("name", ROBOTS)
def test_multibody_zmp_tracks_the_reference(plans, name):
    robot, params, plan = plans[name]
    assert plan.zmp_error[-1] < 5e-3  # m, the multibody ZMP against the reference
    assert plan.zmp_error[-1] < 0.5 * plan.zmp_error[0]  # the Kajita second stage helps
    # the reference itself is inside the judged regions, with its waypoints' depth
    t = plan.times()
    margin = signed_margin(plan_regions(plan, t), plan.zmp_reference(t))
    assert margin.min() > 0.015


def test_hip_track_is_c2_and_starts_and_ends_at_rest(plans):
    robot, params, plan = plans["nao"]
    track = plan.hip_track
    knots = track.xy.x[1:-1]
    for nu in range(3):
        left = track.evaluate(knots - 1e-9, nu)[:, :2]
        right = track.evaluate(knots + 1e-9, nu)[:, :2]
        scale = max(1.0, np.abs(left).max())
        assert np.abs(left - right).max() < 1e-5 * scale, nu  # continuous up to the acceleration
    # the jerk jumps at knots (it is the piecewise-constant input): a cubic, not smoother
    jerk_l = track.xy(knots - 1e-6, 3)
    jerk_r = track.xy(knots + 1e-6, 3)
    assert np.abs(jerk_l - jerk_r).max() > 1e-3
    start = [track.evaluate(np.array([0.0]), nu)[0] for nu in range(3)]
    np.testing.assert_allclose(start[0], plan.spline_hip_track.evaluate(np.array([0.0]))[0], atol=1e-12)
    np.testing.assert_allclose(start[1][:2], 0.0, atol=1e-12)
    np.testing.assert_allclose(start[2][:2], 0.0, atol=1e-12)
    end = np.array([plan.duration])
    assert np.abs(track.evaluate(end, 1)).max() < 2e-3  # m/s: at rest, between the feet
    assert abs(track.evaluate(end)[0, 1]) < 1e-3


def test_plan_behaves_like_a_gait_plan(plans):
    robot, params, plan = plans["nao"]
    traj = plan.sample()
    assert len(traj) == plan.times().size
    acc = plan.evaluate(traj.t, nu=2)
    assert acc.hip.shape == (len(traj), 3)
    np.testing.assert_allclose(acc.hip[:, 2], 0.0)
    # feet are the spline planner's
    spline = gf.plan_walk(robot, params)
    t = spline.times()
    np.testing.assert_array_equal(plan.sample(t).lankle, spline.sample(t).lankle)
    summary = plan.summary()
    assert summary["pattern"] == "preview" and summary["n_preview"] == 160


def test_plan_is_deterministic(plans):
    robot, params, plan = plans["nao-simspark"]
    again = plan_walk_preview(robot, params)
    np.testing.assert_array_equal(again.sample().hip, plan.sample().hip)
    assert again.zmp_error == plan.zmp_error


def test_monotone_handover_keeps_the_thesis_rule_at_a_smaller_margin(plans):
    robot, params, deepest = plans["nao"]
    mono = plan_walk_preview(robot, params, handover="monotone")
    a, b = judge_plan(deepest).walk, judge_plan(mono).walk
    assert b.outside_samples == 0 and 0.005 < b.min_margin < a.min_margin  # observed 9.6 against 17.9 mm
    assert b.handover_m < 0.25 * a.handover_m  # observed 0.035 against 0.285 m
    assert mono.summary()["handover"] == "monotone"
    with pytest.raises(GaitParamsError, match="handover"):
        preview_gait_plan(robot, params, handover="sideways")


def test_the_judged_zmp_is_the_plans_multibody_zmp(plans):
    robot, params, plan = plans["nao"]
    t = plan.times()[::25]
    zmp, com = JudgedZmp(robot)(plan, t)
    reference = plan_zmp(plan, t)
    np.testing.assert_array_equal(zmp, reference.zmp)
    np.testing.assert_array_equal(com, reference.com)


def test_patterns_by_name(plans):
    robot, params, plan = plans["nao-thesis"]
    spline = plan_pattern(robot, params, "spline")
    assert type(spline) is gf.plan.GaitPlan
    preview = plan_pattern(robot, params, "preview", iterations=1)
    assert preview.pattern == "preview" and preview.iterations_run <= 1
    with pytest.raises(GaitParamsError, match="unknown pattern 'zig'"):
        plan_pattern(robot, params, "zig")
    with pytest.raises(GaitParamsError, match="hip-height"):
        plan_walk_preview(robot, params.replace(hip_height=1.0))
