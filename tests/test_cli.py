"""A fast start: ``import gaitforge`` and ``gaitforge --help`` load no job module, NumPy or SciPy.

Each check runs a fresh interpreter, since this one has imported everything already.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

import gaitforge as gf
from gaitforge.cli import COMMANDS, NO_REPORT_FLAG, build_parser, command_of, main

PROBE = """
import json, sys
{setup}
heavy = sorted(m for m in sys.modules
               if m.split(".")[0] in ("numpy", "scipy", "matplotlib", "mujoco") or m.startswith("gaitforge.jobs."))
print(json.dumps(heavy))
"""


def loaded_after(setup: str) -> list[str]:
    """The heavy modules (NumPy, SciPy, matplotlib, MuJoCo, job modules) a fresh interpreter holds after ``setup``."""
    result = subprocess.run([sys.executable, "-c", PROBE.format(setup=setup)], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout.strip().splitlines()[-1])


HELP = """
import contextlib, io
from gaitforge.cli import main
with contextlib.redirect_stdout(io.StringIO()):
    try:
        main({argv!r})
    except SystemExit:
        pass
"""


def test_import_gaitforge_loads_nothing_heavy():
    assert loaded_after("import gaitforge") == []


def test_top_level_help_imports_no_job_module():
    assert loaded_after(HELP.format(argv=["--help"])) == []


def test_a_commands_help_imports_that_job_module_and_no_other():
    jobs = [m for m in loaded_after(HELP.format(argv=["plan", "--help"])) if m.startswith("gaitforge.jobs.")]
    assert "gaitforge.jobs.plan" in jobs
    others = {module for name, (module, _) in COMMANDS.items() if name != "plan"}
    assert not others & set(jobs), sorted(others & set(jobs))


#: What a command's ``--help`` must not load (issue 15: each ``--help`` within 0.3 s of ``python -c pass``).
NOT_FOR_HELP = ("scipy", "matplotlib", "mujoco", "shapely", "ray", "cma", "pyswarms")
JOB_PROBE = """
import sys
import {module}
from gaitforge.cli import build_parser
build_parser([{name!r}])
print(sorted(m for m in {heavy!r} if m in sys.modules))
"""


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_a_job_module_and_its_options_load_no_heavy_library(name):
    # a test of the imports' structure, not of timing: the heavy ones wait for run()
    code = JOB_PROBE.format(module=COMMANDS[name][0], name=name, heavy=NOT_FOR_HELP)
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "[]", f"gaitforge {name} --help loads {result.stdout.strip()}"


@pytest.mark.parametrize("argv, command", [
    (["plan", "--steps", "4"], "plan"),
    (["--version"], None),
    (["-h"], None),
    (["--", "plan"], None),
    (["bogus", "plan"], None),  # the first word names the command; argparse rejects it
    ([], None),
])
def test_the_command_is_the_first_word_that_is_not_an_option(argv, command):
    assert command_of(argv) == command


def test_every_command_is_listed_in_the_top_level_help(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    for name in COMMANDS:
        assert name in out


def test_no_command_prints_the_help_and_exits_2(capsys):
    assert main([]) == 2
    assert "COMMAND" in capsys.readouterr().out


def test_an_unknown_command_is_one_line_and_exit_2(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["bogus"])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "invalid choice: 'bogus'" in err[0]


def test_a_parser_for_one_command_parses_its_options():
    args = build_parser(["plan"]).parse_args(["plan", "--steps", "4", "--out", "x"])
    assert args.command == "plan" and args.gait_steps == 4 and args.out == "x"


def test_the_package_names_resolve_on_first_use():
    robot = gf.load_robot("nao-thesis")
    plan = gf.plan_walk(robot, gf.default_params(robot, steps=4))
    assert plan.params.steps == 4
    assert {"load_robot", "plan_walk", "GaitParams", "__version__"} <= set(dir(gf))
    with pytest.raises(AttributeError, match="no attribute 'plan_walks'"):
        gf.plan_walks  # noqa: B018 - the attribute access is the test


def test_every_command_writes_its_report_with_the_flag(tmp_path, capsys):
    out = tmp_path / "judge"
    assert main(["zmp", "--robot", "nao-thesis", "--steps", "4", "--out", str(out), "--report"]) == 0
    assert f"report → {out / 'report.html'}" in capsys.readouterr().out
    page = (out / "report.html").read_text()
    assert 'alt="zmp.png"' in page and "gaitforge zmp --robot nao-thesis --steps 4 --out " in page
    # without the flag, no page; and the flag is there for every command but report and demo
    assert main(["plan", "--steps", "4", "--no-plots", "--out", str(tmp_path / "p")]) == 0
    assert not (tmp_path / "p" / "report.html").exists()
    for name in COMMANDS:
        with pytest.raises(SystemExit):
            main([name, "--help"])
        assert ("--report" in capsys.readouterr().out) == (name not in NO_REPORT_FLAG), name
