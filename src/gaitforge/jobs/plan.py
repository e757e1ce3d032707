"""``gaitforge plan``: plan a walk and write its Cartesian tracks, joint angles and pictures.

Files: ``cartesian.csv``, ``joints.csv`` (the 12 leg joint angles from the
IK), ``gait.json``, ``summary.json`` and, unless ``--no-plots``, the PNG
figures and the GIF of :data:`gaitforge.viz.PLOT_FILES`.

With ``--command`` (or ``--waypoints``) the walk is the walk engine's instead of the
thesis planner's: :func:`write_engine_plan` plays the commands open loop at the
gait's ``dt`` (:func:`gaitforge.engine.offline.run_open_loop`), exactly as
``simulate`` and ``agent`` send them, and writes ``cartesian.csv``
(:func:`~gaitforge.engine.offline.to_cartesian`), ``joints.csv`` (the engine's
leg angles), ``gait.json``, ``summary.json`` and ``top_view.png``
(:func:`gaitforge.viz.top_view_figure`). Under the gait's own straight command
its periodic part is the thesis planner's (``tests/engine/test_offline.py``).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from gaitforge.errors import GaitforgeError
from gaitforge.jobs.options import add_command_options, add_plan_options, command_source, plan_inputs

if TYPE_CHECKING:
    from gaitforge.engine.offline import OfflineWalk
    from gaitforge.plan import GaitParams, GaitPlan
    from gaitforge.robot.schema import Robot

SUMMARY_KEYS = ["robot", "steps", "duration_s", "distance_m", "speed_mps", "samples"]
ENGINE_SUMMARY_KEYS = ["robot", "planner", "commands", "steps", "duration_s", "distance_m", "heading_turned_deg",
                       "samples"]  # fmt: skip
TOP_VIEW_FILE = "top_view.png"
#: The longest ``--duration`` (s): an hour of samples at 10 ms is 360 000 rows.
MAX_DURATION_S = 3600.0


def joints_line(summary: dict[str, Any]) -> str:
    """One line on the joints: the fastest joint against its limit, clamped violations."""
    speeds = summary.get("max_joint_speed") or {}
    if not speeds:
        return ""
    name, fastest = max(speeds.items(), key=lambda item: item[1]["fraction_of_limit"])
    line = (
        f"  joints         fastest {name} {fastest['max_rad_s']:.2f} rad/s "
        f"({100 * fastest['fraction_of_limit']:.0f}% of its limit)"
    )
    violations = summary.get("joint_limit_violations") or []
    if violations:
        line += f"; clamped {len(violations)} limit violation(s), first: {violations[0]['message']}"
    return line


def plan_summary(plan: GaitPlan) -> dict[str, Any]:
    """The plan's figures for ``summary.json``."""
    traj = plan.sample()
    # the feet's travel: the hip comes to rest a little ahead of the ankles
    distance = float(min(traj.lankle[-1, 0], traj.rankle[-1, 0]) - min(traj.lankle[0, 0], traj.rankle[0, 0]))
    return {
        "steps": plan.params.steps,
        "duration_s": plan.duration,
        "distance_m": distance,
        "speed_mps": distance / plan.duration,
        "samples": len(traj),
        "dt": plan.params.dt,
        "period_s": plan.params.period,
        "step_length_m": plan.params.step_length,
    }


def write_plan(
    robot: Robot,
    params: GaitParams,
    out: str | Path,
    *,
    plots: bool = True,
    clamp_joints: bool = False,
    hip_yaw_pitch: str = "auto",
) -> tuple[GaitPlan, dict[str, Any]]:
    """Plan the walk and write its files into ``out``; returns the plan and the summary.

    Raises :class:`~gaitforge.kinematics.JointLimitError` if a joint leaves
    its range or speed limit, unless ``clamp_joints`` (then ``joints.csv``
    holds the clamped angles and ``summary.json`` lists the violations).
    ``hip_yaw_pitch`` is the IK's mode (``free``, ``shared``, ``zero``, see
    :func:`gaitforge.kinematics.ik.legs_ik`).
    """
    # the planner, IK and writers only when planning: `gaitforge plan --help` imports none of them
    from gaitforge.kinematics import fk_residual, hip_yaw_pitch_mismatch, joint_summary, joint_trajectory  # noqa: PLC0415
    from gaitforge.kinematics.joints import JointLimitError  # noqa: PLC0415
    from gaitforge.plan import plan_walk, save_gait  # noqa: PLC0415
    from gaitforge.results import prepare_out_dir, write_summary  # noqa: PLC0415

    out = prepare_out_dir(out)
    plan = plan_walk(robot, params)
    try:
        joints = joint_trajectory(plan, robot, clamp=clamp_joints, hip_yaw_pitch=hip_yaw_pitch)
    except JointLimitError as exc:  # the library names its parameters; on the command line they are flags
        flags = "--clamp-joints" + (", --hip-yaw-pitch zero|shared" if "hip_yaw_pitch" in str(exc) else "")
        raise GaitforgeError(f"{exc} (on the command line: {flags})") from None
    traj = plan.sample()
    traj.write_csv(out / "cartesian.csv")
    joints.write_csv(out / "joints.csv")
    save_gait(out / "gait.json", robot, params)
    files = ["cartesian.csv", "joints.csv", "gait.json"]
    if plots:
        from gaitforge.viz import write_plots  # noqa: PLC0415 - matplotlib only when drawing

        files += write_plots(plan, joints, out)
    error_m, error_rad = fk_residual(robot, traj, joints.angles)
    summary = write_summary(
        out,
        "plan",
        robot.name,
        files,
        **plan_summary(plan),
        **joint_summary(robot, joints),
        hip_yaw_pitch_mismatch_rad=hip_yaw_pitch_mismatch(robot, joints.angles),
        ik_max_error_m=error_m,
        ik_max_error_rad=error_rad,
    )
    return plan, summary


# -- the walk engine's plan (--command, --waypoints) ---------------------------------------


def default_duration(params: GaitParams, source: Any) -> float:
    """How long the commands play when ``--duration`` is not given (s).

    As long as the thesis' walk of ``--steps`` steps walks before its stop,
    ``start_time·T + (steps − 1.5)·T/2`` (so ``--command 2·Ds/T,0,0`` takes the steps ``plan`` takes);
    a schedule at least one period T beyond its last change; waypoints 120 s.
    """
    from gaitforge.engine.navigate import ScheduledCommands, WaypointNavigator  # noqa: PLC0415

    steps = params.start_time * params.period + (params.steps - 1.5) * params.period / 2
    if isinstance(source, WaypointNavigator):
        return 120.0
    if isinstance(source, ScheduledCommands):
        return max(steps, source.schedule[-1][0] + params.period)
    return steps


def engine_summary(walk: OfflineWalk, params: GaitParams, duration: float) -> dict[str, Any]:
    """The engine plan's figures: time, steps, distance and heading turned (from the pattern), its report.

    Distance: how far the point between the ankles moved, start to end (the feet's travel, as ``plan``
    measures it: for a straight walk (N − 1)·Ds); heading: the hip's yaw, end minus start.
    """
    import numpy as np  # noqa: PLC0415

    f = walk.frame
    middle = (f.lankle[:, :2] + f.rankle[:, :2]) / 2
    shift = middle[-1] - middle[0]
    turned = float(np.unwrap(f.hip_yaw)[-1] - f.hip_yaw[0])
    total = float(f.t[-1] - f.t[0]) + params.dt
    report = walk.engine.report.to_dict()
    return {
        "planner": "engine",
        "command_duration_s": duration,
        "duration_s": total,
        "steps": len(walk.engine.step_log),
        "distance_m": float(np.hypot(*shift)),
        "displacement_m": [float(shift[0]), float(shift[1])],
        "heading_turned_rad": turned,
        "heading_turned_deg": float(np.degrees(turned)),
        "speed_mps": float(np.hypot(*shift)) / total,
        "samples": len(f),
        "dt": params.dt,
        "period_s": params.period,
        "step_length_m": params.step_length,
        "limits": dataclasses.asdict(walk.engine.limits),
        "clamped": report["clamp_reports"],
        "engine": report,
    }


def write_engine_plan(robot: Robot, params: GaitParams, source: Any, out: str | Path, *,
                      duration: float | None = None, commands: str = "", plots: bool = True,
                      ) -> tuple[OfflineWalk, dict[str, Any]]:  # fmt: skip
    """Play ``source`` (a command source, :mod:`gaitforge.engine.navigate`) on the walk engine offline and
    write its files into ``out`` (see the module docstring); returns the walk and the summary.

    A command beyond the limits is clamped and reported once (``summary.json`` → ``clamped``), as the
    engine does online; a joint beyond its speed limit is listed (``joint_limit_violations``), not an
    error: this is what the engine will send.
    """
    from gaitforge.engine.offline import play_commands, to_cartesian  # noqa: PLC0415
    from gaitforge.kinematics import JointTrajectory, joint_summary  # noqa: PLC0415
    from gaitforge.kinematics.joints import check_joint_limits  # noqa: PLC0415
    from gaitforge.plan import save_gait  # noqa: PLC0415
    from gaitforge.results import prepare_out_dir, write_summary  # noqa: PLC0415

    duration = default_duration(params, source) if duration is None else check_duration(duration)
    out = prepare_out_dir(out)
    walk = play_commands(robot, params, source, duration)
    traj = to_cartesian(robot, walk.frame)
    t = walk.frame.t
    violations = check_joint_limits(robot, t, walk.angles, walk.velocities, walk.names)
    joints = JointTrajectory(t.copy(), walk.names, walk.angles, walk.velocities, tuple(violations), False, "engine")
    traj.write_csv(out / "cartesian.csv")
    joints.write_csv(out / "joints.csv")
    save_gait(out / "gait.json", robot, params)
    files = ["cartesian.csv", "joints.csv", "gait.json"]
    fields = {"commands": commands, **engine_summary(walk, params, duration)}
    if hasattr(source, "results"):  # waypoints
        fields["waypoints"] = [r.to_dict() for r in source.results]
    if plots:
        files.append(_write_top_view(robot, walk, traj, out, fields))
    summary = write_summary(out, "plan", robot.name, files, **fields, **joint_summary(robot, joints))
    return walk, summary


def _write_top_view(robot: Robot, walk: OfflineWalk, traj: Any, out: Path, fields: dict[str, Any]) -> str:
    from gaitforge.engine.offline import footprints  # noqa: PLC0415
    from gaitforge.viz import save_png, top_view_figure  # noqa: PLC0415 - matplotlib only when drawing

    foot = robot.leg_geometry().foot
    prints = footprints(walk.frame, foot.heel)
    title = (f"{robot.name}, the walk engine: --command {fields['commands']}\n{fields['steps']} steps in "
             f"{fields['duration_s']:.3g} s, {fields['distance_m']:.3f} m, turned {fields['heading_turned_deg']:.1f}°")
    save_png(top_view_figure(traj.t, traj.hip, walk.frame.hip_yaw, prints, foot, title=title), out / TOP_VIEW_FILE)
    return TOP_VIEW_FILE


def check_duration(duration: float) -> float:
    """``--duration`` as given, or a one-line error naming it."""
    if not (math.isfinite(duration) and 0 < duration <= MAX_DURATION_S):
        raise GaitforgeError(f"--duration must be a time in s within (0, {MAX_DURATION_S:g}], got {duration}")
    return float(duration)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_plan_options(parser)
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG figures and the GIF (faster)")
    parser.add_argument(
        "--clamp-joints",
        action="store_true",
        help="clamp joint angles to their ranges and speeds to their limits, and report the violations "
        "in summary.json (default: a violation is an error)",
    )
    parser.add_argument(
        "--hip-yaw-pitch",
        choices=("auto", "free", "shared", "zero"),
        default="auto",
        help="auto (default): the first of free, shared, zero that keeps within the joint limits; "
        "free: each leg's exact IK, the foot's orientation met exactly; shared: both "
        "HipYawPitch joints at one angle (the real Nao's single motor); zero: held at 0. Held joints "
        "keep the ankle and the sole's normal exact and let the foot yaw slightly",
    )
    add_command_options(parser)  # --command, --command-every, --waypoints: the walk engine's plan
    parser.add_argument("--duration", type=float, metavar="S",
                        help="with --command/--waypoints: seconds the commands play before the engine stops "
                        "(default: as long as the thesis' walk of --steps steps walks before its stop; a schedule "
                        "one period past its last change; waypoints 120 s)")  # fmt: skip
    parser.add_argument("--seed", type=int, default=0, metavar="S", help="seed of --command random (default 0)")


def run(args: argparse.Namespace) -> int:
    from gaitforge.results import format_summary  # noqa: PLC0415

    robot, params = plan_inputs(args)
    if getattr(args, "walk_command", None) or getattr(args, "waypoints", None):
        return run_engine(args, robot, params)
    if getattr(args, "duration", None) is not None:
        raise GaitforgeError(f"--duration {args.duration} needs --command or --waypoints (the thesis' walk lasts "
                             "--steps steps)")  # fmt: skip
    _, summary = write_plan(
        robot,
        params,
        args.out,
        plots=not args.no_plots,
        clamp_joints=args.clamp_joints,
        hip_yaw_pitch=args.hip_yaw_pitch,
    )
    print(f"planned {params.steps} steps for {robot.name} → {args.out}")
    print(format_summary(summary, SUMMARY_KEYS))
    print(joints_line(summary))
    return 0


def run_engine(args: argparse.Namespace, robot: Robot, params: GaitParams) -> int:
    """``plan --command …`` / ``--waypoints …``: the walk engine's plan (:func:`write_engine_plan`)."""
    from gaitforge.results import format_summary  # noqa: PLC0415

    if args.clamp_joints or args.hip_yaw_pitch != "auto":
        flag = "--clamp-joints" if args.clamp_joints else f"--hip-yaw-pitch {args.hip_yaw_pitch}"
        raise GaitforgeError(f"{flag} is for the thesis planner; with --command the engine's leg IK keeps the "
                             "joints in range and holds HipYawPitch itself")  # fmt: skip
    source = command_source(args, robot, params)
    commands = args.walk_command or f"waypoints {args.waypoints}"
    _, summary = write_engine_plan(robot, params, source, args.out, duration=args.duration, commands=commands,
                                   plots=not args.no_plots)  # fmt: skip
    print(f"planned {summary['steps']} steps for {robot.name} with the walk engine → {args.out}")
    print(format_summary(summary, ENGINE_SUMMARY_KEYS))
    for line in summary["clamped"]:
        print(f"  note           {line}")
    violations = summary["joint_limit_violations"]
    if violations:
        print(f"  joints         {len(violations)} limit violation(s), first: {violations[0]['message']}")
    return 0
