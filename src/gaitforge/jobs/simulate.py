"""``gaitforge simulate``: plan a walk (or read joints.csv), play it in MuJoCo, measure it.

Writes into ``--out``:

* ``steps.csv`` — the per-step log (one row per touch-down, :class:`~gaitforge.sim.runner.StepEvent`);
* ``timeseries.csv`` — per control tick: torso position, up-vector z, yaw, sole forces, CoP;
* ``cop.png`` — the measured centre of pressure against the planned ZMP
  (when :mod:`gaitforge.stability` is installed) or against the soles on the ground;
* ``gait.json`` — the gait file of the run (when planned);
* ``summary.json`` — ``time_s, steps, falls, distance_m, speed_mps, energy_j``, drifts, torques,
  the IK's report, and ``cop_zmp_error_m`` when the planned ZMP is available: the RMS distance
  between the measured CoP and the planned ZMP (:func:`gaitforge.stability.plan_zmp` at the
  program's time, the loop wrapped), both taken from the torso, since the simulated robot
  drifts from the plan's world position; over the ticks when the program plays and a sole
  carries weight.

``--render FILE.gif|.mp4`` adds an offscreen video from the tracking camera.

Before simulating, a planned walk's joint torques are computed by inverse dynamics
(:mod:`gaitforge.sim.torques`) and compared with each servo's limit: ``summary.json`` has
``planned_torque_peak`` (N·m per joint), ``planned_torque_ratio``, ``over_limit`` (the joints the
plan asks more of than their servo gives) and the method; the worst are printed.

Options beyond the plan:

* ``--planner linear`` plays the reconstruction of the thesis' TAIJI3D_1.0 baseline (the same key
  points joined by straight lines, :mod:`gaitforge.plan.linear`) instead of the splines;
* ``--closed-loop`` turns on the IMU feedback (:mod:`gaitforge.sim.balance`) with its default
  gains for every ``fb_*`` gain the gait file's ``extra`` does not set (non-zero ``fb_*`` gains in
  a gait file act without the flag); the summary then reports ``closed_loop: true`` and the gains;
* ``--pushes`` adds random pushes on the torso (every 5–10 s, ``--push-force`` N for 0.1 s, random
  direction, from ``--seed``: :class:`~gaitforge.sim.balance.PushSchedule`), listed in the summary;
* ``--mass-scale`` scales every mass and inertia, ``--friction`` the floor's friction.

Every run reports the torso's attitude as the simulated IMU sees it (``torso_pitch_rms_rad``,
``torso_roll_rms_rad`` and maxima), open or closed loop, so the two compare directly.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from gaitforge.errors import GaitforgeError
from gaitforge.jobs.options import add_command_options, add_plan_options, command_source, plan_inputs
from gaitforge.results import format_summary, prepare_out_dir, write_summary

SUMMARY_KEYS = ["robot", "time_s", "steps", "falls", "distance_m", "speed_mps", "energy_j", "realtime_factor"]
PLANNERS = ("spline", "linear")
PLAYERS = ("engine", "program")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_plan_options(parser)
    parser.add_argument("--duration", type=float, default=10.0, metavar="S", help="simulated time in s (default 10)")
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")
    parser.add_argument("--render", metavar="FILE", help="write an offscreen video (.gif, or .mp4 with imageio-ffmpeg)")
    parser.add_argument("--joints", metavar="CSV",
                        help="play this joints.csv (t and joint columns, rad) instead of a plan")
    parser.add_argument("--no-loop", action="store_true",
                        help="play the planned walk of --steps once, then stand (default: repeat its gait cycle)")
    parser.add_argument("--ik", choices=("auto", "analytic", "numeric", "coupled"), default="auto",
                        help="leg IK: auto (default), the Nao closed form, numerical, or coupled HipYawPitch")
    parser.add_argument("--control-dt", type=float, metavar="S", help="servo update interval (default: the robot's)")
    parser.add_argument("--kp", type=float, metavar="X", help="servo stiffness for every joint, N·m/rad")
    parser.add_argument("--kv", type=float, metavar="X", help="servo damping for every joint, N·m·s/rad")
    parser.add_argument("--friction", type=float, default=1.0, metavar="X", help="floor sliding friction (default 1)")
    parser.add_argument("--fps", type=float, default=25.0, metavar="HZ", help="video frame rate (default 25)")
    parser.add_argument("--render-seconds", type=float, default=20.0, metavar="S",
                        help="the video shows the first S seconds (default 20; software rendering is slow)")
    parser.add_argument("--player", choices=PLAYERS, default=None,
                        help="engine (default): the walk engine, online, omnidirectional, on the simulated sensors; "
                        "program: the planned straight walk as a fixed joint program (the default with --joints, "
                        "--planner linear or --no-loop)")
    add_command_options(parser)
    add_physics_options(parser)


def add_physics_options(parser: argparse.ArgumentParser, *, planner: bool = True) -> None:
    """Options ``simulate`` shares with ``experiment``: the planner, feedback, pushes, mass."""
    if planner:
        parser.add_argument("--planner", choices=PLANNERS, default="spline",
                            help="spline (default, the thesis' planner) or linear (the TAIJI3D_1.0 reconstruction: "
                            "the same key points joined by straight lines)")
        parser.add_argument("--closed-loop", action="store_true",
                            help="IMU feedback to the stance ankles and hips with the default gains "
                            "(gains in the gait file's extra, fb_*, take precedence)")
    parser.add_argument("--pushes", action="store_true",
                        help="random pushes on the torso: every 5-10 s a horizontal force for 0.1 s, random direction")
    parser.add_argument("--push-force", type=float, default=None, metavar="N",
                        help=f"push force in N (default {DEFAULT_PUSH_FORCE:g})")
    parser.add_argument("--mass-scale", type=float, default=1.0, metavar="X",
                        help="scale every mass and inertia of the model (default 1)")
    if not any(a.dest == "seed" for a in parser._actions):
        parser.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the pushes (default 0)")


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


def _check(args: argparse.Namespace) -> None:
    for name in ("duration", "control_dt", "kp", "kv", "friction", "fps", "render_seconds", "mass_scale"):
        value = getattr(args, name, None)
        if value is not None and (not math.isfinite(value) or value <= 0):
            raise GaitforgeError(f"--{name.replace('_', '-')} must be positive, got {value}")
    if args.duration > 100_000:
        raise GaitforgeError(f"--duration {args.duration} s is more than 100000 s")
    if getattr(args, "render", None) and Path(args.render).suffix.lower() not in (".gif", ".mp4"):
        raise GaitforgeError(f"--render {args.render!r}: the video must end in .gif or .mp4")
    force = getattr(args, "push_force", None)
    if force is not None and (not math.isfinite(force) or force < 0):
        raise GaitforgeError(f"--push-force must be a number >= 0, got {force}")
    if force is not None and not getattr(args, "pushes", False):
        raise GaitforgeError("--push-force needs --pushes")


def run_simulation(args: argparse.Namespace) -> tuple[dict[str, Any], Any]:
    """Everything ``simulate`` does; returns the summary and the :class:`SimResult`."""
    _check(args)
    robot, params = plan_inputs(args)
    if getattr(args, "closed_loop", False):
        from gaitforge.sim.balance import DEFAULT_GAINS, with_gains  # noqa: PLC0415

        params = with_gains(params, DEFAULT_GAINS, keep=True)
    options = SimOptions(
        duration=args.duration,
        planner=getattr(args, "planner", "spline"),
        ik=args.ik,
        loop=not args.no_loop,
        joints=args.joints,
        control_dt=args.control_dt,
        kp=args.kp,
        kv=args.kv,
        friction=args.friction,
        mass_scale=getattr(args, "mass_scale", 1.0),
        push_force=(DEFAULT_PUSH_FORCE if getattr(args, "push_force", None) is None else args.push_force)
        if getattr(args, "pushes", False) else 0.0,
        seed=getattr(args, "seed", 0),
        render=args.render,
        fps=args.fps,
        render_seconds=args.render_seconds,
    )
    fixed = bool(args.joints) or options.planner != "spline" or not options.loop
    if args.player == "engine" and fixed:
        raise GaitforgeError("--joints, --planner linear and --no-loop play a fixed program: leave out --player engine")
    engine = args.player == "engine" or (args.player is None and not fixed)
    if not engine and (args.walk_command or args.waypoints):
        raise GaitforgeError("--command and --waypoints drive the walk engine: leave out --player program")
    if engine:
        options.player = "engine"
        options.commands = command_source(args, robot, params)
        return simulate_engine(robot, params, args.out, options)[:2]
    summary, result, _ = simulate_walk(robot, params, args.out, options)
    return summary, result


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
    _write_timeseries(result, out / "timeseries.csv")
    extra: dict[str, Any] = {"player": "engine", **driver.summary()}
    if options.plots:
        from gaitforge.sim.engine_driver import planned_zmp_in_heading  # noqa: PLC0415

        planned = planned_zmp_in_heading(robot, driver, len(result.t))
        error = _cop_figure(robot, result, None, out / "cop.png", planned=planned, heading_frame=True)
        if error is not None:
            extra["cop_zmp_error_m"] = error
        waypoints = [w["target"] for w in extra.get("waypoints", [])]
        plot_path(result, out / "path.png", waypoints=waypoints, origin=driver.first_origin,
                  title=f"{robot.name}: {driver.describe_commands()}")
        files += ["cop.png", "path.png"]
    gains = engine.stabiliser.gains
    extra.update(closed_loop=gains.active, feedback_gains=gains.to_extra(), mass_scale=options.mass_scale,
                 friction=options.friction, pushes=pushes.describe() if pushes else [])
    if options.render:
        _render(robot, options, result, out, files, extra)
    figures = {**result.summary(), "realtime_factor": result.realtime_factor, "wall_s": result.wall_s, **extra}
    summary = write_summary(out, "simulate", robot.name, files, **figures)
    return summary, result, {"driver": driver, "pushes": pushes}


def make_walk_program(robot, params, *, planner: str = "spline", ik: str = "auto", loop: bool = True):
    """A :class:`~gaitforge.sim.runner.WalkProgram` from the spline planner (``walk_program``) or
    from the linear reconstruction (:mod:`gaitforge.plan.linear`), built the same way: at least
    8 steps, and with ``loop`` one gait cycle (heel-off of step 2 to that of step 4) repeated."""
    from gaitforge.sim.runner import walk_program  # noqa: PLC0415

    if planner == "spline":
        return walk_program(robot, params, ik=ik, loop=loop)
    if planner != "linear":
        raise GaitforgeError(f"unknown planner {planner!r} (choose from {', '.join(PLANNERS)})")
    from gaitforge.plan.linear import plan_linear_walk  # noqa: PLC0415
    from gaitforge.sim.numeric_ik import walk_angles  # noqa: PLC0415
    from gaitforge.sim.runner import JointProgram, WalkProgram  # noqa: PLC0415

    if loop and params.steps < 8:
        params = dataclasses.replace(params, steps=8)
    plan = plan_linear_walk(robot, params)
    dt = params.dt
    if loop:
        start, period = plan.footsteps[2].heel_off, params.period
        times = np.concatenate([np.arange(0.0, start, dt), start + np.arange(0.0, period, dt), [start + period]])
        times = np.unique(np.round(times, 12))
    else:
        times = plan.times()
    solved = walk_angles(robot, plan.sample(times), ik)
    window = (float(start), float(start + period)) if loop else None
    program = JointProgram(times, robot.leg_joint_names, solved.angles, window)
    return WalkProgram(program, plan, solved.method, solved.max_error, solved.clipped, solved.foot_yaw)


def simulate_walk(robot, params, out_dir, options: SimOptions) -> tuple[dict[str, Any], Any, dict[str, Any]]:
    """Plan (or read), simulate and write one walk into ``out_dir``: the ``simulate`` command's work.

    Returns (summary, :class:`~gaitforge.sim.runner.SimResult`, details) where details holds the
    walk program, the planned torques and the push schedule (None where not made)."""
    from gaitforge.plan import save_gait  # noqa: PLC0415
    from gaitforge.sim.balance import BalanceController, chain, gains_of  # noqa: PLC0415
    from gaitforge.sim.runner import JointProgram  # noqa: PLC0415

    out = prepare_out_dir(out_dir)
    files = ["steps.csv", "timeseries.csv"] + (["cop.png"] if options.plots else [])
    extra: dict[str, Any] = {}
    walk = None
    torques = None
    gains = gains_of(params)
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
    _write_timeseries(result, out / "timeseries.csv")
    if options.plots:
        zmp_error = _cop_figure(robot, result, walk, out / "cop.png")
        if zmp_error is not None:
            extra["cop_zmp_error_m"] = zmp_error
    extra.update(controller.summary())
    extra["closed_loop"] = gains.active
    extra["feedback_gains"] = gains.to_extra()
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
    if duration < 30:
        return None
    try:
        from tqdm import tqdm  # noqa: PLC0415
    except ImportError:  # pragma: no cover
        return None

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


def _write_timeseries(result, path: Path) -> None:
    cols = np.column_stack([result.t, result.torso, result.torso_up_z, result.torso_yaw, result.foot_force, result.cop])
    header = "t,torso_x,torso_y,torso_z,torso_up_z,torso_yaw,left_force,right_force,cop_x,cop_y"
    np.savetxt(path, cols, delimiter=",", header=header, comments="", fmt="%.6g")


def _planned_zmp(robot, walk, result):
    """Planned ZMP relative to the planned root, at the simulation's program times, or None."""
    if walk is None:
        return None
    try:
        from gaitforge import stability  # noqa: PLC0415
    except ImportError:
        return None
    zmp_of = getattr(stability, "plan_zmp", None)
    if zmp_of is None:
        return None
    from gaitforge.kinematics.ik import root_from_hip  # noqa: PLC0415

    tau = result.program_time
    ok = np.isfinite(tau)
    if not ok.any():
        return None
    program = walk.program
    times = tau[ok] - result.control_dt  # targets applied during the tick that ends at tau
    if program.loop is not None:
        start, end = program.loop
        times = np.where(times >= start, start + np.mod(times - start, end - start), times)
    try:
        zmp = np.asarray(zmp_of(walk.plan, times).zmp)[:, :2]
    except Exception:  # noqa: BLE001 - an optional module with an API still settling
        return None
    root = root_from_hip(robot, walk.plan.sample(times).hip)[:, :2]
    rel = np.full((tau.size, 2), np.nan)
    rel[ok] = zmp - root
    return rel


def _cop_figure(robot, result, walk, path: Path, *, planned=None, heading_frame: bool = False) -> float | None:
    """The measured CoP against the planned ZMP, both from the torso (``heading_frame``: in the torso's
    heading frame, as the walk engine's plans turn); returns their RMS distance, or None."""
    import matplotlib  # noqa: PLC0415

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    if planned is None:
        planned = _planned_zmp(robot, walk, result)
    cop_rel = result.cop - result.torso[:, :2]
    if heading_frame:
        c, s = np.cos(result.torso_yaw), np.sin(result.torso_yaw)
        cop_rel = np.column_stack([c * cop_rel[:, 0] + s * cop_rel[:, 1], -s * cop_rel[:, 0] + c * cop_rel[:, 1]])
    fig, axes = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True)
    error = None
    for i, (ax, label) in enumerate(zip(axes, ("x (forward)", "y (left)"))):
        ax.plot(result.t, cop_rel[:, i], lw=1, label="measured CoP")
        if planned is not None:
            ax.plot(result.t, planned[:, i], lw=1, label="planned ZMP")
        ax.set_ylabel(f"{label} from torso, m")
        for fall in result.fall_log:
            ax.axvline(fall.t, color="red", lw=0.8, alpha=0.6)
        ax.grid(alpha=0.3)
    if planned is not None:
        both = np.isfinite(planned).all(axis=1) & np.isfinite(cop_rel).all(axis=1)
        if both.any():
            error = float(np.sqrt(np.mean(np.sum((planned[both] - cop_rel[both]) ** 2, axis=1))))
    else:
        _support_band(axes, result)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time, s (red: falls)")
    title = f"{robot.name}: centre of pressure, {result.steps} steps, {result.falls} falls in {result.time_s:g} s"
    if error is not None:
        title += f", CoP-ZMP RMS {error * 1000:.1f} mm"
    axes[0].set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return error


def _support_band(axes, result) -> None:
    """Shade when each foot carries weight (no planned ZMP to compare with)."""
    for k, color in ((0, "tab:green"), (1, "tab:orange")):
        on = result.foot_force[:, k] > 0.05 * np.nanmax(result.foot_force.sum(axis=1), initial=1.0)
        axes[1].fill_between(result.t, -0.02 if k else 0.0, 0.0 if k else 0.02, where=on, color=color, alpha=0.25,
                             step="mid", label="left sole down" if k == 0 else "right sole down")
    axes[1].legend(loc="upper right", fontsize=8)


def torque_line(summary: dict[str, Any], robot=None) -> str | None:
    """One printed line about the planned torques in a summary, or None."""
    ratio = summary.get("planned_torque_ratio")
    if not ratio:
        return None
    peak = summary["planned_torque_peak"]
    worst = sorted(ratio, key=lambda n: -ratio[n])[:3]
    parts = ", ".join(f"{n} {peak[n]:.2f} N·m ({100 * ratio[n]:.0f}% of its limit)" for n in worst)
    over = summary.get("over_limit") or []
    return f"  planned torques: {parts}; over the limit: {', '.join(over) if over else 'none'}"


def run(args: argparse.Namespace) -> int:
    summary, result = run_simulation(args)
    print(f"simulated {summary['time_s']:g} s of {summary['robot']} → {args.out}")
    print(format_summary(summary, SUMMARY_KEYS + ["closed_loop", "torso_pitch_rms_rad", "torso_roll_rms_rad"]))
    line = torque_line(summary)
    if line:
        print(line)
    return 0
