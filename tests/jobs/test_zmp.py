"""``gaitforge zmp``: zmp.csv's columns and rows, the accelerations it may use, a judged trajectory file."""

from __future__ import annotations

import csv
import json

import pytest

from gaitforge.cli import build_parser, main
from gaitforge.jobs.zmp import ZMP_COLUMNS
from gaitforge.stability.accelerations import ACCEL_MODES


@pytest.fixture(scope="module")
def judged(tmp_path_factory):
    out = tmp_path_factory.mktemp("zmp") / "j"
    assert main(["zmp", "--robot", "nao-thesis", "--steps", "4", "--accel", "three-point", "--out", str(out)]) == 0
    return out


def test_zmp_csv_has_one_row_per_sample_with_the_support_code(judged):
    with (judged / "zmp.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    summary = json.loads((judged / "summary.json").read_text())
    assert list(rows[0]) == list(ZMP_COLUMNS) and len(rows) == summary["samples"]
    assert {r["support"] for r in rows} <= {"L", "R", "D", "N"}
    assert min(float(r["margin"]) for r in rows) == pytest.approx(summary["min_margin"], abs=1e-6)
    assert summary["source"] == "plan" and "cartesian.csv" in summary["files"]


def test_the_accelerations_are_the_stability_modules_choices():
    assert build_parser(["zmp"]).parse_args(["zmp", "--out", "x"]).accel == "spline" in ACCEL_MODES
    with pytest.raises(SystemExit):
        build_parser(["zmp"]).parse_args(["zmp", "--out", "x", "--accel", "five-point"])


def test_a_trajectory_file_is_judged_instead_of_a_plan(judged, tmp_path, capsys):
    out = tmp_path / "t"
    assert main(["zmp", "--robot", "nao-thesis", "--trajectory", str(judged / "cartesian.csv"), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["source"] == str(judged / "cartesian.csv") and "plan" not in summary
    assert f"judged {judged / 'cartesian.csv'}" in capsys.readouterr().out
