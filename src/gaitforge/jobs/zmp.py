"""``gaitforge zmp``: judge a gait — ZMP, CoM, support region, margins and the thesis' J.

Plans the walk the options describe (the plan's files as ``gaitforge plan``
writes them) or, with ``--trajectory``, reads a ``cartesian.csv``, then writes

* ``zmp.csv`` — ``t, zmp_x, zmp_y, com_x, com_y, com_z, margin, support`` (SI units;
  margin in m, positive inside; support L, R, D or N);
* ``zmp.png`` — ZMP and CoM over the footprints, the margin over time beneath;
* ``summary.json`` — ``min_margin``, ``mean_margin``, ``J``, ``J_s``, ``J_d``,
  ``violations``, ``outside_intervals``, ``no_flight`` and more
  (:meth:`gaitforge.stability.judge.WalkJudgement.summary`).

The conventions (units of J, the penalty, the periodic cycle) are in
:mod:`gaitforge.stability.judge` and ``docs/stability.md``.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from gaitforge.jobs.options import add_plan_options, plan_inputs
from gaitforge.jobs.plan import plan_summary, write_plan
from gaitforge.plan.trajectory import read_cartesian_csv
from gaitforge.results import format_summary, prepare_out_dir, write_summary
from gaitforge.robot import load_robot
from gaitforge.stability.accelerations import ACCEL_MODES

if TYPE_CHECKING:
    from gaitforge.stability.judge import WalkJudgement

ZMP_COLUMNS = ("t", "zmp_x", "zmp_y", "com_x", "com_y", "com_z", "margin", "support")
SUMMARY_KEYS = ["robot", "samples", "min_margin", "mean_margin", "J", "J_s", "J_d", "score", "J_window", "no_flight"]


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


def write_judgement(judgement: WalkJudgement, out: Path, files: list[str], **extra: Any) -> dict[str, Any]:
    """Write ``zmp.csv``, ``zmp.png`` and ``summary.json`` into ``out``; returns the summary."""
    from gaitforge.viz.zmp_plot import write_zmp_png  # noqa: PLC0415 - matplotlib only when drawing

    write_zmp_csv(judgement, out / "zmp.csv")
    write_zmp_png(judgement, out / "zmp.png")
    fields = {**extra, **judgement.summary()}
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


def run(args: argparse.Namespace) -> int:
    from gaitforge.stability.judge import judge_plan, judge_trajectory  # noqa: PLC0415 - SciPy and shapely, not for --help

    if args.trajectory:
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
    return 0
