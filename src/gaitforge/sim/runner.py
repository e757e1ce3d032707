"""Play a joint program on the MuJoCo model with PD position servos, and measure the walk.

:func:`simulate` (or a reusable :class:`Simulator`) plays a
:class:`~gaitforge.sim.program.JointProgram`:

* Physics at the model's 2 ms step; the servo targets change at the robot's
  control rate (``robot.control_dt``, RoboCup 3D's 20 ms unless the
  description says otherwise) and are the program's targets at each control
  tick, linearly interpolated. The Nao's shared HipYawPitch joints both get
  the left one's target (one motor). Joints the program does not name hold
  the robot's rest pose (``Robot.rest_pose``).
* Standing start: the robot is put down in the program's first pose, its
  lowest sole corner on the floor, and settles for ``settle`` s (1 s) before
  the clock starts.
* Falls, by the robot's fall rule (``robot.fall``, a
  :class:`~gaitforge.robot.schema.FallRule`; magmaChallenge's for the presets:
  the torso's up-vector z below 0.6 or the torso below 0.5 × its standing
  height). A fall is counted; the robot is stood up where it fell (x, y
  kept, facing forward, the program's first pose), settles for ``settle`` s
  and starts the program again; the clock keeps running, as in the thesis'
  300-second experiment.
* Steps: touch-downs (:mod:`gaitforge.sim.steps`), from the normal force of
  each sole's floor contacts (``mj_contactForce``'s normal force; the loop
  sums the same numbers from the contacts' pyramid rows of ``efc_force``,
  vectorised, and a test checks they agree). Each touch-down is a row of the
  per-step log.
* Measured (:class:`~gaitforge.sim.results.SimResult`): distance (torso x),
  speed, the torso's path length from step to step, lateral drift (torso y),
  heading drift (torso yaw), the centre of pressure of the sole contacts at
  every control tick, joint torques (``actuator_force``) and the mechanical
  energy Σ|τ·q̇|·dt over every physics step.

The loop calls ``mj_step`` directly and does the bookkeeping once per control
tick, so it runs at nearly the raw ``mj_step`` rate (``bench/sim_speed.py``).
The simulation is deterministic: the same robot, program and options give
the same numbers.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from gaitforge.errors import GaitforgeError
from gaitforge.robot.schema import SIDES, FallRule, Robot
from gaitforge.sim.program import JointProgram
from gaitforge.sim.results import FallEvent, SimResult, StepEvent
from gaitforge.sim.steps import CONTACT_FRACTION, MIN_AIR, StepCounter

SETTLE = 1.0  # s
GRAVITY = 9.81


# The simulator
# ---------------------------------------------------------------------------------------


class Simulator:
    """A robot's MuJoCo model, ready to play programs (build once, run many)."""

    def __init__(
        self,
        robot: Robot,
        *,
        kp: float | Mapping[str, float] | None = None,
        kv: float | Mapping[str, float] | None = None,
        friction: float = 1.0,
        mass_scale: float = 1.0,
        control_dt: float | None = None,
        rest: Mapping[str, float] | None = None,
    ) -> None:
        import mujoco  # noqa: PLC0415

        from gaitforge.sim.model import load_model, shared_joints  # noqa: PLC0415

        self.mj = mujoco
        self.robot = robot
        self.model = load_model(robot, kp=kp, kv=kv, friction=friction, mass_scale=mass_scale)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.control_dt = float(control_dt or robot.control_dt)
        self.substeps = max(1, int(round(self.control_dt / m.opt.timestep)))
        if abs(self.substeps * m.opt.timestep - self.control_dt) > 1e-9:
            raise GaitforgeError(
                f"control interval {self.control_dt} s must be a multiple of the physics step {m.opt.timestep} s"
            )
        self.joint_names = tuple(m.actuator(i).name for i in range(m.nu))
        self.act_index = {n: i for i, n in enumerate(self.joint_names)}
        self.qpos_index = np.array([m.jnt_qposadr[m.actuator_trnid[i, 0]] for i in range(m.nu)])
        self.root = m.body(robot.root).id
        self.sole = [m.geom(f"{side}_sole").id for side in SIDES]
        self.floor = m.geom("floor").id
        if self.floor != 0:  # pragma: no cover - build_mjcf writes the floor first
            raise GaitforgeError("the model's floor must be its first geom")
        self.weight = float(m.body_subtreemass[self.root]) * GRAVITY
        self.limits = np.array([float(m.actuator_forcerange[i, 1]) for i in range(m.nu)])
        shared = shared_joints(robot)
        self.shared = (self.act_index[shared[0]], self.act_index[shared[1]]) if shared else None
        self.program_tick = -1
        self.rest = np.zeros(m.nu)
        for name, value in (robot.rest_pose if rest is None else rest).items():
            if name not in self.act_index:
                raise GaitforgeError(f"rest pose: robot {robot.name!r} has no joint {name!r}")
            self.rest[self.act_index[name]] = value

    # -- poses ----------------------------------------------------------------------------
    def _program_columns(self, program: JointProgram) -> np.ndarray:
        unknown = [n for n in program.names if n not in self.act_index]
        if unknown:
            raise GaitforgeError(
                f"the trajectory names joints robot {self.robot.name!r} lacks: {', '.join(unknown)}"
            )
        return np.array([self.act_index[n] for n in program.names], dtype=int)

    def put_down(self, pose: np.ndarray, x: float = 0.0, y: float = 0.0) -> None:
        """Place the robot upright at (x, y), facing +x, in ``pose``, its lowest sole corner on the floor."""
        mj, m, d = self.mj, self.model, self.data
        mj.mj_resetData(m, d)  # also the solver's warm start: the same inputs give the same run
        d.qpos[0:3] = (x, y, 1.0)
        d.qpos[3:7] = (1.0, 0.0, 0.0, 0.0)
        d.qpos[self.qpos_index] = pose
        if self.shared:
            d.qpos[self.qpos_index[self.shared[0]]] = d.qpos[self.qpos_index[self.shared[1]]]
        d.ctrl[:] = pose
        mj.mj_kinematics(m, d)
        lowest = min(self._lowest_corner(g) for g in self.sole)
        d.qpos[2] = 1.0 - lowest + 1e-4
        mj.mj_forward(m, d)

    def _lowest_corner(self, g: int) -> float:
        d, m = self.data, self.model
        half = m.geom_size[g]
        rot = d.geom_xmat[g].reshape(3, 3)
        return float(d.geom_xpos[g][2] - np.abs(rot[2]) @ half)

    # -- measurement helpers --------------------------------------------------------------
    def normal_force(self, i: int, force6: np.ndarray) -> float:
        """The normal force of contact ``i`` (N), by ``mj_contactForce``."""
        self.mj.mj_contactForce(self.model, self.data, i, force6)
        return float(force6[0])

    def sole_forces(self) -> tuple[float, float, float, float]:
        """(left, right normal force, CoP x, y) of the sole–floor contacts now, by ``mj_contactForce``
        (the loop computes the same, vectorised)."""
        d, force6 = self.data, np.zeros(6)
        fl = fr = sx = sy = 0.0
        for i in range(d.ncon):
            g1, g2 = d.contact.geom[i]
            other = g2 if g1 == self.floor else (g1 if g2 == self.floor else -1)
            if other not in self.sole:
                continue
            fn = self.normal_force(i, force6)
            if other == self.sole[0]:
                fl += fn
            else:
                fr += fn
            sx += fn * d.contact.pos[i][0]
            sy += fn * d.contact.pos[i][1]
        total = fl + fr
        return (fl, fr, sx / total, sy / total) if total > 0 else (fl, fr, math.nan, math.nan)

    # -- the run ------------------------------------------------------------------------------
    def run(
        self,
        program: JointProgram,
        duration: float,
        *,
        settle: float = SETTLE,
        fall: FallRule | None = None,
        frame_rate: float | None = None,
        frame_until: float | None = None,
        control: Callable[[int, Any], None] | None = None,
        on_tick: Callable[[int, Any], None] | None = None,
        progress: Callable[[float], None] | None = None,
    ) -> SimResult:
        """Play ``program`` for ``duration`` s of clock time (after the initial settle).

        ``fall`` is the fall rule (default the robot's own, ``robot.fall``);
        ``frame_rate`` (Hz) keeps qpos snapshots for a video (until
        ``frame_until`` s, default the whole run); ``control(tick, data)`` is
        called after the program's targets are written to ``data.ctrl`` and
        before the tick's physics steps, and may change them (closed-loop
        stabilisation from ``data.sensordata``: ``imu_gyro``, ``imu_quat``…);
        ``self.program_tick`` holds the program's tick during the call (0 at each (re)start,
        −1 while the robot settles), so a controller that plays its own targets (the walk
        engine's :class:`~gaitforge.sim.engine_driver.EngineDriver`) knows when to begin;
        ``on_tick(tick, data)`` after each tick (pushes, probes);
        ``progress(fraction)`` about every simulated second.
        """
        if not duration > 0:
            raise GaitforgeError(f"duration must be positive, got {duration}")
        cdt = self.control_dt
        ticks = int(round(duration / cdt))
        table = self._target_table(program, ticks)
        wall0 = time.perf_counter()
        settle_ticks = int(round(settle / cdt))
        first = table[0].copy()
        self.put_down(first)
        for _ in range(settle_ticks):
            self.mj.mj_step(self.model, self.data, nstep=self.substeps)
        run = _Run(self, first, ticks, settle_ticks, fall or self.robot.fall, frame_rate, frame_until)
        next_progress = 1.0
        for k in range(ticks):
            run.play_tick(k, table, control)
            run.bookkeep(k)
            if on_tick is not None:
                on_tick(k, self.data)
            if progress is not None and run.ts[k] >= next_progress:
                progress(run.ts[k] / duration)
                next_progress += 1.0
        return run.result(time.perf_counter() - wall0)

    def _target_table(self, program: JointProgram, ticks: int) -> np.ndarray:
        """Targets (ticks + 1, nu) for every tick since a (re)start, computed once, vectorised:
        the program's joints, the rest pose elsewhere, the shared joint following its leader."""
        columns = self._program_columns(program)
        table = np.tile(self.rest, (ticks + 1, 1))
        table[:, columns] = program.at(np.arange(ticks + 1) * self.control_dt)
        if self.shared:
            table[:, self.shared[0]] = table[:, self.shared[1]]
        return table


class _Run:
    """One run's state and records: the tick loop's steps, each once per control tick."""

    def __init__(
        self, sim: Simulator, first: np.ndarray, ticks: int, settle_ticks: int, fall: FallRule,
        frame_rate: float | None, frame_until: float | None,
    ) -> None:
        m, d, cdt = sim.model, sim.data, sim.control_dt
        self.sim, self.ticks, self.settle_ticks, self.fall = sim, ticks, settle_ticks, fall
        self.first = first
        self.start_xy = d.xpos[sim.root][:2].copy()
        self.stand_z = float(d.xpos[sim.root][2])
        self.ts = np.arange(1, ticks + 1) * cdt
        self.torso = np.zeros((ticks, 3))
        self.mats = np.zeros((ticks, 9))
        self.torques = np.zeros((ticks, m.nu))
        self.ptime = np.full(ticks, np.nan)
        self.sums: list[tuple[float, float, float, float]] = []  # per tick: left, right force, Σ f·x, Σ f·y
        self.threshold = CONTACT_FRACTION * sim.weight
        self.counter = StepCounter(int(round(MIN_AIR / cdt)))
        self.steps: list[StepEvent] = []
        self.falls: list[FallEvent] = []
        self.frames: list[np.ndarray] = []
        self.frame_every = max(1, int(round(1.0 / (frame_rate * cdt)))) if frame_rate else 0
        self.frame_ticks = ticks if frame_until is None else int(round(frame_until / cdt))
        sub = sim.substeps
        self.forces = np.zeros((sub, m.nu))  # τ and q̇ of each physics step in the tick, for the energy
        self.speeds = np.zeros((sub, m.nu))
        self.power = np.zeros((sub, m.nu))
        self.rows = list(zip(self.forces, self.speeds))
        self.work = np.zeros((sub, m.nu))  # Σ |τ q̇| per physics-step slot and actuator
        self.force6 = np.zeros(6)
        self.ones4 = np.ones(4)
        self.four_rows = m.opt.cone == sim.mj.mjtCone.mjCONE_PYRAMIDAL and bool((m.geom_condim == 3).all())
        self.sides = np.zeros((m.ngeom, 2))  # geom → (is the left sole, is the right sole)
        self.sides[sim.sole[0], 0] = self.sides[sim.sole[1], 1] = 1.0
        self.on_sole = self.sides.sum(axis=1)
        self.restart = 0  # tick at which the program (re)started
        self.settling_until = 0  # ticks before this are a post-fall settle

    def play_tick(self, k: int, table: np.ndarray, control: Callable[[int, Any], None] | None) -> None:
        """Write the tick's targets, let ``control`` change them, and step the physics through the tick,
        adding each physics step's |τ·q̇| to the energy."""
        sim, d = self.sim, self.sim.data
        settling = k < self.settling_until
        d.ctrl[:] = self.first if settling else table[k - self.restart]
        sim.program_tick = -1 if settling else k - self.restart
        if control is not None:
            control(k, d)
        step, m, af, av = sim.mj.mj_step, sim.model, d.actuator_force, d.actuator_velocity
        for f_row, v_row in self.rows:
            step(m, d)
            f_row[:] = af
            v_row[:] = av
        np.multiply(self.forces, self.speeds, out=self.power)
        np.add(self.work, np.abs(self.power, out=self.power), out=self.work)

    def sole_sums(self) -> tuple[float, float, float, float]:
        """(left, right normal force, Σ f·x, Σ f·y) of the sole–floor contacts now.

        The normal force is ``mj_contactForce``'s: with condim 3 and the pyramidal cone, the sum of each
        contact's four pyramid edges in ``efc_force`` (contacts are the last constraint rows, in order).
        """
        d = self.sim.data
        ncon = d.ncon
        if not ncon:
            return 0.0, 0.0, 0.0, 0.0
        contact = d.contact  # a view sized to this step's contacts
        other = contact.geom[:, 1]  # robot shapes touch only the floor, geom 0
        if self.four_rows:
            normal = d.efc_force[d.nefc - 4 * ncon :].reshape(ncon, 4) @ self.ones4
        else:
            normal = np.array([self.sim.normal_force(i, self.force6) for i in range(ncon)])
        fl, fr = (normal @ self.sides[other]).tolist()
        sx = sy = 0.0
        if fl + fr > 0.0:
            sx, sy = ((normal * self.on_sole[other]) @ contact.pos[:, :2]).tolist()
        return fl, fr, sx, sy

    def bookkeep(self, k: int) -> None:
        """Record the tick (torso, torques, sole forces), count touch-downs, catch a fall, keep a frame."""
        sim, d = self.sim, self.sim.data
        fl, fr, sx, sy = self.sole_sums()
        self.sums.append((fl, fr, sx, sy))
        p, r = d.xpos[sim.root], d.xmat[sim.root]
        self.torso[k] = p
        self.mats[k] = r
        self.torques[k] = d.actuator_force
        if k >= self.settling_until:
            self.ptime[k] = (k - self.restart + 1) * sim.control_dt
            left_down, right_down = fl > self.threshold, fr > self.threshold
            if not self.counter.idle(left_down, right_down):
                for foot in self.counter.update(left_down, right_down):
                    self.log_step(k, foot, p, r)
            reason = self.fall.reason(float(r[8]), float(p[2]), self.stand_z)
            if reason is not None:
                self.stand_up(k, p, reason)
        elif k + 1 == self.settling_until:
            self.counter.reset(fl > self.threshold, fr > self.threshold)
        if self.frame_every and k % self.frame_every == 0 and k < self.frame_ticks:
            self.frames.append(d.qpos.copy())

    def log_step(self, k: int, foot: int, p: np.ndarray, r: np.ndarray) -> None:
        """A touch-down of ``foot`` (0 left, 1 right) at tick ``k``: a row of the per-step log."""
        geom_xpos, sole = self.sim.data.geom_xpos, self.sim.sole
        here, other = geom_xpos[sole[foot]], geom_xpos[sole[1 - foot]]
        self.steps.append(
            StepEvent(
                index=len(self.steps) + 1,
                t=float(self.ts[k]),
                foot="LR"[foot],
                foot_x=float(here[0]),
                foot_y=float(here[1]),
                torso_x=float(p[0]),
                torso_y=float(p[1]),
                torso_yaw=math.atan2(r[3], r[0]),
                step_length=float(here[0] - other[0]),
                falls=len(self.falls),
            )
        )

    def stand_up(self, k: int, p: np.ndarray, reason: str) -> None:
        """A fall at tick ``k``: logged; the robot is stood up where it fell and settles, then the program restarts."""
        x, y = float(p[0]), float(p[1])
        self.falls.append(FallEvent(float(self.ts[k]), x, y, reason))
        self.sim.put_down(self.first, x, y)
        self.counter.reset(True, True)
        self.settling_until = k + 1 + self.settle_ticks
        self.restart = self.settling_until

    def result(self, wall: float) -> SimResult:
        """The run's :class:`SimResult`: the time series, the CoP from the force sums, the summary figures."""
        sim, ticks, cdt = self.sim, self.ticks, self.sim.control_dt
        up = self.mats[:, 8].copy()
        yaw = np.arctan2(self.mats[:, 3], self.mats[:, 0])
        cop = np.full((ticks, 2), np.nan)
        force = np.zeros((ticks, 2))
        if ticks:
            raw = np.array(self.sums)
            force[:] = raw[:, :2]
            total = raw[:, 0] + raw[:, 1]
            loaded = total > 0.0
            cop[loaded] = raw[loaded, 2:] / total[loaded, None]
        end = self.torso[-1] if ticks else np.array([self.start_xy[0], self.start_xy[1], self.stand_z])
        distance = float(end[0] - self.start_xy[0])
        time_s = ticks * cdt
        return SimResult(
            robot=sim.robot.name,
            time_s=time_s,
            control_dt=cdt,
            timestep=float(sim.model.opt.timestep),
            steps=len(self.steps),
            falls=len(self.falls),
            distance_m=distance,
            speed_mps=distance / time_s if time_s > 0 else 0.0,
            lateral_drift_m=float(end[1] - self.start_xy[1]),
            heading_drift_rad=float(yaw[-1]) if ticks else 0.0,
            energy_j=float(self.work.sum() * sim.model.opt.timestep),
            step_log=self.steps,
            fall_log=self.falls,
            t=self.ts,
            torso=self.torso,
            torso_up_z=up,
            torso_yaw=yaw,
            cop=cop,
            foot_force=force,
            torques=self.torques,
            joint_names=sim.joint_names,
            torque_limits=sim.limits,
            program_time=self.ptime,
            wall_s=wall,
            frames=self.frames,
            frame_dt=self.frame_every * cdt if self.frame_every else 0.0,
        )


def simulate(robot: Robot, program: JointProgram, duration: float, **options: Any) -> SimResult:
    """Play ``program`` on ``robot`` for ``duration`` s (options: those of :class:`Simulator` and
    :meth:`Simulator.run`)."""
    sim_keys = ("kp", "kv", "friction", "mass_scale", "control_dt", "rest")
    sim = Simulator(robot, **{k: options.pop(k) for k in sim_keys if k in options})
    return sim.run(program, duration, **options)
