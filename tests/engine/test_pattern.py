"""The pattern generator (engine/pattern.py): C² joins under changing commands, start and stop to standing."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitforge.engine import STOP, WalkCommand, WalkEngine, walk_limits
from gaitforge.engine.footsteps import FootstepPlanner, Pose2
from gaitforge.engine.pattern import HipSegment, PatternFrame, PatternGenerator
from gaitforge.errors import GaitforgeError
from gaitforge.plan import default_params
from gaitforge.robot import load_robot

DT = 0.02


def _schedule(limits):
    """A command sequence that changes every 1.3 s (not on a step boundary): forward, turn, side, back, mixed."""
    plan = [
        WalkCommand(0.5 * limits.max_vx, 0.0, 0.0),
        WalkCommand(limits.max_vx, 0.0, 0.5 * limits.max_vyaw),
        WalkCommand(0.0, limits.max_vy, 0.0),
        WalkCommand(-limits.max_vx_back, 0.0, -limits.max_vyaw),
        WalkCommand(0.3 * limits.max_vx, -limits.max_vy, limits.max_vyaw),
        STOP,
        WalkCommand(0.0, 0.0, limits.max_vyaw),
        STOP,
    ]
    return lambda t: plan[min(int(t // 1.3), len(plan) - 1)]


def _run_recording_segments(name: str, duration: float = 14.0):
    """Step an engine under the changing schedule; keep each hip segment it plans (and the rest ones)."""
    robot = load_robot(name)
    engine = WalkEngine(robot, default_params(robot))
    schedule = _schedule(engine.limits)
    segments: list[HipSegment] = [engine.pattern.segment]
    frames = []
    for k in range(int(round(duration / DT))):
        engine.step(DT, schedule(k * DT))
        frames.append(engine.frame)
        if engine.pattern.segment is not segments[-1]:
            segments.append(engine.pattern.segment)
    return engine, segments, frames


@pytest.fixture(scope="module", params=["nao", "K1"])
def recorded(request):
    return _run_recording_segments(request.param)


def test_hip_is_c2_at_every_step_join(recorded):
    engine, segments, _ = recorded
    assert engine.report.steps >= 10  # the schedule walked: many joins to check
    joins = 0
    for before, after in zip(segments, segments[1:]):
        t = after.t0
        if math.isfinite(before.t1):
            # The next step starts where the last one ends; only after a stop may the walk restart later
            # (from rest: the stop segment, evaluated past its end, is its end state).
            assert before.t1 <= t + 1e-9
            if before.t1 < t - 1e-9:
                end = np.array([before.t1])
                assert [float(v[0]) for v in before.evaluate(end, 1)] == pytest.approx([0.0] * 3, abs=1e-12)
            else:
                assert before.t1 == pytest.approx(t, abs=1e-9)
        at = np.array([t])
        for nu, tol in ((0, 1e-9), (1, 1e-8), (2, 1e-6)):
            # x and y: the segment's yaw track is unused (the trunk's heading bisects the feet's, below)
            left = [float(v[0]) for v in before.evaluate(at, nu)[:2]]
            right = [float(v[0]) for v in after.evaluate(at, nu)[:2]]
            assert left == pytest.approx(right, abs=tol), (t, nu, left, right)
        joins += 1
    assert joins == len(segments) - 1 >= 10


def _played(gen, times: np.ndarray) -> np.ndarray:
    """The pattern as played (trunk heading, both ankles, the feet's yaw and pitch) at ``times``, (n, 11)."""
    f = gen.evaluate(times)
    return np.column_stack([f.hip[:, :2], f.hip_yaw, f.lankle, f.rankle, f.lyaw, f.ryaw])


@pytest.mark.parametrize("name", ["nao", "K1"])
def test_played_pattern_is_c2_at_every_step_join(name):
    """Across each re-plan, the trunk's heading (the feet's bisector) and the ankles keep their position,
    rate and acceleration: one-sided differences just before (old plan) and after (new plan) agree."""
    robot = load_robot(name)
    engine = WalkEngine(robot, default_params(robot))
    schedule = _schedule(engine.limits)
    h = 1e-4
    joins = 0
    for k in range(int(round(12.0 / DT))):
        seg = engine.pattern.segment
        crossing = engine.walking and not engine.stopping and engine.time >= seg.t1 - 1e-9
        if crossing:
            t1 = seg.t1
            before = _played(engine.pattern, t1 - h * np.arange(3))  # t1, t1-h, t1-2h
        engine.step(DT, schedule(k * DT))
        if crossing and engine.pattern.segment is not seg and engine.pattern.segment.t0 == pytest.approx(t1):
            after = _played(engine.pattern, t1 + h * np.arange(3))  # t1, t1+h, t1+2h
            assert after[0] == pytest.approx(before[0], abs=1e-9), t1
            v_before, v_after = (before[0] - before[1]) / h, (after[1] - after[0]) / h
            assert v_after == pytest.approx(v_before, abs=5e-3), t1
            a_before = (before[0] - 2 * before[1] + before[2]) / h**2
            a_after = (after[2] - 2 * after[1] + after[0]) / h**2
            assert a_after == pytest.approx(a_before, abs=0.1), (t1, a_before - a_after)
            joins += 1
    assert joins >= 8


def test_sampled_pattern_has_no_jumps(recorded):
    """Between samples the hip and the feet move by at most what their speed allows: no step changes abruptly."""
    engine, _, frames = recorded
    f = PatternFrame.concat(frames)
    assert np.all(np.diff(f.t) == pytest.approx(DT))
    top = 3 * max(engine.limits.max_vx, engine.limits.max_vy) * DT  # the hip's sway and the swing's peak included
    for track in (f.hip, f.lankle, f.rankle):
        assert np.abs(np.diff(track[:, :2], axis=0)).max() < 10 * top
    for yaw in (f.hip_yaw, f.lyaw, f.ryaw):
        assert np.abs(np.diff(yaw)).max() < 2 * engine.limits.max_vyaw * DT * 5


def test_a_command_mid_step_changes_nothing_until_the_boundary():
    robot = load_robot("nao")
    engine = WalkEngine(robot, default_params(robot))
    go = WalkCommand(0.1, 0.0, 0.0)
    for _ in range(60):
        engine.step(DT, go)
    segment = engine.pattern.segment
    assert engine.time < segment.t1 - DT  # mid-step
    t_now = engine.time
    engine.step(DT, WalkCommand(-0.1, 0.04, -0.3))
    assert engine.pattern.segment is segment
    assert engine.frame.t[0] == pytest.approx(t_now)


@pytest.mark.parametrize("name", ["nao", "nao-simspark", "K1"])
@pytest.mark.parametrize("command", [(1.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.0, -1.0, 0.0), (-1.0, 0.5, -0.5)])
def test_stop_brings_the_feet_together_and_the_hip_to_rest_between_them(name, command):
    robot = load_robot(name)
    engine = WalkEngine(robot, default_params(robot))
    lim = engine.limits
    c = WalkCommand(command[0] * (lim.max_vx if command[0] > 0 else lim.max_vx_back), command[1] * lim.max_vy,
                    command[2] * lim.max_vyaw)  # fmt: skip
    k = 0
    while engine.time < 4.0:
        engine.step(DT, c)
        k += 1
    assert engine.walking
    while engine.walking and engine.time < 20.0:
        engine.step(DT, STOP)
    assert not engine.walking, "the engine did not come to standing within 16 s of the stop"
    for _ in range(5):
        engine.step(DT, STOP)
    f = engine.frame
    left, right = engine.pattern.feet["L"].pose, engine.pattern.feet["R"].pose
    # Feet together: parallel, side by side (neither ahead) at the nominal width.
    assert left.yaw == pytest.approx(right.yaw, abs=1e-9)
    rel = left.relative(right)
    assert rel.x == pytest.approx(0.0, abs=1e-9)
    assert rel.y == pytest.approx(-engine.width, abs=1e-9)
    # The hip at rest over the middle of the ankles, heading with the feet.
    assert f.hip[0, 0] == pytest.approx((left.x + right.x) / 2, abs=1e-9)
    assert f.hip[0, 1] == pytest.approx((left.y + right.y) / 2, abs=1e-9)
    assert f.hip_yaw[0] == pytest.approx(left.yaw, abs=1e-9)
    (_, vx, ax), (_, vy, ay), (_, vyaw, ayaw) = engine.pattern.hip_state(engine.time)
    assert (vx, vy, vyaw, ax, ay, ayaw) == pytest.approx((0.0,) * 6, abs=1e-12)
    assert np.allclose(f.lankle[0], [left.x, left.y, robot.leg_geometry().foot.ankle_height])
    assert f.lcontact[0] == "F" and f.rcontact[0] == "F"


def test_stop_state_is_approached_with_zero_velocity():
    """Just before the stop's hip segment ends, the hip is already slow (the rest is reached smoothly)."""
    robot = load_robot("nao")
    engine = WalkEngine(robot, default_params(robot))
    for _ in range(150):
        engine.step(DT, WalkCommand(engine.limits.max_vx, 0.0, 0.0))
    while not engine.stopping and engine.time < 10.0:
        engine.step(DT, STOP)
    assert engine.stopping  # the stop step is planned (after slowing within the limits)
    segment = engine.pattern.segment
    end = np.array([segment.t1])
    for nu in (1, 2):
        assert [float(v[0]) for v in segment.evaluate(end, nu)] == pytest.approx([0.0, 0.0, 0.0], abs=1e-9)


def test_generator_alone_from_standing():
    """The generator driven by hand: stand, plan one step from the planner, evaluate inside it."""
    robot = load_robot("nao-thesis")
    params = default_params(robot)
    foot = robot.leg_geometry().foot
    width = robot.leg_geometry().hip_width
    gen = PatternGenerator(params, foot, width, Pose2(1.0, 2.0, 0.5))
    stand = gen.evaluate(np.array([0.0]))
    assert stand.hip[0, :2] == pytest.approx([1.0, 2.0])
    assert np.linalg.norm(stand.lankle[0, :2] - stand.rankle[0, :2]) == pytest.approx(width)
    planner = FootstepPlanner(foot, width, params.period / 2, _limits(robot, params))
    step = planner.next_step("R", gen.feet["L"].pose, gen.feet["R"].pose, WalkCommand(0.1, 0.0, 0.0))
    seg = gen.plan_step(0.0, step, first=True)
    # The first step waits start_time·T before its heel-off: the swing foot is still flat then.
    wait = params.start_time * params.period
    f = gen.evaluate(np.array([0.0, 0.5 * wait, 0.99 * wait]))
    assert np.allclose(f.rankle, f.rankle[0]) and set(f.rcontact) == {"F"}
    assert seg.duration == pytest.approx(wait + params.period / 2)
    # At the end of the step the right foot has landed where the planner said.
    end = gen.evaluate(np.array([seg.t1 + params.period * 0.2]))
    assert end.rankle[0, :2] == pytest.approx([step.end.x, step.end.y], abs=1e-9)


def _limits(robot, params):
    return walk_limits(robot, params)


def _side_steps(advance: float, steps: int = 5, **extra):
    """A generator walking ``steps`` side steps to the left (the left foot opens by 2a, the right closes)."""
    from gaitforge.engine.footsteps import Footstep  # noqa: PLC0415

    robot = load_robot("nao")
    params = default_params(robot)
    params = params.replace(extra={**params.extra, **extra})
    width = robot.leg_geometry().hip_width
    gen = PatternGenerator(params, robot.leg_geometry().foot, width)
    t0, planned = 0.0, []
    for k in range(steps):
        swing, support = ("L", "R") if k % 2 == 0 else ("R", "L")
        base = gen.feet[support].pose
        end = base.compose(Pose2(0.0, width + 2 * advance if swing == "L" else -width, 0.0))
        step = Footstep(swing, gen.feet[swing].pose, end, base, (0.0, advance, 0.0))
        segment = gen.plan_step(t0, step, first=k == 0)
        planned.append((t0, step, segment, base))
        t0 += segment.duration
    return params, gen, planned


def test_side_step_sways_about_the_moving_point_between_the_feet():
    """In a side step the sway's keys (d_ym at toe-off, d_ye at the apex) are the thesis' about the point
    between the feet, which moves uniformly: the opening step's hip stands k·e further toward the new
    foot at its key (k = τ/T), the closing step's (½ − k)·e; without a side step they are the thesis' own."""
    e = 0.04
    params, gen, planned = _side_steps(e / 2)
    k1, k2 = params.key_times[:2]
    for t0, step, segment, base in planned[2:]:
        opening = step.foot == "L"
        s = 1.0 if step.foot == "R" else -1.0  # +1: the left foot supports
        for d, k in ((params.d_ym, k1), (params.d_ye, k2)):
            local = base.relative(Pose2(*(float(v[0]) for v in segment.evaluate(np.array([t0 + k * params.period])))))
            shift = k * e if opening else (0.5 - k) * e
            # toward the swing side: +y when the left foot swings
            assert local.y == pytest.approx(-s * d - s * shift, abs=1e-9)
    _, _, still = _side_steps(0.0)
    for t0, step, segment, base in still[2:]:
        s = 1.0 if step.foot == "R" else -1.0
        local = base.relative(Pose2(*(float(v[0]) for v in segment.evaluate(np.array([t0 + k2 * params.period])))))
        assert local.y == pytest.approx(-s * params.d_ye, abs=1e-9)


def test_side_step_limit_is_where_a_leg_reaches_its_roll_margin():
    """walk_limits' sideways limit: at it every leg's frontal roll is within 80 % of its ranges; 10 % more
    and one leg is beyond (the limit is the reach, not a guess); the Nao's is about twice the old one."""
    from gaitforge.engine.limits import side_step_legs  # noqa: PLC0415

    robot = load_robot("nao")
    params = default_params(robot)
    geometry = robot.leg_geometry()
    lim = walk_limits(robot, params)
    advance = lim.max_vy * params.period / 2
    assert advance > 1.5 * 0.00746  # the key-point model before the moving sway: 0.0138 m/s
    hip_roll, ankle_roll = robot.joint("LHipRoll").range, robot.joint("LAnkleRoll").range
    top, bottom = 0.8 * min(hip_roll[1], -ankle_roll[0]), 0.8 * max(hip_roll[0], -ankle_roll[1])

    def worst(a):
        legs = side_step_legs(params, geometry.foot, geometry.hip_width, geometry.hip_width, a)
        roll_l, roll_r = legs["L"][0], -legs["R"][0]  # the right leg mirrored onto the left's ranges
        return max(roll_l.max(), roll_r.max()) / top, max(roll_l.min() / bottom, roll_r.min() / bottom)

    assert max(worst(advance)) <= 1.0 + 1e-9
    assert max(worst(1.1 * advance)) > 1.0


def _apex_heights(params, command, duration=6.0):
    """The highest swing-ankle height of each foot over a walk of the engine under ``command``."""
    robot = load_robot("nao-simspark")
    engine = WalkEngine(robot, params)
    top = 0.0
    for _ in range(int(round(duration / DT))):
        engine.step(DT, command)
        top = max(top, float(engine.frame.lankle[:, 2].max()), float(engine.frame.rankle[:, 2].max()))
    return top - robot.foot.ankle_height


def test_lift_slow_lowers_short_forward_and_side_steps_only():
    params = default_params(load_robot("nao-simspark"))
    slow = params.replace(extra={**params.extra, "lift_slow": 0.01})
    gen = PatternGenerator(slow, load_robot("nao-simspark").foot, 0.1)
    ds, h = slow.step_length, slow.lift
    assert gen.lift(0.0) == pytest.approx(0.01)
    assert gen.lift(ds) == pytest.approx(0.01 + (h - 0.01) / 2)  # half-way at half a full step's travel
    assert gen.lift(2 * ds) == gen.lift(5 * ds) == pytest.approx(h)
    assert gen.lift(-0.01) == pytest.approx(h)  # stepping back keeps the full lift
    assert gen.lift(0.0, turn=0.05) == pytest.approx(0.01 + (h - 0.01) / 2)  # a commanded turn lifts
    plain = PatternGenerator(params, load_robot("nao-simspark").foot, 0.1)
    assert plain.lift(0.0) == plain.lift(-0.02) == params.lift  # without the key: the gait's lift always
    # In a walk: stepping sideways swings lower, straight at the gait's speed as high as without the key.
    side = WalkCommand(0.0, 0.05, 0.0)
    assert _apex_heights(slow, side) < 0.6 * _apex_heights(params, side)
    full = WalkCommand(2 * params.step_length / params.period, 0.0, 0.0)
    assert _apex_heights(slow, full) == pytest.approx(_apex_heights(params, full), abs=1e-3)


@pytest.mark.parametrize("value", [-0.01, 1.0, math.nan])
def test_lift_slow_out_of_range_is_named(value):
    params = default_params(load_robot("nao-simspark"))
    bad = params.replace(extra={**params.extra, "lift_slow": value})
    with pytest.raises(GaitforgeError, match="lift_slow"):
        PatternGenerator(bad, load_robot("nao-simspark").foot, 0.1)


def _toe_off_pitch(gen: PatternGenerator, travel: float, turn: float) -> float:
    profile = gen.profile(travel, turn)
    return float(profile.pitch(gen.timing.toe_off))


def test_turn_flat_lowers_the_foot_pitches_of_turning_steps_only():
    robot = load_robot("nao-simspark")
    params = default_params(robot)
    flat = params.replace(extra={**params.extra, "turn_flat": 0.2})
    gen, plain = PatternGenerator(flat, robot.foot, 0.1), PatternGenerator(params, robot.foot, 0.1)
    ds, top = params.step_length, params.toe_off_pitch
    short = 0.5 * ds  # half a full step's travel: the pitches' gain is 0.5 without the key
    assert _toe_off_pitch(plain, short, 0.0) == pytest.approx(0.5 * top)
    assert _toe_off_pitch(gen, short, 0.0) == _toe_off_pitch(plain, short, 0.0)  # straight: unchanged
    assert _toe_off_pitch(gen, short, 0.1) == pytest.approx(0.25 * top)  # half-way to θ_f
    assert _toe_off_pitch(gen, short, -0.1) == pytest.approx(0.25 * top)  # either way
    assert _toe_off_pitch(gen, short, 0.3) == pytest.approx(0.0, abs=1e-12)  # past θ_f: flat
    assert _toe_off_pitch(plain, short, 0.3) == pytest.approx(0.5 * top)  # without the key
    # a full step keeps its pitches turning; within the band below it they blend back
    assert _toe_off_pitch(gen, ds, 0.3) == pytest.approx(top)
    assert _toe_off_pitch(gen, 0.98 * ds, 0.3) == pytest.approx(0.98 * 0.6 * top)
    assert _toe_off_pitch(gen, 0.9 * ds, 0.3) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("value", [0.0, -0.1, math.nan, math.inf])
def test_turn_flat_out_of_range_is_named(value):
    params = default_params(load_robot("nao-simspark"))
    bad = params.replace(extra={**params.extra, "turn_flat": value})
    with pytest.raises(GaitforgeError, match="turn_flat"):
        PatternGenerator(bad, load_robot("nao-simspark").foot, 0.1)


def test_side_steps_are_the_sway_plus_a_steady_drift():
    """With extra.side_drift, side-stepping, the hip's lateral acceleration is the straight walk's sway's at
    every instant (the steps' ends carry the drift's rate e/T): no stop and restart sideways at each step.
    Without it (the default) each step ends at the sway's rate alone, so the two differ."""
    e = 0.04
    params, _, side = _side_steps(e / 2, steps=7, side_drift=1)
    _, _, still = _side_steps(0.0, steps=7, side_drift=1)
    _, _, plain = _side_steps(e / 2, steps=7)
    for (_, _, seg, _), (_, _, seg0, _), (_, _, old, _) in zip(side[2:], still[2:], plain[2:]):
        tau = np.linspace(0.0, seg.duration, 41)
        assert np.allclose(seg.y(tau, 2), seg0.y(tau, 2), atol=1e-9)
        assert np.allclose(seg.y(tau, 1) - seg0.y(tau, 1), e / params.period, atol=1e-9)
        assert np.abs(old.y(tau, 2) - seg0.y(tau, 2)).max() > 0.5  # m/s²: the default's stop-and-go


@pytest.mark.parametrize("value", [2, 0.5, "yes"])
def test_side_drift_other_than_0_or_1_is_named(value):
    robot = load_robot("nao")
    params = default_params(robot)
    with pytest.raises(GaitforgeError, match="side_drift"):
        PatternGenerator(params.replace(extra={**params.extra, "side_drift": value}), robot.leg_geometry().foot, 0.1)
