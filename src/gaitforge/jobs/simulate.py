"""``gaitforge simulate``: plan a walk (or read joints.csv), play it in MuJoCo, measure it.

The work and the files it writes (``steps.csv``, ``timeseries.csv``, ``cop.png``,
``gait.json``, ``summary.json``; ``path.png`` for the walk engine) are
:mod:`gaitforge.sim.playback`; ``--render FILE.gif|.mp4`` adds an offscreen
video from the tracking camera.

Options beyond the plan:

* ``--player engine`` (the default) walks the walk engine on the simulated sensors under
  ``--command`` / ``--waypoints``; ``--player program`` plays the planned straight walk as a fixed
  joint program (the default with ``--joints``, ``--planner linear`` or ``--no-loop``);
* ``--planner linear`` plays the reconstruction of the thesis' TAIJI3D_1.0 baseline (the same key
  points joined by straight lines, :mod:`gaitforge.plan.linear`) instead of the splines;
* ``--closed-loop`` turns on the IMU feedback (:mod:`gaitforge.sim.balance`) with its default
  gains for every ``fb_*`` gain the gait file's ``feedback`` does not set (non-zero ``fb_*`` gains in
  a gait file act without the flag); the summary then reports ``closed_loop: true`` and the gains;
* ``--pushes`` adds random pushes on the torso (every 5–10 s, ``--push-force`` N for 0.1 s, random
  direction, from ``--seed``: :class:`~gaitforge.sim.balance.PushSchedule`), listed in the summary;
* ``--mass-scale`` scales every mass and inertia, ``--friction`` the floor's friction.

Without ``--params`` a robot named in :data:`gaitforge.gaits.SIM_GAITS` walks its shipped gait file
(``K1``: ``K1-omni-slow.json``; the planner's gait scaled to it falls), as ``agent`` walks the server's.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from gaitforge.errors import GaitforgeError
from gaitforge.gaits import SIM_GAITS, gait_path
from gaitforge.jobs.options import add_command_options, add_plan_options, command_source, plan_inputs
from gaitforge.plan.params import EXTRA_CHOICES
from gaitforge.results import format_summary
from gaitforge.sim.playback import DEFAULT_PUSH_FORCE, PLANNERS, SimOptions, simulate_engine, simulate_walk

SUMMARY_KEYS = ["robot", "time_s", "steps", "falls", "distance_m", "speed_mps", "energy_j", "realtime_factor"]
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
    parser.add_argument("--ik", choices=("auto", "analytic", "numeric", "shared"), default="auto",
                        help="leg IK: auto (default), the Nao closed form, numerical, or shared HipYawPitch")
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
    parser.add_argument("--pattern", choices=PATTERNS, default=None,
                        help="the walk engine's pattern: spline (the thesis' hip splines) or preview (ZMP preview "
                        "control, engine.preview_pattern). Default: the gait file's extra pattern, else spline")
    add_command_options(parser)
    add_physics_options(parser)


def add_physics_options(parser: argparse.ArgumentParser, *, planner: bool = True, seed: bool = True) -> None:
    """Options ``simulate`` shares with ``experiment``: the planner, feedback, pushes, mass, and ``--seed``
    (``seed=False`` for a command that has its own)."""
    if planner:
        parser.add_argument("--planner", choices=PLANNERS, default="spline",
                            help="spline (default, the thesis' planner) or linear (the TAIJI3D_1.0 reconstruction: "
                            "the same key points joined by straight lines)")
        parser.add_argument("--closed-loop", action="store_true",
                            help="IMU feedback to the stance ankles and hips with the default gains "
                            "(non-zero gains in the gait file's feedback take precedence)")
        parser.add_argument("--stabiliser", choices=STABILISERS, default=None,
                            help="none: open loop, whatever the gait file says; feedback: as --closed-loop; "
                            "step: feedback plus capture-point stepping (engine.step_adjust; the walk engine "
                            "only). Default: the gait file's, or --closed-loop")
    parser.add_argument("--pushes", action="store_true",
                        help="random pushes on the torso: every 5-10 s a horizontal force for 0.1 s, random direction")
    parser.add_argument("--push-force", type=float, default=None, metavar="N",
                        help=f"push force in N (default {DEFAULT_PUSH_FORCE:g})")
    parser.add_argument("--mass-scale", type=float, default=1.0, metavar="X",
                        help="scale every mass and inertia of the model (default 1)")
    if seed:
        parser.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the pushes (default 0)")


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


STABILISERS = ("none", "feedback", "step")
#: The walk engine's patterns, as a gait file names them (the engine's PATTERNS; --help loads no engine).
PATTERNS = EXTRA_CHOICES["pattern"]


def _patterned(args: argparse.Namespace, params: Any) -> Any:
    """The gait with the pattern ``--pattern`` asks for (``extra`` keeps it as its index; gait.json names it)."""
    pattern = getattr(args, "pattern", None)
    if pattern is None:
        return params
    return params.replace(extra={**params.extra, "pattern": float(PATTERNS.index(pattern))})


def _record_pattern(out: str, summary: dict[str, Any], params: Any) -> dict[str, Any]:
    """``summary.json`` with the walk engine's ``pattern`` (the player writes the rest)."""
    from gaitforge.engine.walk import pattern_choice  # noqa: PLC0415
    from gaitforge.results import write_summary  # noqa: PLC0415

    fields = {k: v for k, v in summary.items() if k not in ("command", "gaitforge", "robot", "files")}
    return write_summary(out, summary["command"], summary["robot"], summary["files"],
                         pattern=pattern_choice(None, params), **fields)  # fmt: skip


def _stabilised(args: argparse.Namespace, params: Any) -> Any:
    """The gait with the feedback that ``--closed-loop`` / ``--stabiliser`` ask for."""
    stabiliser = getattr(args, "stabiliser", None)
    closed = getattr(args, "closed_loop", False)
    if stabiliser == "none":
        if closed:
            raise GaitforgeError("--stabiliser none is open loop: leave out --closed-loop")
        return params.open_loop().replace(extra={**params.extra, "step_adjust": 0})
    if stabiliser == "step" and (args.player == "program" or getattr(args, "planner", "spline") != "spline"):
        raise GaitforgeError("--stabiliser step moves the walk engine's footsteps: leave out --player program "
                             "and --planner linear")
    if closed or stabiliser in ("feedback", "step"):
        from gaitforge.engine.stabiliser import DEFAULT_GAINS  # noqa: PLC0415 - the engine only when simulating

        params = params.with_default_feedback(DEFAULT_GAINS)
    if stabiliser is not None:
        params = params.replace(extra={**params.extra, "step_adjust": 1 if stabiliser == "step" else 0})
    return params


def run_simulation(args: argparse.Namespace) -> tuple[dict[str, Any], Any]:
    """Everything ``simulate`` does; returns the summary and the :class:`SimResult`."""
    _check(args)
    shipped = SIM_GAITS.get(args.robot)
    if args.params is None and shipped and not args.joints:
        args.params = str(gait_path(shipped))  # the robot's scaled default gait falls in MuJoCo (docs/engine_k1.md)
    robot, params = plan_inputs(args)
    params = _patterned(args, _stabilised(args, params))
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
    if not engine and getattr(args, "pattern", None) == "preview":
        raise GaitforgeError("--pattern preview is the walk engine's: leave out --player program")
    if engine:
        options.player = "engine"
        options.commands = command_source(args, robot, params)
        summary, result = simulate_engine(robot, params, args.out, options)[:2]
        return _record_pattern(args.out, summary, params), result
    summary, result, _ = simulate_walk(robot, params, args.out, options)
    return summary, result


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

