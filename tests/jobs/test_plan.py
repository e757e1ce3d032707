"""The command line as a user meets it: files written, one-line errors, exit status 2."""

import csv
import json
import subprocess
import sys
from importlib import resources

import pytest

from gaitforge.cli import main
from gaitforge.plan import CSV_COLUMNS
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
