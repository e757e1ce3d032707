"""Reading MJCF bipeds (Booster K1 and T1 from rcsssmj, small synthetic ones) into robot descriptions."""

from __future__ import annotations

import importlib.util
import math
import re
from importlib.resources import files
from pathlib import Path

import mujoco
import numpy as np
import pytest

from gaitforge.cli import main
from gaitforge.errors import RobotDescriptionError
from gaitforge.plan import default_params, plan_walk
from gaitforge.robot import load_robot
from gaitforge.robot.mjcf import DEFAULT_MAX_SPEED, robot_from_mjcf
from gaitforge.sim.model import load_model

HAS_RCSSSMJ = importlib.util.find_spec("rcsssmj") is not None
needs_rcsssmj = pytest.mark.skipif(not HAS_RCSSSMJ, reason="rcsssmj (Booster K1/T1 MJCF files) is not installed")


def booster(name: str) -> Path:
    return Path(str(files("rcsssmj") / "resources" / "robots" / name / "robot.xml"))


# -- a small synthetic biped: a rotated hip body, a welded (jointless) body, a waist -------------
def leg(side: str, y: float, *, drop: str = "") -> str:
    s = side[0]
    joints = [("hp", "0 1 0"), ("hr", "1 0 0"), ("hy", "0 0 1"), ("kn", "0 1 0"), ("ap", "0 1 0"), ("ar", "1 0 0")]
    pos = ["0 {y} -0.05", "0 0 -0.02", "0 0 -0.03", "0 0 -0.1", "0 0 -0.1", "0 0 0"]
    xml, close = "", ""
    for (jname, axis), p in zip(joints, pos):
        joint = "" if jname == drop else f'<joint name="{s}_{jname}" axis="{axis}" range="-1.5 1.5"/>'
        extra = '<geom type="box" size="0.06 0.03 0.01" pos="0.02 0 -0.03"/>' if jname == "ar" else ""
        xml += (f'<body name="{s}_{jname}_link" pos="{p.format(y=y)}"><inertial pos="0 0 -0.02" mass="0.2" '
                f'diaginertia="1e-4 1e-4 1e-4"/>{joint}{extra}')
        close += "</body>"
    return xml + close


def biped(*, one_leg: bool = False, drop: str = "", ball: bool = False, weld: bool = True) -> str:
    arm = ('<body name="arm" pos="0 0.1 0.1"><joint name="shoulder" axis="0 1 0" type="{}"/>'
           '<inertial pos="0 0 -0.05" mass="0.3" diaginertia="1e-4 1e-4 1e-4"/>'
           '<geom type="capsule" fromto="0 0 0 0 0 -0.1" size="0.02"/></body>').format("ball" if ball else "hinge")
    welded = ('<body name="battery" pos="-0.03 0 0.05"><inertial pos="0 0 0" mass="0.5" '
              'diaginertia="2e-4 2e-4 2e-4"/></body>') if weld else ""
    legs = leg("left", 0.05, drop=drop) + ("" if one_leg else leg("right", -0.05))
    return (f'<mujoco model="mini"><worldbody><body name="trunk" pos="0 0 0.5"><freejoint/>'
            f'<inertial pos="0 0 0.05" mass="2" diaginertia="0.01 0.01 0.01"/>'
            f'<geom type="box" size="0.05 0.07 0.08" pos="0 0 0.05"/>{welded}{arm}{legs}</body></worldbody>'
            f'<actuator><motor joint="l_kn" gear="2" ctrlrange="-3 3"/></actuator></mujoco>')


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_a_synthetic_biped_reads_with_legs_foot_masses_and_limits(tmp_path):
    robot = robot_from_mjcf(write(tmp_path, "mini.xml", biped()))
    assert robot.name == "mini" and robot.root == "trunk"
    assert robot.legs["left"] == ("l_hp", "l_hr", "l_hy", "l_kn", "l_ap", "l_ar")
    assert robot.legs["right"][0] == "r_hp"
    assert "battery" not in {link.name for link in robot.links}  # welded into the trunk
    assert robot.total_mass == pytest.approx(2 + 0.5 + 0.3 + 12 * 0.2)
    trunk = robot.link("trunk")
    assert trunk.mass == pytest.approx(2.5)
    np.testing.assert_allclose(trunk.com, [(-0.03 * 0.5) / 2.5, 0, (0.05 * 2 + 0.05 * 0.5) / 2.5], atol=1e-12)
    assert robot.joint("l_kn").max_torque == pytest.approx(6.0)  # motor gear × ctrlrange
    assert robot.joint("l_hp").max_speed == DEFAULT_MAX_SPEED
    foot = robot.foot  # box 0.12 × 0.06 × 0.02 at x +0.02, 0.03 below the ankle
    assert (foot.length, foot.width, foot.heel, foot.toe) == pytest.approx((0.12, 0.06, 0.04, 0.08))
    assert foot.ankle_height == pytest.approx(0.04)
    geometry = robot.leg_geometry()
    assert geometry.hip_width == pytest.approx(0.10)
    assert geometry.thigh == pytest.approx(0.15) and geometry.shank == pytest.approx(0.10)
    assert geometry.hip_offset == pytest.approx((0.0, 0.05, -0.05))  # the hip pitch joint, not the third one


def test_body_rotations_become_axes_in_the_robot_frame(tmp_path):
    text = biped().replace('<body name="l_hr_link" pos="0 0 -0.02">',
                           '<body name="l_hr_link" pos="0 0 -0.02" quat="0.7071068 0 0 0.7071068">')
    text = text.replace('<joint name="l_hr" axis="1 0 0"', '<joint name="l_hr" axis="0 -1 0"')
    text = text.replace('<body name="l_hy_link" pos="0 0 -0.03">',
                        '<body name="l_hy_link" pos="0 0 -0.03" quat="0.7071068 0 0 -0.7071068">')
    robot = robot_from_mjcf(write(tmp_path, "turned.xml", text))
    # The body is turned 90° about z, so its local -y axis is the robot's +x.
    np.testing.assert_allclose(robot.joint("l_hr").axis, [1, 0, 0], atol=1e-7)


@pytest.mark.parametrize(
    "text, message",
    [
        (biped(one_leg=True), r"mini\.xml: found 1 leg chain \('l_ar_link'\), a biped needs 2"),
        (biped(drop="hy"), r"the leg to foot 'l_ar_link' has 5 hinge joints, a 6-DoF leg needs 6"),
        (biped(ball=True), r"joint 'shoulder' is a ball joint; only hinges are supported"),
        ("<mujoco><worldbody><body><geom size='1'/></worldbody>", r"mini\.xml: MuJoCo cannot read it"),
        ("<mujoco><worldbody><geom type='plane' size='1 1 1'/></worldbody></mujoco>", r"no hinge joints"),
    ],
)
def test_broken_mjcf_files_are_one_line_errors(tmp_path, text, message):
    with pytest.raises(RobotDescriptionError, match=message) as info:
        robot_from_mjcf(write(tmp_path, "mini.xml", text))
    assert "\n" not in str(info.value)


def test_a_missing_file_is_a_one_line_error(tmp_path):
    with pytest.raises(RobotDescriptionError, match="no such MJCF file"):
        load_robot(tmp_path / "nothing.xml")


@needs_rcsssmj
@pytest.mark.slow
def test_booster_k1_reads_as_a_biped():
    robot = load_robot("K1")
    assert robot.name == "K1" and robot.root == "torso"
    assert robot.legs["left"] == (
        "Left_Hip_Pitch", "Left_Hip_Roll", "Left_Hip_Yaw", "Left_Knee_Pitch", "Left_Ankle_Pitch", "Left_Ankle_Roll",
    )
    assert robot.joint("Left_Knee_Pitch").max_torque == 40.0  # the jXL class' actuatorfrcrange
    assert robot.joint("Left_Hip_Yaw").range == (-1.0, 1.0)
    # The foot box (0.026, 0, -0.02) ± (0.09, 0.035, 0.018) in the foot frame, at the ankle pitch axis.
    foot = robot.foot
    assert (foot.length, foot.width, foot.heel, foot.toe, foot.ankle_height) == pytest.approx(
        (0.18, 0.07, 0.064, 0.116, 0.038))
    geometry = robot.leg_geometry()
    assert geometry.hip_offset == pytest.approx((0.0, 0.096, -0.077))  # hip pitch, the chain's first joint
    assert geometry.thigh == pytest.approx(math.dist((0, -0.077), (-0.002, -0.2685)), abs=1e-6)
    # Every body's mass is kept: the file's total.
    model = mujoco.MjModel.from_xml_path(str(booster("K1")))
    assert robot.total_mass == pytest.approx(float(model.body_mass.sum()), abs=1e-9)


@pytest.mark.slow
@needs_rcsssmj
@pytest.mark.parametrize("name", ["K1", "T1"])
def test_booster_robots_keep_the_files_centre_of_mass(name):
    """Our model of the description puts the whole-body CoM where the original file does, at q = 0."""
    robot = load_robot(name)
    original = mujoco.MjModel.from_xml_path(str(booster(name)))
    d0 = mujoco.MjData(original)
    mujoco.mj_forward(original, d0)
    ours = load_model(robot)
    d1 = mujoco.MjData(ours)
    mujoco.mj_forward(ours, d1)
    root0 = original.body(robot.root).id
    com0 = d0.subtree_com[root0] - d0.xpos[root0]
    com1 = d1.subtree_com[ours.body(robot.root).id] - d1.xpos[ours.body(robot.root).id]
    np.testing.assert_allclose(com1, com0, atol=1e-9)


@needs_rcsssmj
def test_booster_t1_keeps_its_waist_out_of_the_legs():
    robot = load_robot("T1")
    assert "Waist" in {j.name for j in robot.joints}
    assert "Waist" not in robot.leg_joint_names and len(robot.leg_joint_names) == 12


@needs_rcsssmj
@pytest.mark.slow
def test_k1_plans_with_default_parameters(tmp_path):
    robot = load_robot("K1")
    params = default_params(robot, steps=6)
    plan_walk(robot, params)
    assert main(["plan", "--robot", str(booster("K1")), "--out", str(tmp_path)]) == 0
    assert re.search(r'"robot": "K1"', (tmp_path / "summary.json").read_text())


def test_a_reader_states_the_foot_pitch_fit_but_does_not_plan(tmp_path):
    robot = robot_from_mjcf(write(tmp_path, "mini.xml", biped()))
    assert robot.fit_foot_pitch and "fit_foot_pitch" in robot.sources
    assert not {"heel_strike_pitch", "toe_off_pitch"} & set(robot.gait_defaults)
    assert not load_robot("nao").fit_foot_pitch  # a preset states its gait
