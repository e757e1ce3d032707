"""The engine's fast paths (plain floats, cached systems, PPoly without its checks) against the slow originals."""

import dataclasses
import math

import numpy as np
import pytest
from scipy.interpolate import PPoly

import gaitforge as gf
from gaitforge.engine import DEFAULT_GAINS, walk_limits
from gaitforge.engine.command import CommandClamp, WalkCommand, WalkLimits
from gaitforge.engine.fastspline import Cubic, c2_spline
from gaitforge.engine.footsteps import Footstep, Pose2, corner_list, sole_corners, sole_gap
from gaitforge.engine.hip_track import HipSegment, periodic_end_state
from gaitforge.engine.leg_ik import _NewtonLegs, _targets
from gaitforge.engine.navigate import RandomCommands
from gaitforge.engine.pattern import PatternGenerator
from gaitforge.engine.swing import FastSwingProfile, FootSwing
from gaitforge.engine.walk import WalkEngine
from gaitforge.errors import GaitParamsError
from gaitforge.kinematics.ik_newton import newton_leg_ik
from gaitforge.plan.swing import SwingProfile, SwingTiming


def test_cubic_evaluates_exactly_as_ppoly_does():
    rng = np.random.default_rng(3)
    for knots in (2, 3, 5):
        t = np.cumsum(np.r_[0.0, rng.uniform(0.05, 0.5, knots - 1)])
        fast = c2_spline(t, rng.normal(size=knots), tuple(rng.normal(size=2)), tuple(rng.normal(size=2)))
        assert isinstance(fast, Cubic) and isinstance(fast, PPoly)
        slow = PPoly(fast.c, fast.x)
        samples = np.r_[np.linspace(t[0] - 0.2, t[-1] + 0.2, 41), fast.x]  # outside, inside, on the breakpoints
        for nu in range(5):
            np.testing.assert_array_equal(fast(samples, nu), slow(samples, nu))
        for x in samples.tolist():
            assert fast.state(x) == tuple(float(slow(x, nu)) for nu in range(3))
        assert np.ndim(fast(0.1)) == 0 and float(fast(0.1)) == float(slow(0.1))


def test_hip_segment_state_is_its_evaluation():
    rng = np.random.default_rng(4)
    x = c2_spline([0.0, 0.1, 0.5], rng.normal(size=3) * 0.02, (0.1, 0.2), (0.5, -1.0))
    y = c2_spline([0.0, 0.1, 0.3, 0.5], rng.normal(size=4) * 0.02, (0.0, 0.1), (0.2, 0.3))
    yaw = c2_spline([0.0, 0.5], [0.0, 0.1], (0.0, 0.0), (0.0, 0.0))
    seg = HipSegment(2.0, 0.5, Pose2(0.3, -0.1, 0.7), x, y, yaw)
    for t in (1.9, 2.0, 2.13, 2.5, 2.6):
        got = seg.state(t)
        for nu in range(3):
            want = seg.evaluate(np.array([t]), nu)
            assert [got[axis][nu] for axis in range(3)] == [float(v[0]) for v in want]


@pytest.mark.parametrize("travel", [-0.04, 0.0, 0.02, 0.08])
def test_fast_swing_profile_is_the_planner_s(travel):
    foot = gf.load_robot("nao").leg_geometry().foot
    timing = SwingTiming.from_fractions(1.08, (0.1, 0.3, 0.5, 0.6))
    fast = FastSwingProfile(foot, timing, travel, 0.02, 0.1, 0.15)
    slow = SwingProfile(foot, timing, travel, 0.02, 0.1, 0.15, c2=True)
    tau = np.linspace(-0.05, 0.7, 301)
    for nu in range(3):
        for a, b in zip(fast.evaluate(tau, nu), slow.evaluate(tau, nu)):
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(fast.contact(tau), slow.contact(tau))
    for a, b in zip(fast.evaluate(tau), SwingProfile.evaluate(fast, tau)):  # its own evaluation, to the bit
        np.testing.assert_array_equal(a, b)
    with pytest.raises(ValueError, match="C²"):
        FastSwingProfile(foot, timing, travel, 0.02, 0.1, 0.15, c2=False)


def _numpy_gap(a: np.ndarray, b: np.ndarray) -> float:
    best = -math.inf
    for poly in (a, b):
        for i in range(4):
            edge = poly[(i + 1) % 4] - poly[i]
            axis = np.array([-edge[1], edge[0]]) / math.hypot(*edge)
            pa, pb = a @ axis, b @ axis
            best = max(best, pb.min() - pa.max(), pa.min() - pb.max())
    return float(best)


def test_float_sole_gap_and_corners_equal_the_numpy_ones():
    foot = gf.load_robot("nao").leg_geometry().foot
    rng = np.random.default_rng(5)
    support = Pose2(0.0, 0.05, 0.0)
    for _ in range(200):
        pose = Pose2(*rng.uniform(-0.12, 0.12, 2), float(rng.uniform(-1.0, 1.0)))
        a, b = sole_corners(foot, support, "L"), sole_corners(foot, pose, "R")
        np.testing.assert_allclose(np.array(corner_list(foot, pose, "R")), b, rtol=0, atol=1e-15)
        want = _numpy_gap(a, b)
        assert sole_gap(a, b) == pytest.approx(want, abs=1e-15)
        assert sole_gap(corner_list(foot, support, "L"), corner_list(foot, pose, "R")) == pytest.approx(want, abs=1e-15)


def test_a_repeated_command_is_clamped_and_counted_every_time_but_reported_once():
    limits = WalkLimits.for_gait(0.04, 1.0, 0.1)
    clamp = CommandClamp(limits)
    fast = WalkCommand(10.0, 0.0, 0.0)
    outs = [clamp(fast) for _ in range(3)]
    assert outs[0] == outs[2] == WalkCommand(limits.max_vx, 0.0, 0.0)
    assert clamp.clamped == 3 and len(clamp.reports) == 1
    assert clamp(WalkCommand(0.01, 0.0, 0.0)) == WalkCommand(0.01, 0.0, 0.0) and clamp.clamped == 3


def test_the_engine_s_two_leg_newton_batch_is_kinematics_newton_leg_by_leg():
    """Both legs in one batch iterate until both converge, so a leg may take one step more than alone, and the
    engine's last step is unchecked (``LAST_STEP_BELOW``): the same angles to within 1e-8 rad, not to the bit."""
    robot = gf.load_robot("K1")
    engine = WalkEngine(robot, gf.default_params(robot))
    frame = engine.pattern.evaluate(np.linspace(0.0, 0.3, 7))
    root, root_rot, lankle, lrot, rankle, rrot = _targets(robot, frame, engine.ik)
    legs = _NewtonLegs(robot)
    for initial in (None, [np.full((7, 6), 0.05)] * 2):
        got = legs.solve(np.stack([lankle, rankle]), np.stack([lrot, rrot]), root, root_rot, frame.t, initial)
        for k, (side, ankle, rot) in enumerate((("left", lankle, lrot), ("right", rankle, rrot))):
            start = None if initial is None else initial[k]
            want = newton_leg_ik(robot, side, ankle, rot, root, root_rot, times=frame.t, initial=start)
            np.testing.assert_allclose(got[k], want, rtol=0, atol=1e-8)


def test_the_two_leg_newton_batch_names_the_leg_and_time_it_fails_at():
    robot = gf.load_robot("K1")
    legs = _NewtonLegs(robot)
    n = 3
    ankles = np.zeros((2, n, 3))
    ankles[1, 2] = [0.0, -0.1, -1.0]  # a metre below the hip
    rots = np.tile(np.eye(3), (2, n, 1, 1))
    ankles[0, :] = ankles[1, 0] = [0.0, 0.1, -0.45]
    ankles[1, 1] = [0.0, -0.1, -0.45]
    with pytest.raises(GaitParamsError, match=r"right leg's IK did not converge at t = 0\.400 s"):
        legs.solve(ankles, rots, np.zeros((n, 3)), np.tile(np.eye(3), (n, 1, 1)), np.array([0.0, 0.2, 0.4]), None)


def test_the_linear_periodic_end_state_is_the_spline_s():
    robot = gf.load_robot("nao")
    params = gf.default_params(robot)
    gen = PatternGenerator(params, robot.leg_geometry().foot, 0.1)
    for advance in (-0.03, 0.0, 0.02, 0.045):
        for sign in (1.0, -1.0):
            got, want = gen._periodic_end_linear(advance, sign), periodic_end_state(params, advance, 0.1, sign)
            np.testing.assert_allclose(np.array(got), np.array(want), rtol=0, atol=1e-12)


def test_the_sideways_bound_skips_only_swings_the_full_clearance_test_passes(monkeypatch):
    """The sideways bound (the exact one and the quick one of a plain swing, without world coordinates)
    skips the full 13-sole test only where that test would pass; the quick one never disagrees with the
    exact one and decides most turning steps."""
    robot = gf.load_robot("nao")
    params = gf.default_params(robot)
    engine = WalkEngine(robot, params, gains=DEFAULT_GAINS)
    bound, quick = PatternGenerator._apart_sideways, PatternGenerator._clearly_apart
    checked, quick_checked = [], []

    def full_test_passes(self, ankle, yaw, step, need):
        support = sole_corners(self.foot, step.support, "R" if step.foot == "L" else "L")
        gaps = [sole_gap(support, sole_corners(self.foot, Pose2(a[0], a[1], w), step.foot)) for a, w in zip(ankle, yaw)]
        return min(gaps) >= need

    def checking(self, ankle, yaw, step, corners, need):
        apart = bound(self, ankle, yaw, step, corners, need)
        assert not apart or full_test_passes(self, ankle, yaw, step, need)
        checked.append(apart)
        return apart

    def quick_checking(self, swing, tau, step, corners, need):
        apart = quick(self, swing, tau, step, corners, need)
        ankle, yaw = swing.plan_view(tau)
        assert not apart or bound(self, ankle, yaw, step, corners, need)
        quick_checked.append(apart)
        return apart

    monkeypatch.setattr(PatternGenerator, "_apart_sideways", checking)
    monkeypatch.setattr(PatternGenerator, "_clearly_apart", quick_checking)
    source = RandomCommands(walk_limits(robot, params), seed=3, every=1.0)
    for k in range(1500):
        engine.step(0.02, source(k * 0.02, None))
    assert sum(quick_checked) > 20 and not all(quick_checked)  # it skipped many turning steps' tests, not all
    assert checked and not all(checked)  # the exact bound and the full test still decide the close ones


def test_the_swing_bound_is_below_the_sideways_projection_all_along():
    """_swing_bound (plain floats, over the whole swing) is at most the sampled quick projection's least value
    at any sample of turning swings (up to 3 rad: a corner's least value then falls inside the turn, which the
    chord alone would miss), either foot, with lateral moves both ways; and it is not loose by much."""
    robot = gf.load_robot("nao")
    params = gf.default_params(robot)
    gen = PatternGenerator(params, robot.leg_geometry().foot, 0.1)
    rng = np.random.default_rng(7)
    profile = gen.profile(0.05)
    gaps = []
    for _ in range(200):
        foot = "L" if rng.random() < 0.5 else "R"
        side = 1.0 if foot == "L" else -1.0
        support = Pose2(*rng.normal(size=2), rng.uniform(-3, 3))
        start = support.compose(Pose2(-0.04, side * 0.1 + rng.normal(scale=0.01), rng.uniform(-1.5, 1.5)))
        end = support.compose(Pose2(0.05, side * 0.1 + rng.normal(scale=0.02), rng.uniform(-1.5, 1.5)))
        step = Footstep(foot, start, end, support, (0.05, 0.0, 0.0), (0.05, 0.0, 0.0))
        swing = FootSwing(step, 0.0, profile)
        bound = gen._swing_bound(swing, foot, side)
        tau = np.linspace(-0.1, 0.8, 400)
        blend = swing.blend(tau)
        phi = swing.yaw0 + (swing.yaw1 - swing.yaw0) * blend
        xs, ys = gen._sole_corners(foot)
        along = side * (xs * np.sin(phi)[:, None] + ys * np.cos(phi)[:, None] + (swing.lateral * blend)[:, None])
        assert bound <= along.min() + 1e-15
        gaps.append(along.min() - bound)
    assert np.median(gaps) < 0.03  # m, for turns of up to 3 rad


def test_the_engine_takes_a_repeated_command_from_the_clamp_and_counts_each_clamped_one():
    robot = gf.load_robot("nao")
    params = gf.default_params(robot)
    engine = WalkEngine(robot, params)
    fast, slow = WalkCommand(10.0, 0.0, 0.0), WalkCommand(0.01, 0.0, 0.0)
    for command, want in ((slow, 0), (slow, 0), (fast, 1), (fast, 2), (fast, 3), (slow, 3), (slow, 3)):
        engine.step(0.01, command)
        assert engine.report.clamped_commands == want and len(engine.report.clamp_reports) == min(1, want)
    assert engine.command is engine.clamp(slow) and engine.command == slow
    engine.reset()
    engine.step(0.01, slow)
    assert engine.command == slow  # a reset's standing command is replaced by the repeated one


def test_walk_limits_are_kept_per_robot_and_gait():
    robot = gf.load_robot("nao")
    params = gf.default_params(robot)
    assert walk_limits(robot, params) is walk_limits(robot, params)
    other = gf.load_robot("nao")
    assert walk_limits(other, params) == walk_limits(robot, params)
    custom = dataclasses.replace(params, extra={**params.extra, "limit_max_vx": 0.05})
    assert walk_limits(robot, custom).max_vx == 0.05 and walk_limits(robot, params).max_vx != 0.05
    params.extra["limit_max_vx"] = 0.04  # an edited extra is another gait
    try:
        assert walk_limits(robot, params).max_vx == 0.04
    finally:
        del params.extra["limit_max_vx"]
