"""Play a joint trajectory on the MuJoCo model with PD position servos, and measure the walk.

:class:`JointProgram` holds what the servos play: joint targets over time, of
which one periodic window (one gait cycle) repeats after the first pass, so
a walk of any duration is *start + cycles, forever*; :func:`walk_program`
makes one from a planned walk. :func:`simulate` (or a reusable
:class:`Simulator`) plays it:

* Physics at the model's 2 ms step; the servo targets change at the robot's
  control rate (``robot.control_dt``, RoboCup 3D's 20 ms unless the
  description says otherwise) and are the program's targets at each control
  tick, linearly interpolated. The Nao's coupled HipYawPitch joints both get
  the left one's target (one motor). Joints the program does not name hold
  the rest pose (:func:`rest_pose`: the ZMP model's, arms hanging down).
* Standing start: the robot is put down in the program's first pose, its
  lowest sole corner on the floor, and settles for ``settle`` s (1 s) before
  the clock starts.
* Falls, by the magmaChallenge rule: the torso's up-vector z below
  ``fall_up`` (0.6) or the torso below ``fall_height`` (0.5) × its standing
  height. A fall is counted; the robot is stood up where it fell (x, y
  kept, facing forward, the program's first pose), settles for ``settle`` s
  and starts the program again; the clock keeps running, as in the thesis'
  300-second experiment.
* Steps: touch-downs, from the normal force of each sole's floor contacts
  (``mj_contactForce``'s normal force; the loop sums the same numbers from
  the contacts' pyramid rows of ``efc_force``, vectorised, and a test checks
  they agree): a foot touches down when its force rises above
  :data:`CONTACT_FRACTION` of the robot's weight after at least
  :data:`MIN_AIR` s off the ground (:class:`StepCounter`; shorter flights
  are bounces). Each touch-down is a row of the per-step log.
* Measured: distance (torso x), speed, the torso's path length from step to
  step, lateral drift (torso y), heading drift (torso yaw), the centre of
  pressure of the sole contacts at every control tick, joint torques
  (``actuator_force``) and the mechanical energy Σ|τ·q̇|·dt over every
  physics step.

The loop calls ``mj_step`` directly and does the bookkeeping once per control
tick, so it runs at nearly the raw ``mj_step`` rate (``bench/sim_speed.py``).
The simulation is deterministic: the same robot, program and options give
the same numbers.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gaitforge.errors import GaitforgeError
from gaitforge.robot.schema import SIDES, Robot

CONTACT_FRACTION = 0.05  # of the robot's weight: a foot touches the ground above this normal force
MIN_AIR = 0.1  # s off the ground before a new contact counts as a touch-down (a swing lasts 0.4 T)
SETTLE = 1.0  # s
FALL_UP = 0.6
FALL_HEIGHT = 0.5
GRAVITY = 9.81


# ---------------------------------------------------------------------------------------
# What to play
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class JointProgram:
    """Joint targets: ``t`` (n,) increasing from 0, ``names`` (k,), ``angles`` (n, k) in rad.

    With ``loop = (start, end)``, times from ``start`` on wrap into
    [start, end): the window repeats for ever (its end pose must equal its
    start pose). Without, the last pose is held after the end.
    """

    t: np.ndarray
    names: tuple[str, ...]
    angles: np.ndarray
    loop: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        angles = np.asarray(self.angles, dtype=float)
        if t.ndim != 1 or t.size < 1 or angles.shape != (t.size, len(self.names)):
            raise GaitforgeError(
                f"joint program: expected t (n,) and angles (n, {len(self.names)}), got {t.shape} and {angles.shape}"
            )
        if t.size > 1 and (np.diff(t) <= 0).any():
            raise GaitforgeError("joint program: times must increase")
        if not np.isfinite(angles).all():
            raise GaitforgeError("joint program: angles must be finite")
        if self.loop is not None and not (t[0] <= self.loop[0] < self.loop[1] <= t[-1] + 1e-12):
            raise GaitforgeError(f"joint program: loop {self.loop} must lie within the times {t[0]}..{t[-1]}")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "angles", angles)
        object.__setattr__(self, "names", tuple(self.names))

    @classmethod
    def from_trajectory(cls, traj: Any, loop: tuple[float, float] | None = None) -> JointProgram:
        """From any object with ``t``, ``names`` and ``angles`` (a joint trajectory)."""
        return cls(np.asarray(traj.t), tuple(traj.names), np.asarray(traj.angles), loop)

    @property
    def first_pose(self) -> np.ndarray:
        return self.angles[0]

    def at(self, tau: np.ndarray) -> np.ndarray:
        """Targets (m, k) at program times ``tau`` (m,), looping and holding as documented."""
        tau = np.asarray(tau, dtype=float)
        if self.loop is not None:
            start, end = self.loop
            tau = np.where(tau >= start, start + np.mod(tau - start, end - start), tau)
        tau = np.clip(tau, self.t[0], self.t[-1])
        return np.column_stack([np.interp(tau, self.t, self.angles[:, j]) for j in range(len(self.names))])


def constant_program(names: Sequence[str], pose: Sequence[float]) -> JointProgram:
    """A program that holds one pose."""
    return JointProgram(np.array([0.0]), tuple(names), np.asarray(pose, dtype=float)[None, :])


@dataclass(frozen=True)
class WalkProgram:
    """A planned walk made playable: the program, the plan, and the IK's report."""

    program: JointProgram
    plan: Any
    ik_method: str
    ik_max_error: float
    ik_clipped: int
    ik_foot_yaw: float = 0.0


def walk_program(robot: Robot, params: Any, *, ik: str = "auto", loop: bool = True, min_steps: int = 8) -> WalkProgram:
    """Plan a straight walk, solve its legs, and make a :class:`JointProgram`.

    With ``loop`` the plan has at least ``min_steps`` steps and the program
    repeats one gait cycle, from the heel-off of step 2 to that of step 4
    (both inside the periodic part), after the start: the robot walks for
    as long as it is simulated. Without, it plays the walk of
    ``params.steps`` steps once and then stands.
    """
    import dataclasses  # noqa: PLC0415

    from gaitforge.plan import plan_walk  # noqa: PLC0415
    from gaitforge.sim.numeric_ik import walk_angles  # noqa: PLC0415

    if loop and params.steps < min_steps:
        params = dataclasses.replace(params, steps=min_steps)
    plan = plan_walk(robot, params)
    dt = params.dt
    if loop:
        start = plan.footsteps[2].heel_off
        period = params.period
        times = np.concatenate([np.arange(0.0, start, dt), start + np.arange(0.0, period, dt), [start + period]])
        times = np.unique(np.round(times, 12))
    else:
        times = plan.times()
    traj = plan.sample(times)
    solved = walk_angles(robot, traj, ik)
    window = None
    if loop:
        window = (float(start), float(start + period))
        first = solved.angles[int(np.argmin(np.abs(times - start)))]
        mismatch = float(np.abs(solved.angles[-1] - first).max())
        if mismatch > 1e-6:
            raise GaitforgeError(
                f"{robot.name}: the planned gait cycle is not periodic in joint space ({mismatch:.3g} rad); "
                f"use more steps"
            )
    program = JointProgram(times, robot.leg_joint_names, solved.angles, window)
    return WalkProgram(program, plan, solved.method, solved.max_error, solved.clipped, solved.foot_yaw)


def rest_pose(robot: Robot) -> dict[str, float]:
    """Angles for the joints a walk does not move: the ZMP model's pose
    (:data:`gaitforge.stability.zmp.DEFAULT_POSE`, the Nao's arms hanging down), so the
    simulated and the judged robot carry their arms alike; other joints 0."""
    try:
        from gaitforge.stability.zmp import DEFAULT_POSE  # noqa: PLC0415
    except ImportError:  # pragma: no cover - the stability module is optional here
        DEFAULT_POSE = {"LShoulderPitch": math.pi / 2, "RShoulderPitch": math.pi / 2}  # noqa: N806
    names = {j.name for j in robot.joints}
    return {k: float(v) for k, v in DEFAULT_POSE.items() if k in names and k not in robot.leg_joint_names}


# ---------------------------------------------------------------------------------------
# Steps
# ---------------------------------------------------------------------------------------


class StepCounter:
    """Touch-downs from per-foot contact flags given once per control tick.

    A foot touches down when it is in contact after at least ``min_air_ticks``
    ticks without. :meth:`reset` sets the feet's state without counting (after
    the robot is put down).
    """

    def __init__(self, min_air_ticks: int = 2) -> None:
        self.min_air = max(1, int(min_air_ticks))
        self.air = [0, 0]
        self.down = [True, True]

    def reset(self, left: bool = True, right: bool = True) -> None:
        self.down = [bool(left), bool(right)]
        self.air = [0 if left else self.min_air, 0 if right else self.min_air]

    def idle(self, left: bool, right: bool) -> bool:
        """True when :meth:`update` would change nothing: both feet down, as before (the loop's shortcut)."""
        return left and right and self.down[0] and self.down[1]

    def update(self, left: bool, right: bool) -> list[int]:
        """Feet (0 left, 1 right) that touch down at this tick."""
        events = []
        for k, now in enumerate((left, right)):
            if now:
                if not self.down[k] and self.air[k] >= self.min_air:
                    events.append(k)  # (a shorter flight is a bounce, not a step)
                self.down[k] = True
                self.air[k] = 0
            else:
                self.down[k] = False
                self.air[k] += 1
        return events


def count_touchdowns(contacts: np.ndarray, min_air_ticks: int = 2) -> list[tuple[int, int]]:
    """(tick, foot) of every touch-down in a contact sequence (n, 2) of booleans, feet down at the start."""
    counter = StepCounter(min_air_ticks)
    out = []
    for i, (left, right) in enumerate(np.asarray(contacts, dtype=bool)):
        out.extend((i, k) for k in counter.update(bool(left), bool(right)))
    return out


# ---------------------------------------------------------------------------------------
# Results
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class StepEvent:
    """One touch-down: time (s), foot ('L'/'R'), the sole centre (m), the torso (m, rad),
    the step length (m: this foot ahead of the other, in x), and falls so far."""

    index: int
    t: float
    foot: str
    foot_x: float
    foot_y: float
    torso_x: float
    torso_y: float
    torso_yaw: float
    step_length: float
    falls: int

    CSV_FIELDS = ("index", "t", "foot", "foot_x", "foot_y", "torso_x", "torso_y", "torso_yaw", "step_length", "falls")


@dataclass(frozen=True)
class FallEvent:
    """A fall: time (s), where the torso was (m), and why (``tilt`` or ``height``)."""

    t: float
    x: float
    y: float
    reason: str


@dataclass
class SimResult:
    """What a simulation measured. Time series are per control tick (``t``)."""

    robot: str
    time_s: float
    control_dt: float
    timestep: float
    steps: int
    falls: int
    distance_m: float
    speed_mps: float
    lateral_drift_m: float
    heading_drift_rad: float
    energy_j: float
    step_log: list[StepEvent]
    fall_log: list[FallEvent]
    t: np.ndarray
    torso: np.ndarray  # (n, 3) m
    torso_up_z: np.ndarray  # (n,)
    torso_yaw: np.ndarray  # (n,) rad
    cop: np.ndarray  # (n, 2) m, NaN while no sole touches
    foot_force: np.ndarray  # (n, 2) N, normal force per sole
    torques: np.ndarray  # (n, nu) N·m
    joint_names: tuple[str, ...]
    torque_limits: np.ndarray  # (nu,)
    program_time: np.ndarray  # (n,) s since the program (re)started; NaN while settling
    wall_s: float = 0.0
    frames: list[np.ndarray] = field(default_factory=list)  # qpos snapshots for rendering
    frame_dt: float = 0.0

    @property
    def realtime_factor(self) -> float:
        return self.time_s / self.wall_s if self.wall_s > 0 else math.inf

    @property
    def path_m(self) -> float:
        """Length of the torso's path (m), from touch-down to touch-down (not across a fall):
        unlike ``distance_m`` (torso x), it counts a walk that curves away from +x."""
        total = 0.0
        for a, b in zip(self.step_log, self.step_log[1:]):
            if a.falls == b.falls:
                total += math.hypot(b.torso_x - a.torso_x, b.torso_y - a.torso_y)
        return total

    @property
    def peak_torque_ratio(self) -> float:
        """Largest |τ| / limit over joints and time (1.0: a servo saturated)."""
        if self.torques.size == 0:
            return 0.0
        return float((np.abs(self.torques).max(axis=0) / self.torque_limits).max())

    def saturation_fraction(self, joints: Sequence[str] | None = None) -> float:
        """Fraction of control ticks with any (chosen) servo at its torque limit (to 0.1 %)."""
        cols = [self.joint_names.index(n) for n in joints] if joints else slice(None)
        sat = np.abs(self.torques[:, cols]) >= 0.999 * self.torque_limits[cols]
        return float(sat.any(axis=1).mean()) if len(sat) else 0.0

    def summary(self) -> dict[str, Any]:
        """The figures of ``summary.json``."""
        return {
            "time_s": self.time_s,
            "steps": self.steps,
            "falls": self.falls,
            "distance_m": self.distance_m,
            "speed_mps": self.speed_mps,
            "path_m": self.path_m,
            "lateral_drift_m": self.lateral_drift_m,
            "heading_drift_rad": self.heading_drift_rad,
            "energy_j": self.energy_j,
            "peak_torque_ratio": self.peak_torque_ratio,
            "torque_saturation_fraction": self.saturation_fraction(),
            "control_dt": self.control_dt,
            "timestep": self.timestep,
            "fall_times_s": [f.t for f in self.fall_log],
        }

    def write_step_log(self, path) -> None:
        """The per-step log as CSV (:attr:`StepEvent.CSV_FIELDS`)."""
        with open(path, "w") as handle:
            handle.write(",".join(StepEvent.CSV_FIELDS) + "\n")
            for e in self.step_log:
                handle.write(
                    f"{e.index},{e.t:.4f},{e.foot},{e.foot_x:.6f},{e.foot_y:.6f},{e.torso_x:.6f},{e.torso_y:.6f},"
                    f"{e.torso_yaw:.6f},{e.step_length:.6f},{e.falls}\n"
                )


# ---------------------------------------------------------------------------------------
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

        from gaitforge.sim.model import coupled_joints, load_model  # noqa: PLC0415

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
        coupled = coupled_joints(robot)
        self.coupled = (self.act_index[coupled[0]], self.act_index[coupled[1]]) if coupled else None
        self.program_tick = -1
        self.rest = np.zeros(m.nu)
        for name, value in (rest_pose(robot) if rest is None else rest).items():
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
        if self.coupled:
            d.qpos[self.qpos_index[self.coupled[0]]] = d.qpos[self.qpos_index[self.coupled[1]]]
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
    def _normal_force(self, i: int, force6: np.ndarray) -> float:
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
            fn = self._normal_force(i, force6)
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
        fall_up: float = FALL_UP,
        fall_height: float = FALL_HEIGHT,
        frame_rate: float | None = None,
        frame_until: float | None = None,
        control: Callable[[int, Any], None] | None = None,
        on_tick: Callable[[int, Any], None] | None = None,
        progress: Callable[[float], None] | None = None,
    ) -> SimResult:
        """Play ``program`` for ``duration`` s of clock time (after the initial settle).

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
            raise GaitforgeError(f"--duration must be positive, got {duration}")
        mj, m, d = self.mj, self.model, self.data
        columns = self._program_columns(program)
        cdt, sub = self.control_dt, self.substeps
        ticks = int(round(duration / cdt))
        settle_ticks = int(round(settle / cdt))
        # Targets for every tick since a (re)start, computed once, vectorised.
        table = np.tile(self.rest, (ticks + 1, 1))
        table[:, columns] = program.at(np.arange(ticks + 1) * cdt)
        if self.coupled:
            table[:, self.coupled[0]] = table[:, self.coupled[1]]
        first = table[0].copy()

        wall0 = time.perf_counter()
        self.put_down(first)
        for _ in range(settle_ticks):
            mj.mj_step(m, d, nstep=sub)
        root = self.root
        start_xy = d.xpos[root][:2].copy()
        stand_z = float(d.xpos[root][2])
        min_z = fall_height * stand_z

        ts = np.arange(1, ticks + 1) * cdt
        torso = np.zeros((ticks, 3))
        up = np.zeros(ticks)
        yaw = np.zeros(ticks)
        cop = np.full((ticks, 2), np.nan)
        force = np.zeros((ticks, 2))
        torques = np.zeros((ticks, m.nu))
        ptime = np.full(ticks, np.nan)
        threshold = CONTACT_FRACTION * self.weight
        counter = StepCounter(int(round(MIN_AIR / cdt)))
        steps: list[StepEvent] = []
        falls: list[FallEvent] = []
        frames: list[np.ndarray] = []
        frame_every = max(1, int(round(1.0 / (frame_rate * cdt)))) if frame_rate else 0
        frame_ticks = ticks if frame_until is None else int(round(frame_until / cdt))

        af, av = d.actuator_force, d.actuator_velocity
        forces = np.zeros((sub, m.nu))  # τ and q̇ of each physics step in the tick, for the energy
        speeds = np.zeros((sub, m.nu))
        power = np.zeros((sub, m.nu))
        rows = list(zip(forces, speeds))
        work = np.zeros((sub, m.nu))  # Σ |τ q̇| per physics-step slot and actuator
        mats = np.zeros((ticks, 9))
        sums: list[tuple[float, float, float, float]] = []  # per tick: left, right force, Σ f·x, Σ f·y
        ctrl = d.ctrl
        xpos, xmat = d.xpos, d.xmat
        geom_xpos = d.geom_xpos
        force6 = np.zeros(6)
        four_rows = m.opt.cone == mj.mjtCone.mjCONE_PYRAMIDAL and bool((m.geom_condim == 3).all())
        sides = np.zeros((m.ngeom, 2))  # geom → (is the left sole, is the right sole)
        sides[self.sole[0], 0] = sides[self.sole[1], 1] = 1.0
        on_sole = sides.sum(axis=1)
        ones4 = np.ones(4)
        step = mj.mj_step
        multiply, absolute, add = np.multiply, np.abs, np.add
        restart = 0  # tick at which the program (re)started
        settling_until = 0  # ticks before this are a post-fall settle
        next_progress = 1.0
        for k in range(ticks):
            ctrl[:] = first if k < settling_until else table[k - restart]
            self.program_tick = k - restart if k >= settling_until else -1
            if control is not None:
                control(k, d)
            for f_row, v_row in rows:
                step(m, d)
                f_row[:] = af
                v_row[:] = av
            multiply(forces, speeds, out=power)
            add(work, absolute(power, out=power), out=work)
            # -- once per control tick: contacts of the soles with the floor → forces, CoP
            fl = fr = sx = sy = 0.0
            ncon = d.ncon
            if ncon:
                contact = d.contact  # a view sized to this step's contacts
                other = contact.geom[:, 1]  # robot shapes touch only the floor, geom 0
                if four_rows:
                    # mj_contactForce's normal force: the sum of each contact's four pyramid edges
                    # (condim 3, pyramidal cone; contacts are the last constraint rows, in order).
                    normal = d.efc_force[d.nefc - 4 * ncon :].reshape(ncon, 4) @ ones4
                else:
                    normal = np.array([self._normal_force(i, force6) for i in range(ncon)])
                fl, fr = (normal @ sides[other]).tolist()
                if fl + fr > 0.0:
                    sx, sy = ((normal * on_sole[other]) @ contact.pos[:, :2]).tolist()
            sums.append((fl, fr, sx, sy))
            p = xpos[root]
            r = xmat[root]
            torso[k] = p
            mats[k] = r
            torques[k] = af
            if k >= settling_until:
                ptime[k] = (k - restart + 1) * cdt
                left_down, right_down = fl > threshold, fr > threshold
                touched = () if counter.idle(left_down, right_down) else counter.update(left_down, right_down)
                for foot in touched:
                    sole = geom_xpos[self.sole[foot]]
                    other = geom_xpos[self.sole[1 - foot]]
                    steps.append(
                        StepEvent(
                            index=len(steps) + 1,
                            t=float(ts[k]),
                            foot="LR"[foot],
                            foot_x=float(sole[0]),
                            foot_y=float(sole[1]),
                            torso_x=float(p[0]),
                            torso_y=float(p[1]),
                            torso_yaw=math.atan2(r[3], r[0]),
                            step_length=float(sole[0] - other[0]),
                            falls=len(falls),
                        )
                    )
                if r[8] < fall_up or p[2] < min_z:
                    reason = "tilt" if r[8] < fall_up else "height"
                    falls.append(FallEvent(float(ts[k]), float(p[0]), float(p[1]), reason))
                    self.put_down(first, float(p[0]), float(p[1]))
                    counter.reset(True, True)
                    settling_until = k + 1 + settle_ticks
                    restart = settling_until
            elif k + 1 == settling_until:
                counter.reset(fl > threshold, fr > threshold)
            if frame_every and k % frame_every == 0 and k < frame_ticks:
                frames.append(d.qpos.copy())
            if on_tick is not None:
                on_tick(k, d)
            if progress is not None and ts[k] >= next_progress:
                progress(ts[k] / duration)
                next_progress += 1.0
        up[:] = mats[:, 8]
        yaw[:] = np.arctan2(mats[:, 3], mats[:, 0])
        if ticks:
            raw = np.array(sums)
            force[:] = raw[:, :2]
            total = raw[:, 0] + raw[:, 1]
            loaded = total > 0.0
            cop[loaded] = raw[loaded, 2:] / total[loaded, None]
        wall = time.perf_counter() - wall0
        end = torso[-1] if ticks else np.array([start_xy[0], start_xy[1], stand_z])
        distance = float(end[0] - start_xy[0])
        time_s = ticks * cdt
        return SimResult(
            robot=self.robot.name,
            time_s=time_s,
            control_dt=cdt,
            timestep=float(m.opt.timestep),
            steps=len(steps),
            falls=len(falls),
            distance_m=distance,
            speed_mps=distance / time_s if time_s > 0 else 0.0,
            lateral_drift_m=float(end[1] - start_xy[1]),
            heading_drift_rad=float(yaw[-1]) if ticks else 0.0,
            energy_j=float(work.sum() * m.opt.timestep),
            step_log=steps,
            fall_log=falls,
            t=ts,
            torso=torso,
            torso_up_z=up,
            torso_yaw=yaw,
            cop=cop,
            foot_force=force,
            torques=torques,
            joint_names=self.joint_names,
            torque_limits=self.limits,
            program_time=ptime,
            wall_s=wall,
            frames=frames,
            frame_dt=frame_every * cdt if frame_every else 0.0,
        )


def simulate(robot: Robot, program: JointProgram, duration: float, **options: Any) -> SimResult:
    """Play ``program`` on ``robot`` for ``duration`` s (options: those of :class:`Simulator` and
    :meth:`Simulator.run`)."""
    sim_keys = ("kp", "kv", "friction", "mass_scale", "control_dt", "rest")
    sim = Simulator(robot, **{k: options.pop(k) for k in sim_keys if k in options})
    return sim.run(program, duration, **options)
