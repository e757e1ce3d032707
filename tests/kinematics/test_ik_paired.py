"""Both Nao legs at once (kinematics/ik_paired.py): the one-leg closed forms' answers, to rounding."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gaitforge.errors import GaitforgeError, GaitParamsError
from gaitforge.kinematics.ik_closed_form import closed_leg_ik, held_leg_ik
from gaitforge.kinematics.ik_paired import PairedNaoIK
from gaitforge.kinematics.rotations import foot_rotation, rot_z
from gaitforge.robot import load_robot

NAOS = ["nao", "nao-simspark", "nao-thesis"]


def _targets(robot, n: int, seed: int, spread: float = 0.01):
    """Random reachable targets near the standing pose: trunk yaw ψ, ankle points in the root frame (2, n)
    each, foot pitch and yaw relative to the trunk (2, n), the world-frame ankles and rotations for the
    one-leg solvers, and the root's rotation."""
    from gaitforge.kinematics.leg_model import leg_model  # noqa: PLC0415

    rng = np.random.default_rng(seed)
    ankle = np.zeros((3, 2, n))
    for k, side in enumerate(("left", "right")):
        model = leg_model(robot, side)
        low = model.hip + np.array([0.0, 0.0, -0.8 * model.reach[1]])
        ankle[:, k] = low[:, None] + rng.normal(scale=spread, size=(3, n))
    pitch = rng.normal(scale=0.3, size=(2, n))
    yaw = rng.normal(scale=0.3, size=(2, n))
    psi = rng.uniform(-np.pi, np.pi, n)
    root_rot = rot_z(psi)
    world = np.einsum("nij,jkn->kni", root_rot, ankle)  # (2, n, 3): root at the origin
    rots = [foot_rotation(pitch[k], 0.0, yaw[k] + psi) for k in range(2)]
    return psi, list(ankle), pitch, yaw, world, rots, root_rot


@pytest.mark.parametrize("name", NAOS)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_free_hip_yaw_pitch_is_the_closed_form_s(name, seed):
    robot = load_robot(name)
    ik = PairedNaoIK(robot)
    psi, ankle, pitch, yaw, world, rots, root_rot = _targets(robot, 40, seed)
    trig = ik.rotation(pitch, yaw)
    p, _, pulled = ik.hip_to_foot(ankle, trig)
    assert pulled == 0
    got = ik.free_hip_yaw_pitch(p, trig)
    for k, side in enumerate(("left", "right")):
        want = closed_leg_ik(robot, side, world[k], rots[k], np.zeros(3), root_rot)[:, 0]
        np.testing.assert_allclose(got[k], want, rtol=0, atol=1e-12)
    assert np.abs(got).max() > 0.05  # the yawed feet really need it


@pytest.mark.parametrize("name", NAOS)
@pytest.mark.parametrize("seed", [0, 3])
def test_held_is_held_leg_ik_for_a_shared_angle_and_for_zero(name, seed):
    robot = load_robot(name)
    ik = PairedNaoIK(robot)
    psi, ankle, pitch, yaw, world, rots, root_rot = _targets(robot, 30, seed)
    trig = ik.rotation(pitch, yaw)
    _, rel, _ = ik.hip_to_foot(ankle, trig)
    for q1 in (np.random.default_rng(seed).normal(scale=0.2, size=30), np.zeros(30)):
        got = ik.held(rel, trig, q1)
        assert got.shape == (30, 12)
        for k, side in enumerate(("left", "right")):
            want = held_leg_ik(robot, side, world[k], rots[k], np.zeros(3), q1, root_rot)
            np.testing.assert_allclose(got[:, 6 * k : 6 * k + 6], want, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", NAOS)
def test_targets_beyond_the_reach_are_pulled_along_the_leg_and_counted(name):
    robot = load_robot(name)
    ik = PairedNaoIK(robot, reach=0.998)
    _, ankle, pitch, yaw, *_ = _targets(robot, 20, 5)
    far = [a.copy() for a in ankle]
    far[2][:, :5] -= 0.2  # five samples of each leg far below the hip
    trig = ik.rotation(pitch, yaw)
    p, rel, pulled = ik.hip_to_foot(far, trig)
    assert pulled == 10
    length = np.sqrt(sum(v * v for v in p))
    np.testing.assert_allclose(length[:, :5], ik.longest * np.ones((2, 5)), rtol=1e-12)
    p0, rel0, _ = ik.hip_to_foot(ankle, trig)
    for i in range(3):  # the others untouched
        np.testing.assert_array_equal(rel[i][:, 5:], rel0[i][:, 5:])
    assert np.isfinite(ik.held(rel, trig, np.zeros(20))).all()


def test_an_unreachable_target_raises_naming_the_leg_and_the_time():
    robot = load_robot("nao")
    ik = PairedNaoIK(robot, reach=2.0)  # nothing pulled in: the knee cannot stretch that far
    _, ankle, pitch, yaw, *_ = _targets(robot, 8, 6)
    ankle[2] = ankle[2].copy()
    ankle[2][1, 3] -= 0.2
    trig = ik.rotation(pitch, yaw)
    p, rel, pulled = ik.hip_to_foot(ankle, trig)
    assert pulled == 0
    times = np.arange(8) * 0.02
    with pytest.raises(GaitParamsError, match=r"right leg cannot reach its foot target at t = 0\.060 s"):
        ik.free_hip_yaw_pitch(p, trig, times)
    with pytest.raises(GaitParamsError, match="right leg"):
        ik.held(rel, trig, np.zeros(8), times)


def test_a_leg_without_the_nao_structure_is_refused_in_one_line():
    with pytest.raises(GaitforgeError, match="K1") as info:
        PairedNaoIK(load_robot("K1"))
    assert "\n" not in str(info.value)


def test_a_yaw_pitch_axis_with_an_x_component_takes_the_general_root():
    """The Nao's HipYawPitch axes lie in the y–z plane (tan q1 = −A/B); an axis tilted forward takes the
    general root of A cos q1 + B sin q1 = −C, still the closed form's."""
    nao = load_robot("nao")
    tilted = []
    for joint in nao.joints:
        axis = np.asarray(joint.axis, dtype=float) + np.array([0.3, 0.0, 0.0])
        hyp = joint.name in ("LHipYawPitch", "RHipYawPitch")
        tilted.append(dataclasses.replace(joint, axis=tuple(axis / np.linalg.norm(axis))) if hyp else joint)
    robot = dataclasses.replace(nao, joints=tuple(tilted))
    ik = PairedNaoIK(robot)
    assert isinstance(ik.axis[0], float) and ik.axis[0] != 0.0
    psi, ankle, pitch, yaw, world, rots, root_rot = _targets(robot, 30, 7)
    trig = ik.rotation(pitch, yaw)
    p, rel, _ = ik.hip_to_foot(ankle, trig)
    got = ik.free_hip_yaw_pitch(p, trig)
    q1 = 0.5 * (got[0] + got[1])
    held = ik.held(rel, trig, q1)
    for k, side in enumerate(("left", "right")):
        free = closed_leg_ik(robot, side, world[k], rots[k], np.zeros(3), root_rot)[:, 0]
        np.testing.assert_allclose(got[k], free, rtol=0, atol=1e-12)
        want = held_leg_ik(robot, side, world[k], rots[k], np.zeros(3), q1, root_rot)
        np.testing.assert_allclose(held[:, 6 * k : 6 * k + 6], want, rtol=0, atol=1e-12)
