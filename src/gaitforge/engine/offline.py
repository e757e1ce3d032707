"""The engine run offline, open loop: a command schedule in, the sampled pattern and joint angles out.

``plan`` and the judges use this to see exactly what the engine will play:
:func:`run_open_loop` steps a :class:`~gaitforge.engine.walk.WalkEngine`
with no sensors under a schedule of commands; :func:`straight_walk` is the
thesis' walk of ``params.steps`` steps (the gait's own speed 2·Ds/T, then a
stop), and :func:`to_cartesian` turns a pattern into the planner's
:class:`~gaitforge.plan.trajectory.CartesianTrajectory` (origin midway
between the heels, as the thesis' figures have it) for the ZMP judge and
the CSV files. Under a constant command the engine's periodic part is the
thesis' periodic splines exactly (tests/engine/test_offline.py).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from gaitforge.engine.command import STOP, WalkCommand
from gaitforge.engine.pattern import PatternFrame
from gaitforge.engine.walk import WalkEngine
from gaitforge.plan.knee import knee_positions
from gaitforge.plan.params import GaitParams
from gaitforge.plan.trajectory import CartesianTrajectory
from gaitforge.robot.schema import Robot

Schedule = Callable[[float], WalkCommand]


@dataclass(frozen=True)
class OfflineWalk:
    """A walk as the engine plays it: pattern, leg angles (n, 12) and velocities, by sample."""

    frame: PatternFrame
    angles: np.ndarray
    velocities: np.ndarray
    names: tuple[str, ...]
    engine: WalkEngine


def run_open_loop(engine: WalkEngine, schedule: Schedule, duration: float, dt: float) -> OfflineWalk:
    """Step ``engine`` every ``dt`` for ``duration`` s with ``schedule(t)`` as the command, no sensors."""
    n = int(round(duration / dt)) + 1
    frames, angles, velocities = [], np.zeros((n, len(engine.names))), np.zeros((n, len(engine.names)))
    for k in range(n):
        targets = engine.step(dt, schedule(k * dt))
        frames.append(engine.frame)
        angles[k], velocities[k] = targets.angles, targets.velocities
    return OfflineWalk(PatternFrame.concat(frames), angles, velocities, engine.names, engine)


def walk_duration(params: GaitParams) -> float:
    """How long the thesis' walk of ``params.steps`` steps takes, standing to standing."""
    return params.period * (2 * params.start_time + params.steps / 2 + 0.5)


def straight_walk(robot: Robot, params: GaitParams, **engine_options) -> OfflineWalk:
    """The thesis' straight walk: ``params.steps`` steps at 2·Ds/T, then a stop, sampled at ``params.dt``."""
    engine = WalkEngine(robot, params, **engine_options)
    speed = 2 * params.step_length / params.period
    half = params.period / 2
    stop_at = params.start_time * params.period + (params.steps - 1.5) * half
    go = WalkCommand(speed, 0.0, 0.0)
    return run_open_loop(engine, lambda t: go if t < stop_at else STOP, walk_duration(params), params.dt)


def to_cartesian(robot: Robot, frame: PatternFrame) -> CartesianTrajectory:
    """The pattern as the planner's Cartesian trajectory (thesis frame: origin midway between the heels).

    The hip points are the hip centre ± W_hip/2 across the hip's heading; knees by the two-link geometry.
    """
    g = robot.leg_geometry()
    shift = np.array([g.foot.heel, 0.0, 0.0])
    hip = frame.hip + shift
    across = np.column_stack([-np.sin(frame.hip_yaw), np.cos(frame.hip_yaw), np.zeros(len(frame))]) * g.hip_width / 2
    lhip, rhip = hip + across, hip - across
    lankle, rankle = frame.lankle + shift, frame.rankle + shift
    return CartesianTrajectory(
        t=frame.t,
        hip=hip,
        lhip=lhip,
        rhip=rhip,
        lknee=knee_positions(lhip, lankle, g.thigh, g.shank, times=frame.t, side="left"),
        rknee=knee_positions(rhip, rankle, g.thigh, g.shank, times=frame.t, side="right"),
        lankle=lankle,
        rankle=rankle,
        lfoot_pitch=frame.lpitch,
        rfoot_pitch=frame.rpitch,
        lcontact=frame.lcontact,
        rcontact=frame.rcontact,
    )
