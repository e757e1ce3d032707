"""``gaitforge export --format naoqi|csv|json --out DIR``: hand a gait over to a robot or another program.

* ``naoqi`` — ``walk_naoqi.py`` and ``gait_naoqi.json`` for a real Nao (one
  ``ALMotion.angleInterpolation`` call, stand-up and stop-to-stand at the ends,
  refused in one line if the Nao cannot follow it); 50 Hz by default;
* ``csv`` — ``joints_<names>.csv``: ``t``, the leg joint angles, their velocities
  (``<name>_vel``) at ``--rate`` (default the gait's ``dt``), with the robot's or a
  server's joint names and signs (``--names``), in rad or ``--degrees``;
* ``json`` — ``gait_splines.json``: every track as piecewise cubics, and
  ``gaitforge_gait.hpp``, the header-only C++17 reader.

Every format also writes ``gait.json`` and ``summary.json``.
"""

from __future__ import annotations

import argparse
import json
from typing import Any

from gaitforge.export.common import export_walk
from gaitforge.jobs.options import add_plan_options, plan_inputs
from gaitforge.plan import save_gait
from gaitforge.results import prepare_out_dir, write_summary

FORMATS = ("naoqi", "csv", "json")
#: Default rate per format (Hz); None: the gait's own dt.
DEFAULT_RATE = {"naoqi": 50.0, "csv": None, "json": None}
SPLINES_NAME = "gait_splines.json"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_plan_options(parser)
    # no --robot: nao for naoqi (the real robot), nao-thesis otherwise (every command's default)
    parser.set_defaults(robot=None)
    parser.add_argument("--format", required=True, choices=FORMATS,
                        help="naoqi (a real Nao; --robot defaults to nao), csv (joints), json (splines + C++)")
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")
    parser.add_argument("--rate", type=float, metavar="HZ",
                        help="samples per second (default: 50 for naoqi, the gait's 1/dt otherwise)")
    parser.add_argument("--hip-yaw-pitch", choices=("auto", "free", "shared", "zero"),
                        help="IK mode for HipYawPitch (default: shared for naoqi — the Nao's one motor — else auto)")
    from gaitforge.export.table import NAME_SOURCES  # noqa: PLC0415

    parser.add_argument("--names", choices=NAME_SOURCES, default="robot",
                        help="csv: joint names and signs of the robot (default) or of a server's joint map")
    parser.add_argument("--degrees", action="store_true", help="csv: angles in degrees and deg/s (default rad)")


def run(args: argparse.Namespace) -> int:
    if args.robot is None:
        args.robot = "nao" if args.format == "naoqi" else "nao-thesis"
    robot, params = plan_inputs(args)
    out = prepare_out_dir(args.out)
    rate = args.rate if args.rate is not None else DEFAULT_RATE[args.format]
    mode = args.hip_yaw_pitch or ("shared" if args.format == "naoqi" else "auto")
    if args.format == "naoqi":
        from gaitforge.export.naoqi import check_nao_legs  # noqa: PLC0415

        check_nao_legs(robot)
    walk = export_walk(robot, params, rate, mode)
    fields: dict[str, Any] = {"format": args.format, "rate_hz": 1.0 / walk.params.dt,
                              "hip_yaw_pitch": walk.joints.hip_yaw_pitch, "duration_s": walk.plan.duration,
                              "samples": len(walk.joints), "joints": list(walk.joints.names)}
    if args.format == "naoqi":
        from gaitforge.export.naoqi import write_naoqi  # noqa: PLC0415

        files = write_naoqi(out, walk)
        doc = json.loads((out / files[1]).read_text())
        fields.update(limits_from=doc["limits_from"], keys=len(doc["timeLists"][0]), call_duration_s=doc["duration_s"],
                      ramp_in_s=doc["ramp_in_s"], ramp_out_s=doc["ramp_out_s"], commanded_joints=doc["names"])
    elif args.format == "csv":
        from gaitforge.export.table import write_joint_csv  # noqa: PLC0415

        name = f"joints_{args.names}.csv"
        write_joint_csv(out / name, walk, args.names, args.degrees)
        files = [name]
        fields.update(names=args.names, units="deg" if args.degrees else "rad")
    else:
        from gaitforge.export.splines import copy_cpp_header, gait_splines, spline_document, write_splines  # noqa: PLC0415

        tracks = gait_splines(walk)
        write_splines(out / SPLINES_NAME, spline_document(walk, tracks))
        header = copy_cpp_header(out)
        files = [SPLINES_NAME, header.name]
        fields.update(tracks=len(tracks), knots=len(tracks[0].x),
                      fit_max_error={t.name: t.fit_max_error for t in tracks})
    save_gait(out / "gait.json", robot, walk.params)
    summary = write_summary(out, "export", robot.name, [*files, "gait.json"], **fields)
    print(f"exported {args.format} for {robot.name} → {args.out}: {', '.join(files)}")
    print(f"  {summary['samples']} samples at {summary['rate_hz']:g} Hz, {summary['duration_s']:.2f} s walk")
    return 0
