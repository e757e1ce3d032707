"""Command-line start-up: ``gaitforge --help`` and every subcommand's ``--help`` beside ``python -c pass``.

Goal (issue 15): each within 0.3 s of a bare interpreter start, because the CLI
imports only the job module of the command it runs (``gaitforge.cli``) and
``import gaitforge`` defers NumPy and SciPy to first use.
Run: ``.venv/bin/python bench/cli_start.py [--repeats N]``

Each command runs ``--repeats`` times as a fresh process; the figure is the
median wall time (the machine is shared, so the median is steadier than the mean).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

from gaitforge.cli import COMMANDS

GOAL_S = 0.3


def console_script() -> list[str]:
    """The installed ``gaitforge`` script beside this interpreter, else ``python -m gaitforge.cli``."""
    script = Path(sys.executable).with_name("gaitforge")
    return [str(script)] if script.is_file() else [sys.executable, "-m", "gaitforge.cli"]


def median_wall(argv: list[str], repeats: int) -> float:
    """Median wall time of ``repeats`` fresh runs of ``argv`` (output discarded; a failure raises)."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run(argv, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15, help="fresh processes per command (default 15)")
    args = parser.parse_args()
    gaitforge = console_script()
    cases = [
        ("python -c pass", [sys.executable, "-c", "pass"]),
        ("python -c 'import gaitforge'", [sys.executable, "-c", "import gaitforge"]),
        ("gaitforge --help", [*gaitforge, "--help"]),
        *((f"gaitforge {name} --help", [*gaitforge, name, "--help"]) for name in COMMANDS),
    ]
    base = median_wall(cases[0][1], args.repeats)
    worst = 0.0
    print(f"median of {args.repeats} fresh processes; goal: --help within {GOAL_S} s of python -c pass")
    for label, argv in cases:
        wall = base if argv is cases[0][1] else median_wall(argv, args.repeats)
        extra = wall - base
        if "--help" in argv:
            worst = max(worst, extra)
        print(f"{label:<30} {wall * 1e3:7.1f} ms  (+{extra * 1e3:6.1f} ms, {wall / base:5.1f}x python -c pass)")
    print(f"worst --help: +{worst * 1e3:.1f} ms over python -c pass ({'meets' if worst <= GOAL_S else 'misses'} "
          f"the {GOAL_S} s goal)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
