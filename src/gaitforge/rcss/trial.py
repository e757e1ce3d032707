"""One walk measured in a real RoboCup 3D server: the building block of Table 5-2 in the server.

:func:`server_trial` launches a private server (:func:`gaitforge.servers.launch`,
ground truth on, referee off), walks one gait there for ``duration`` s of
server time with the agent — the walk engine (open or closed loop, from the
gait's ``fb_*`` gains) or, for the thesis' straight-line baseline, the fixed
program of :mod:`gaitforge.plan.linear` — re-beaming at the field end and
after each fall, and writes ``summary.json`` and ``gait.json`` into ``out``.
Distance and speed come from the server's ground truth (``distance_source``).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from gaitforge.plan import GaitParams, save_gait
from gaitforge.rcss.config import LAUNCHED_BEAM_JITTER, AgentConfig, beam_fields
from gaitforge.rcss.cycle import CYCLE_S
from gaitforge.rcss.motion import engine_motion
from gaitforge.rcss.program import CycleProgram, resample
from gaitforge.rcss.servermap import JointMap, server_map
from gaitforge.rcss.session import run_agent
from gaitforge.results import write_summary
from gaitforge.robot.schema import Robot


def linear_program(robot: Robot, params: GaitParams, duration: float) -> CycleProgram:
    """The thesis' straight-line baseline (:mod:`gaitforge.plan.linear`) as a fixed 20 ms program."""
    from gaitforge.kinematics import solve_legs  # noqa: PLC0415
    from gaitforge.plan.linear import plan_linear_walk  # noqa: PLC0415

    steps = int(min(1000, max(8, np.ceil(duration / (params.period / 2)) + 2)))
    plan = plan_linear_walk(robot, dataclasses.replace(params, steps=steps))
    traj = plan.sample()
    angles = solve_legs(robot, traj, "analytic", hip_yaw_pitch="zero").angles  # within the ranges
    angles = resample(np.asarray(traj.t), angles, CYCLE_S)
    swing_ends: list[int] = []
    scale = params.dt / CYCLE_S
    for contact in (traj.lcontact, traj.rcontact):
        swinging = np.asarray(contact) == "S"
        swing_ends += [int(round(i * scale)) for i in np.flatnonzero(swinging[:-1] & ~swinging[1:]) + 1]
    return CycleProgram(names=tuple(robot.leg_joint_names), angles=angles,
                       velocities=np.gradient(angles, CYCLE_S, axis=0), swing_ends=tuple(sorted(swing_ends)),
                       step_length=params.step_length, hold=dict(robot.rest_pose),
                       label="straight-line baseline (fixed program)")  # fmt: skip


def server_trial(server: str, robot: Robot, params: GaitParams, duration: float, out: str | Path, *,
                 planner: str = "spline", label: str = "", seed: int = 0,
                 field_end: str = "stop") -> dict[str, Any]:  # fmt: skip
    """Walk one gait in a freshly launched ``server`` for ``duration`` s; write and return ``summary.json``.

    The server's own beam noise is off and the agent draws the same spread from ``seed``
    (:data:`~gaitforge.rcss.config.LAUNCHED_BEAM_JITTER`), so a trial repeats.
    """
    from gaitforge.servers import launch  # noqa: PLC0415

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    motion = linear_program(robot, params, duration) if planner == "linear" else engine_motion(robot, params)
    smap = server_map(robot, server)
    joint_map = JointMap.from_server_map(smap, motion.names)
    save_gait(out / "gait.json", robot, params)
    with launch(server, ground_truth=True, referee=False, beam_noise=False) as running:
        config = AgentConfig.for_server(server, port=running.agent_port, duration_s=duration,
                                        robot_type=smap.robot_type or robot.name,
                                        beam_jitter=LAUNCHED_BEAM_JITTER[server], beam_seed=seed,
                                        field_end=field_end)  # fmt: skip
        result = run_agent(config, motion, joint_map)
    fields = result.summary()
    fields.pop("robot", None)
    engine = getattr(motion, "engine", None)
    extra: dict[str, Any] = {"player": "engine" if engine else "program", "label": label or motion.label,
                             **beam_fields(config),
                             "closed_loop": bool(engine and engine.stabiliser.gains.active),
                             "field_end": config.field_end}  # fmt: skip
    if engine is not None:
        extra["engine"] = engine.report.to_dict()
        extra.update(motion.tracking())  # heading and lateral drift, command tracking: as `agent` reports them
    return write_summary(out, "agent", robot.name, ["gait.json"], **{**fields, **extra})
