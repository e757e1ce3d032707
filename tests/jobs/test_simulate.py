"""``gaitforge simulate``: the options checked, the player chosen, the summary of a closed-loop pushed walk."""

from __future__ import annotations

import csv
import json

import pytest

from gaitforge.cli import build_parser, main
from gaitforge.gaits import SIM_GAITS, gait_path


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
    (["--stabiliser", "none", "--closed-loop"], "--stabiliser none is open loop: leave out --closed-loop"),
    (["--stabiliser", "step", "--player", "program"], "--stabiliser step moves the walk engine's footsteps"),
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


@pytest.mark.parametrize("stabiliser, closed", [("none", False), ("feedback", True), ("step", True)])
def test_the_stabiliser_option_sets_the_feedback_and_the_stepping(tmp_path, stabiliser, closed):
    out = tmp_path / stabiliser
    argv = ["simulate", "--robot", "nao", "--duration", "1", "--stabiliser", stabiliser, "--out", str(out)]
    assert main(argv) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["stabiliser"] == stabiliser and summary["closed_loop"] is closed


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


def test_simulate_writes_the_step_log_summary_and_cop_picture(tmp_path, capsys):
    out = tmp_path / "sim"
    # nao-thesis walks the thesis' planner gait (nao-simspark now walks a shipped gait file whose heading
    # feedback turns the hip, for which the straight-walk ZMP judge plans nothing)
    argv = ["simulate", "--robot", "nao-thesis", "--smoothness", "C1", "--duration", "4", "--out", str(out)]
    assert main(argv) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["command"] == "simulate" and summary["robot"] == "nao-thesis"
    for key in ("time_s", "steps", "falls", "distance_m", "speed_mps", "energy_j"):
        assert key in summary
    assert summary["time_s"] == pytest.approx(4.0)
    assert set(summary["files"]) >= {"steps.csv", "timeseries.csv", "cop.png", "gait.json", "summary.json"}
    with (out / "steps.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == summary["steps"] > 0
    assert {r["foot"] for r in rows} == {"L", "R"}
    assert (out / "cop.png").stat().st_size > 10_000
    assert "cop_zmp_error_m" in summary  # the stability module's planned ZMP is there to compare
    assert "simulated 4 s of nao-thesis" in capsys.readouterr().out


def test_simulate_plays_a_joints_csv_and_rejects_joints_the_robot_lacks(tmp_path, capsys):
    good = tmp_path / "joints.csv"
    good.write_text("t,LKneePitch,RKneePitch\n0,0.2,0.2\n0.5,0.3,0.3\n1,0.4,0.4\n")
    argv = ["simulate", "--robot", "nao", "--duration", "1", "--joints"]
    assert main([*argv, str(good), "--out", str(tmp_path / "a")]) == 0
    bad = tmp_path / "bad.csv"
    bad.write_text("t,LKneePitch,LToe\n0,0.2,0.1\n0.5,0.3,0.1\n1,0.4,0.1\n")
    assert main([*argv, str(bad), "--out", str(tmp_path / "b")]) == 2
    err = capsys.readouterr().err.strip()
    assert err == "gaitforge simulate: error: the trajectory names joints robot 'nao' lacks: LToe"


def test_simulate_rejects_an_mjcf_that_is_not_a_biped(tmp_path, capsys):
    xml = tmp_path / "arm.xml"
    xml.write_text("<mujoco model='arm'><worldbody><body><joint type='hinge'/><geom size='0.1'/>"
                   "<body pos='0 0 -0.3'><joint type='hinge'/><geom size='0.1'/></body></body></worldbody></mujoco>")
    assert main(["simulate", "--robot", str(xml), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "found 1 leg chain" in err[0] and "a biped needs 2" in err[0]


@pytest.mark.parametrize("argv, message", [
    (["--duration", "-1"], "--duration must be positive"),
    (["--render", "x.avi"], "the video must end in .gif or .mp4"),
])
def test_simulate_bad_options_are_one_line_errors(tmp_path, capsys, argv, message):
    assert main(["simulate", "--out", str(tmp_path), *argv]) == 2
    assert message in capsys.readouterr().err


def test_the_pattern_option_runs_the_preview_pattern_and_names_it(tmp_path):
    out = tmp_path / "preview"
    argv = ["simulate", "--robot", "nao", "--duration", "1", "--pattern", "preview", "--out", str(out)]
    assert main(argv) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["pattern"] == "preview" and summary["player"] == "engine" and "summary.json" in summary["files"]
    assert main(["simulate", "--robot", "nao", "--duration", "1", "--out", str(tmp_path / "spline")]) == 0
    assert json.loads((tmp_path / "spline" / "summary.json").read_text())["pattern"] == "spline"


def test_the_preview_pattern_needs_the_walk_engine(tmp_path, capsys):
    argv = ["simulate", "--robot", "nao", "--pattern", "preview", "--player", "program", "--out", str(tmp_path / "o")]
    assert main(argv) == 2
    assert "--pattern preview is the walk engine's" in capsys.readouterr().err


def test_nao_simspark_without_a_gait_file_walks_the_omnidirectional_gait_with_its_arms_swinging(tmp_path):
    shipped = json.loads(gait_path(SIM_GAITS["nao-simspark"]).read_text())["params"]
    server = json.loads(gait_path("nao-simspark-rcssserver3d-omni.json").read_text())["params"]
    assert shipped["extra"]["arm_swing"] > 0 and "arm_swing" not in server["extra"]  # the server gait keeps still arms
    own = ("extra", "toe_off_pitch", "heel_strike_pitch")  # its arms, heading gain and flatter feet (MuJoCo's floor)
    assert {k: v for k, v in shipped.items() if k not in own} == {k: v for k, v in server.items() if k not in own}
    assert shipped["toe_off_pitch"] < server["toe_off_pitch"]
    out = tmp_path / "ns"
    assert main(["simulate", "--robot", "nao-simspark", "--duration", "6", "--out", str(out)]) == 0
    walked = json.loads((out / "gait.json").read_text())["params"]
    assert walked["period"] == shipped["period"] and walked["step_length"] == shipped["step_length"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["falls"] == 0 and summary["speed_mps"] > 0.3  # the thesis-derived gait: ~0.13 m/s, falls


def test_k1_without_a_gait_file_walks_its_shipped_one(tmp_path):
    shipped = json.loads(gait_path(SIM_GAITS["K1"]).read_text())["params"]
    out = tmp_path / "k1"
    assert main(["simulate", "--robot", "K1", "--duration", "6", "--out", str(out)]) == 0
    walked = json.loads((out / "gait.json").read_text())["params"]
    assert walked["period"] == shipped["period"] and walked["lift"] == shipped["lift"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["falls"] == 0 and summary["speed_mps"] > 0.15  # the scaled default gait fell here
    # a gait file given wins over the shipped one
    other = tmp_path / "k1-server"
    assert main(["simulate", "--robot", "K1", "--duration", "2", "--out", str(other),
                 "--params", str(gait_path("K1-rcssservermj.json"))]) == 0  # fmt: skip
    assert json.loads((other / "gait.json").read_text())["params"]["period"] != shipped["period"]
