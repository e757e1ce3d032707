"""ZMP preview control (gaitforge.plan.preview): gains, tracking, the plan's ZMP margin, continuity."""

from __future__ import annotations

import numpy as np
import pytest

import gaitforge as gf
from gaitforge.errors import GaitforgeError, GaitParamsError
from gaitforge.plan.preview import (
    PreviewController,
    PreviewGaitPlan,
    deepest_point,
    min_jerk,
    monotone_pair,
    plan_pattern,
    plan_walk_preview,
    preview_gains,
    preview_track,
)
from gaitforge.stability import judge_plan
from gaitforge.stability.objective import plan_regions
from gaitforge.stability.support import signed_margin

ROBOTS = ("nao", "nao-simspark", "nao-thesis")


@pytest.fixture(scope="module")
def plans():
    out = {}
    for name in ROBOTS:
        robot = gf.load_robot(name)
        params = gf.default_params(robot, steps=10)
        out[name] = (robot, params, plan_walk_preview(robot, params))
    return out


# -- gains ------------------------------------------------------------------------------------


def test_gains_are_cached_by_value_not_identity():
    preview_gains.cache_clear()
    a = preview_gains(0.25, 0.01)
    b = preview_gains(0.5 / 2, 0.02 / 2)  # equal values, other float objects
    assert a is b
    assert preview_gains.cache_info().hits == 1
    assert preview_gains(0.26, 0.01) is not a
    assert a.n_preview == 160  # 1.6 s at 10 ms
    with pytest.raises(ValueError):
        a.gd[0] = 1.0  # shared by the cache: read-only


def test_plans_of_one_robot_share_their_gains(plans):
    robot, params, plan = plans["nao"]
    again = PreviewGaitPlan(robot, params, iterations=0)
    assert again.gains is plan.gains


def test_gains_make_a_stable_loop_and_preview_decays():
    g = preview_gains(0.26, 0.01)
    at = np.zeros((4, 4))
    at[0, 0] = 1.0
    at[0, 1:] = g.c @ g.A
    at[1:, 1:] = g.A
    bt = np.concatenate([[g.c @ g.b], g.b])[:, None]
    closed = at - bt @ np.concatenate([[g.gi], g.gx])[None, :]
    assert np.abs(np.linalg.eigvals(closed)).max() < 1.0
    assert g.gd[0] == -g.gi
    # the far future matters little: the last preview gain is tiny against the largest
    assert abs(g.gd[-1]) < 1e-3 * np.abs(g.gd).max()


def test_bad_gain_inputs_are_one_line_errors():
    with pytest.raises(GaitParamsError, match="CoM height"):
        preview_gains(-0.2, 0.01)
    with pytest.raises(GaitParamsError, match="dt"):
        preview_gains(0.25, float("nan"))
    with pytest.raises(GaitParamsError, match="unknown pattern 'zig'"):
        plan_pattern(gf.load_robot("nao"), gf.default_params(gf.load_robot("nao")), "zig")
    with pytest.raises(GaitforgeError, match="finite"):
        preview_track(preview_gains(0.25, 0.01), np.array([0.0, np.nan]))


# -- the controller ----------------------------------------------------------------------------


def test_step_reference_is_tracked_with_zero_steady_state_error():
    g = preview_gains(0.25, 0.01)
    ref = np.where(np.arange(600) * 0.01 >= 2.0, 0.05, 0.0)
    run = preview_track(g, ref)
    assert run.zmp.shape == (601, 1)
    np.testing.assert_allclose(run.state[-1, :, 0], [0.05, 0.0, 0.0], atol=1e-6)
    # the CoM is on its way before the ZMP steps: preview
    assert run.state[190, 0, 0] > 0.005
    # and the ZMP follows the step once it has happened (within 2 mm 0.3 s after it)
    assert np.abs(run.zmp[230:, 0] - 0.05).max() < 2e-3


def test_online_controller_equals_the_offline_run():
    g = preview_gains(0.25, 0.02)
    t = np.arange(300) * 0.02
    ref = np.column_stack([0.05 * np.sin(2 * t), 0.03 * np.sign(np.sin(3 * t))])
    offline = preview_track(g, ref, np.zeros((3, 2)))
    ctrl = PreviewController(g, np.zeros((3, 2)))
    for k in range(len(t)):
        state = ctrl.step(ref[k : k + g.n_preview + 1])
        np.testing.assert_allclose(state, offline.state[k + 1], atol=1e-12)


def test_min_jerk_ends_at_rest():
    s = min_jerk(np.array([0.0, 0.5, 1.0, 2.0]))
    np.testing.assert_allclose(s, [0.0, 0.5, 1.0, 1.0])


def test_deepest_point_of_two_overlapping_squares():
    a = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]])
    b = a + [1.0, 1.0]
    point, depth = deepest_point(a, b)  # the overlap is the unit square [1, 2]²
    np.testing.assert_allclose(point, [1.5, 1.5], atol=1e-9)
    assert depth == pytest.approx(0.5)
    with pytest.raises(GaitforgeError, match="do not overlap"):
        deepest_point(a, a + [5.0, 0.0])


# -- the plan ----------------------------------------------------------------------------------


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


def test_monotone_pair_moves_forward_and_toward_the_new_foot():
    rear = np.array([[0.0, -0.1], [0.1, -0.1], [0.1, 0.0], [0.0, 0.0]])
    both = np.array([[0.0, -0.1], [0.1, -0.1], [0.1, 0.1], [0.0, 0.1]])
    front = np.array([[0.0, 0.0], [0.1, 0.0], [0.1, 0.1], [0.0, 0.1]])
    p1, p2, depth = monotone_pair((rear, both), (both, front), toward=1.0)
    assert p2[0] >= p1[0] - 1e-12 and p2[1] >= p1[1] - 1e-12
    assert depth == pytest.approx(0.05)
    with pytest.raises(GaitforgeError, match="monotone"):
        monotone_pair((rear, both), (both, front + [1.0, 0.0]), toward=1.0)


def test_monotone_handover_keeps_the_thesis_rule_at_a_smaller_margin(plans):
    robot, params, deepest = plans["nao"]
    mono = plan_walk_preview(robot, params, handover="monotone")
    a, b = judge_plan(deepest).walk, judge_plan(mono).walk
    assert b.outside_samples == 0 and 0.005 < b.min_margin < a.min_margin  # observed 9.6 against 17.9 mm
    assert b.handover_m < 0.25 * a.handover_m  # observed 0.035 against 0.285 m
    assert mono.summary()["handover"] == "monotone"
    with pytest.raises(GaitParamsError, match="handover"):
        PreviewGaitPlan(robot, params, handover="sideways")
