"""The walk engine in MuJoCo: the simulated body's sensors in, the engine's joint targets out.

:class:`EngineDriver` is a ``control(tick, data)`` hook for
:meth:`~gaitforge.sim.runner.Simulator.run`. Each control tick it turns the
model's sensors (``imu_gyro``, ``imu_acc``, ``imu_quat``, the sole touch
sensors) into a plain :class:`~gaitforge.engine.sensors.Sensors` record,
asks its command source for this tick's command (with the torso's
ground-truth pose in the start frame, for waypoints), and writes the
engine's targets into ``data.ctrl``. The simulator plays a constant program
(the engine's standing pose), which is what the robot settles in after a
fall; at each (re)start the engine is reset. It records, per tick, the
command and the torso's pose for :func:`~gaitforge.engine.navigate.tracking_summary`.
"""

from __future__ import annotations

import math
from operator import itemgetter
from typing import Any

import numpy as np

from gaitforge.engine import Pose2, Sensors, WalkCommand, WalkEngine
from gaitforge.engine.footsteps import ORIGIN, wrap
from gaitforge.engine.navigate import (
    CommandSource,
    ConstantCommand,
    ScheduledCommands,
    WaypointNavigator,
    heading_and_drift,
    switch_response,
    tracking_summary,
)
from gaitforge.engine.stabiliser import yaw_from_quaternion
from gaitforge.errors import GaitforgeError
from gaitforge.sim.program import JointProgram, constant_program
from gaitforge.sim.runner import Simulator

_NO_COMMAND = (math.nan,) * 3  # a stop: no velocity to track


class EngineDriver:
    """Drives a :class:`WalkEngine` from a :class:`Simulator` (see the module docstring)."""

    def __init__(self, sim: Simulator, engine: WalkEngine, commands: CommandSource | WalkCommand) -> None:
        m = sim.model
        if isinstance(commands, WalkCommand):
            commands = ConstantCommand(commands)
        self.sim, self.engine, self.commands = sim, engine, commands
        self.cols = np.array([sim.act_index[n] for n in engine.names])
        self.follower = None
        if sim.shared:
            follower, leader = sim.shared
            self.follower = (follower, int(np.where(self.cols == leader)[0][0]))
        adr = lambda name: int(m.sensor_adr[m.sensor(name).id])  # noqa: E731
        self._gyro, self._acc, self._quat = adr("imu_gyro"), adr("imu_acc"), adr("imu_quat")
        self._vel = adr("imu_vel")
        self._touch = [adr(f"{side}_touch") for side in ("left", "right")]
        g, a, q, v = self._gyro, self._acc, self._quat, self._vel
        # each reading's values out of sensordata's floats in one call (gyro, accel, orientation, soles, velocity)
        self._pick = (itemgetter(g, g + 1, g + 2), itemgetter(a, a + 1, a + 2), itemgetter(q, q + 1, q + 2, q + 3),
                      itemgetter(*self._touch), itemgetter(v, v + 1, v + 2))  # fmt: skip
        self.dt = sim.control_dt
        self.first_origin: Pose2 | None = None
        self.t: list[float] = []
        self.ticks: list[int] = []
        self._frames: list = []  # (the engine's table, row) at each tick it ran: see frames
        self.command_log: list[tuple[float, float, float]] = []
        self._torso: list[tuple] = []  # per tick ([x, y, z], xmat[3], xmat[0]) of the torso: see pose_log
        self._poses: list[tuple[float, float, float]] = []  # pose_log as far as made
        self.restarts = 0
        self._views: tuple | None = None  # see _bind
        self._origin = (0.0, 0.0, 0.0, 1.0, 0.0)
        self._logged: tuple = (None, _NO_COMMAND)  # the last clamped command and its command_log entry

    def program(self) -> JointProgram:
        """The constant program the simulator plays under the engine: the engine's standing pose."""
        self.engine.reset()
        return constant_program(self.engine.names, self.engine.stand_angles())

    def pose(self, data: Any) -> Pose2:
        """The torso's ground-truth pose in the frame of the first start (waypoints are given in it)."""
        root = self.sim.root
        x, y, _ = data.xpos[root].tolist()
        r = data.xmat[root]
        world = Pose2(x, y, math.atan2(float(r[3]), float(r[0])))
        return world if self.first_origin is None else self.first_origin.relative(world)

    def _bind(self, data: Any) -> None:
        """Keep the views of ``data`` read every tick (an MjData attribute costs a new view per access) and
        the first start's cos and sin (:meth:`pose`)."""
        root, origin = self.sim.root, self.first_origin or ORIGIN
        ctrl, cols = data.ctrl, self.cols
        first = int(cols[0]) if cols.size else 0
        consecutive = bool(cols.size) and bool((cols == np.arange(first, first + cols.size)).all())
        legs = ctrl[first : first + cols.size] if consecutive else None  # a view: no index array per tick
        self._views = (data, data.sensordata, data.xpos[root], data.xmat[root], ctrl, legs)
        self._origin = (origin.x, origin.y, origin.yaw, math.cos(origin.yaw), math.sin(origin.yaw))

    def __call__(self, tick: int, data: Any) -> None:
        ptick = self.sim.program_tick
        if ptick < 0:
            return
        if ptick == 0:
            self.engine.reset()
            if self.first_origin is None:
                self.first_origin = self.pose(data)
            self.restarts += 1
        if self._views is None or self._views[0] is not data:
            self._bind(data)
        _, sensordata, xpos, xmat, ctrl, legs = self._views
        s = sensordata.tolist()  # plain floats at once: per-element float() of NumPy scalars costs more
        gyro, accel, quat, touch, velocity = self._pick
        total = sum(s)  # finite only if every reading is (a NaN or ±inf carries through): the guard's check
        sensors = Sensors.of(gyro(s), accel(s), quat(s), touch(s), velocity(s), finite=total - total == 0.0)
        torso = (xpos.tolist(), xmat[3], xmat[0])  # the pose is made from these when asked for (pose_log)
        t = tick * self.dt
        # the run's clock: a restart does not replay the commands; a constant one (its call returns its command
        # whatever the time and pose) needs no pose made
        source = self.commands
        command = source.command if type(source) is ConstantCommand else source(t, Pose2(*self._pose_of(torso)))
        engine = self.engine
        angles = engine.step(self.dt, command, sensors).angles
        if legs is not None:
            legs[:] = angles
        else:
            ctrl[self.cols] = angles
        if self.follower:
            ctrl[self.follower[0]] = angles[self.follower[1]]
        clamped = engine.command
        if clamped is not self._logged[0]:  # the clamp returns the same record for a repeated command
            self._logged = (clamped, _NO_COMMAND if clamped.stop else (clamped.vx, clamped.vy, clamped.vyaw))
        self.t.append(t)
        self.ticks.append(tick)
        self._frames.append(engine.frame_at)
        self.command_log.append(self._logged[1])
        self._torso.append(torso)

    def _pose_of(self, torso: tuple) -> tuple[float, float, float]:
        """(x, y, heading) of the torso in the first start's frame from a tick's readings: :meth:`pose` with the
        frame's cos and sin kept, the same operations as ``Pose2.relative``."""
        (x, y, _), r3, r0 = torso
        ox, oy, oyaw, c, sn = self._origin
        dx, dy = x - ox, y - oy
        return (c * dx + sn * dy, -sn * dx + c * dy, wrap(math.atan2(float(r3), float(r0)) - oyaw))

    @property
    def pose_log(self) -> list[tuple[float, float, float]]:
        """The torso's pose (x, y, heading) in the first start's frame at each tick the engine ran, made when
        asked for (the loop keeps the readings: a constant command needs no pose per tick)."""
        poses, torso = self._poses, self._torso
        if len(poses) < len(torso):
            poses.extend(map(self._pose_of, torso[len(poses) :]))
        return poses

    @property
    def frames(self) -> list:
        """The engine's pattern at each tick it ran (one-sample PatternFrame rows), made when asked for."""
        return [table.row(i) for table, i in self._frames]

    def describe_commands(self) -> str:
        """The command source in words, for titles."""
        from gaitforge.engine.navigate import RandomCommands  # noqa: PLC0415 - titles only

        c = self.commands
        if isinstance(c, ConstantCommand):
            k = c.command
            return "stop" if k.stop else f"command vx {k.vx:.3g} m/s, vy {k.vy:.3g} m/s, vyaw {k.vyaw:.3g} rad/s"
        if isinstance(c, RandomCommands):
            return f"random commands every {c.every:g} s"
        if isinstance(c, ScheduledCommands):
            return f"{len(c.schedule)} scheduled commands"
        if isinstance(c, WaypointNavigator):
            return f"{len(c.targets)} waypoints"
        return type(c).__name__

    def summary(self) -> dict[str, Any]:
        """``command_tracking``, ``heading_drift_deg``, ``lateral_drift_m``, the engine's report, waypoints."""
        t = np.asarray(self.t)
        commands = np.asarray(self.command_log, dtype=float).reshape(-1, 3)
        poses = np.asarray(self.pose_log, dtype=float).reshape(-1, 3)
        out: dict[str, Any] = {
            "engine": self.engine.report.to_dict(),
            "command_tracking": tracking_summary(t, commands, poses, self.engine.params.period),
            **heading_and_drift(poses, commands, self.dt, self.engine.params.period),
            "engine_restarts": self.restarts,
        }
        out.update(self.engine.stabiliser.summary())
        if isinstance(self.commands, ScheduledCommands):  # how fast each change was followed
            out["switch_response"] = switch_response(t, commands, poses, self.engine.params.period)
        if isinstance(self.commands, WaypointNavigator):
            if poses.shape[0]:
                self.commands.finish(float(t[-1]), Pose2(*poses[-1]))
            out["waypoints"] = [r.to_dict() for r in self.commands.results]
        return out


def planned_zmp_in_heading(robot, driver: EngineDriver, n_ticks: int):
    """The engine's planned ZMP relative to its planned root, in the planned heading's frame (n_ticks, 2);
    NaN where the engine did not run. Three-point accelerations of the pattern as played, per walk."""
    from gaitforge.engine import PatternFrame  # noqa: PLC0415
    from gaitforge.engine.offline import to_cartesian  # noqa: PLC0415
    from gaitforge.kinematics.ik import root_from_hip  # noqa: PLC0415
    from gaitforge.kinematics.rotations import rot_z  # noqa: PLC0415
    from gaitforge.stability.zmp import trajectory_zmp  # noqa: PLC0415

    out = np.full((n_ticks, 2), np.nan)
    ticks = np.asarray(driver.ticks, dtype=int)
    if ticks.size < 5:
        return out
    breaks = np.flatnonzero(np.diff(ticks) != 1) + 1
    frames = driver.frames
    for part in np.split(np.arange(ticks.size), breaks):
        if part.size < 5:
            continue
        frame = PatternFrame.concat([frames[i] for i in part])
        fields = list(PatternFrame.__dataclass_fields__)[1:]
        frame = PatternFrame(np.arange(part.size) * driver.dt, *(getattr(frame, f) for f in fields))
        if np.ptp(frame.hip_yaw) > 0.05:  # the judge's model walks straight: no planned ZMP for a turning walk
            continue
        try:
            traj = to_cartesian(robot, frame)
            zmp = np.asarray(trajectory_zmp(robot, traj).zmp)[:, :2]
        except GaitforgeError:  # a pose the judge's straight-walk model (or its knee geometry) cannot reach
            continue
        root = root_from_hip(robot, traj.hip, rot_z(frame.hip_yaw))[:, :2]
        c, s = np.cos(frame.hip_yaw), np.sin(frame.hip_yaw)
        d = zmp - root
        out[ticks[part]] = np.column_stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]])
    return out


def yaw_of(quat) -> float:
    """Heading of a (w, x, y, z) orientation (re-exported for the jobs)."""
    return yaw_from_quaternion(tuple(quat))


def drive(sim: Simulator, engine: WalkEngine, commands: CommandSource | WalkCommand, duration: float,
          **run_options: Any):  # fmt: skip
    """Walk ``engine`` in ``sim`` for ``duration`` s under ``commands``; returns (SimResult, driver)."""
    from gaitforge.sim.balance import chain  # noqa: PLC0415

    if isinstance(commands, WalkCommand):
        commands = ConstantCommand(commands)
    driver = EngineDriver(sim, engine, commands)
    program = driver.program()
    hooks = run_options.pop("control", None)
    result = sim.run(program, duration, control=chain(driver, hooks), **run_options)
    return result, driver
