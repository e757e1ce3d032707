"""The command line as a user meets it: files written, one-line errors, exit status 2."""

import csv
import json
import subprocess
import sys
from importlib import resources

import numpy as np
import pytest

from gaitforge.cli import main
from gaitforge.gaits import gait_path
from gaitforge.kinematics.joints import read_joint_csv
from gaitforge.plan import CSV_COLUMNS, default_params
from gaitforge.plan.trajectory import read_cartesian_csv
from gaitforge.robot import load_robot, preset_names
from gaitforge.viz import PLOT_FILES


@pytest.mark.slow
def test_plan_writes_cartesian_csv_gait_and_summary(tmp_path, capsys):
    assert main(["plan", "--robot", "nao-thesis", "--steps", "4", "--out", str(tmp_path)]) == 0
    with (tmp_path / "cartesian.csv").open() as handle:
        rows = list(csv.reader(handle))
    assert tuple(rows[0]) == CSV_COLUMNS
    assert rows[0][:4] == ["t", "hip_x", "hip_y", "hip_z"]
    assert {r[rows[0].index("support")] for r in rows[1:]} == {"L", "R", "D"}
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["command"] == "plan" and summary["steps"] == 4
    assert summary["distance_m"] == pytest.approx(0.3)
    gait = json.loads((tmp_path / "gait.json").read_text())
    assert gait["params"]["steps"] == 4
    assert "planned 4 steps" in capsys.readouterr().out


@pytest.mark.slow
def test_params_file_reproduces_a_run(tmp_path):
    first, second = tmp_path / "a", tmp_path / "b"
    assert main(["plan", "--steps", "5", "--period", "1.0", "--out", str(first)]) == 0
    assert main(["plan", "--params", str(first / "gait.json"), "--out", str(second)]) == 0
    assert (first / "cartesian.csv").read_bytes() == (second / "cartesian.csv").read_bytes()


@pytest.mark.slow
@pytest.mark.parametrize(
    "argv, message",
    [
        (["--period", "-1"], "period must be positive, got -1.0"),
        (["--dt", "2"], "dt 2.0 must be smaller than the period"),
        (["--step-length", "0.4"], "cannot reach"),
        (["--robot", "robby"], "unknown robot 'robby'"),
        (["--steps", "many"], "invalid int value: 'many'"),
        (["--params", "/nonexistent/gait.json"], "cannot read gait file"),
        (["--hip-height", "0.5"], "out of reach"),
    ],
)
def test_bad_options_give_one_line_and_exit_2(tmp_path, argv, message):
    result = subprocess.run(
        [sys.executable, "-m", "gaitforge.cli", "plan", "--out", str(tmp_path / "o"), *argv],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert message in lines[0]
    assert "Traceback" not in result.stderr


@pytest.mark.parametrize("command", ["plan", "demo"])
def test_every_command_has_help(command, capsys):
    with pytest.raises(SystemExit) as exc:
        main([command, "--help"])
    assert exc.value.code == 0
    assert "--out" in capsys.readouterr().out


def test_plan_writes_joints_csv_with_the_leg_joint_names(tmp_path):
    assert main(["plan", "--robot", "nao", "--steps", "4", "--no-plots", "--out", str(tmp_path)]) == 0
    with (tmp_path / "joints.csv").open() as handle:
        rows = list(csv.reader(handle))
    assert rows[0] == ["t", *load_robot("nao").leg_joint_names]
    assert rows[0][1:7] == ["LHipYawPitch", "LHipRoll", "LHipPitch", "LKneePitch", "LAnklePitch", "LAnkleRoll"]
    with (tmp_path / "cartesian.csv").open() as handle:
        assert len(rows) == len(list(csv.reader(handle)))
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert "joints.csv" in summary["files"]
    assert summary["joint_limit_violations"] == [] and summary["joints_clamped"] is False
    speed = summary["max_joint_speed"]["LKneePitch"]
    assert 0 < speed["max_rad_s"] < speed["limit_rad_s"] == pytest.approx(6.40)
    assert summary["ik_max_error_m"] < 1e-9 and summary["ik_max_error_rad"] < 1e-9


def test_no_plots_writes_no_pictures(tmp_path):
    assert main(["plan", "--steps", "3", "--no-plots", "--out", str(tmp_path)]) == 0
    assert not list(tmp_path.glob("*.png")) and not list(tmp_path.glob("*.gif"))


@pytest.mark.slow
def test_plan_with_plots_lists_the_pictures(tmp_path):
    assert main(["plan", "--steps", "3", "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    for name in PLOT_FILES:
        assert (tmp_path / name).stat().st_size > 0 and name in summary["files"]


@pytest.mark.slow
def test_joint_limit_violation_is_one_line_or_clamped_with_a_report(tmp_path):
    data = json.loads(resources.files("gaitforge.robot").joinpath("presets", "nao-thesis.json").read_text())
    for joint in data["joints"]:
        if joint["name"] == "LKneePitch":
            joint["range"] = [-0.087266, 1.2]  # the thesis gait bends it to 1.36 rad
    robot_file = tmp_path / "tight.json"
    robot_file.write_text(json.dumps(data))
    argv = [sys.executable, "-m", "gaitforge.cli", "plan", "--robot", str(robot_file), "--steps", "4", "--no-plots"]
    result = subprocess.run([*argv, "--out", str(tmp_path / "a")], capture_output=True, text=True)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr
    assert "LKneePitch reaches" in lines[0] and "above its upper limit 1.200 rad" in lines[0]
    assert " rad at t = " in lines[0] and "--clamp-joints" in lines[0]
    result = subprocess.run([*argv, "--clamp-joints", "--out", str(tmp_path / "b")], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    summary = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert summary["joints_clamped"] is True
    first = summary["joint_limit_violations"][0]
    assert (first["joint"], first["kind"], first["limit"]) == ("LKneePitch", "upper", 1.2)
    assert summary["joint_range_rad"]["LKneePitch"]["max"] <= 1.2


def test_k1s_server_gait_too_fast_for_its_joints_names_the_violation_and_only_the_flags_that_apply(tmp_path, capsys):
    code = main(["plan", "--robot", "K1", "--params", str(gait_path("K1-rcssservermj.json")), "--no-plots",
                 "--out", str(tmp_path / "k1")])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 2 and "Nao-structure" not in err
    assert "above its speed limit" in err and err.strip().endswith("(on the command line: --clamp-joints)")


def test_hip_yaw_pitch_option_holds_both_joints(tmp_path):
    assert main(["plan", "--steps", "4", "--no-plots", "--hip-yaw-pitch", "shared", "--out", str(tmp_path)]) == 0
    with (tmp_path / "joints.csv").open() as handle:
        rows = list(csv.reader(handle))
    left, right = rows[0].index("LHipYawPitch"), rows[0].index("RHipYawPitch")
    assert all(float(r[left]) == pytest.approx(float(r[right]), abs=1e-11) for r in rows[1:])
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["hip_yaw_pitch"] == "shared" and summary["hip_yaw_pitch_mismatch_rad"] < 1e-12
    assert summary["ik_max_error_m"] < 1e-9


def test_every_preset_plans_with_default_options(tmp_path):
    """Issue 2's promise: `plan` works out of the box for every preset (nao-simspark holds HipYawPitch)."""
    for name in preset_names():
        out = tmp_path / name
        assert main(["plan", "--robot", name, "--steps", "6", "--no-plots", "--out", str(out)]) == 0
        summary = json.loads((out / "summary.json").read_text())
        assert summary["joint_limit_violations"] == []
        assert summary["hip_yaw_pitch"] in ("free", "shared", "zero")


# -- plan --command: the walk engine's plan (issue 11) ------------------------------------------------


def _engine_plan(tmp_path, *argv, name="engine"):
    """Run ``plan`` with ``argv`` (no pictures unless asked) and return (its folder, its summary)."""
    out = tmp_path / name
    assert main(["plan", *argv, "--out", str(out)]) == 0
    return out, json.loads((out / "summary.json").read_text())


def test_a_turning_plan_turns_by_about_vyaw_times_t_on_the_spot(tmp_path):
    _, summary = _engine_plan(tmp_path, "--command", "0,0,0.2", "--duration", "8", "--no-plots")
    assert summary["planner"] == "engine" and summary["commands"] == "0,0,0.2"
    assert summary["clamped"] == [] and summary["engine"]["clamped_commands"] == 0
    assert summary["heading_turned_rad"] == pytest.approx(0.2 * 8, rel=0.1)
    assert summary["distance_m"] < 0.01  # on the spot: the feet end together where they began
    assert summary["steps"] >= 12


def test_a_side_step_plan_moves_sideways_without_turning(tmp_path):
    out, summary = _engine_plan(tmp_path, "--command", "0,-0.05,0", "--duration", "6", "--no-plots")
    dx, dy = summary["displacement_m"]
    assert dy == pytest.approx(-0.05 * 6, rel=0.15)
    assert abs(dx) < 0.01 and abs(summary["heading_turned_rad"]) < 1e-9
    traj = read_cartesian_csv(out / "cartesian.csv")
    assert traj.hip[-1, 1] == pytest.approx(dy, abs=0.01)  # the hip came along, centred between the feet


def test_the_straight_engine_plan_is_todays_plan_until_the_stop(tmp_path):
    """`plan --command 2·Ds/T,0,0` = `plan` (the thesis planner) to the CSV's 9 digits, start and periodic
    steps; only the stop step is the engine's own (tests/engine/test_offline.py)."""
    robot = load_robot("nao-thesis")
    params = default_params(robot, steps=6)
    speed = repr(2 * params.step_length / params.period)
    thesis, _ = _engine_plan(tmp_path, "--steps", "6", "--no-plots", name="thesis")
    engine, summary = _engine_plan(tmp_path, "--steps", "6", "--no-plots", "--command", f"{speed},0,0")
    a, b = read_cartesian_csv(thesis / "cartesian.csv"), read_cartesian_csv(engine / "cartesian.csv")
    stop_heel_off = params.start_time * params.period + (params.steps - 1) * params.period / 2
    n = int(np.searchsorted(a.t, stop_heel_off))
    assert n > 0.6 * len(a) and len(b) >= n
    assert np.array_equal(a.t[:n], b.t[:n])
    for track in ("hip", "lhip", "rhip", "lknee", "rknee", "lankle", "rankle", "lfoot_pitch", "rfoot_pitch"):
        assert np.abs(getattr(a, track)[:n] - getattr(b, track)[:n]).max() < 1e-7, track
    for ca, cb in ((a.lcontact[:n], b.lcontact[:n]), (a.rcontact[:n], b.rcontact[:n])):
        # a sample exactly on a key time may fall either side (the engine's clock adds dt, the planner's
        # multiplies): the labels differ only there
        changes = np.flatnonzero(ca[1:] != ca[:-1])
        assert set(np.flatnonzero(ca != cb)) <= set(changes) | set(changes + 1)
    assert summary["steps"] == 6 and summary["distance_m"] == pytest.approx(5 * params.step_length, abs=1e-9)


def test_the_engine_plan_writes_files_that_parse(tmp_path):
    out, summary = _engine_plan(tmp_path, "--robot", "nao", "--command", "0.1,0,0.15", "--duration", "4")
    assert set(summary["files"]) == {"cartesian.csv", "joints.csv", "gait.json", "summary.json", "top_view.png"}
    traj = read_cartesian_csv(out / "cartesian.csv")
    joints = read_joint_csv(out / "joints.csv", load_robot("nao"))
    with (out / "joints.csv").open() as handle:
        header = next(csv.reader(handle))
    assert header == ["t", *load_robot("nao").leg_joint_names]
    assert len(joints) == len(traj) == summary["samples"] and np.isfinite(joints.angles).all()
    assert np.array_equal(joints.t, traj.t)
    gait = json.loads((out / "gait.json").read_text())
    assert gait["format"] == "gaitforge.gait" and gait["robot"] == "nao"
    assert (out / "top_view.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert summary["joint_limit_violations"] == [] and summary["hip_yaw_pitch"] == "engine"
    assert summary["heading_turned_rad"] > 0.3 and summary["displacement_m"][1] > 0.05  # turned left on the way


def test_a_command_beyond_the_limits_is_clamped_and_reported_once(tmp_path, capsys):
    _, summary = _engine_plan(tmp_path, "--command", "0,0,5", "--duration", "3", "--no-plots")
    assert len(summary["clamped"]) == 1
    assert summary["clamped"][0].startswith("command vyaw=5 rad/s is beyond the limit; clamped to 0.25")
    assert summary["heading_turned_rad"] == pytest.approx(0.25 * 3, rel=0.2)
    assert capsys.readouterr().out.count("beyond the limit") == 1


def test_a_schedule_and_waypoints_plan_too(tmp_path):
    _, summary = _engine_plan(tmp_path, "--command", "0.1,0,0@0;0,0,0.2@3;stop@6", "--no-plots", name="s")
    assert summary["duration_s"] < 10 and summary["heading_turned_rad"] > 0.3 and summary["distance_m"] > 0.2
    _, summary = _engine_plan(tmp_path, "--robot", "nao", "--waypoints", "0.3,0,0;0.3,0.2,90", "--no-plots",
                              name="w")  # fmt: skip
    assert [w["reached"] for w in summary["waypoints"]] == [True, True]
    assert summary["duration_s"] < 60  # the standing after the last waypoint is left out


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--command", "0.1,0"], "--command must be VX,VY,VYAW (three finite numbers: m/s, m/s, rad/s), got '0.1,0'"),
        (["--command", "0.1,0,0", "--duration", "-1"], "--duration must be a time in s within (0, 3600], got -1.0"),
        (["--command", "0.1,0,0", "--duration", "nan"], "got nan"),
        (["--duration", "5"], "--duration 5.0 needs --command or --waypoints"),
        (["--command", "0.1,0,0", "--waypoints", "1,0,0"], "--command and --waypoints exclude each other"),
        (["--command", "0.1,0,0", "--clamp-joints"], "--clamp-joints is for the thesis planner"),
        (["--command", "0.1,0,0@1"], "schedule times must start at 0"),
    ],
)
def test_bad_engine_plan_options_are_one_line(tmp_path, capsys, argv, message):
    assert main(["plan", "--no-plots", "--out", str(tmp_path / "o"), *argv]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], lines


def test_zmp_judges_the_engine_plan_as_its_cartesian_csv(tmp_path, capsys):
    """`zmp --command` = `zmp --trajectory` of `plan --command`'s cartesian.csv (both from the samples)."""
    argv = ["--command", "0,0.05,0", "--duration", "4"]
    plan_out, _ = _engine_plan(tmp_path, *argv, "--no-plots", name="plan")
    judged = tmp_path / "zmp"
    assert main(["zmp", *argv, "--out", str(judged)]) == 0
    summary = json.loads((judged / "summary.json").read_text())
    assert summary["source"] == "engine" and summary["plan"]["planner"] == "engine"
    assert {"cartesian.csv", "joints.csv", "zmp.csv", "zmp.png"} <= set(summary["files"])
    assert summary["max_heading_rad"] < 1e-9 and summary["turned_soles_judged"] is False
    assert summary["plan"]["joint_limit_violations"] == 0 and 0 < summary["plan"]["max_joint_speed_fraction"] < 1
    again = tmp_path / "again"
    assert main(["zmp", "--trajectory", str(plan_out / "cartesian.csv"), "--out", str(again)]) == 0
    other = json.loads((again / "summary.json").read_text())
    assert other["samples"] == summary["samples"]
    assert other["min_margin"] == pytest.approx(summary["min_margin"], abs=1e-6)
    assert "warning" not in capsys.readouterr().out


def test_zmp_judges_a_turning_engine_walk_with_turned_soles(tmp_path, capsys):
    """`zmp --command` turns the soles; the same walk's cartesian.csv (no feet headings) is warned about."""
    argv = ["--command", "0,0,0.2", "--duration", "4"]
    assert main(["zmp", *argv, "--out", str(tmp_path / "z")]) == 0
    summary = json.loads((tmp_path / "z" / "summary.json").read_text())
    assert summary["max_heading_rad"] > 0.5 and summary["turned_soles_judged"] is False
    assert summary["soles"] == "turned by the feet's headings"
    assert "warning" not in capsys.readouterr().out
    plan_out, _ = _engine_plan(tmp_path, *argv, "--no-plots", name="plan")
    assert main(["zmp", "--trajectory", str(plan_out / "cartesian.csv"), "--out", str(tmp_path / "t")]) == 0
    other = json.loads((tmp_path / "t" / "summary.json").read_text())
    assert other["turned_soles_judged"] is True and other["soles"] == "facing +x"
    assert "support regions take the soles as facing +x" in capsys.readouterr().out


@pytest.mark.parametrize("argv, message", [
    (["--command", "0.1,0,0", "--trajectory", "x.csv"], "--trajectory and --command/--waypoints exclude each other"),
    (["--duration", "3"], "--duration 3.0 needs --command or --waypoints"),
    (["--command", "0.1,0,0", "--duration", "0"], "--duration must be a time in s within (0, 3600], got 0.0"),
])  # fmt: skip
def test_bad_zmp_engine_options_are_one_line(tmp_path, capsys, argv, message):
    assert main(["zmp", "--out", str(tmp_path / "o"), *argv]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], lines
