"""The engine offline (engine/offline.py): = the thesis planner under a constant command; the stop's ZMP."""

from __future__ import annotations

import numpy as np
import pytest

import gaitforge as gf
from gaitforge.engine import STOP, WalkCommand, WalkEngine
from gaitforge.engine.navigate import ConstantCommand
from gaitforge.engine.offline import (
    footprints,
    judge_walk,
    play_commands,
    run_open_loop,
    straight_walk,
    to_cartesian,
    walk_duration,
)
from gaitforge.plan import default_params
from gaitforge.robot import load_robot
from gaitforge.stability.judge import judge_trajectory

_WALKS: dict = {}


def _walk(name: str):
    """(robot, params, the engine's straight walk, its Cartesian trajectory); cached per module."""
    if name not in _WALKS:
        robot = load_robot(name)
        params = default_params(robot, steps=10)
        walk = straight_walk(robot, params)
        _WALKS[name] = (robot, params, walk, to_cartesian(robot, walk.frame))
    return _WALKS[name]


@pytest.mark.parametrize("name", ["nao-thesis", "nao", "nao-simspark", "K1"])
def test_constant_command_is_the_thesis_planner_until_the_stop(name):
    """Under the gait's own constant command the engine plays the thesis' splines exactly (to 1e-9):
    the start transition and every periodic step; only the stop step is the engine's own."""
    robot, params, walk, traj = _walk(name)
    plan = gf.plan_walk(robot, params)
    ref = plan.sample(traj.t)
    stop_start = walk.engine.step_log[-1][0]
    periodic_from = walk.engine.step_log[1][0]
    assert periodic_from > 0.5 * params.period  # the start step came first
    window = traj.t < stop_start - 1e-9
    assert window.sum() > 0.6 * len(traj)
    for field in ("hip", "lankle", "rankle", "lhip", "rhip"):
        assert np.abs(getattr(traj, field)[window] - getattr(ref, field)[window]).max() < 1e-9, field
    for field in ("lfoot_pitch", "rfoot_pitch"):
        assert np.abs(getattr(traj, field)[window] - getattr(ref, field)[window]).max() < 1e-9, field
    assert (traj.lcontact[window] == ref.lcontact[window]).all()
    assert (traj.rcontact[window] == ref.rcontact[window]).all()
    # The engine's footsteps are the planner's (the heel shift applied), step for step.
    heel = robot.leg_geometry().foot.heel
    engine_steps = [(s.foot, s.end.x + heel, s.end.y) for _, s in walk.engine.step_log[:-1]]
    plan_steps = [(f.foot, f.end[0], f.end[1]) for f in plan.footsteps[: len(engine_steps)]]
    for (ef, ex, ey), (pf, px, py) in zip(engine_steps, plan_steps):
        assert ef == pf and ex == pytest.approx(px, abs=1e-12) and ey == pytest.approx(py, abs=1e-12)


@pytest.mark.parametrize("name", ["nao", "nao-simspark", "nao-thesis"])
def test_stop_keeps_the_planned_zmp_inside_the_stance_sole(name):
    """In single support during the stop (the last 2 s) the planned ZMP stays inside the stance sole
    (the thesis planner's own stop leaves it by 12-22 mm)."""
    robot, _, _, traj = _walk(name)
    judged = judge_trajectory(robot, traj, edge_contact=True)
    single = np.asarray(traj.support) != "D"
    last = traj.t > traj.t[-1] - 2.0
    window = single & last
    assert window.sum() >= 10  # the stop's last single support is in the window
    margin = judged.margin[window]
    assert np.isfinite(margin).all()
    assert margin.min() > 0.0, f"ZMP {-1e3 * margin.min():.1f} mm outside the stance sole during the stop"


def test_the_walk_ends_standing_still():
    robot, params, walk, traj = _walk("nao")
    assert not walk.engine.walking
    assert len(traj) == int(round(walk_duration(params) / params.dt)) + 1
    tail = traj.t > traj.t[-1] - 0.2
    assert np.ptp(traj.hip[tail], axis=0).max() < 1e-12
    assert np.abs(walk.velocities[-5:]).max() < 1e-9
    assert traj.lankle[-1, 0] == pytest.approx(traj.rankle[-1, 0], abs=1e-12)  # the feet together
    # Walked (steps − 1)·Ds, as the thesis' walk does.
    assert traj.lankle[-1, 0] - traj.lankle[0, 0] == pytest.approx((params.steps - 1) * params.step_length, abs=1e-9)


def test_to_cartesian_shifts_by_the_heel_and_keeps_the_hip_width():
    robot, _, walk, traj = _walk("nao")
    g = robot.leg_geometry()
    f = walk.frame
    assert np.allclose(traj.hip[:, 0] - f.hip[:, 0], g.foot.heel)
    assert np.allclose(traj.lankle[:, 1], f.lankle[:, 1])
    assert np.allclose(np.linalg.norm(traj.lhip - traj.rhip, axis=1), g.hip_width)
    # knees on the two links
    assert np.allclose(np.linalg.norm(traj.lknee - traj.lhip, axis=1), g.thigh)
    assert np.allclose(np.linalg.norm(traj.lankle - traj.lknee, axis=1), g.shank)


def test_judge_walk_judges_the_walk_as_it_turns_in_the_thesis_frame():
    """The walk's judgement from its joint angles, soles turned, where to_cartesian puts its tracks."""
    robot = load_robot("nao")
    params = default_params(robot)
    walk = play_commands(robot, params, ConstantCommand(WalkCommand(0.05, 0.0, 0.3)), 3.0)
    judged = judge_walk(robot, walk)
    traj = to_cartesian(robot, walk.frame)
    assert judged.traj.t.size == traj.t.size and judged.foot_yaw is not None
    assert np.abs(judged.zmp.com[:, :2] - traj.hip[:, :2]).max() < 0.05  # the CoM near the hip, same frame
    assert judged.summary()["soles"] == "turned by the feet's headings"


def test_run_open_loop_follows_the_schedule():
    robot = load_robot("nao")
    params = default_params(robot)
    engine = WalkEngine(robot, params)
    go = WalkCommand(0.1, 0.0, 0.0)
    walk = run_open_loop(engine, lambda t: go if t < 3.0 else STOP, 6.0, 0.02)
    assert walk.angles.shape == (301, 12) and walk.velocities.shape == (301, 12)
    assert walk.names == tuple(robot.leg_joint_names)
    assert np.isfinite(walk.angles).all()
    assert walk.frame.t == pytest.approx(np.arange(301) * 0.02)
    # The velocities are the angles' rate (central differences inside a step).
    rate = np.gradient(walk.angles, 0.02, axis=0)
    assert np.median(np.abs(rate - walk.velocities)) < 0.05
    assert walk.frame.hip[-1, 0] > 0.15


def test_played_commands_stop_to_standing_and_the_feet_alternate():
    robot = gf.load_robot("nao")
    params = gf.default_params(robot)
    turn = WalkCommand(0.05, 0.0, 0.2)
    walk = play_commands(robot, params, lambda t, pose: turn, 4.0)
    assert not walk.engine.walking  # stopped and standing at the end
    assert len(walk.angles) == len(walk.frame) and walk.frame.t[-1] < 4.0 + 4 * params.period
    sides = [p[0] for p in footprints(walk.frame, 0.0)]
    assert len(sides) > 4 and all(a != b for a, b in zip(sides[2:-1], sides[3:-1]))  # one foot after the other
    assert abs(walk.frame.hip_yaw[-1]) > 0.3  # it turned
