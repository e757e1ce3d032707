"""The online footstep planner (engine/footsteps.py): landings, change limits, no colliding soles."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon

from gaitforge.engine import STOP, WalkCommand, WalkEngine, WalkLimits, walk_limits
from gaitforge.engine.footsteps import Footstep, FootstepPlanner, Pose2, sole_corners, wrap
from gaitforge.engine.offline import run_open_loop
from gaitforge.plan import default_params
from gaitforge.robot import load_robot

ROBOTS = ("nao", "nao-simspark", "K1")


def _setup(name: str):
    robot = load_robot(name)
    params = default_params(robot)
    geometry = robot.leg_geometry()
    width = params.step_width or geometry.hip_width
    limits = walk_limits(robot, params)
    return robot, params, geometry.foot, width, limits


@pytest.fixture(scope="module", params=ROBOTS)
def setup(request):
    return _setup(request.param)


def _planner(setup) -> FootstepPlanner:
    _, params, foot, width, limits = setup
    return FootstepPlanner(foot, width, params.period / 2, limits)


def _walk(planner: FootstepPlanner, commands: list[WalkCommand], first: str = "R") -> tuple[list[Footstep], dict]:
    """Plan one step per command, alternating feet from ``first``; returns the steps and the final feet."""
    w = planner.width
    feet = {"L": Pose2(0.0, w / 2, 0.0), "R": Pose2(0.0, -w / 2, 0.0)}
    swing, steps = first, []
    for command in commands:
        support = "L" if swing == "R" else "R"
        step = planner.next_step(swing, feet[support], feet[swing], command)
        steps.append(step)
        feet[swing] = step.end
        swing = support
    return steps, feet


def _sole(foot, pose: Pose2, side: str) -> Polygon:
    return Polygon(sole_corners(foot, pose, side))


def test_pose_compose_and_relative_are_inverse():
    a = Pose2(0.3, -0.2, 0.7)
    b = Pose2(-0.1, 0.5, -2.9)
    back = a.compose(a.relative(b))
    assert (back.x, back.y, wrap(back.yaw)) == pytest.approx((b.x, b.y, b.yaw))
    assert wrap(3 * math.pi) == pytest.approx(math.pi)


def test_sole_corners_is_the_foot_rectangle(setup):
    _, _, foot, _, _ = setup
    sole = _sole(foot, Pose2(0.1, 0.2, 0.4), "L")
    assert sole.is_valid
    assert sole.area == pytest.approx(foot.width * (foot.heel + foot.toe))
    # The ankle is heel behind the back edge and toe before the front edge, the sole offset outwards.
    corners = sole_corners(foot, Pose2(0.0, 0.0, 0.0), "R")
    assert corners[:, 0].min() == pytest.approx(-foot.heel) and corners[:, 0].max() == pytest.approx(foot.toe)
    assert corners[:, 1].mean() == pytest.approx(-foot.lateral_offset)


def test_straight_walk_lands_advance_ahead_and_width_beside(setup):
    _, params, _, width, limits = setup
    planner = _planner(setup)
    half = params.period / 2
    v = 2 * params.step_length / params.period
    steps, _ = _walk(planner, [WalkCommand(v, 0.0, 0.0)] * 6)
    assert [s.foot for s in steps] == ["R", "L", "R", "L", "R", "L"]
    for step in steps:
        rel = step.support.relative(step.end)
        assert rel.x == pytest.approx(step.advance[0], abs=1e-12)  # the advance ahead of the support
        assert rel.y == pytest.approx(-width if step.foot == "R" else width, abs=1e-12)
        assert rel.yaw == pytest.approx(0.0, abs=1e-12)
        assert step.advance[1:] == (0.0, 0.0)
    # Within the change limit it reaches the gait's own step Ds = v·T/2, and keeps it.
    assert v * half == pytest.approx(params.step_length)
    assert [s.advance[0] for s in steps[-3:]] == pytest.approx([params.step_length] * 3)


def test_change_limits_per_step_are_respected(setup):
    _, params, _, _, limits = setup
    planner = _planner(setup)
    big = WalkCommand(limits.max_vx, limits.max_vy, limits.max_vyaw)
    back = WalkCommand(-limits.max_vx_back, -limits.max_vy, -limits.max_vyaw)
    commands = [big] * 6 + [back] * 8 + [WalkCommand()] * 4
    steps, _ = _walk(planner, commands)
    change = (limits.max_step_change_x, limits.max_step_change_y, limits.max_step_change_yaw)
    previous = (0.0, 0.0, 0.0)
    reached_top = False
    half = params.period / 2
    for step in steps:
        for axis in range(3):
            slowing = axis == 0 and abs(step.planned[0]) < abs(previous[0]) and step.planned[0] * previous[0] >= 0
            allowed = max(change[0], planner.start_step) if slowing else change[axis]
            assert abs(step.planned[axis] - previous[axis]) <= allowed + 1e-12, (axis, step.planned, previous)
        reached_top |= step.planned[0] == pytest.approx(limits.max_vx * half)
        previous = step.planned
    assert reached_top  # the limit slows the change; it does not cap the speed
    assert steps[-1].planned == pytest.approx((0.0, 0.0, 0.0))  # and zero is reached again


def test_a_forward_walk_slows_by_the_gait_step_at_once(setup):
    """Slowing down (the forward advance shrinking, not reversing) may change by the gait's own step Ds in
    one step, as the thesis' stop step does; speeding up, reversing and the other axes keep their limits."""
    _, params, foot, width, limits = setup
    planner = FootstepPlanner(foot, width, params.period / 2, limits, start_step=params.step_length)
    top = WalkCommand(limits.max_vx, 0.0, 0.0)
    steps, _ = _walk(planner, [top] * 6 + [WalkCommand(0.0, 0.0, limits.max_vyaw)] * 4)
    half = params.period / 2
    assert steps[5].planned[0] == pytest.approx(limits.max_vx * half)
    slowed = steps[5].planned[0] - steps[6].planned[0]
    assert slowed == pytest.approx(min(params.step_length, limits.max_vx * half))
    assert slowed > limits.max_step_change_x + 1e-9  # faster than speeding up may go
    assert steps[6].planned[2] == pytest.approx(min(limits.max_step_change_yaw, steps[6].planned[2]))
    assert all(s.planned[0] >= -1e-12 for s in steps)  # never overshoots into walking backwards
    ups = [b.planned[0] - a.planned[0] for a, b in zip(steps[:5], steps[1:6])]
    assert max(ups[1:]) <= limits.max_step_change_x + 1e-12


def test_turning_opens_with_the_leading_foot_only(setup):
    _, params, _, width, limits = setup
    planner = _planner(setup)
    turn = limits.max_vyaw * 0.8
    steps, _ = _walk(planner, [WalkCommand(0.0, 0.0, turn)] * 8, first="L")
    a = turn * params.period / 2
    for i, step in enumerate(steps):
        rel = step.support.relative(step.end)
        target = min(a, (i + 1) * limits.max_step_change_yaw)
        if step.foot == "L":  # the leading foot (a left turn): opens by twice the step's turn
            assert rel.yaw == pytest.approx(2 * step.advance[2], abs=1e-12)
            assert rel.yaw > 0
        else:  # the other closes parallel to it, never yawed inwards
            assert rel.yaw == pytest.approx(0.0, abs=1e-12)
        assert step.advance[2] == pytest.approx(target, abs=1e-12)
    # The mirror turn opens with the right foot.
    planner.reset()
    steps, _ = _walk(planner, [WalkCommand(0.0, 0.0, -turn)] * 4, first="R")
    yaws = [s.support.relative(s.end).yaw for s in steps]
    assert yaws[0] < 0 and yaws[1] == pytest.approx(0.0, abs=1e-12) and yaws[2] < 0


def test_side_step_opens_with_the_leading_foot(setup):
    _, params, _, width, limits = setup
    planner = _planner(setup)
    vy = limits.max_vy
    steps, _ = _walk(planner, [WalkCommand(0.0, vy, 0.0)] * 6, first="L")
    for step in steps:
        rel = step.support.relative(step.end)
        if step.foot == "L":
            assert rel.y == pytest.approx(width + 2 * step.advance[1], abs=1e-9)
        else:
            assert rel.y == pytest.approx(-width, abs=1e-9)
    # The feet keep the nominal width on average: the hip moves 2·a_y per pair of steps.
    assert steps[-1].advance[1] > 0


def test_stop_lands_the_swing_foot_beside_the_support(setup):
    _, _, _, width, limits = setup
    planner = _planner(setup)
    steps, feet = _walk(planner, [WalkCommand(0.0, 0.0, limits.max_vyaw)] * 3 + [STOP])
    last = steps[-1]
    rel = last.support.relative(last.end)
    assert rel.x == pytest.approx(0.0, abs=1e-12)
    assert abs(rel.y) == pytest.approx(width, abs=1e-12)
    assert rel.yaw == pytest.approx(0.0, abs=1e-12)
    assert planner.advance == (0.0, 0.0, 0.0)


def test_landing_pushed_out_to_keep_the_gap():
    # A planner with a huge min_foot_gap: the landing is moved outwards until the soles are that far apart.
    robot, params, foot, width, limits = _setup("nao")
    wide = dataclasses.replace(limits, min_foot_gap=0.05)
    planner = FootstepPlanner(foot, width, params.period / 2, wide)
    steps, _ = _walk(planner, [WalkCommand(0.0, 0.0, 0.0)] * 2)
    for step in steps:
        gap = _sole(foot, step.support, "L" if step.foot == "R" else "R").distance(_sole(foot, step.end, step.foot))
        assert gap >= 0.05 - 1e-6
        assert abs(step.support.relative(step.end).y) > width  # pushed outwards, not inwards


def _command(limits, fx: float, fy: float, fyaw: float) -> WalkCommand:
    vx = fx * (limits.max_vx if fx > 0 else limits.max_vx_back)
    return WalkCommand(vx, fy * limits.max_vy, fyaw * limits.max_vyaw)


fractions = st.tuples(*(st.floats(-1.0, 1.0, allow_nan=False) for _ in range(3)))


@pytest.mark.parametrize("name", ROBOTS)
@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(sequence=st.lists(fractions, min_size=4, max_size=14), first=st.sampled_from("LR"))
def test_landings_never_overlap_the_support_sole(name, sequence, first):
    """Over random command sequences (within the limits), each landing sole keeps min_foot_gap from the support."""
    setup = _SETUPS[name]
    _, _, foot, _, limits = setup
    planner = _planner(setup)
    steps, _ = _walk(planner, [_command(limits, *f) for f in sequence], first=first)
    for step in steps:
        support = _sole(foot, step.support, "L" if step.foot == "R" else "R")
        landing = _sole(foot, step.end, step.foot)
        assert not support.intersects(landing), (step.foot, step.support, step.end)
        assert support.distance(landing) >= limits.min_foot_gap - 1e-6


_SETUPS = {name: _setup(name) for name in ROBOTS}


@pytest.mark.parametrize("name", ("nao", "nao-simspark"))
@pytest.mark.parametrize("turn_dir", (1.0, -1.0))
def test_soles_never_overlap_during_the_swing_when_walking_and_turning(name, turn_dir):
    """Forward at full speed while turning at full rate: at no instant may the two soles' footprints
    overlap (the swing sole is then only a lift above the floor, below the support foot's ankle, so an
    overlap of the footprints is the two feet colliding)."""
    robot, params, foot, _, limits = _SETUPS[name]
    engine = WalkEngine(robot, params)
    command = WalkCommand(limits.max_vx, 0.0, turn_dir * limits.max_vyaw)
    walk = run_open_loop(engine, lambda t: command, 6.0, 0.01)
    f = walk.frame
    worst = 0.0
    for i in range(len(f)):
        left = _sole(foot, Pose2(f.lankle[i, 0], f.lankle[i, 1], f.lyaw[i]), "L")
        right = _sole(foot, Pose2(f.rankle[i, 0], f.rankle[i, 1], f.ryaw[i]), "R")
        worst = max(worst, left.intersection(right).area)
    assert worst == 0.0, f"the soles' footprints overlap by up to {worst * 1e4:.2f} cm² mid-swing"


@pytest.mark.parametrize("name", ("nao", "K1"))
@pytest.mark.parametrize("command", [(0.0, 0.0, 1.0), (0.0, 0.0, -1.0), (0.0, 1.0, 0.0), (0.0, -1.0, 0.0),
                                     (-1.0, 0.0, 1.0), (0.3, -1.0, 1.0)])  # fmt: skip
def test_soles_never_overlap_turning_or_side_stepping_in_place(name, command):
    robot, params, foot, _, limits = _SETUPS[name]
    engine = WalkEngine(robot, params)
    c = _command(limits, *command)
    walk = run_open_loop(engine, lambda t: c, 5.0, 0.02)
    f = walk.frame
    for i in range(len(f)):
        left = _sole(foot, Pose2(f.lankle[i, 0], f.lankle[i, 1], f.lyaw[i]), "L")
        right = _sole(foot, Pose2(f.rankle[i, 0], f.rankle[i, 1], f.ryaw[i]), "R")
        assert not left.intersects(right), f.t[i]
    assert np.isfinite(walk.angles).all()


@pytest.mark.parametrize("name", ("nao", "nao-simspark"))
@settings(max_examples=4, deadline=None)
@given(sequence=st.lists(fractions, min_size=3, max_size=3))
def test_footprints_never_overlap_at_any_instant_over_random_commands(name, sequence):
    """The engine under random commands within the limits (each held 1.5 s): at no sample do the two
    soles' footprints overlap, swing included."""
    robot, params, foot, _, limits = _SETUPS[name]
    engine = WalkEngine(robot, params)
    commands = [_command(limits, *f) for f in sequence]
    walk = run_open_loop(engine, lambda t: commands[min(int(t // 1.5), 2)], 4.5, 0.02)
    f = walk.frame
    for i in range(len(f)):
        left = _sole(foot, Pose2(f.lankle[i, 0], f.lankle[i, 1], f.lyaw[i]), "L")
        right = _sole(foot, Pose2(f.rankle[i, 0], f.rankle[i, 1], f.ryaw[i]), "R")
        assert left.intersection(right).area == 0.0, (f.t[i], commands)


def test_a_start_step_limit_ramps_the_first_steps_and_the_slowing_ones(setup):
    _, params, foot, width, limits = setup
    ramp = dataclasses.replace(limits, max_step_change_x=params.step_length / 4, max_start_step=params.step_length / 4)
    fast = WalkCommand(2 * params.step_length / params.period, 0.0, 0.0)
    for lim, expected in ((limits, params.step_length), (ramp, params.step_length / 4)):
        planner = FootstepPlanner(foot, width, params.period / 2, lim, params.step_length)
        first = planner.next_step("R", Pose2(0, width / 2, 0), Pose2(0, -width / 2, 0), fast, first=True)
        assert first.advance[0] == pytest.approx(expected)  # default: the thesis' start, the gait's own step at once
    planner = FootstepPlanner(foot, width, params.period / 2, ramp, params.step_length)
    advances = []
    for k, command in enumerate([fast] * 5 + [WalkCommand(0.0, 0.0, 0.0)] * 5):
        step = planner.next_step("RL"[k % 2], Pose2(0, 0, 0), Pose2(0, 0, 0), command, first=k == 0)
        advances.append(step.advance[0])
    ramp_up_and_down = [0.25, 0.5, 0.75, 1.0, 1.0, 0.75, 0.5, 0.25, 0.0, 0.0]
    assert np.array(advances) / params.step_length == pytest.approx(ramp_up_and_down, abs=1e-9)


def test_clip_is_numpy_s_clip_of_plain_floats_to_the_bit():
    """The planner's scalar clip gives np.clip's value and sign, NaN and infinities included."""
    import itertools  # noqa: PLC0415

    from gaitforge.engine.footsteps import clip  # noqa: PLC0415

    values = [-1.5, -0.0, 0.0, 0.3, 2.0, math.inf, -math.inf, math.nan]
    for x, low, high in itertools.product(values, repeat=3):
        got, want = clip(x, low, high), float(np.clip(x, low, high))
        assert type(got) is float
        same = got == want and math.copysign(1, got) == math.copysign(1, want)
        assert same or (math.isnan(got) and math.isnan(want)), (x, low, high, got, want)


@pytest.fixture(scope="module")
def omni():
    """The planner's setting for nao-simspark-rcssserver3d-omni (s = 0.02 m slowing, d = 0.01 m speeding up),
    without its forward + sideways budget (each test sets the one it checks)."""
    from gaitforge.gaits import gait_path  # noqa: PLC0415
    from gaitforge.plan.params import resolve_params  # noqa: PLC0415

    robot = load_robot("nao-simspark")
    params = resolve_params(robot, gait_path("nao-simspark-rcssserver3d-omni.json"), dt=0.02)
    limits = dataclasses.replace(walk_limits(robot, params), max_step_change_x=0.01, max_start_step=0.02, xy_budget=0.0)
    assert limits.max_reverse_step is None  # the gait's own: a reversal at the speeding-up rate
    return robot.leg_geometry().foot, params, limits


def _advances(planner: FootstepPlanner, commands: list[WalkCommand]) -> list[tuple[float, float, float]]:
    return [planner.next_step("RL"[k % 2], Pose2(0, 0, 0), Pose2(0, 0, 0), c).advance for k, c in enumerate(commands)]


@pytest.mark.parametrize("reverse", [None, 0.02, 0.015])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_a_reversal_shrinks_to_zero_at_its_own_limit_and_speeds_up_beyond_it(omni, sign, reverse):
    """Full forward to full backward (sign +1) or back: at most r = ``max_reverse_step`` a step toward zero,
    d = 0.01 m beyond it, the crossing step's two parts within the step (|a|/r + |b|/d ≤ 1). With r = 0.02 m
    12 steps forward to back (0.119 m at r, 0.060 m at d), 15 back to forward; unset (r = d), 18 each."""
    foot, params, limits = omni
    limits = dataclasses.replace(limits, max_reverse_step=reverse)
    planner = FootstepPlanner(foot, 0.1, params.period / 2, limits, params.step_length)
    forward, back = WalkCommand(limits.max_vx, 0.0, 0.0), WalkCommand(-limits.max_vx_back, 0.0, 0.0)
    before, after = (forward, back) if sign > 0 else (back, forward)
    _advances(planner, [before] * 40)
    target = after.vx * params.period / 2
    path = [planner.advance[0]] + [a[0] for a in _advances(planner, [after] * 40)]
    d = limits.max_step_change_x
    r = d if reverse is None else reverse
    for a, b in zip(path, path[1:]):
        if a * b > 0 and abs(b) < abs(a):  # toward zero
            assert abs(a - b) <= r + 1e-12, (a, b)
        elif a * b < 0:  # across it
            assert abs(a) / r + abs(b) / d <= 1 + 1e-9, (a, b)
        else:  # away from zero (or from zero)
            assert abs(a - b) <= d + 1e-12, (a, b)
    steps = next(k for k, x in enumerate(path) if x == pytest.approx(target, abs=1e-12))
    expected = {None: (18, 18), 0.02: (12, 15), 0.015: (14, 16)}[reverse]
    assert steps == expected[0 if sign > 0 else 1]
    assert max(abs(a - b) for a, b in zip(path, path[1:]) if a * b > 0 and abs(b) < abs(a)) == pytest.approx(r)


def test_ramp_with_equal_limits_is_one_clip_to_the_bit():
    """Where slowing and speeding up are limited alike the reversal rule changes nothing (other gaits unchanged)."""
    from gaitforge.engine.footsteps import clip, ramp  # noqa: PLC0415

    values = [-0.13, -0.05, -0.02, -0.0149, -1e-6, 0.0, 3e-7, 0.011, 0.0201, 0.07, 0.12]
    for a in values:
        for t in values:
            for step in (0.01, 0.02, 0.0406):
                assert ramp(a, t, step, step) == clip(t, a - step, a + step), (a, t, step)
    assert ramp(0.015, -0.05, 0.01, 0.02) == pytest.approx(-0.0025)  # zero after 3/4 of the step, then 1/4 of d
    assert ramp(0.05, -0.05, 0.01, 0.02) == pytest.approx(0.03)
    assert ramp(0.05, -0.05, 0.01, 0.02, reverse=0.01) == pytest.approx(0.04)  # its own limit toward zero
    assert ramp(0.005, -0.05, 0.01, 0.02, reverse=0.01) == pytest.approx(-0.005)
    assert ramp(-0.05, 0.0, 0.01, 0.02) == pytest.approx(-0.03) and ramp(0.0, -0.05, 0.01, 0.02) == -0.01


def _fractions(limits: WalkLimits, half: float, advance) -> tuple[float, float]:
    top_x = (limits.max_vx if advance[0] >= 0 else limits.max_vx_back) * half
    return abs(advance[0]) / top_x, abs(advance[1]) / (limits.max_vy * half)


@pytest.mark.parametrize("p", [1.0, 2.0, 3.0])
def test_an_xy_budget_holds_every_step_and_keeps_a_steady_command_s_direction(omni, p):
    foot, params, limits = omni
    half = params.period / 2
    budget = dataclasses.replace(limits, xy_budget=p)
    corners = [WalkCommand(limits.max_vx, limits.max_vy, 0.0), WalkCommand(-limits.max_vx_back, -limits.max_vy, 0.0),
               WalkCommand(limits.max_vx, 0.0, 0.0), WalkCommand(limits.max_vx, -limits.max_vy, 0.0)]  # fmt: skip
    planner = FootstepPlanner(foot, 0.1, half, budget, params.step_length)
    previous = (0.0, 0.0, 0.0)
    for command in corners:
        advances = _advances(planner, [command] * 40)
        for a in advances:
            fx, fy = _fractions(limits, half, a)
            assert fx**p + fy**p <= 1 + 1e-9, (p, command, a)
            assert abs(a[0] - previous[0]) <= limits.max_start_step + 1e-12  # the forward ramp is kept
            previous = a
        fx, fy = _fractions(limits, half, advances[-1])
        if command.vy:  # a diagonal command at the full speed of both axes: on the budget's edge, at 45°
            assert (fx, fy) == pytest.approx((2 ** (-1 / p),) * 2)
        else:
            assert (fx, fy) == pytest.approx((1.0, 0.0))
    # Off (the default), the diagonal goes to both axes' full step.
    planner = FootstepPlanner(foot, 0.1, half, limits, params.step_length)
    assert _fractions(limits, half, _advances(planner, corners[:1] * 40)[-1]) == pytest.approx((1.0, 1.0))


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)), min_size=1, max_size=30),
       st.sampled_from([1.0, 2.0]))  # fmt: skip
def test_an_xy_budget_holds_over_random_commands(omni, sequence, p):
    foot, params, limits = omni
    half = params.period / 2
    budget = dataclasses.replace(limits, xy_budget=p)
    planner = FootstepPlanner(foot, 0.1, half, budget, params.step_length)
    top = (limits.max_vx, limits.max_vy, limits.max_vyaw)
    commands = [WalkCommand(*(f * t for f, t in zip(fractions, top))) for fractions in sequence for _ in range(4)]
    for a in _advances(planner, commands):
        fx, fy = _fractions(limits, half, a)
        assert fx**p + fy**p <= 1 + 1e-9, (p, a)
