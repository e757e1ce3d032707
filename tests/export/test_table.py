"""``gaitforge export --format csv``: joint angles and velocities at a rate, robot or server names and signs."""

import csv

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid

import gaitforge as gf
from gaitforge.cli import main
from gaitforge.export import export_walk
from gaitforge.kinematics import joint_trajectory


def read(path):
    with open(path, newline="") as handle:
        rows = list(csv.reader(handle))
    return rows[0], np.array(rows[1:], dtype=float)


def test_robot_names_at_a_chosen_rate(tmp_path):
    assert main(["export", "--format", "csv", "--robot", "nao-thesis", "--steps", "4", "--rate", "40",
                 "--out", str(tmp_path)]) == 0
    header, data = read(tmp_path / "joints_robot.csv")
    robot = gf.load_robot("nao-thesis")
    names = list(robot.leg_joint_names)
    assert header == ["t", *names, *(f"{n}_vel" for n in names)]
    np.testing.assert_allclose(np.diff(data[:, 0]), 1 / 40, atol=1e-12)
    # the same numbers as the planner's joint trajectory sampled at 40 Hz
    plan = gf.plan_walk(robot, gf.default_params(robot, steps=4).replace(dt=1 / 40))
    joints = joint_trajectory(plan, robot, hip_yaw_pitch="auto")
    np.testing.assert_allclose(data[:, 1:13], joints.angles, atol=1e-15)
    np.testing.assert_allclose(data[:, 13:], joints.velocities, atol=1e-15)
    # velocities are the angles' rates: integrated (trapezoids at 40 Hz) they give the angles back
    knee = data[:, header.index("LKneePitch")]
    integral = knee[0] + cumulative_trapezoid(data[:, header.index("LKneePitch_vel")], data[:, 0], initial=0.0)
    assert np.max(np.abs(integral - knee)) < 0.02 * np.ptp(knee)


def test_rcssserver3d_names_signs_and_degrees(tmp_path):
    assert main(["export", "--format", "csv", "--robot", "nao-simspark", "--steps", "4", "--names", "rcssserver3d",
                 "--degrees", "--out", str(tmp_path)]) == 0
    header, data = read(tmp_path / "joints_rcssserver3d.csv")
    robot = gf.load_robot("nao-simspark")
    walk = export_walk(robot, gf.default_params(robot, steps=4))
    mapping = robot.servers["rcssserver3d"].joints
    assert header[1:13] == [mapping[n].effector for n in robot.leg_joint_names]
    assert header[1] == "lle1" and header[4] == "lle4"
    knee = robot.leg_joint_names.index("LKneePitch")
    # SimSpark's knee turns the other way (sign −1): bent knees are negative degrees there
    assert mapping["LKneePitch"].sign == -1
    np.testing.assert_allclose(data[:, 1 + knee], -np.degrees(walk.joints.angles[:, knee]), atol=1e-12)
    assert data[:, 1 + knee].max() < 0
    np.testing.assert_allclose(data[:, 13 + knee], -np.degrees(walk.joints.velocities[:, knee]), atol=1e-12)


def test_rcssservermj_names_for_k1(tmp_path):
    pytest.importorskip("rcsssmj", reason="rcssservermj names need the rcss extra (pip install 'gaitforge[rcss]')")
    assert main(["export", "--format", "csv", "--robot", "K1", "--steps", "4", "--names", "rcssservermj",
                 "--out", str(tmp_path)]) == 0
    header, data = read(tmp_path / "joints_rcssservermj.csv")
    from gaitforge.rcss.servermap import rcssservermj_map  # noqa: PLC0415 - after the rcss extra is found

    robot = gf.load_robot("K1")
    mapping = rcssservermj_map(robot).joints
    effectors = [mapping[n].effector for n in robot.leg_joint_names]
    assert header == ["t", *effectors, *(f"{e}_vel" for e in effectors)]
    assert len(set(effectors)) == 12 and np.all(np.isfinite(data))


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--rate", "0"], "rate must be a number of Hz in (0, 2000], got 0.0"),
        (["--rate", "nan"], "rate must be a number of Hz"),
        (["--rate", "0.5"], "samples less than once per gait period"),
        (["--robot", "nao-thesis", "--names", "rcssserver3d"], "has no rcssserver3d joint map"),
    ],
)
def test_bad_options_are_one_line(tmp_path, capsys, argv, message):
    assert main(["export", "--format", "csv", "--steps", "4", *argv, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
