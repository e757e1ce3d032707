"""``gaitforge simulate``: the options checked, the player chosen, the summary of a closed-loop pushed walk."""

from __future__ import annotations

import json

import pytest

from gaitforge.cli import build_parser, main


def _args(*argv):
    return build_parser(["simulate"]).parse_args(["simulate", "--out", "x", *argv])


@pytest.mark.parametrize("argv, message", [
    (["--duration", "0"], "--duration must be positive, got 0.0"),
    (["--kp", "-3"], "--kp must be positive, got -3.0"),
    (["--duration", "200000"], "--duration 200000.0 s is more than 100000 s"),
    (["--render", "walk.png"], "--render 'walk.png': the video must end in .gif or .mp4"),
    (["--push-force", "5"], "--push-force needs --pushes"),
    (["--pushes", "--push-force", "-1"], "--push-force must be a number >= 0, got -1.0"),
    (["--player", "engine", "--no-loop"], "--joints, --planner linear and --no-loop play a fixed program"),
    (["--player", "program", "--command", "random"], "--command and --waypoints drive the walk engine"),
])
def test_bad_options_are_one_line_errors(tmp_path, capsys, argv, message):
    assert main(["simulate", "--robot", "nao", "--out", str(tmp_path / "o"), *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]


def test_the_physics_options_and_their_defaults():
    args = _args()
    assert (args.planner, args.closed_loop, args.pushes, args.push_force, args.mass_scale, args.seed) == \
        ("spline", False, False, None, 1.0, 0)
    assert args.player is None  # the engine, unless the walk is a fixed program
    pushed = _args("--closed-loop", "--pushes", "--push-force", "8", "--mass-scale", "1.1", "--seed", "3")
    assert (pushed.closed_loop, pushed.pushes, pushed.push_force, pushed.mass_scale, pushed.seed) == \
        (True, True, 8.0, 1.1, 3)


def test_walking_backwards_through_the_command_line(tmp_path):
    out = tmp_path / "back"
    assert main(["simulate", "--robot", "nao", "--duration", "1", "--command", "-0.05,0,0", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["player"] == "engine" and summary["command_tracking"]


def test_simulate_closed_loop_with_pushes_on_the_linear_plan(tmp_path, capsys):
    out = tmp_path / "s"
    argv = ["simulate", "--robot", "nao", "--duration", "12", "--planner", "linear", "--closed-loop", "--pushes",
            "--push-force", "5", "--seed", "2", "--out", str(out)]
    assert main(argv) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["closed_loop"] is True and summary["program"]["planner"] == "linear"
    assert summary["feedback_gains"]["fb_hip_roll_kp"] > 0
    assert len(summary["pushes"]) >= 1 and summary["push_force_n"] == 5.0
    assert summary["over_limit"] and summary["planned_torque_peak"]["LAnkleRoll"] > 3.35
    gait = json.loads((out / "gait.json").read_text())
    assert gait["params"]["feedback"]["ankle_pitch_kp"] == summary["feedback_gains"]["fb_ankle_pitch_kp"]
    printed = capsys.readouterr().out
    assert "planned torques:" in printed and "over the limit:" in printed
