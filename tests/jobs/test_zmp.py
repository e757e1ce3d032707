"""``gaitforge zmp``: zmp.csv's columns and rows, the accelerations it may use, a three_point trajectory file."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from importlib import resources

import numpy as np
import pytest

from gaitforge.cli import build_parser, main
from gaitforge.jobs.zmp import ZMP_COLUMNS
from gaitforge.plan import default_params, plan_walk, read_cartesian_csv
from gaitforge.robot import load_robot
from gaitforge.stability import plan_zmp
from gaitforge.stability.accelerations import ACCEL_MODES


@pytest.fixture(scope="module")
def three_point(tmp_path_factory):
    out = tmp_path_factory.mktemp("zmp") / "j"
    assert main(["zmp", "--robot", "nao-thesis", "--steps", "4", "--accel", "three-point", "--out", str(out)]) == 0
    return out


def test_zmp_csv_has_one_row_per_sample_with_the_support_code(three_point):
    with (three_point / "zmp.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    summary = json.loads((three_point / "summary.json").read_text())
    assert list(rows[0]) == list(ZMP_COLUMNS) and len(rows) == summary["samples"]
    assert {r["support"] for r in rows} <= {"L", "R", "D", "N"}
    assert min(float(r["margin"]) for r in rows) == pytest.approx(summary["min_margin"], abs=1e-6)
    assert summary["source"] == "plan" and "cartesian.csv" in summary["files"]


def test_the_accelerations_are_the_stability_modules_choices():
    assert build_parser(["zmp"]).parse_args(["zmp", "--out", "x"]).accel == "spline" in ACCEL_MODES
    with pytest.raises(SystemExit):
        build_parser(["zmp"]).parse_args(["zmp", "--out", "x", "--accel", "five-point"])


def test_a_trajectory_file_is_judged_instead_of_a_plan(three_point, tmp_path, capsys):
    out = tmp_path / "t"
    trajectory = str(three_point / "cartesian.csv")
    assert main(["zmp", "--robot", "nao-thesis", "--trajectory", trajectory, "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["source"] == str(three_point / "cartesian.csv") and "plan" not in summary
    assert f"judged {three_point / 'cartesian.csv'}" in capsys.readouterr().out


@pytest.fixture(scope="module")
def judged(tmp_path_factory):
    out = tmp_path_factory.mktemp("zmp")
    assert main(["zmp", "--robot", "nao-thesis", "--steps", "6", "--out", str(out)]) == 0
    return out


def test_zmp_writes_plan_files_csv_summary_and_picture(judged, capsys):
    for name in ("cartesian.csv", "gait.json", "zmp.csv", "zmp.png", "summary.json"):
        assert (judged / name).stat().st_size > 0, name
    with (judged / "zmp.csv").open() as handle:
        rows = list(csv.reader(handle))
    assert tuple(rows[0]) == ZMP_COLUMNS
    assert {r[-1] for r in rows[1:]} == {"L", "R", "D"}
    summary = json.loads((judged / "summary.json").read_text())
    assert summary["command"] == "zmp" and summary["robot"] == "nao-thesis"
    for key in ("min_margin", "mean_margin", "J", "J_s", "J_d", "violations", "outside_intervals", "no_flight"):
        assert key in summary, key
    assert summary["no_flight"] is True and summary["J_window"] == "cycle"
    assert summary["J"] == pytest.approx(summary["J_s"] + summary["J_d"])
    assert summary["min_margin"] < 0 < summary["mean_margin"]
    assert all(a <= b for a, b in summary["outside_intervals"])
    assert summary["violations"]["outside_samples"] == sum(float(r[6]) < 0 for r in rows[1:])
    assert set(summary["files"]) >= {"cartesian.csv", "gait.json", "zmp.csv", "zmp.png", "summary.json"}
    margins = np.array([float(r[6]) for r in rows[1:]])
    assert summary["min_margin"] == pytest.approx(margins.min(), abs=1e-8)


def test_zmp_prints_the_summary(tmp_path, capsys):
    assert main(["zmp", "--robot", "nao-thesis", "--steps", "4", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "min_margin" in out and "J_window" in out and "walk" in out  # 4 steps: no periodic cycle
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["J_window"] == "walk" and "cycle" not in summary


def test_zmp_judges_a_given_trajectory(judged, tmp_path):
    assert main(["zmp", "--robot", "nao-thesis", "--trajectory", str(judged / "cartesian.csv"),
                 "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["accel"] == "three-point" and summary["source"].endswith("cartesian.csv")
    assert not (tmp_path / "gait.json").exists()
    robot = load_robot("nao-thesis")
    plan = plan_walk(robot, default_params(robot, steps=6))
    expected = plan_zmp(plan, accel="three-point")
    with (tmp_path / "zmp.csv").open() as handle:
        rows = list(csv.reader(handle))[1:]
    got = np.array([[float(r[1]), float(r[2])] for r in rows])
    np.testing.assert_allclose(got, expected.zmp, atol=2e-5)  # the file holds 9 significant digits


def test_zmp_multibody_robot(tmp_path):
    assert main(["zmp", "--robot", "nao", "--steps", "5", "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["model"] == "multibody" and summary["no_flight"]


def write_rows(path, header, rows):
    path.write_text(",".join(header) + "\n" + "\n".join(",".join(r) for r in rows) + "\n")
    return path


@pytest.fixture(scope="module")
def good_rows(judged):
    with (judged / "cartesian.csv").open() as handle:
        rows = list(csv.reader(handle))
    return rows[0], rows[1:]


def run_cli(*args):
    result = subprocess.run([sys.executable, "-m", "gaitforge.cli", "zmp", *args], capture_output=True, text=True)
    lines = result.stderr.strip().splitlines()
    return result.returncode, lines, result.stderr


@pytest.mark.slow
@pytest.mark.parametrize("case", ["nan", "missing", "time", "text"])
def test_bad_trajectory_files_give_one_line_naming_row_and_column(tmp_path, good_rows, case):
    header, rows = good_rows
    rows = [list(r) for r in rows[:20]]
    if case == "nan":
        rows[4][header.index("lknee_z")] = "nan"
        expect = ["row 6", "column lknee_z"]
    elif case == "missing":
        keep = [i for i, h in enumerate(header) if h != "rankle_y"]
        header = [header[i] for i in keep]
        rows = [[r[i] for i in keep] for r in rows]
        expect = ["missing columns rankle_y"]
    elif case == "time":
        rows[7][0] = rows[5][0]
        expect = ["row 9", "column t", "time must increase"]
    else:
        rows[2][header.index("hip_x")] = "abc"
        expect = ["row 4", "column hip_x", "not a number"]
    path = write_rows(tmp_path / "bad.csv", header, rows)
    code, lines, stderr = run_cli("--trajectory", str(path), "--out", str(tmp_path / "o"))
    assert code == 2 and len(lines) == 1, stderr
    assert "Traceback" not in stderr
    for text in expect:
        assert text in lines[0], lines[0]
    read_errors = pytest.raises(Exception)
    with read_errors:
        read_cartesian_csv(path)


@pytest.mark.slow
def test_a_robot_without_masses_is_refused(tmp_path):
    data = json.loads(resources.files("gaitforge.robot").joinpath("presets", "nao-thesis.json").read_text())
    for link in data["links"]:
        link["mass"] = 0.0
    robot_file = tmp_path / "massless.json"
    robot_file.write_text(json.dumps(data))
    code, lines, stderr = run_cli("--robot", str(robot_file), "--out", str(tmp_path / "o"))
    assert code == 2 and len(lines) == 1, stderr
    assert "no mass" in lines[0]


def test_zmp_has_help(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["zmp", "--help"])
    assert exc.value.code == 0
    text = capsys.readouterr().out
    assert "--trajectory" in text and "--accel" in text
