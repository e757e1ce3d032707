"""``gaitforge plan``: plan a walk and write its Cartesian tracks, joint angles and pictures.

Files: ``cartesian.csv``, ``joints.csv`` (the 12 leg joint angles from the
IK), ``gait.json``, ``summary.json`` and, unless ``--no-plots``, the PNG
figures and the GIF of :data:`gaitforge.viz.PLOT_FILES`.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING, Any

from gaitforge.errors import GaitforgeError
from gaitforge.jobs.options import add_plan_options, plan_inputs

if TYPE_CHECKING:
    from gaitforge.plan import GaitParams, GaitPlan
    from gaitforge.robot.schema import Robot

SUMMARY_KEYS = ["robot", "steps", "duration_s", "distance_m", "speed_mps", "samples"]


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
        raise GaitforgeError(f"{exc} (on the command line: --clamp-joints, --hip-yaw-pitch zero|shared)") from None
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


def run(args: argparse.Namespace) -> int:
    from gaitforge.results import format_summary  # noqa: PLC0415

    robot, params = plan_inputs(args)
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
