"""The plan options every command shares, the walk-command options, and dash-led values."""

from __future__ import annotations

import argparse
import math

import pytest

from gaitforge.engine.navigate import ConstantCommand, RandomCommands, WaypointNavigator
from gaitforge.errors import GaitforgeError
from gaitforge.jobs.options import (
    PLAN_OPTIONS,
    add_command_options,
    add_plan_options,
    command_source,
    join_dash_values,
    plan_inputs,
)


def _parser(**options) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser()
    add_plan_options(parser, **options)
    add_command_options(parser)
    parser.add_argument("--seed", type=int, default=0)
    return parser


def test_one_flag_per_gait_parameter_overrides_the_robots_defaults():
    args = _parser().parse_args(["--steps", "6", "--period", "0.9", "--smoothness", "C1"])
    robot, params = plan_inputs(args)
    assert robot.name == "nao-thesis" and params.steps == 6 and params.period == 0.9 and params.smoothness == "C1"
    assert {f"gait_{dest}" for _, dest, _, _ in PLAN_OPTIONS} <= set(vars(args))


def test_a_command_sets_its_own_robot_default_and_help(capsys):
    parser = _parser(robot_default="nao", helps={"steps": "steps: enough for the duration"})
    assert parser.parse_args([]).robot == "nao"
    parser.print_help()
    text = capsys.readouterr().out
    assert "(default nao)" in text and "steps: enough for the duration" in text
    with pytest.raises(ValueError, match="no gait option for"):
        add_plan_options(argparse.ArgumentParser(), helps={"speed": "x"})


def test_a_non_finite_gait_value_is_one_line_naming_the_flag():
    with pytest.raises(GaitforgeError, match="--period must be finite, got nan"):
        plan_inputs(_parser().parse_args(["--period", "nan"]))


@pytest.mark.parametrize("argv, joined", [
    (["--command", "-0.1,0,0"], ["--command=-0.1,0,0"]),
    (["--command", "-.5,-0.1,0.2", "--steps", "4"], ["--command=-.5,-0.1,0.2", "--steps", "4"]),
    (["--d-xs", "-0.01"], ["--d-xs", "-0.01"]),  # a plain negative number argparse reads itself
    (["--command=-0.1,0,0"], ["--command=-0.1,0,0"]),
    (["--", "--command", "-0.1,0,0"], ["--", "--command", "-0.1,0,0"]),  # after "--" nothing is touched
    (["--command", "-0.1,0,0@0;0,0,-0.5@10;stop@12"], ["--command=-0.1,0,0@0;0,0,-0.5@10;stop@12"]),  # a schedule
])
def test_a_list_of_numbers_after_an_option_is_its_value(argv, joined):
    assert join_dash_values(argv) == joined


def test_walking_backwards_parses_through_the_cli():
    args = _parser().parse_args(join_dash_values(["--command", "-0.1,0,0"]))
    assert args.walk_command == "-0.1,0,0"


def test_the_command_source_the_options_describe():
    robot, params = plan_inputs(_parser().parse_args([]))

    def source(*argv):
        return command_source(_parser().parse_args(list(argv)), robot, params)

    default = source()
    assert isinstance(default, ConstantCommand)
    assert default.command.vx == pytest.approx(2 * params.step_length / params.period)
    assert source("--command=0.05,0,0.1").command.vyaw == pytest.approx(0.1)
    assert isinstance(source("--command", "random"), RandomCommands)
    assert isinstance(source("--waypoints", "0.5,0,0"), WaypointNavigator)
    with pytest.raises(GaitforgeError, match="--command and --waypoints exclude each other"):
        source("--command", "random", "--waypoints", "1,0,0")
    with pytest.raises(GaitforgeError, match="--command-every must be positive, got 0.0"):
        source("--command", "random", "--command-every", "0")
    assert math.isfinite(default.command.vx)
    from gaitforge.engine.navigate import ScheduledCommands  # noqa: PLC0415

    scheduled = source("--command=0.15,0,0@0;0,0,0.5@10")
    assert isinstance(scheduled, ScheduledCommands) and scheduled.change_times == [10.0]
    with pytest.raises(GaitforgeError, match="'0,0,x@10'"):
        source("--command=0.15,0,0@0;0,0,x@10")


def test_waypoints_take_the_gait_files_own_navigator_settings():
    robot, params = plan_inputs(_parser().parse_args([]))
    args = _parser().parse_args(["--waypoints", "0.5,0,0"])
    plain = command_source(args, robot, params)
    tuned = command_source(args, robot, params.replace(extra={**params.extra, "nav_max_speed": 0.05,
                                                              "nav_stop_lead_m": 0.05}))
    assert plain.max_speed == pytest.approx(2 * params.step_length / params.period) and plain.stop_lead_m != 0.05
    assert tuned.max_speed == 0.05 and tuned.stop_lead_m == 0.05 and tuned.average_s == params.period
    with pytest.raises(GaitforgeError, match=r"nav_max_speed must be a speed \(m/s\), a finite number > 0, got -1"):
        command_source(args, robot, params.replace(extra={**params.extra, "nav_max_speed": -1.0}))
