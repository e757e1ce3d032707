"""``gaitforge simulate``: files written, summary figures, one-line errors with exit status 2."""

from __future__ import annotations

import csv
import json

import pytest

from gaitforge.cli import main


def test_simulate_writes_the_step_log_summary_and_cop_picture(tmp_path, capsys):
    out = tmp_path / "sim"
    argv = ["simulate", "--robot", "nao-simspark", "--smoothness", "C1", "--duration", "4", "--out", str(out)]
    assert main(argv) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["command"] == "simulate" and summary["robot"] == "nao-simspark"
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
    assert "simulated 4 s of nao-simspark" in capsys.readouterr().out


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
