"""Play a walk in MuJoCo and write its run folder: what ``gaitforge simulate`` does, for any caller.

:func:`simulate_walk` plays a planned walk (or a ``joints.csv``) as a fixed
joint program, :func:`simulate_engine` walks the walk engine under a command
source; both write into their folder:

* ``steps.csv`` — the per-step log (one row per touch-down, :class:`~gaitforge.sim.results.StepEvent`);
* ``timeseries.csv`` — per control tick: torso position, up-vector z, yaw, sole forces, CoP;
* ``cop.png`` — the measured centre of pressure against the planned ZMP
  (:mod:`gaitforge.sim.cop_figure`), or against the soles on the ground;
* ``gait.json`` — the gait file of the run (when planned);
* ``summary.json`` — ``time_s, steps, falls, distance_m, speed_mps, energy_j``, drifts, torques,
  the IK's report, and ``cop_zmp_error_m`` when the planned ZMP is available.

Before a planned walk is played, its joint torques are computed by inverse
dynamics (:mod:`gaitforge.sim.torques`) and compared with each servo's limit:
``summary.json`` has ``planned_torque_peak`` (N·m per joint),
``planned_torque_ratio``, ``over_limit`` and the method. Pushes
(:class:`~gaitforge.sim.balance.PushSchedule`: every 5–10 s a horizontal
force of ``push_force`` N for 0.1 s in a random direction from ``seed``),
mass and friction scales and an offscreen video are options
(:class:`SimOptions`); every run reports the torso's attitude as the
simulated IMU sees it, open or closed loop.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from gaitforge.errors import UnknownChoiceError
from gaitforge.results import prepare_out_dir, write_summary
from gaitforge.sim.cop_figure import cop_figure

__all__ = ["DEFAULT_PUSH_FORCE", "PLANNERS", "SimOptions", "make_walk_program", "simulate_engine", "simulate_walk",
           "write_timeseries"]

PLANNERS = ("spline", "linear")


DEFAULT_PUSH_FORCE = 20.0  # N, for 0.1 s (2 N·s): see docs/experiment.md


@dataclass
class SimOptions:
    """How :func:`simulate_walk` plays a walk (the ``simulate`` options as fields)."""

    duration: float = 10.0
    planner: str = "spline"
    ik: str = "auto"
    loop: bool = True
    joints: str | None = None
    control_dt: float | None = None
    kp: float | None = None
    kv: float | None = None
    friction: float = 1.0
    mass_scale: float = 1.0
    push_force: float = 0.0  # N; 0: no pushes
    seed: int = 0
    render: str | None = None
    fps: float = 25.0
    render_seconds: float = 20.0
    frame_rate: float | None = None  # keep qpos frames in the result (for a caller's own video)
    frame_until: float | None = None
    plots: bool = True
    torques: bool = True
    progress: Callable[[float], None] | None = None
    progress_bar: bool = True
    player: str = "program"  # "engine": the walk engine drives the robot (the simulate command's default)
    commands: Any = None  # the engine's command source (None: the gait's own speed straight ahead)


def simulate_engine(robot, params, out_dir, options: SimOptions) -> tuple[dict[str, Any], Any, dict[str, Any]]:
    """Walk the walk engine in MuJoCo under ``options.commands`` and write ``out_dir``.

    The same files as :func:`simulate_walk`, plus ``path.png`` (the torso's path, the footsteps
    and the waypoints) and, in ``summary.json``, the engine's figures: ``command_tracking``,
    ``heading_drift_deg``, ``lateral_drift_m`` (with ``along_m``), ``waypoints``, ``engine``.
    """
    from gaitforge.engine import WalkCommand, WalkEngine  # noqa: PLC0415
    from gaitforge.plan import save_gait  # noqa: PLC0415
    from gaitforge.sim.engine_driver import drive  # noqa: PLC0415
    from gaitforge.viz.path_plot import plot_path  # noqa: PLC0415

    out = prepare_out_dir(out_dir)
    engine = WalkEngine(robot, params)
    commands = options.commands or WalkCommand(2 * params.step_length / params.period, 0.0, 0.0)
    sim, pushes, frame_rate, frame_until, bar, progress = _run_setup(robot, options)
    try:
        result, driver = drive(sim, engine, commands, options.duration, frame_rate=frame_rate,
                               frame_until=frame_until, control=pushes, progress=progress)
    finally:
        if bar:
            bar.close()
    save_gait(out / "gait.json", robot, params)
    files = ["steps.csv", "timeseries.csv", "gait.json"]
    result.write_step_log(out / "steps.csv")
    write_timeseries(result, out / "timeseries.csv")
    extra: dict[str, Any] = {"player": "engine", **driver.summary()}
    if options.plots:
        from gaitforge.sim.engine_driver import planned_zmp_in_heading  # noqa: PLC0415

        planned = planned_zmp_in_heading(robot, driver, len(result.t))
        error = cop_figure(robot, result, None, out / "cop.png", planned=planned, heading_frame=True)
        if error is not None:
            extra["cop_zmp_error_m"] = error
        waypoints = [w["target"] for w in extra.get("waypoints", [])]
        plot_path(result, out / "path.png", waypoints=waypoints, origin=driver.first_origin,
                  title=f"{robot.name}: {driver.describe_commands()}")
        files += ["cop.png", "path.png"]
    gains = engine.stabiliser.gains
    extra.update(closed_loop=gains.active, feedback_gains=gains.named(), mass_scale=options.mass_scale,
                 friction=options.friction, pushes=pushes.describe() if pushes else [],
                 stabiliser="step" if engine.step_adjust else ("feedback" if gains.active else "none"))
    if options.render:
        _render(robot, options, result, out, files, extra)
    figures = {**result.summary(), "realtime_factor": result.realtime_factor, "wall_s": result.wall_s, **extra}
    summary = write_summary(out, "simulate", robot.name, files, **figures)
    return summary, result, {"driver": driver, "pushes": pushes}


def make_walk_program(robot, params, *, planner: str = "spline", ik: str = "auto", loop: bool = True):
    """A :class:`~gaitforge.sim.program.WalkProgram` from the spline planner (``walk_program``) or
    from the linear reconstruction (:mod:`gaitforge.plan.linear`), built the same way: at least
    8 steps, and with ``loop`` one gait cycle (heel-off of step 2 to that of step 4) repeated."""
    from gaitforge.sim.program import walk_program  # noqa: PLC0415

    if planner == "spline":
        return walk_program(robot, params, ik=ik, loop=loop)
    if planner != "linear":
        raise UnknownChoiceError("planner", planner, PLANNERS)
    from gaitforge.plan.linear import plan_linear_walk  # noqa: PLC0415
    from gaitforge.sim.program import program_from_plan, repeated_cycle  # noqa: PLC0415

    if loop and params.steps < 8:
        params = dataclasses.replace(params, steps=8)
    plan = plan_linear_walk(robot, params)
    cycle = repeated_cycle(plan, params.period) if loop else None
    return program_from_plan(robot, plan, ik=ik, cycle=cycle, dt=params.dt)


def simulate_walk(robot, params, out_dir, options: SimOptions) -> tuple[dict[str, Any], Any, dict[str, Any]]:
    """Plan (or read), simulate and write one walk into ``out_dir``: the ``simulate`` command's work.

    Returns (summary, :class:`~gaitforge.sim.results.SimResult`, details) where details holds the
    walk program, the planned torques and the push schedule (None where not made)."""
    from gaitforge.plan import save_gait  # noqa: PLC0415
    from gaitforge.sim.balance import BalanceController, chain  # noqa: PLC0415
    from gaitforge.sim.program import JointProgram  # noqa: PLC0415

    out = prepare_out_dir(out_dir)
    files = ["steps.csv", "timeseries.csv"] + (["cop.png"] if options.plots else [])
    extra: dict[str, Any] = {}
    walk = None
    torques = None
    gains = params.feedback
    if options.joints:
        from gaitforge.kinematics import read_joint_csv  # noqa: PLC0415

        joints = read_joint_csv(options.joints)
        program = JointProgram.from_trajectory(joints)
        extra["program"] = {"source": str(options.joints), "samples": len(joints.t)}
    else:
        walk = make_walk_program(robot, params, planner=options.planner, ik=options.ik, loop=options.loop)
        program = walk.program
        save_gait(out / "gait.json", robot, walk.plan.params)
        files.append("gait.json")
        extra["program"] = {
            "source": "plan",
            "planner": options.planner,
            "loop_s": list(program.loop) if program.loop else None,
            "ik_method": walk.ik_method,
            "ik_max_error": walk.ik_max_error,
            "ik_samples_clipped": walk.ik_clipped,
            "ik_foot_yaw_rad": walk.ik_foot_yaw,
        }
        if options.torques:
            from gaitforge.sim.torques import planned_torques  # noqa: PLC0415

            torques = planned_torques(robot, walk, h=options.control_dt, mass_scale=options.mass_scale)
            extra.update(torques.summary())
    sim, pushes, frame_rate, frame_until, bar, progress = _run_setup(robot, options)
    controller = BalanceController(sim, gains)  # zero gains: it only records the IMU's attitude
    try:
        result = sim.run(program, options.duration, frame_rate=frame_rate, frame_until=frame_until,
                         control=chain(controller, pushes), progress=progress)
    finally:
        if bar:
            bar.close()
    result.write_step_log(out / "steps.csv")
    write_timeseries(result, out / "timeseries.csv")
    if options.plots:
        zmp_error = cop_figure(robot, result, walk, out / "cop.png")
        if zmp_error is not None:
            extra["cop_zmp_error_m"] = zmp_error
    extra.update(controller.summary())
    extra["closed_loop"] = gains.active
    extra["feedback_gains"] = gains.named()
    extra["mass_scale"] = options.mass_scale
    extra["friction"] = options.friction
    extra["pushes"] = pushes.describe() if pushes else []
    if pushes:
        extra["push_force_n"] = options.push_force
        extra["push_seed"] = options.seed
    if options.render:
        _render(robot, options, result, out, files, extra)
    summary = write_summary(
        out,
        "simulate",
        robot.name,
        files,
        **result.summary(),
        realtime_factor=result.realtime_factor,
        wall_s=result.wall_s,
        **extra,
    )
    return summary, result, {"walk": walk, "torques": torques, "pushes": pushes, "controller": controller}


def _run_setup(robot, options: SimOptions):
    """What both players need before the run: the simulator, the pushes, the video frames, the progress bar."""
    from gaitforge.sim.balance import PushSchedule  # noqa: PLC0415
    from gaitforge.sim.runner import Simulator  # noqa: PLC0415

    sim = Simulator(robot, kp=options.kp, kv=options.kv, friction=options.friction, mass_scale=options.mass_scale,
                    control_dt=options.control_dt)
    pushes = None
    if options.push_force > 0:
        pushes = PushSchedule(robot, sim.root, sim.control_dt, options.duration, force=options.push_force,
                              seed=options.seed)
    frame_rate = options.fps if options.render else options.frame_rate
    frame_until = options.render_seconds if options.render else options.frame_until
    bar = _progress_bar(options.duration) if options.progress_bar and options.progress is None else None
    progress = options.progress or (bar.update if bar else None)
    return sim, pushes, frame_rate, frame_until, bar, progress


def _render(robot, options: SimOptions, result, out: Path, files: list[str], extra: dict[str, Any]) -> None:
    """The offscreen video of the run's frames; listed in ``files`` when it lies in ``out``."""
    from gaitforge.sim.model import build_mjcf  # noqa: PLC0415
    from gaitforge.sim.render import render_video  # noqa: PLC0415

    xml = build_mjcf(robot, kp=options.kp, kv=options.kv, friction=options.friction, mass_scale=options.mass_scale)
    extra["render"] = {"file": str(options.render),
                       "gl": render_video(xml, result.frames, result.frame_dt, options.render)}  # fmt: skip
    if Path(options.render).resolve().parent == out.resolve():
        files.append(Path(options.render).name)


def _progress_bar(duration: float):
    """A tqdm bar over the run's fraction for runs of 30 s or more (None for shorter ones)."""
    if duration < 30:
        return None
    from tqdm import tqdm  # noqa: PLC0415 - the bar's import only for a long run

    class Bar:
        def __init__(self) -> None:
            self.bar = tqdm(total=100, unit="%", desc="simulate", leave=False)
            self.done = 0

        def update(self, fraction: float) -> None:
            now = int(fraction * 100)
            self.bar.update(now - self.done)
            self.done = now

        def close(self) -> None:
            self.bar.close()

    return Bar()


def write_timeseries(result, path: Path) -> None:
    """``timeseries.csv``: per control tick the torso's position, up-vector z and yaw, the sole forces, the CoP."""
    cols = np.column_stack([result.t, result.torso, result.torso_up_z, result.torso_yaw, result.foot_force, result.cop])
    header = "t,torso_x,torso_y,torso_z,torso_up_z,torso_yaw,left_force,right_force,cop_x,cop_y"
    np.savetxt(path, cols, delimiter=",", header=header, comments="", fmt="%.6g")


