"""The engine run offline, open loop: a command schedule in, the sampled pattern and joint angles out.

``plan`` and the judges use this to see exactly what the engine will play:
:func:`run_open_loop` steps a :class:`~gaitforge.engine.walk.WalkEngine`
with no sensors under a schedule of commands; :func:`straight_walk` is the
thesis' walk of ``params.steps`` steps (the gait's own speed 2·Ds/T, then a
stop), and :func:`to_cartesian` turns a pattern into the planner's
:class:`~gaitforge.plan.trajectory.CartesianTrajectory` (origin midway
between the heels, as the thesis' figures have it) for the ZMP judge and
the CSV files; :func:`judge_walk` judges a walk as it turns. Under a
constant command the engine's periodic part is the thesis' periodic splines
exactly (tests/engine/test_offline.py). :func:`play_commands` plays a
command source (``plan --command``, ``--waypoints``) and stops it to
standing; :func:`footprints` lists where the feet stood.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from gaitforge.engine.cartesian import thesis_frame, to_cartesian
from gaitforge.engine.command import STOP, WalkCommand
from gaitforge.engine.footsteps import ORIGIN, Pose2
from gaitforge.engine.frame import PatternFrame
from gaitforge.engine.walk import WalkEngine
from gaitforge.plan.params import GaitParams
from gaitforge.robot.schema import Robot

Schedule = Callable[[float], WalkCommand]

#: Extra half-periods a stop may take beyond the thesis' one stop step (slowing from speed, closing a turn).
MAX_STOP_STEPS = 20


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
    """The thesis' straight walk: ``params.steps`` steps at 2·Ds/T, then a stop, sampled at ``params.dt``, until
    the engine stands (``engine_options``: :class:`WalkEngine`'s, e.g. ``pattern="preview"``)."""
    engine = WalkEngine(robot, params, **engine_options)
    speed = 2 * params.step_length / params.period
    half = params.period / 2
    stop_at = params.start_time * params.period + (params.steps - 1.5) * half
    go = WalkCommand(speed, 0.0, 0.0)
    walks = [run_open_loop(engine, lambda t: go if t < stop_at else STOP, walk_duration(params), params.dt)]
    for _ in range(MAX_STOP_STEPS):  # the preview pattern's CoM takes longer to come to rest than the splines'
        if not engine.walking:
            break
        walks.append(run_open_loop(engine, lambda t: STOP, params.period / 2, params.dt))
    return join_walks(walks)


def play_commands(robot: Robot, params: GaitParams, source: Callable[[float, Pose2], WalkCommand],
                  duration: float) -> OfflineWalk:  # fmt: skip
    """The engine open loop at ``params.dt``: ``source(t, pose)`` for ``duration`` s, then a stop, until it stands.

    ``pose`` is the engine's own (planned) hip pose in the start frame, what ``--waypoints`` steer by offline.
    The run lasts ``duration + start_time·T + 1.25·T`` (the thesis' stop, as
    :func:`~gaitforge.engine.offline.straight_walk` runs it), then half-periods of stop while the engine
    still walks (a fast walk may slow over several steps), then trailing standing samples beyond
    ``start_time·T`` are left out.
    """
    engine = WalkEngine(robot, params)

    def pose() -> Pose2:
        frame = getattr(engine, "frame", None)  # set by the first step
        if frame is None:
            return ORIGIN
        return Pose2(float(frame.hip[-1, 0]), float(frame.hip[-1, 1]), float(frame.hip_yaw[-1]))

    def schedule(t: float):
        return STOP if t >= duration - 1e-9 else source(t, pose())

    tail = params.start_time * params.period + 1.25 * params.period
    walks = [run_open_loop(engine, schedule, duration + tail, params.dt)]
    for _ in range(MAX_STOP_STEPS):
        if not engine.walking:
            break
        walks.append(run_open_loop(engine, lambda t: STOP, params.period / 2, params.dt))
    return trim_standing(join_walks(walks), params.start_time * params.period)


def judge_walk(robot: Robot, walk: OfflineWalk, **options):
    """``walk`` judged as the engine plays it, turns included (:func:`gaitforge.stability.posed_walk.
    judge_posed_walk`: its joint angles, its soles turned), in the thesis' frame where :func:`to_cartesian`
    puts its tracks; ``options`` as that function's (``rotational``, ``edge_contact``, J's weights)."""
    from gaitforge.stability.posed_walk import judge_posed_walk  # noqa: PLC0415 - shapely only when judging

    return judge_posed_walk(robot, thesis_frame(robot, walk.frame), walk.angles, walk.names,
                            to_cartesian(robot, walk.frame), **options)  # fmt: skip


def join_walks(walks: list[OfflineWalk]) -> OfflineWalk:
    """One walk of consecutive runs of the same engine."""
    if len(walks) == 1:
        return walks[0]
    frame = PatternFrame.concat([w.frame for w in walks])
    angles = np.vstack([w.angles for w in walks])
    velocities = np.vstack([w.velocities for w in walks])
    return OfflineWalk(frame, angles, velocities, walks[0].names, walks[0].engine)


def trim_standing(walk: OfflineWalk, hold: float) -> OfflineWalk:
    """``walk`` without the samples after it has stood still for ``hold`` s (a waypoint walk done early)."""
    f = walk.frame
    track = np.column_stack([f.hip, f.hip_yaw, f.lankle, f.rankle, f.lyaw, f.ryaw, f.lpitch, f.rpitch])
    moving = np.flatnonzero(np.abs(np.diff(track, axis=0)).max(axis=1) > 1e-12)
    last = (moving[-1] + 1) if moving.size else 0
    end = min(len(f), int(np.searchsorted(f.t, f.t[last] + hold - 1e-9)) + 1)
    if end >= len(f):
        return walk
    frame = type(f)(*(getattr(f, name)[:end] for name in f.__dataclass_fields__))
    return dataclasses.replace(walk, frame=frame, angles=walk.angles[:end], velocities=walk.velocities[:end])


def footprints(frame: PatternFrame, heel: float) -> list[tuple[str, float, float, float]]:
    """Where each foot stands flat, in order: (foot, ankle x, y, yaw) at the start of each flat contact,
    in the thesis' frame (x shifted by the heel, as :func:`~gaitforge.engine.offline.to_cartesian` does)."""
    prints = []
    for side, contact, ankle, yaw in (("L", frame.lcontact, frame.lankle, frame.lyaw),
                                      ("R", frame.rcontact, frame.rankle, frame.ryaw)):  # fmt: skip
        flat = np.asarray(contact) == "F"
        starts = np.flatnonzero(flat & ~np.concatenate([[False], flat[:-1]]))
        prints += [(float(frame.t[k]), side, float(ankle[k, 0] + heel), float(ankle[k, 1]), float(yaw[k]))
                   for k in starts]  # fmt: skip
    return [p[1:] for p in sorted(prints, key=lambda p: (p[0], p[1]))]
