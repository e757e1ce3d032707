"""Closed-loop stabilisation from the IMU (gaitforge.sim.balance): gains, signs, pushes, and that it helps."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitforge.engine.stabiliser import DEFAULT_GAINS, feedback_joints
from gaitforge.plan import default_params
from gaitforge.plan.feedback import BalanceGains
from gaitforge.sim.balance import BalanceController, PushSchedule, chain
from gaitforge.sim.program import constant_program, walk_program


@pytest.fixture(scope="module")
def nao_walk(nao):
    return walk_program(nao, default_params(nao)).program


def _tilt(result) -> np.ndarray:
    return np.arccos(np.clip(result.torso_up_z, -1.0, 1.0))


@pytest.mark.parametrize("force", [(-15.0, 0.0), (15.0, 0.0), (0.0, 15.0), (0.0, -15.0)])
def test_closed_loop_reduces_the_torso_attitude_error_after_a_push(nao_sim, nao_walk, force):
    """The same walk and the same 15 N × 0.1 s push on the torso at t = 2.5 s, open and closed loop."""

    def push(tick, data):
        data.xfrc_applied[nao_sim.root, :2] = force if 250 <= tick < 260 else (0.0, 0.0)

    tilts = {}
    for label, gains in (("open", BalanceGains()), ("closed", DEFAULT_GAINS)):
        result = nao_sim.run(nao_walk, 4.0, control=chain(BalanceController(nao_sim, gains), push))
        after = (result.t > 2.5) & (result.t < 4.0)
        assert result.falls == 0
        tilts[label] = float(np.sqrt(np.mean(_tilt(result)[after] ** 2)))
    assert tilts["closed"] < 0.8 * tilts["open"], tilts


def test_zero_gains_leave_the_open_loop_walk_unchanged(nao_sim, nao_walk):
    plain = nao_sim.run(nao_walk, 1.5)
    recorder = BalanceController(nao_sim, BalanceGains())
    watched = nao_sim.run(nao_walk, 1.5, control=recorder)
    np.testing.assert_array_equal(plain.torso, watched.torso)
    assert len(recorder.pitch) == len(plain.t)
    # The IMU's attitude agrees with the torso's up-vector that the simulator records.
    tilt = np.arccos(np.cos(np.array(recorder.pitch)) * np.cos(np.array(recorder.roll)))
    np.testing.assert_allclose(tilt[1:], _tilt(plain)[:-1], atol=2e-3)


def test_attitude_is_pitch_and_roll_in_the_torso_frame_whatever_the_heading():
    def quat(axis, angle):
        axis = np.asarray(axis, dtype=float)
        return np.concatenate([[math.cos(angle / 2)], math.sin(angle / 2) * axis])

    def mul(a, b):
        w1, x1, y1, z1 = a
        w2, x2, y2, z2 = b
        return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                         w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])

    assert BalanceController.attitude(quat([0, 1, 0], 0.2)) == pytest.approx((0.2, 0.0))
    assert BalanceController.attitude(quat([1, 0, 0], -0.1)) == pytest.approx((0.0, -0.1))
    yawed = mul(quat([0, 0, 1], 1.3), quat([0, 1, 0], 0.15))  # heading 1.3 rad, then a forward tilt
    assert BalanceController.attitude(yawed) == pytest.approx((0.15, 0.0), abs=1e-12)


def test_feedback_joints_of_the_nao_and_their_signs(nao):
    joints = feedback_joints(nao)
    assert joints["left"] == {"hip_pitch": ("LHipPitch", 1.0), "hip_roll": ("LHipRoll", 1.0),
                              "ankle_pitch": ("LAnklePitch", 1.0), "ankle_roll": ("LAnkleRoll", 1.0)}
    assert joints["right"]["ankle_roll"] == ("RAnkleRoll", 1.0)


def test_the_correction_signs_turn_the_torso_back_toward_upright(nao, nao_sim):
    """Physics behind the signs: raising both stance ankles' pitch (hip roll) targets by s·δ tilts the
    torso backward (to its right, about −x), so a positive pitch (roll) error is corrected by +s·δ."""
    joints = feedback_joints(nao)
    base = nao_sim.rest.copy()
    for target, index in (("ankle_pitch", 0), ("hip_roll", 1)):
        pose = base.copy()
        for side in ("left", "right"):
            name, sign = joints[side][target]
            pose[nao_sim.act_index[name]] += sign * 0.1
        program = constant_program(nao_sim.joint_names, pose)
        recorder = BalanceController(nao_sim, BalanceGains())
        nao_sim.run(program, 0.5, settle=0.0, control=recorder)
        attitude = (recorder.pitch, recorder.roll)[index]
        assert attitude[-1] < -0.02, (target, attitude[-1])


def test_pushes_are_documented_random_impulses_from_the_seed(nao, nao_sim):
    a = PushSchedule(nao, nao_sim.root, 0.01, 300.0, force=20.0, seed=4)
    b = PushSchedule(nao, nao_sim.root, 0.01, 300.0, force=20.0, seed=4)
    c = PushSchedule(nao, nao_sim.root, 0.01, 300.0, force=20.0, seed=5)
    assert a.describe() == b.describe() != c.describe()
    times = np.array([p.t for p in a.pushes])
    gaps = np.diff(np.concatenate([[0.0], times]))
    assert ((gaps >= 5.0) & (gaps <= 10.0)).all() and 30 <= len(times) <= 60
    assert all(p.duration == 0.1 and math.hypot(p.fx, p.fy) == pytest.approx(20.0) for p in a.pushes)
    angles = np.arctan2([p.fy for p in a.pushes], [p.fx for p in a.pushes])
    assert (angles > 0).any() and (angles < 0).any()
