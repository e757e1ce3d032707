"""Joint maps from the robot description: rcssservermj's from the MJCF, SimSpark's from the Nao preset."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest

from gaitforge.errors import RobotDescriptionError
from gaitforge.rcss.commands import effector_for
from gaitforge.rcss.fakeserver import read_capture
from gaitforge.rcss.perception import parse_perception
from gaitforge.rcss.servermap import (
    DAMPING_TIME_S,
    SATURATION_ERROR_RAD,
    JointMap,
    rcssserver3d_map,
    rcssservermj_map,
    server_map,
    servermap_to_dict,
)
from gaitforge.robot import load_robot
from gaitforge.robot.schema import robot_from_dict

pytest.importorskip("rcsssmj")


def _samples_dir() -> Path:
    root = Path(__file__).resolve().parents[2]
    env = os.environ.get("GAITFORGE_SAMPLES")
    folders = [root / "tests" / "data" / "samples", root / "shared" / "samples", root.parent / "shared" / "samples"]
    for candidate in [Path(env)] if env else folders:
        if candidate.is_dir():
            return candidate
    pytest.fail("captured server messages not found (tests/data/samples, copied from shared/samples)")


@pytest.fixture(scope="module")
def k1_map():
    return rcssservermj_map("K1")


def test_k1_map_comes_from_the_mjcf_actuators_and_sensors(k1_map) -> None:
    assert k1_map.server == "rcssservermj" and k1_map.robot_type == "K1"
    assert len(k1_map.joints) == 22
    knee = k1_map.joints["Left_Knee_Pitch"]
    assert (knee.effector, knee.perceptor, knee.sign, knee.offset) == ("lle4", "q_llj4", 1.0, 0.0)
    hip = k1_map.joints["Right_Hip_Pitch"]  # K1's leg starts with hip pitch: rle1 is a pitch joint
    assert (hip.effector, hip.perceptor) == ("rle1", "q_rlj1")
    # the naming rule holds for every joint (checked against the MJCF, not assumed)
    assert all(effector_for(j.perceptor) == j.effector for j in k1_map.joints.values())


def test_k1_gains_follow_the_torque_limits(k1_map) -> None:
    knee = k1_map.joints["Left_Knee_Pitch"]  # actuatorfrcrange ±40 N·m (class jXL)
    assert knee.kp == pytest.approx(40 / SATURATION_ERROR_RAD)
    assert knee.kd == pytest.approx(knee.kp * DAMPING_TIME_S)
    assert k1_map.joints["AAHead_yaw"].kp == pytest.approx(6 / SATURATION_ERROR_RAD)  # jXXS ±6
    # a light link's damping is capped for the server's explicit integration (M_ii / h)
    wrist = k1_map.joints["Left_Elbow_Yaw"]
    assert wrist.kp == pytest.approx(14 / SATURATION_ERROR_RAD) and wrist.kd < wrist.kp * DAMPING_TIME_S / 2


def test_the_k1_robot_and_the_server_agree_on_joint_names(k1_map) -> None:
    robot = load_robot("K1")
    assert set(robot.leg_joint_names) <= set(k1_map.joints)
    assert rcssservermj_map(robot).joints == k1_map.joints
    assert server_map(robot, "rcssservermj").robot_type == "K1"


def test_t1_map_has_the_waist() -> None:
    t1 = rcssservermj_map("T1")
    assert len(t1.joints) == 23 and t1.joints["Waist"].effector == "te1"


def test_k1_sample_maps_to_k1_joints_in_radians(k1_map) -> None:
    messages = read_capture(_samples_dir() / "rcssservermj-k1-perceptions.txt")
    p = parse_perception(messages[-1])  # RAW[59]: a fallen K1, joints far from zero
    hj = set(p.joints)
    assert hj == {j.perceptor for j in k1_map.joints.values()}
    jm = JointMap.from_server_map(k1_map, load_robot("K1").leg_joint_names)
    angles, missing = jm.read(p.joints)
    assert missing == 0
    # (HJ (n q_llj1)(ax -43.67)...), (HJ (n q_raj3)(ax -128.68)...)
    assert angles[jm.index("Left_Hip_Pitch")] == pytest.approx(math.radians(-43.67))
    assert angles[jm.index("Right_Elbow_Pitch")] == pytest.approx(math.radians(-128.68))
    assert jm.names[:12] == load_robot("K1").leg_joint_names


def test_simspark_sample_maps_to_nao_simspark_joints_with_signs() -> None:
    robot = load_robot("nao-simspark")
    nao = rcssserver3d_map(robot)
    messages = read_capture(_samples_dir() / "rcssserver3d-nao-perceptions.txt")
    p = parse_perception(messages[-1])  # RAW[61]: the head, arms and left knee have moved
    assert set(p.joints) == {j.perceptor for j in nao.joints.values()}
    jm = JointMap.from_server_map(nao, robot.leg_joint_names)
    angles, missing = jm.read(p.joints)
    assert missing == 0
    assert angles[jm.index("HeadYaw")] == pytest.approx(math.radians(23.49))  # sign +1
    assert angles[jm.index("LShoulderPitch")] == pytest.approx(math.radians(-46.98))  # sign -1
    assert angles[jm.index("LKneePitch")] == pytest.approx(math.radians(14.09))  # sign -1: knee bends positive
    # and back: the robot angle goes out as the server angle
    assert jm.to_server(angles)[jm.index("LKneePitch")] == pytest.approx(math.radians(-14.09))


def test_missing_perceptors_keep_the_previous_angle() -> None:
    nao = rcssserver3d_map(load_robot("nao-simspark"))
    jm = JointMap.from_server_map(nao)
    previous = np.full(len(jm), 0.5)
    angles, missing = jm.read({}, previous)
    assert missing == len(jm) and np.all(angles == 0.5)


def test_a_robot_without_a_map_is_a_clear_error() -> None:
    with pytest.raises(RobotDescriptionError, match="no rcssserver3d joint map"):
        rcssserver3d_map(load_robot("nao-thesis"))
    with pytest.raises(RobotDescriptionError, match="unknown server"):
        server_map(load_robot("nao-simspark"), "rcssserver2d")
    with pytest.raises(RobotDescriptionError, match="has no robot 'R2D2'"):
        rcssservermj_map("R2D2")


def test_the_map_fits_a_robot_description(k1_map) -> None:
    robot = load_robot("K1")
    data = {
        "schema_version": 1,
        "name": "K1-copy",
        "root": robot.root,
        "links": [{"name": link.name, "mass": link.mass} for link in robot.links],
        "joints": [
            {"name": j.name, "parent": j.parent, "child": j.child, "origin": list(j.origin), "axis": list(j.axis),
             "range": list(j.range), "max_speed": j.max_speed, "max_torque": j.max_torque}
            for j in robot.joints
        ],
        "legs": {side: list(chain) for side, chain in robot.legs.items()},
        "foot": {"length": robot.foot.length, "width": robot.foot.width, "heel": robot.foot.heel,
                 "toe": robot.foot.toe, "ankle_height": robot.foot.ankle_height},
        "servers": {"rcssservermj": servermap_to_dict(k1_map)},
    }
    copy = robot_from_dict(data)
    assert copy.servers["rcssservermj"].joints == k1_map.joints
    assert rcssservermj_map(copy) is copy.servers["rcssservermj"]
