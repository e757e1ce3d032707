"""The ``gaitforge`` command line: a thin layer over the Python API.

Each subcommand lives in ``gaitforge.jobs.<name>`` with two functions,
``add_arguments(parser)`` and ``run(args) -> int``. Problems the user can fix
(a bad option, a malformed file) print one line and exit with status 2.

Start-up is lazy: ``gaitforge --help`` imports no job module, and
``gaitforge plan ...`` imports only ``gaitforge.jobs.plan`` — the command is
the first word of the command line that is not an option (the top-level
parser has no option that takes a value), so it is known before parsing.
"""

from __future__ import annotations

import argparse
import importlib
import shlex
import sys
from collections.abc import Iterable, Sequence
from pathlib import Path

from gaitforge.errors import GaitforgeError
from gaitforge.version import __version__

#: Subcommand name → (module, one-line help).
COMMANDS: dict[str, tuple[str, str]] = {
    "plan": ("gaitforge.jobs.plan", "plan a walk and write its Cartesian tracks"),
    "zmp": ("gaitforge.jobs.zmp", "judge a gait: ZMP, CoM, support region, stability margin and the thesis' J"),
    "optimize": ("gaitforge.jobs.optimize",
                 "optimise the hip parameters of a gait (the thesis' PSO, CMA-ES, PSO, random)"),
    "agent": ("gaitforge.jobs.agent", "walk the planned gait in a RoboCup 3D server (rcssservermj, rcssserver3d)"),
    "simulate": ("gaitforge.jobs.simulate", "play a planned walk in MuJoCo physics: steps, falls, speed, CoP, energy"),
    "experiment": ("gaitforge.jobs.experiment",
                   "the thesis' 300 s walking experiment (Table 5-2) in MuJoCo, and robustness runs"),
    "demo": ("gaitforge.jobs.demo", "run the main job on the default setup and write out/demo"),
    "push-test": ("gaitforge.jobs.push_test",
                  "push a walking robot from each direction: the largest impulse it survives (MuJoCo)"),
    "export": ("gaitforge.jobs.export",
               "export a gait: a NAOqi script for a real Nao, joint CSV for any server, splines for C++"),
    "report": ("gaitforge.jobs.report",
               "one self-contained HTML page for an output folder (or several runs side by side)"),
}

#: Commands without the generic ``--report`` flag (report writes the page itself; demo always does).
NO_REPORT_FLAG = {"report", "demo"}


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr and exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def command_of(argv: Sequence[str]) -> str | None:
    """The subcommand named on the command line: its first word that is not an option, if registered."""
    for word in argv:
        if word == "--":
            return None
        if not word.startswith("-"):
            return word if word in COMMANDS else None
    return None


def build_parser(commands: Iterable[str] | None = None) -> argparse.ArgumentParser:
    """The top-level parser; the options of ``commands`` (default: every registered one) are loaded.

    Every subcommand is listed in ``--help``, but only the job modules of
    ``commands`` are imported (a subcommand not loaded parses as a bare name).
    """
    loaded = set(COMMANDS if commands is None else commands)
    parser = OneLineParser(prog="gaitforge", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"gaitforge {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)
    for name, (module_name, help_text) in COMMANDS.items():
        command = sub.add_parser(name, help=help_text, description=help_text)
        if name in loaded:
            module = importlib.import_module(module_name)
            module.add_arguments(command)
            if name not in NO_REPORT_FLAG:
                command.add_argument("--report", action="store_true",
                                     help="also write --out/report.html, one self-contained page of the results")
            command.set_defaults(handler=module.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``gaitforge`` console script."""
    argv = list(sys.argv[1:] if argv is None else argv)
    name = command_of(argv)
    parser = build_parser([name] if name else [])
    args = parser.parse_args(_dash_values_joined(argv) if name else argv)
    if not getattr(args, "command", None):
        parser.print_help()
        return 2
    try:
        status = int(args.handler(args) or 0)
        if status == 0 and getattr(args, "report", False) and getattr(args, "out", None):
            write_run_report(args.out, argv)
        return status
    except GaitforgeError as exc:
        print(f"gaitforge {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"gaitforge {args.command}: interrupted", file=sys.stderr)
        return 130


def _dash_values_joined(argv: list[str]) -> list[str]:
    """``--command -0.1,0,0`` as ``--command=-0.1,0,0`` (:func:`gaitforge.jobs.options.join_dash_values`)."""
    # the job module is imported already (its parser is built), so this import costs nothing more
    from gaitforge.jobs.options import join_dash_values  # noqa: PLC0415

    return join_dash_values(argv)


def write_run_report(out: str, argv: Sequence[str]) -> None:
    """``--report``: the HTML page of the command's ``--out`` folder, written into it."""
    # the report's HTML machinery only for a run that asks for it
    from gaitforge.report import REPORT_NAME, write_report  # noqa: PLC0415

    path = write_report(out, Path(out) / REPORT_NAME, "gaitforge " + shlex.join(argv))
    print(f"report → {path}")


if __name__ == "__main__":
    sys.exit(main())
