"""The trunk lean (engine/trunk.py): both hips flexed by one angle, the feet where the IK put them, the
torso pitched forward by it, the stabiliser holding that pitch, and a bad value named."""

from __future__ import annotations

import numpy as np
import pytest

import gaitforge as gf
from gaitforge.engine import DEFAULT_GAINS, Sensors, WalkCommand, WalkEngine
from gaitforge.engine.trunk import trunk_offsets, trunk_pitch
from gaitforge.errors import GaitParamsError
from gaitforge.kinematics.fk import forward_kinematics
from gaitforge.kinematics.ik import ankle_poses


def _walk(robot, params, cycles=60, sensors=None):
    engine = WalkEngine(robot, params)
    command = WalkCommand(2 * params.step_length / params.period, 0.0, 0.0)
    rows = []
    for _ in range(cycles):
        targets = engine.step(0.02, command, sensors if sensors is not None else Sensors())
        rows.append(np.array(targets.angles[: len(robot.leg_joint_names)]))
    return engine, np.array(rows)


def _feet_and_torso(robot, angles):
    """Each foot's ankle point and rotation relative to the left foot, and the torso's pitch in that foot's frame."""
    names = robot.leg_joint_names
    poses = forward_kinematics(robot, dict(zip(names, angles.T)), np.zeros((len(angles), 3)))
    feet = ankle_poses(robot, poses)
    (lp, lr), (rp, rr) = feet["left"], feet["right"]
    rel = np.einsum("nji,nj->ni", lr, rp - lp)  # the right ankle in the left foot's frame
    torso_in_foot = np.transpose(lr, (0, 2, 1))  # the root's rotation seen from the left foot
    pitch = np.arctan2(torso_in_foot[:, 0, 2], torso_in_foot[:, 2, 2])
    return rel, np.einsum("nji,njk->nik", lr, rr), pitch


@pytest.mark.parametrize("name", ["nao", "nao-simspark", "K1"])
def test_a_lean_turns_the_trunk_and_keeps_the_feet(name):
    robot = gf.load_robot(name)
    params = gf.default_params(robot)
    lean = 0.1
    _, upright = _walk(robot, params)
    _, leaned = _walk(robot, params.replace(extra={**params.extra, "trunk_pitch": lean}))
    offsets = trunk_offsets(robot, lean)
    np.testing.assert_allclose(leaned - upright, np.broadcast_to(offsets, upright.shape), atol=1e-12)
    assert np.count_nonzero(offsets) == 2  # the two hip pitch joints, nothing else
    rel_u, rot_u, pitch_u = _feet_and_torso(robot, upright)
    rel_l, rot_l, pitch_l = _feet_and_torso(robot, leaned)
    # the feet relative to each other as planned: exactly where the hip pitch comes first (K1), to 3 mm where a
    # hip roll before it parts the two legs' axes (the Nao family: 2.2–2.4 mm at this lean)
    tol = 1e-9 if name == "K1" else 3e-3
    assert np.abs(rel_l - rel_u).max() < tol and np.abs(rot_l - rot_u).max() < max(tol, 1e-2)
    # the torso pitched forward by the lean, seen from the stance foot
    np.testing.assert_allclose(pitch_l - pitch_u, lean, atol=0.01)


def test_the_stabiliser_holds_the_lean_not_upright():
    """Fed a torso pitched forward by the lean, the attitude feedback corrects nothing; upright, it does."""
    robot = gf.load_robot("nao")
    params = gf.default_params(robot)
    lean = 0.08
    leaned = params.replace(extra={**params.extra, "trunk_pitch": lean})
    engine = WalkEngine(robot, leaned, gains=DEFAULT_GAINS)
    assert engine.stabiliser.pitch_target == lean
    stab = engine.stabiliser
    stab.pitch, stab.roll = lean, 0.0
    assert np.allclose(stab.corrections(Sensors(gyro=(0.0, 0.0, 0.0)), (1.0, 1.0)), 0.0)
    stab.pitch = 0.0
    assert not np.allclose(stab.corrections(Sensors(gyro=(0.0, 0.0, 0.0)), (1.0, 1.0)), 0.0)


def test_no_lean_is_the_upright_walk_to_the_bit():
    robot = gf.load_robot("nao")
    params = gf.default_params(robot)
    assert trunk_offsets(robot, 0.0) is None and trunk_pitch({}) == 0.0
    _, a = _walk(robot, params, 30)
    _, b = _walk(robot, params.replace(extra={**params.extra, "trunk_pitch": 0.0}), 30)
    np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("value", [0.5, -0.4, "much"])
def test_a_bad_lean_is_an_error_naming_it(value):
    robot = gf.load_robot("nao")
    params = gf.default_params(robot)
    with pytest.raises(GaitParamsError, match="trunk_pitch"):
        WalkEngine(robot, params.replace(extra={**params.extra, "trunk_pitch": value}))
