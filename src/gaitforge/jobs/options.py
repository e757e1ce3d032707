"""Options shared by every command that plans a walk (plan, zmp, optimize, simulate, agent…)."""

from __future__ import annotations

import argparse
import math
import re
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

from gaitforge.robot.catalog import preset_names

if TYPE_CHECKING:
    from gaitforge.plan.params import GaitParams
    from gaitforge.robot.schema import Robot

#: (flag, GaitParams field, type, help)
PLAN_OPTIONS: tuple[tuple[str, str, type, str], ...] = (
    ("--steps", "steps", int, "number of steps (swings of one foot), start and stop included"),
    ("--period", "period", float, "gait cycle T in s (one left and one right step)"),
    ("--step-length", "step_length", float, "step length Ds in m (the hip's advance per step)"),
    ("--lift", "lift", float, "swing ankle apex height above its flat height, m"),
    ("--hip-height", "hip_height", float, "constant hip joint height, m"),
    ("--toe-off-pitch", "toe_off_pitch", float, "foot pitch at toe-off, rad"),
    ("--heel-strike-pitch", "heel_strike_pitch", float, "foot pitch at heel strike, rad"),
    ("--d-xs", "d_xs", float, "hip ahead of the rear ankle when the swing foot lands, m"),
    ("--d-xe", "d_xe", float, "hip behind the new support ankle at lift-off, m"),
    ("--d-ys", "d_ys", float, "lateral hip parameter d_ys, m (3.18)"),
    ("--d-ym", "d_ym", float, "lateral hip parameter d_ym, m (3.18)"),
    ("--d-ye", "d_ye", float, "lateral hip parameter d_ye, m (3.18)"),
    ("--step-width", "step_width", float, "lateral distance between the ankles, m (0: the hip width)"),
    ("--dt", "dt", float, "sampling interval, s"),
    ("--start-time", "start_time", float, "standing time before the first heel-off, fraction of T"),
)


def add_robot_option(parser: argparse.ArgumentParser, default: str | None = "nao-thesis",
                     help_text: str | None = None) -> None:
    """``--robot``: a preset name or a robot description file (``default=None``: chosen by the command)."""
    parser.add_argument(
        "--robot",
        default=default,
        help=help_text or f"robot preset ({', '.join(preset_names())}) or a robot JSON/MJCF file (default {default})",
    )


def add_plan_options(parser: argparse.ArgumentParser, *, robot_default: str | None = "nao-thesis",
                     robot_help: str | None = None, helps: Mapping[str, str] | None = None) -> None:
    """``--robot``, ``--params`` and one flag per gait parameter.

    ``robot_default`` and ``robot_help`` set ``--robot``'s default and help; ``helps`` replaces the help of
    gait flags by their ``GaitParams`` field (``{"steps": "..."}``), for a command that uses them differently.
    """
    helps = dict(helps or {})
    unknown = sorted(set(helps) - {dest for _, dest, _, _ in PLAN_OPTIONS})
    if unknown:
        raise ValueError(f"no gait option for {unknown}")  # a programming error, not the user's
    add_robot_option(parser, robot_default, robot_help)
    parser.add_argument("--params", metavar="FILE", help="gait file (JSON) whose values override the defaults")
    group = parser.add_argument_group("gait parameters (override --params and the robot's defaults)")
    for flag, dest, kind, help_text in PLAN_OPTIONS:
        group.add_argument(flag, dest=f"gait_{dest}", type=kind, metavar="N" if kind is int else "X",
                           help=helps.get(dest, help_text))
    group.add_argument("--smoothness", dest="gait_smoothness", choices=("C1", "C2"),
                       help="C2 (default): continuous accelerations; C1: the thesis' plain joins")


def plan_inputs(args: argparse.Namespace) -> tuple[Robot, GaitParams]:
    """The robot and gait parameters the options describe (validated)."""
    # the planner (SciPy) only when a command runs: `gaitforge plan --help` stays fast
    from gaitforge.kinematics.foot_pitch import fit_foot_pitch  # noqa: PLC0415
    from gaitforge.plan.params import resolve_params  # noqa: PLC0415
    from gaitforge.robot.load import load_robot  # noqa: PLC0415

    robot = fit_foot_pitch(load_robot(args.robot))
    overrides = {dest: getattr(args, f"gait_{dest}", None) for _, dest, _, _ in PLAN_OPTIONS}
    overrides["smoothness"] = getattr(args, "gait_smoothness", None)
    for name, value in overrides.items():
        if isinstance(value, float) and not math.isfinite(value):
            from gaitforge.errors import GaitParamsError  # noqa: PLC0415

            raise GaitParamsError(f"--{name.replace('_', '-')} must be finite, got {value}")
    return robot, resolve_params(robot, args.params, **overrides)


def add_command_options(parser: argparse.ArgumentParser) -> None:
    """``--command`` and ``--waypoints``: what the walk engine is asked (``simulate`` and ``agent`` alike)."""
    # "--command -0.1,0,0" (walk backwards) is a value, not an option: join_dash_values() makes it
    # "--command=-0.1,0,0" before parsing, since argparse only knows plain negative numbers.
    group = parser.add_argument_group("walk commands (the walk engine)")
    group.add_argument("--command", dest="walk_command", metavar="VX,VY,VYAW|random|SCHEDULE",
                       help="constant command in the robot's frame (m/s, m/s, rad/s), or 'random': a new random "
                       "command within the limits every --command-every s, seeded by --seed, or a schedule "
                       "'VX,VY,VYAW@T;...' (each command from T s on, e.g. '0.15,0,0@0;0,0,0.5@10'; stop@T stands) "
                       "(default: the gait's own speed 2·Ds/T straight ahead)")  # fmt: skip
    group.add_argument("--command-every", type=float, default=2.0, metavar="S",
                       help="with --command random: seconds between commands (default 2)")
    group.add_argument("--waypoints", metavar="X,Y,THETA;...",
                       help="walk to each pose in turn (m, m, degrees, in the start frame)")
    group.add_argument("--pass-through", action="store_true",
                       help="with --waypoints: stop on the last pose only, each other one counts as reached when "
                       "the walk's pose averaged over a gait period comes within 3 cm and 3 degrees of it")  # fmt: skip


#: A value that starts with "-" but is a list of numbers ("-0.1,0,0"), not an option.
DASH_VALUE = re.compile(r"^-[\d.]+(?:[,;@](?:-?[\d.]+|stop))*$")  # a command schedule's "…@T;…" too
#: The negative numbers argparse itself already reads as values.
PLAIN_NEGATIVE = re.compile(r"^-\d+$|^-\d*\.\d+$")


def join_dash_values(argv: Sequence[str]) -> list[str]:
    """``argv`` with ``--flag -0.1,0,0`` written ``--flag=-0.1,0,0``, so argparse takes the list as the value.

    argparse reads a word that starts with "-" as an option unless it is a plain negative number; a
    comma-separated list of numbers after a long option (``--command -0.1,0,0``: walk backwards) is its value.
    """
    out: list[str] = []
    words = list(argv)
    k = 0
    while k < len(words):
        word = words[k]
        if word == "--":
            return out + words[k:]
        following = words[k + 1] if k + 1 < len(words) else None
        if (word.startswith("--") and "=" not in word and following is not None and DASH_VALUE.match(following)
                and not PLAIN_NEGATIVE.match(following)):
            out.append(f"{word}={following}")
            k += 2
            continue
        out.append(word)
        k += 1
    return out


def command_source(args: argparse.Namespace, robot: Robot, params: GaitParams):
    """The command source the options describe (a one-line error for a bad one)."""
    from gaitforge.engine import WalkCommand, walk_limits  # noqa: PLC0415
    from gaitforge.engine.navigate import (  # noqa: PLC0415
        ConstantCommand,
        RandomCommands,
        ScheduledCommands,
        WaypointNavigator,
        navigator_settings,
        parse_waypoints,
    )
    from gaitforge.errors import GaitforgeError  # noqa: PLC0415

    text = getattr(args, "walk_command", None)
    waypoints = getattr(args, "waypoints", None)
    if text and waypoints:
        raise GaitforgeError("--command and --waypoints exclude each other: give one")
    if getattr(args, "pass_through", False) and not waypoints:
        raise GaitforgeError("--pass-through walks through --waypoints: give them")
    limits = walk_limits(robot, params)
    if waypoints:
        settings = {"max_speed": 2 * params.step_length / params.period, "average_s": params.period,
                    **navigator_settings(params.extra)}  # a gait file's own navigator settings (nav_*) win
        return WaypointNavigator(parse_waypoints(waypoints), limits,
                                 pass_through=bool(getattr(args, "pass_through", False)), **settings)  # fmt: skip
    if text and text.strip().lower() == "random":
        every = getattr(args, "command_every", 2.0)
        if not (math.isfinite(every) and every > 0):
            raise GaitforgeError(f"--command-every must be positive, got {every}")
        return RandomCommands(limits, seed=getattr(args, "seed", 0), every=every)
    if text and "@" in text:
        return ScheduledCommands.parse(text)
    if text:
        return ConstantCommand(WalkCommand.parse(text))
    return ConstantCommand(WalkCommand(2 * params.step_length / params.period, 0.0, 0.0))
