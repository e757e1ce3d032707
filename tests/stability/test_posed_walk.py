"""A posed walk judged as it turns (gaitforge.stability.posed_walk): FK of the engine's angles, turned soles."""

import dataclasses

import numpy as np
import pytest

from gaitforge.engine import WalkCommand
from gaitforge.engine.cartesian import thesis_frame, to_cartesian
from gaitforge.engine.navigate import ConstantCommand
from gaitforge.engine.offline import play_commands, straight_walk
from gaitforge.errors import GaitforgeError
from gaitforge.kinematics.fk import forward_kinematics
from gaitforge.kinematics.ik import root_from_hip
from gaitforge.kinematics.rotations import rot_z
from gaitforge.plan import default_params
from gaitforge.plan.support_region import support_regions
from gaitforge.robot import load_robot
from gaitforge.stability.judge import judge_trajectory
from gaitforge.stability.link_models import MultibodyModel
from gaitforge.stability.posed_walk import judge_posed_walk, posed_walk_zmp


def _walk(name, command=None, duration=4.0):
    robot = load_robot(name)
    params = default_params(robot, steps=6)
    if command is None:
        return robot, straight_walk(robot, params)
    return robot, play_commands(robot, params, ConstantCommand(command), duration)


def _judge(robot, walk, frame=None):
    frame = walk.frame if frame is None else frame
    return judge_posed_walk(robot, thesis_frame(robot, frame), walk.angles, walk.names, to_cartesian(robot, frame))


def _turned(frame, angle):
    """The whole walk turned by ``angle`` about the world's origin (z)."""
    c, s = np.cos(angle), np.sin(angle)
    r = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return dataclasses.replace(
        frame,
        hip=frame.hip @ r.T,
        lankle=frame.lankle @ r.T,
        rankle=frame.rankle @ r.T,
        hip_yaw=frame.hip_yaw + angle,
        lyaw=frame.lyaw + angle,
        ryaw=frame.ryaw + angle,
    )


@pytest.mark.parametrize("name", ["K1", "nao"])
def test_a_straight_walk_is_judged_as_the_cartesian_judge_does(name):
    """K1's legs hold no joint: the same CoMs to its IK's tolerance; the Nao's hold HipYawPitch (< 1 mm)."""
    robot, walk = _walk(name)
    old = judge_trajectory(robot, to_cartesian(robot, walk.frame))
    new = _judge(robot, walk)
    # K1: the Newton IK converged to ~1e-7 m, its second differences at dt move the ZMP < 0.1 mm
    com_tol, zmp_tol = (1e-6, 1e-4) if name == "K1" else (5e-4, 1.5e-3)
    assert np.abs(new.zmp.com - old.zmp.com).max() < com_tol
    assert np.abs(new.zmp.zmp - old.zmp.zmp).max() < zmp_tol
    assert new.walk.min_margin == pytest.approx(old.walk.min_margin, abs=zmp_tol)
    assert new.walk.J == pytest.approx(old.walk.J, rel=1e-4 if name == "K1" else 5e-3)
    assert new.summary()["soles"] == "turned by the feet's headings" and old.summary()["soles"] == "facing +x"


def test_the_links_stand_where_the_engine_put_the_feet_while_turning():
    """The root turned by the planned heading, the engine's angles: FK lands on the pattern's ankles."""
    robot, walk = _walk("nao", WalkCommand(0.05, 0.0, 0.4))
    frame = thesis_frame(robot, walk.frame)
    assert np.ptp(frame.hip_yaw) > 1.0
    model = MultibodyModel(robot)
    q = {k: np.full(len(frame), v) for k, v in model.pose.items()}
    q.update({n: walk.angles[:, i] for i, n in enumerate(walk.names)})
    turn = rot_z(frame.hip_yaw)
    poses = forward_kinematics(robot, q, root_from_hip(robot, frame.hip, turn), turn)
    for side, ankle in (("left", frame.lankle), ("right", frame.rankle)):
        foot = robot.joint(robot.legs[side][-1]).child
        assert np.abs(poses.position[foot] - ankle).max() < 1e-9


@pytest.mark.parametrize("command", [WalkCommand(0.1, 0.0, 0.0), WalkCommand(0.05, 0.0, 0.3)])
def test_a_walk_turned_as_a_whole_is_judged_the_same(command):
    """Margins, J and violations do not depend on which way the whole walk faces: the soles and the
    stance rectangle (the thesis' r_x, r_y) turn with it, and the ZMP turns with the links."""
    robot, walk = _walk("nao", command)
    here = _judge(robot, walk)
    for angle in (np.pi / 2, -2.0):
        there = _judge(robot, walk, _turned(walk.frame, angle))
        assert np.abs(there.margin - here.margin).max() < 1e-9
        assert there.walk.J == pytest.approx(here.walk.J, rel=1e-9)
        assert there.walk.outside_samples == here.walk.outside_samples
        c, s = np.cos(angle), np.sin(angle)
        shift = thesis_frame(robot, walk.frame).hip[0] - walk.frame.hip[0]
        zmp = here.zmp.zmp - shift[:2]  # back in the engine's frame, turned there, then shifted again
        turned = np.column_stack([c * zmp[:, 0] - s * zmp[:, 1], s * zmp[:, 0] + c * zmp[:, 1]]) + shift[:2]
        assert np.abs(there.zmp.zmp - turned).max() < 1e-9


def test_turned_soles_matter_where_the_walk_turns():
    robot, walk = _walk("nao", WalkCommand(0.05, 0.0, 0.4))
    turned = _judge(robot, walk)
    facing = judge_trajectory(robot, to_cartesian(robot, walk.frame))
    assert np.abs(turned.margin - facing.margin).max() > 0.01


def test_support_regions_with_zero_headings_are_the_unturned_ones():
    robot, walk = _walk("nao")
    f = walk.frame
    args = (robot.foot, f.lankle, f.rankle, f.lpitch, f.rpitch, f.lcontact, f.rcontact)
    plain = support_regions(*args)
    zero = support_regions(*args, lyaw=np.zeros(len(f)), ryaw=np.zeros(len(f)))
    assert np.allclose(plain.vertices, zero.vertices, atol=1e-12, equal_nan=True)  # a + (p − a): rounding
    assert np.allclose(plain.rect, zero.rect, atol=1e-12, equal_nan=True) and plain.rect_yaw is None
    assert np.array_equal(np.isnan(plain.rect), np.isnan(zero.rect))
    with pytest.raises(GaitforgeError, match="both feet's headings"):
        support_regions(*args, lyaw=np.zeros(len(f)))


def test_a_seven_link_robot_needs_its_cartesian_tracks():
    robot, walk = _walk("nao-thesis")
    with pytest.raises(GaitforgeError, match="seven-link model: its ZMP needs the walk's Cartesian tracks"):
        posed_walk_zmp(robot, walk.frame, walk.angles, walk.names)
    cartesian = judge_trajectory(robot, to_cartesian(robot, walk.frame))
    assert _judge(robot, walk).walk.min_margin == pytest.approx(cartesian.walk.min_margin)
