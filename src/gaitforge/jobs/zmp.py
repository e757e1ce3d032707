"""``gaitforge zmp``: judge a gait — ZMP, CoM, support region, margins and the thesis' J.

Plans the walk the options describe (the plan's files as ``gaitforge plan``
writes them), with ``--command``/``--waypoints`` the walk engine's plan (as
``gaitforge plan --command`` writes it, judged from its samples), or, with
``--trajectory``, reads a ``cartesian.csv``, then writes

* ``zmp.csv`` — ``t, zmp_x, zmp_y, com_x, com_y, com_z, margin, support`` (SI units;
  margin in m, positive inside; support L, R, D or N);
* ``zmp.png`` — ZMP and CoM over the footprints, the margin over time beneath;
* ``summary.json`` — ``min_margin``, ``mean_margin``, ``J``, ``J_s``, ``J_d``,
  ``violations``, ``outside_intervals``, ``no_flight`` and more
  (:meth:`gaitforge.stability.judge.WalkJudgement.summary`).

The conventions (units of J, the penalty, the periodic cycle) are in
:mod:`gaitforge.stability.judge` and ``docs/stability.md``.

A walk of the engine (``--command``/``--waypoints``) is judged as it turns
(:mod:`gaitforge.stability.posed_walk`): its links by FK of the engine's own joint
angles with the trunk turned, each sole turned by its heading (``summary.json`` →
``soles``). A plan or a ``cartesian.csv`` has no feet headings: its support regions
take the soles as facing +x (``plan/support_region.py``), as the thesis planner plans
them, so straight, backwards and side-stepping walks are judged as they are and a
turning one is not. The hip's heading, ψ = atan2(−Δx, Δy) of the hip joints'
difference Δ = lhip − rhip, tells them apart; ``summary.json`` → ``max_heading_rad``,
and beyond :data:`HEADING_TOLERANCE_RAD` with soles facing +x
(``turned_soles_judged``) a warning says the margins are not valid.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from gaitforge.jobs.options import add_command_options, add_plan_options, command_source, plan_inputs
from gaitforge.jobs.plan import plan_summary, write_engine_plan, write_plan
from gaitforge.plan.trajectory import read_cartesian_csv
from gaitforge.results import format_summary, prepare_out_dir, write_summary
from gaitforge.robot import load_robot
from gaitforge.stability.accelerations import ACCEL_MODES

if TYPE_CHECKING:
    from gaitforge.stability.judge import WalkJudgement

ZMP_COLUMNS = ("t", "zmp_x", "zmp_y", "com_x", "com_y", "com_z", "margin", "support")
SUMMARY_KEYS = ["robot", "samples", "min_margin", "mean_margin", "J", "J_s", "J_d", "score", "J_window", "no_flight"]
#: A heading beyond this (rad, ≈ 3°: a sole's corner moves ≤ 3 mm) makes the un-turned support regions wrong.
HEADING_TOLERANCE_RAD = 0.05


def write_zmp_csv(judgement: WalkJudgement, path: str | Path) -> Path:
    """Write ``zmp.csv`` (:data:`ZMP_COLUMNS`)."""
    path = Path(path)
    z = judgement.zmp
    numeric = np.column_stack([judgement.traj.t, z.zmp, z.com, judgement.margin])
    with path.open("w", newline="") as handle:
        handle.write(",".join(ZMP_COLUMNS) + "\n")
        for row, support in zip(numeric, judgement.regions.support):
            handle.write(",".join(f"{v:.9g}" for v in row) + f",{support}\n")
    return path


def max_heading(traj: Any) -> float:
    """The largest |heading| (rad) of the hip over ``traj``, from its hip joints (module docstring)."""
    d = traj.lhip - traj.rhip
    return float(np.abs(np.arctan2(-d[:, 0], d[:, 1])).max()) if len(d) else 0.0


def write_judgement(judgement: WalkJudgement, out: Path, files: list[str], **extra: Any) -> dict[str, Any]:
    """Write ``zmp.csv``, ``zmp.png`` and ``summary.json`` into ``out``; returns the summary."""
    from gaitforge.viz.zmp_plot import write_zmp_png  # noqa: PLC0415 - matplotlib only when drawing

    write_zmp_csv(judgement, out / "zmp.csv")
    write_zmp_png(judgement, out / "zmp.png")
    heading = max_heading(judgement.traj)
    unturned = judgement.foot_yaw is None and heading > HEADING_TOLERANCE_RAD
    fields = {**extra, "max_heading_rad": heading, "turned_soles_judged": unturned, **judgement.summary()}
    return write_summary(out, "zmp", judgement.robot.name, [*files, "zmp.csv", "zmp.png"], **fields)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_plan_options(parser)
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")
    parser.add_argument(
        "--trajectory", metavar="FILE", help="judge this cartesian.csv instead of planning (plan options are ignored)"
    )
    parser.add_argument(
        "--accel", choices=ACCEL_MODES, default="spline",
        help="spline: exact derivatives of the planned tracks (default); three-point: the thesis' (3.32) "
        "differences at dt (a --trajectory always uses three-point)",
    )
    parser.add_argument("--rotational", action="store_true", help="include the links' rotational terms (2.7)")
    parser.add_argument(
        "--clamp-joints", action="store_true",
        help="as for `plan`: clamp the plan's joints.csv to the joint limits instead of stopping at a violation "
        "(the ZMP is always that of the planned Cartesian tracks)",
    )
    add_command_options(parser)  # the walk engine's plan, judged from its samples (three-point accelerations)
    parser.add_argument("--duration", type=float, metavar="S",
                        help="with --command/--waypoints: seconds the commands play before the engine stops "
                        "(as for `plan`)")  # fmt: skip
    parser.add_argument("--seed", type=int, default=0, metavar="S", help="seed of --command random (default 0)")


def run(args: argparse.Namespace) -> int:
    from gaitforge.stability.judge import judge_plan, judge_trajectory  # noqa: PLC0415 - SciPy and shapely, not for --help

    engine = bool(getattr(args, "walk_command", None) or getattr(args, "waypoints", None))
    if engine:
        summary = _judge_engine(args)
    elif getattr(args, "duration", None) is not None:
        from gaitforge.errors import GaitforgeError  # noqa: PLC0415

        raise GaitforgeError(f"--duration {args.duration} needs --command or --waypoints")
    elif args.trajectory:
        robot = load_robot(args.robot)
        traj = read_cartesian_csv(args.trajectory)
        out = prepare_out_dir(args.out)
        judgement = judge_trajectory(robot, traj, rotational=args.rotational)
        summary = write_judgement(judgement, out, [], source=str(args.trajectory))
        print(f"judged {args.trajectory} ({len(traj)} samples) for {robot.name} → {args.out}")
    else:
        robot, params = plan_inputs(args)
        # the plan's files, as `plan --no-plots` writes them
        plan, written = write_plan(robot, params, args.out, plots=False, clamp_joints=args.clamp_joints)
        judgement = judge_plan(plan, accel=args.accel, rotational=args.rotational)
        plan_fields = {k: v for k, v in plan_summary(plan).items() if k != "samples"}
        files = [f for f in written.get("files", []) if f != "summary.json"]
        summary = write_judgement(judgement, Path(args.out), files, source="plan", plan=plan_fields)
        print(f"judged {params.steps} planned steps for {robot.name} → {args.out}")
    print(format_summary(summary, SUMMARY_KEYS))
    violations = summary["violations"]
    intervals = summary["outside_intervals"]
    print(
        f"  {'outside':<14} {violations['outside_samples']} samples in {len(intervals)} intervals"
        + (": " + ", ".join(f"{a:.2f}-{b:.2f} s" for a, b in intervals[:6]) + (" …" if len(intervals) > 6 else "")
           if intervals else "")
    )
    print(f"  {'hand-over':<14} {violations['handover_m']:.4g} m against the direction")
    if summary["turned_soles_judged"]:
        print(f"  warning        the walk turns up to {summary['max_heading_rad']:.3g} rad, but the support regions "
              "take the soles as facing +x: its margins and J are not valid")  # fmt: skip
    return 0


def _judge_engine(args: argparse.Namespace) -> dict[str, Any]:
    """``zmp --command …``: the engine's plan (``plan --command --no-plots``), judged from its samples."""
    from gaitforge.engine.offline import judge_walk  # noqa: PLC0415
    from gaitforge.errors import GaitforgeError  # noqa: PLC0415

    if args.trajectory or args.clamp_joints:
        raise GaitforgeError(f"{'--trajectory' if args.trajectory else '--clamp-joints'} and --command/--waypoints "
                             "exclude each other")  # fmt: skip
    robot, params = plan_inputs(args)
    commands = args.walk_command or f"waypoints {args.waypoints}"
    walk, written = write_engine_plan(robot, params, command_source(args, robot, params), args.out,
                                      duration=args.duration, commands=commands, plots=False)  # fmt: skip
    judgement = judge_walk(robot, walk, rotational=args.rotational)
    keys = ("planner", "commands", "command_duration_s", "duration_s", "steps", "distance_m", "displacement_m",
            "heading_turned_rad", "clamped")  # fmt: skip
    files = [f for f in written.get("files", []) if f != "summary.json"]
    plan = {k: written[k] for k in keys}
    plan["joint_limit_violations"] = len(written["joint_limit_violations"])  # plan --command lists them
    plan["max_joint_speed_fraction"] = written["max_joint_speed_fraction"]
    summary = write_judgement(judgement, Path(args.out), files, source="engine", accel="three-point", plan=plan)
    print(f"judged {written['steps']} steps of the walk engine under {commands} for {robot.name} → {args.out}")
    for line in written["clamped"]:
        print(f"  note           {line}")
    return summary
