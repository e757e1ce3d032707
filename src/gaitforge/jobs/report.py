"""``gaitforge report DIR [--out FILE.html]``: one self-contained HTML page for an output folder.

Works on the folder of any command (or a folder of several runs, compared
side by side); see :mod:`gaitforge.report`. Every other command writes the
same page into its ``--out`` with ``--report``.
"""

from __future__ import annotations

import argparse

from gaitforge.report import REPORT_NAME, write_report


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("folder", metavar="DIR", help="output folder of a gaitforge command, or a folder of runs")
    parser.add_argument("--out", metavar="FILE.html", help=f"page to write (default DIR/{REPORT_NAME})")


def run(args: argparse.Namespace) -> int:
    path = write_report(args.folder, args.out)
    print(f"report → {path} ({path.stat().st_size / 2**20:.1f} MiB)")
    return 0
