"""Newton-step leg IK (gaitforge.kinematics.ik_newton): agreement with the closed form, convergence, failure."""

import numpy as np
import pytest

from gaitforge.errors import GaitParamsError
from gaitforge.kinematics.fk import forward_kinematics
from gaitforge.kinematics.ik import ankle_poses
from gaitforge.kinematics.ik_closed_form import closed_leg_ik
from gaitforge.kinematics.ik_newton import NEWTON_TOL, LegChain, chain_base, newton_iterate, newton_leg_ik
from gaitforge.kinematics.leg_model import leg_model
from gaitforge.kinematics.rotations import foot_rotation, rotation_angle_between
from gaitforge.robot import load_robot


def _targets(robot, side, n, seed):
    rng = np.random.default_rng(seed)
    names = robot.legs[side]
    low = np.array([robot.joint(j).range[0] for j in names])
    high = np.array([robot.joint(j).range[1] for j in names])
    angles = rng.uniform(0.5 * low, 0.5 * high, size=(n, 6))  # a mid-range crouch family
    angles[:, 3] = rng.uniform(0.3, 1.2, n)
    root = np.tile([0.0, 0.0, 0.3], (n, 1))
    poses = forward_kinematics(robot, dict(zip(names, angles.T)), root)
    ankle, rot = ankle_poses(robot, poses)[side]
    return angles, root, ankle, rot


def test_newton_meets_the_target_and_agrees_with_the_closed_form():
    robot = load_robot("nao-simspark")
    _, root, ankle, rot = _targets(robot, "left", 200, seed=4)
    q = newton_leg_ik(robot, "left", ankle, rot, root)
    poses = forward_kinematics(robot, dict(zip(robot.legs["left"], q.T)), root)
    got_ankle, got_rot = ankle_poses(robot, poses)["left"]
    assert np.abs(got_ankle - ankle).max() < 10 * NEWTON_TOL
    assert rotation_angle_between(got_rot, rot).max() < 10 * NEWTON_TOL
    np.testing.assert_allclose(q, closed_leg_ik(robot, "left", ankle, rot, root), atol=1e-9)
    assert np.all(np.abs(q) <= np.pi)  # wrapped


def test_newton_from_the_answer_stays_there():
    robot = load_robot("nao")
    angles, root, ankle, rot = _targets(robot, "right", 20, seed=9)
    q = newton_leg_ik(robot, "right", ankle, rot, root, initial=angles)
    np.testing.assert_allclose(q, angles, atol=1e-12)


def test_a_target_out_of_reach_does_not_converge_and_says_where():
    robot = load_robot("nao")
    ankle = np.array([[0.0, 0.05, -1.0]])  # a metre below the hip: no leg reaches it
    with pytest.raises(GaitParamsError, match=r"right leg's IK did not converge at t = 2\.000 s"):
        newton_leg_ik(robot, "right", ankle, foot_rotation(np.zeros(1)), np.zeros((1, 3)), times=np.array([2.0]))


@pytest.mark.parametrize("name", ["K1", "nao"])
def test_the_leg_chains_fk_is_the_whole_robot_fk_for_both_legs_at_once(name):
    robot = load_robot(name)
    rng = np.random.default_rng(11)
    n = 9
    models = [leg_model(robot, side) for side in ("left", "right")]
    q = rng.uniform(-0.4, 0.4, size=(2 * n, 6))
    root = np.tile([0.0, 0.0, 0.3], (n, 1))
    bases = [chain_base(robot, model) for model in models]
    base_p = np.concatenate([root + rel_p for rel_p, _ in bases])
    base_r = np.concatenate([np.tile(rel_r, (n, 1, 1)) for _, rel_r in bases])
    point, rot, anchors, axes = LegChain(models).fk(base_p, base_r, q)
    assert point.shape == (2 * n, 3) and rot.shape == (2 * n, 3, 3) and anchors.shape == axes.shape == (2 * n, 6, 3)
    for k, side in enumerate(("left", "right")):
        rows = slice(k * n, (k + 1) * n)
        poses = forward_kinematics(robot, dict(zip(robot.legs[side], q[rows].T)), root)
        want_ankle, want_rot = ankle_poses(robot, poses)[side]
        np.testing.assert_allclose(point[rows], want_ankle, atol=1e-12)
        np.testing.assert_allclose(rot[rows], want_rot, atol=1e-12)
        first = robot.joint(robot.legs[side][0])
        np.testing.assert_allclose(anchors[rows, 0], poses.position[first.parent] + np.einsum(
            "nij,j->ni", poses.rotation[first.parent], first.origin), atol=1e-12)  # fmt: skip


def test_an_unchecked_last_step_lands_within_1e_9_for_one_chain_evaluation_less():
    """``last_step_below``: from a start 0.01 rad off (a walk's warm start), the iteration stops one step after
    every error is below 1e-5, without evaluating the chain again; the answer is still within 1e-9 (m, rad)."""
    robot = load_robot("K1")
    model = leg_model(robot, "left")
    chain = LegChain([model])
    rel_p, rel_r = chain_base(robot, model)
    angles, root, ankle, rot = _targets(robot, "left", 30, seed=5)
    base_p = root + rel_p
    base_r = np.broadcast_to(rel_r, (30, 3, 3))
    start = angles + np.random.default_rng(6).uniform(-0.01, 0.01, angles.shape)
    counts = {}
    for below in (None, 1e-5):
        calls = []

        def fk(q, calls=calls):
            calls.append(1)
            return chain.fk(base_p, base_r, q)

        q, worst = newton_iterate(fk, ankle, rot, start.copy(), last_step_below=below)
        assert worst is None
        point, got, _, _ = chain.fk(base_p, base_r, q)
        assert np.abs(point - ankle).max() < 1e-9 and rotation_angle_between(got, rot).max() < 1e-9
        counts[below] = len(calls)
    assert counts[1e-5] < counts[None], counts
