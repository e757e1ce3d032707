"""``gaitforge export``: the robot and rate each format defaults to, and what the summary says."""

from __future__ import annotations

import json

import pytest

from gaitforge.cli import main


def test_csv_defaults_to_the_thesis_nao_at_the_gaits_own_rate(tmp_path, capsys):
    out = tmp_path / "csv"
    assert main(["export", "--format", "csv", "--steps", "4", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["robot"] == "nao-thesis" and summary["format"] == "csv"
    assert summary["rate_hz"] == pytest.approx(100.0) and summary["units"] == "rad"  # dt 0.01 s
    assert set(summary["files"]) == {"joints_robot.csv", "gait.json", "summary.json"}
    assert summary["hip_yaw_pitch"] == "free"  # auto, on a robot whose two HipYawPitch joints are free
    assert "exported csv for nao-thesis" in capsys.readouterr().out


def test_naoqi_defaults_to_the_real_nao_at_50_hz_with_the_shared_hip_yaw_pitch(tmp_path):
    out = tmp_path / "nao"
    assert main(["export", "--format", "naoqi", "--steps", "4", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["robot"] == "nao" and summary["rate_hz"] == pytest.approx(50.0)
    assert summary["hip_yaw_pitch"] == "shared" and summary["keys"] > 0
    assert summary["call_duration_s"] > summary["duration_s"]  # stand-up and stop-to-stand around the walk


def test_a_bad_rate_is_one_line_naming_the_rate(tmp_path, capsys):
    assert main(["export", "--format", "csv", "--rate", "-1", "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip()
    assert err == "gaitforge export: error: rate must be a number of Hz in (0, 2000], got -1.0"
