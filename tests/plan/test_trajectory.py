"""Cartesian trajectories and cartesian.csv (plan/trajectory.py)."""

from __future__ import annotations

import numpy as np
import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.plan import default_params, plan_walk
from gaitforge.plan.trajectory import CSV_COLUMNS, POINTS, CartesianTrajectory, read_cartesian_csv
from gaitforge.robot import load_robot


@pytest.fixture(scope="module")
def traj() -> CartesianTrajectory:
    robot = load_robot("nao-thesis")
    return plan_walk(robot, default_params(robot, steps=4)).sample()


def test_columns_are_time_seven_points_pitches_and_contacts():
    assert CSV_COLUMNS[0] == "t"
    assert len(CSV_COLUMNS) == 1 + 3 * len(POINTS) + 2 + 3
    assert CSV_COLUMNS[-5:] == ("lfoot_pitch", "rfoot_pitch", "support", "lcontact", "rcontact")


def test_csv_round_trip_keeps_every_track_to_nine_digits(traj, tmp_path):
    path = traj.write_csv(tmp_path / "cartesian.csv")
    back = read_cartesian_csv(path)
    assert len(back) == len(traj)
    assert back.t == pytest.approx(traj.t, rel=1e-8, abs=1e-12)
    for name in POINTS:
        assert back.point(name) == pytest.approx(traj.point(name), rel=1e-8, abs=1e-12), name
    assert back.lfoot_pitch == pytest.approx(traj.lfoot_pitch, rel=1e-8, abs=1e-12)
    assert back.rfoot_pitch == pytest.approx(traj.rfoot_pitch, rel=1e-8, abs=1e-12)
    assert list(back.lcontact) == list(traj.lcontact)
    assert list(back.rcontact) == list(traj.rcontact)
    assert list(back.support) == list(traj.support)


def test_support_is_derived_from_the_contacts():
    n = 4
    zeros = np.zeros((n, 3))
    traj = CartesianTrajectory(t=np.arange(n) * 0.01, hip=zeros, lhip=zeros, rhip=zeros, lknee=zeros, rknee=zeros,
                               lankle=zeros, rankle=zeros, lfoot_pitch=np.zeros(n), rfoot_pitch=np.zeros(n),
                               lcontact=np.array(["F", "S", "T", "H"]), rcontact=np.array(["S", "F", "H", "F"]))
    assert list(traj.support) == ["L", "R", "D", "D"]


def test_a_walk_uses_every_support_and_contact_code(traj):
    assert set(traj.support) == {"L", "R", "D"}
    assert set(traj.lcontact) | set(traj.rcontact) == {"F", "T", "S", "H"}


def _with_bad_contact(traj, tmp_path):
    path = traj.write_csv(tmp_path / "cartesian.csv")
    lines = path.read_text().splitlines()
    cells = lines[1].split(",")
    cells[CSV_COLUMNS.index("rcontact")] = "X"
    lines[1] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    return path


def test_an_unknown_contact_code_is_an_error_naming_the_column(traj, tmp_path):
    with pytest.raises(GaitforgeError, match=r"cartesian.csv: column rcontact: unknown contact codes .*X"):
        read_cartesian_csv(_with_bad_contact(traj, tmp_path))


def test_the_unknown_contact_code_is_quoted_as_plain_text(traj, tmp_path):
    with pytest.raises(GaitforgeError, match=r"unknown contact codes \['X'\]$"):
        read_cartesian_csv(_with_bad_contact(traj, tmp_path))


def test_a_missing_column_is_an_error(traj, tmp_path):
    path = traj.write_csv(tmp_path / "cartesian.csv")
    lines = path.read_text().splitlines()
    drop = CSV_COLUMNS.index("lknee_z")
    path.write_text("\n".join(",".join(c for i, c in enumerate(line.split(",")) if i != drop) for line in lines))
    with pytest.raises(GaitforgeError, match="lknee_z"):
        read_cartesian_csv(path)
