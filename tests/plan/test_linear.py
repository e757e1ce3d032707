"""The TAIJI3D_1.0 reconstruction (gaitforge.plan.linear): straight lines through the spline planner's key points."""

import numpy as np
import pytest

import gaitforge as gf
from gaitforge.errors import GaitforgeError
from gaitforge.plan.linear import (
    LinearGaitPlan,
    LinearHipTrack,
    LinearSwingProfile,
    PiecewiseLinear,
    plan_for,
    plan_linear_walk,
)
from gaitforge.plan.swing import SwingProfile


@pytest.fixture(scope="module")
def thesis():
    robot = gf.load_robot("nao-thesis")
    params = gf.default_params(robot, steps=6)
    return robot, params, gf.plan_walk(robot, params), plan_linear_walk(robot, params)


def test_a_line_holds_its_ends_and_has_right_continuous_slopes():
    f = PiecewiseLinear([0.0, 1.0, 3.0], [1.0, 3.0, 2.0])
    np.testing.assert_allclose(f([-1.0, 0.0, 0.5, 1.0, 2.0, 3.0, 5.0]), [1.0, 1.0, 2.0, 3.0, 2.5, 2.0, 2.0])
    np.testing.assert_allclose(f(np.array([-1.0, 0.0, 0.99, 1.0, 2.9, 3.0]), 1), [0.0, 2.0, 2.0, -0.5, -0.5, 0.0])
    np.testing.assert_array_equal(f(np.array([0.5, 2.0]), 2), 0.0)
    with pytest.raises(ValueError, match="increasing knots"):
        PiecewiseLinear([0.0, 0.0, 1.0], [0.0, 1.0, 2.0])
    with pytest.raises(ValueError, match="periodic track needs"):
        PiecewiseLinear([0.0, 1.0], [0.0, 1.0], periodic=True)


def test_the_swing_passes_the_splines_key_poses_in_straight_lines(thesis):
    robot, params, spline, linear = thesis
    travel = 2 * params.step_length
    lin, spl = linear.profile(travel), spline.profile(travel)
    assert isinstance(lin, LinearSwingProfile) and type(spl) is SwingProfile
    timing = linear.timing
    keys = np.array([0.0, timing.toe_off, timing.apex, timing.heel_strike, timing.flat])
    for a, b in zip(lin.evaluate(keys), spl.evaluate(keys)):
        np.testing.assert_allclose(a, b, atol=1e-12)  # pitch, x and z at every key time
    x, z, _ = lin.evaluate(np.array([timing.apex]))
    assert x[0] == pytest.approx(travel / 2) and z[0] == pytest.approx(robot.foot.ankle_height + params.lift)
    mid = (timing.toe_off + timing.apex) / 2  # in the air: halfway in time is halfway in space
    xs, zs, _ = lin.evaluate(np.array([timing.toe_off, mid, timing.apex]))
    assert xs[1] == pytest.approx((xs[0] + xs[2]) / 2) and zs[1] == pytest.approx((zs[0] + zs[2]) / 2)
    assert np.abs(lin.evaluate(np.array([mid]), 2)[0]).max() == 0.0


def test_the_walk_keeps_the_spline_walk_s_footsteps_and_key_points(thesis):
    robot, params, spline, linear = thesis
    assert isinstance(linear, LinearGaitPlan) and isinstance(linear.hip_track, LinearHipTrack)
    assert linear.footsteps == spline.footsteps and linear.duration == pytest.approx(spline.duration)
    knots = linear.track_knots()
    for foot, ankle in (("L", "lankle"), ("R", "rankle")):
        at = knots[foot]
        np.testing.assert_allclose(getattr(linear.sample(at), ankle), getattr(spline.sample(at), ankle), atol=1e-9)
    t = linear.times()
    acc = linear.evaluate(t[1:-1] + 1e-4, nu=2).hip  # between knots the hip does not accelerate
    assert np.abs(acc).max() == 0.0
    assert np.abs(linear.sample(t).hip[:, 1] - spline.sample(t).hip[:, 1]).max() > 1e-3  # lines, not splines


def test_plan_for_picks_the_planner(thesis):
    robot, params, _, _ = thesis
    assert type(plan_for(robot, params, "spline")) is gf.plan.GaitPlan
    assert isinstance(plan_for(robot, params, "linear"), LinearGaitPlan)
    with pytest.raises(GaitforgeError, match="unknown planner 'cubic'"):
        plan_for(robot, params, "cubic")
