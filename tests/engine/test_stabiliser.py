"""The stabiliser (engine/stabiliser.py): attitude estimates, PD signs checked by FK, load, heading."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from gaitforge.engine import WalkEngine
from gaitforge.engine.sensors import Sensors
from gaitforge.engine.stabiliser import (
    ACCEL_TAU,
    DEFAULT_GAINS,
    MAX_CORRECTION,
    BalanceGains,
    Stabiliser,
    attitude_from_up,
    feedback_joints,
    up_from_quaternion,
    yaw_from_quaternion,
)
from gaitforge.errors import GaitforgeError
from gaitforge.kinematics import angles_by_name, forward_kinematics, leg_model
from gaitforge.plan import default_params
from gaitforge.robot import load_robot

G = 9.81


def quat_axis_angle(axis, angle: float) -> tuple[float, float, float, float]:
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    s = math.sin(angle / 2)
    return (math.cos(angle / 2), *(float(a * s) for a in axis))


def quat_mul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return (w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2)  # fmt: skip


def rotation(quat) -> np.ndarray:
    w, x, y, z = quat
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])  # fmt: skip


@pytest.fixture(scope="module")
def nao():
    return load_robot("nao")


def test_attitude_of_known_tilts():
    # Forward (nose down) is a positive rotation about y; to the right, a positive rotation about x.
    assert attitude_from_up(up_from_quaternion(quat_axis_angle((0, 1, 0), 0.2))) == pytest.approx((0.2, 0.0))
    assert attitude_from_up(up_from_quaternion(quat_axis_angle((1, 0, 0), -0.15))) == pytest.approx((0.0, -0.15))
    assert up_from_quaternion((1.0, 0.0, 0.0, 0.0)) == pytest.approx((0.0, 0.0, 1.0))
    assert yaw_from_quaternion(quat_axis_angle((0, 0, 1), 2.5)) == pytest.approx(2.5)
    # The heading of a yawed and tilted body is its yaw.
    q = quat_mul(quat_axis_angle((0, 0, 1), -1.0), quat_axis_angle((0, 1, 0), 0.3))
    assert yaw_from_quaternion(q) == pytest.approx(-1.0)
    assert up_from_quaternion(q) == pytest.approx(tuple(rotation(q)[2]))


@pytest.mark.parametrize("pitch, roll, yaw", [(0.2, 0.0, 0.0), (0.0, -0.1, 0.0), (-0.15, 0.08, 1.2), (0.3, 0.2, -2.0)])
def test_quaternion_and_accelerometer_agree_for_a_tilted_body(nao, pitch, roll, yaw):
    q = quat_mul(
        quat_axis_angle((0, 0, 1), yaw), quat_mul(quat_axis_angle((0, 1, 0), pitch), quat_axis_angle((1, 0, 0), roll))
    )
    by_quat = Stabiliser(nao, DEFAULT_GAINS)
    by_quat.observe(Sensors(orientation=q), 0.02)
    # At rest the accelerometer reads the specific force +g along the world's up, in the body frame.
    accel = tuple(float(v) for v in G * rotation(q).T @ np.array([0.0, 0.0, 1.0]))
    by_accel = Stabiliser(nao, DEFAULT_GAINS)
    for _ in range(3):
        by_accel.observe(Sensors(accel=accel), 0.02)
    assert by_accel.pitch == pytest.approx(by_quat.pitch, abs=1e-9)
    assert by_accel.roll == pytest.approx(by_quat.roll, abs=1e-9)
    assert math.copysign(1, by_quat.pitch) == math.copysign(1, pitch)


def test_accelerometer_tilt_is_low_pass_filtered(nao):
    stab = Stabiliser(nao, DEFAULT_GAINS)
    stab.observe(Sensors(accel=(0.0, 0.0, G)), 0.02)  # the first reading sets the tilt
    assert stab.pitch == 0.0
    tilted = tuple(G * v for v in up_from_quaternion(quat_axis_angle((0, 1, 0), 0.3)))
    stab.observe(Sensors(accel=tilted), 0.02)
    assert 0.0 < stab.pitch < 0.3 * 0.5  # one cycle moves it only part of the way
    for _ in range(int(round(20 * ACCEL_TAU / 0.02))):
        stab.observe(Sensors(accel=tilted), 0.02)
    assert stab.pitch == pytest.approx(0.3, abs=1e-4)


def test_gyro_and_accelerometer_track_a_rocking_body(nao):
    """Without an orientation sensor the attitude follows a body rocking in pitch and roll (gyro rates
    integrated with the right signs, pulled to the accelerometer's tilt)."""
    stab = Stabiliser(nao, DEFAULT_GAINS)
    dt, worst = 0.01, 0.0
    for k in range(400):
        t = k * dt
        pitch, roll = 0.15 * math.sin(2 * math.pi * t), 0.1 * math.sin(3 * math.pi * t)
        rates = (0.1 * 3 * math.pi * math.cos(3 * math.pi * t), 0.15 * 2 * math.pi * math.cos(2 * math.pi * t), 0.0)
        q = quat_mul(quat_axis_angle((0, 1, 0), pitch), quat_axis_angle((1, 0, 0), roll))
        accel = tuple(float(v) for v in G * rotation(q)[2])
        stab.observe(Sensors(gyro=rates, accel=accel), dt)
        worst = max(worst, abs(stab.pitch - pitch), abs(stab.roll - roll))
    assert worst < 0.02
    # The gyro alone, with the wrong sign, would drift the other way: check the rate sign directly.
    only_gyro = Stabiliser(nao, DEFAULT_GAINS)
    only_gyro.observe(Sensors(accel=(0.0, 0.0, G)), dt)
    for _ in range(10):
        only_gyro.observe(Sensors(gyro=(0.0, 0.5, 0.0)), dt)
    assert only_gyro.pitch == pytest.approx(0.05, rel=1e-6)


def test_zero_gains_give_zero_corrections(nao):
    stab = Stabiliser(nao, BalanceGains())
    stab.observe(Sensors(orientation=quat_axis_angle((0, 1, 0), 0.3), gyro=(1.0, 1.0, 0.0)), 0.02)
    out = stab.corrections(Sensors(gyro=(1.0, 1.0, 0.0), foot_force=(10.0, 10.0)), (1.0, 1.0))
    assert out.shape == (12,) and not out.any()
    assert not BalanceGains().active and DEFAULT_GAINS.active


def test_no_correction_without_load(nao):
    stab = Stabiliser(nao, DEFAULT_GAINS)
    stab.observe(Sensors(orientation=quat_axis_angle((0, 1, 0), 0.2)), 0.02)
    assert not stab.corrections(Sensors(foot_force=(0.0, 0.0)), (1.0, 1.0)).any()  # measured: a flight
    assert not stab.corrections(Sensors(foot_force=(-3.0, -1.0)), (1.0, 1.0)).any()
    assert not stab.corrections(Sensors(), (0.0, 0.0)).any()  # planned: no stance leg
    assert stab.corrections(Sensors(), (1.0, 0.0)).any()


def _leg_indices(robot, side: str) -> np.ndarray:
    names = robot.leg_joint_names
    return np.array([names.index(n) for n in robot.legs[side]])


def test_only_the_loaded_leg_is_corrected_in_proportion(nao):
    stab = Stabiliser(nao, DEFAULT_GAINS)
    stab.observe(Sensors(orientation=quat_axis_angle((0, 1, 0), 0.1)), 0.02)
    left, right = _leg_indices(nao, "left"), _leg_indices(nao, "right")
    out = stab.corrections(Sensors(foot_force=(30.0, 0.0)), (0.0, 1.0))  # measured forces win over the plan
    assert out[left].any() and not out[right].any()
    half = stab.corrections(Sensors(foot_force=(15.0, 15.0)), (1.0, 0.0))
    assert half[left] == pytest.approx(0.5 * out[left])
    assert half[right] == pytest.approx(half[left])  # the legs mirror (same axes)


def test_corrections_are_clipped(nao):
    stab = Stabiliser(nao, BalanceGains(ankle_pitch_kp=50.0))
    stab.observe(Sensors(orientation=quat_axis_angle((0, 1, 0), 0.5)), 0.02)
    out = stab.corrections(Sensors(), (1.0, 1.0))
    assert np.abs(out).max() == pytest.approx(MAX_CORRECTION)


def test_pd_terms(nao):
    stab = Stabiliser(nao, BalanceGains(ankle_pitch_kp=0.5, ankle_pitch_kd=0.1, hip_roll_kd=0.2))
    stab.observe(Sensors(orientation=quat_axis_angle((0, 1, 0), 0.1)), 0.02)
    out = stab.corrections(Sensors(gyro=(0.3, -0.2, 0.0)), (1.0, 0.0))
    joints = feedback_joints(nao)["left"]
    names = nao.leg_joint_names
    ap, ap_sign = joints["ankle_pitch"]
    hr, hr_sign = joints["hip_roll"]
    assert out[names.index(ap)] == pytest.approx(ap_sign * (0.5 * 0.1 + 0.1 * -0.2))
    assert out[names.index(hr)] == pytest.approx(hr_sign * 0.2 * 0.3)
    assert np.count_nonzero(out) == 2


def _flipped(robot, names):
    """The robot with these joints' axes reversed (a body whose servos turn the other way)."""
    joints = tuple(
        dataclasses.replace(j, axis=tuple(-a for a in j.axis), range=(-j.range[1], -j.range[0]))
        if j.name in names
        else j
        for j in robot.joints
    )
    return dataclasses.replace(robot, joints=joints)


def _torso_attitude_after(robot, q0: np.ndarray, q1: np.ndarray, side: str) -> tuple[float, float]:
    """(pitch, roll) of the torso when the ``side`` foot stays where it is and the legs go from q0 to q1,
    starting upright: torso = F(q0)·F(q1)ᵀ with F the foot's rotation in the torso frame."""
    foot = leg_model(robot, side).links[-1]
    f0 = forward_kinematics(robot, angles_by_name(robot, q0[None])).rotation[foot][0]
    f1 = forward_kinematics(robot, angles_by_name(robot, q1[None])).rotation[foot][0]
    torso = f0 @ f1.T
    return attitude_from_up(tuple(torso[2]))


ROBOTS = ["nao", "K1", "nao-flipped"]


def _robot(name):
    if name == "nao-flipped":
        flipped = {"LAnklePitch", "RAnklePitch", "LHipRoll", "RHipRoll", "LHipPitch", "RAnkleRoll"}
        return _flipped(load_robot("nao"), flipped)
    return load_robot(name)


@pytest.mark.parametrize("name", ROBOTS)
@pytest.mark.parametrize("target", ["ankle_pitch", "hip_pitch", "ankle_roll", "hip_roll"])
@pytest.mark.parametrize("tilt", [0.1, -0.1])
@pytest.mark.parametrize("side", ["left", "right"])
def test_corrections_turn_the_torso_back_upright(name, target, tilt, side):
    """A forward tilt (or a roll) gives, on the stance leg, the joint correction that pitches (rolls) the
    torso back, whatever the joint axes' signs (checked by forward kinematics with the foot held)."""
    robot = _robot(name)
    gains = BalanceGains(**{f"{target}_kp": 1.0})
    stab = Stabiliser(robot, gains)
    axis = (0, 1, 0) if target.endswith("pitch") else (1, 0, 0)
    stab.observe(Sensors(orientation=quat_axis_angle(axis, tilt)), 0.02)
    load = (1.0, 0.0) if side == "left" else (0.0, 1.0)
    dq = stab.corrections(Sensors(), load)
    joint, sign = feedback_joints(robot)[side][target]
    assert np.count_nonzero(dq) == 1 and dq[robot.leg_joint_names.index(joint)] == pytest.approx(sign * tilt)
    q0 = _stand(name, robot)
    pitch, roll = _torso_attitude_after(robot, q0, q0 + dq, side)
    turned, other = (pitch, roll) if target.endswith("pitch") else (roll, pitch)
    # Back against the tilt, by about the correction (less where a bent joint before it tilts its axis,
    # as the K1's hip pitch does to its hip roll), and hardly about the other axis.
    assert turned * tilt < 0, (pitch, roll)
    assert 0.6 * abs(tilt) < abs(turned) < 1.05 * abs(tilt), (pitch, roll)
    assert abs(other) < 0.2 * abs(turned)


_STAND: dict = {}


def _stand(name, robot) -> np.ndarray:
    if name not in _STAND:
        _STAND[name] = WalkEngine(robot, default_params(robot)).stand_angles()
    return _STAND[name]


def test_feedback_joints_signs_follow_the_axes():
    robot = _robot("nao-flipped")
    joints = feedback_joints(robot)
    assert joints["left"]["ankle_pitch"] == ("LAnklePitch", -1.0)
    assert joints["left"]["ankle_roll"] == ("LAnkleRoll", 1.0)
    assert joints["right"]["ankle_roll"] == ("RAnkleRoll", -1.0)
    assert joints["left"]["hip_pitch"] == ("LHipPitch", -1.0)


def test_heading_correction_sign(nao):
    stab = Stabiliser(nao, BalanceGains(), heading_gain=2.0)
    assert stab.turn_correction(0.3) == 0.0  # nothing observed yet
    stab.observe(Sensors(orientation=quat_axis_angle((0, 0, 1), 0.5)), 0.02)  # the start heading
    assert stab.heading == pytest.approx(0.0)
    stab.observe(Sensors(orientation=quat_axis_angle((0, 0, 1), 0.6)), 0.02)  # drifted 0.1 rad left
    assert stab.heading == pytest.approx(0.1)
    assert stab.turn_correction(0.0) == pytest.approx(-0.2)  # turn right, back to the reference
    assert stab.turn_correction(0.4) == pytest.approx(0.6)  # behind a left turn: turn left faster
    assert Stabiliser(nao, BalanceGains(), heading_gain=0.0).turn_correction(1.0) == 0.0


def test_heading_integral_sums_the_error_within_its_anti_windup_bound(nao):
    """I ← clip(I + e·interval, ±limit/k_i); the rate k_p·e + k_i·I; a reset forgets I; k_i 0 leaves P alone."""
    stab = Stabiliser(nao, BalanceGains(), heading_gain=1.0, heading_ki=2.0)
    stab.observe(Sensors(orientation=quat_axis_angle((0, 0, 1), 0.0)), 0.02)
    stab.observe(Sensors(orientation=quat_axis_angle((0, 0, 1), -0.1)), 0.02)  # 0.1 rad right of the reference
    assert stab.turn_correction(0.0, 0.25, 1.0) == pytest.approx(0.1 + 2.0 * 0.025)
    assert stab.turn_correction(0.0, 0.25, 1.0) == pytest.approx(0.1 + 2.0 * 0.05)
    for _ in range(100):
        stab.turn_correction(0.0, 0.25, 0.3)
    assert stab.heading_integral == pytest.approx(0.15)  # 0.3 / k_i, not 100 × 0.025
    assert stab.turn_correction(-0.1, 0.25, 0.3) == pytest.approx(0.3)  # e = 0 now: the integral's term alone
    stab.reset_heading_integral()
    assert stab.turn_correction(-0.1, 0.25, 0.3) == pytest.approx(0.0)
    plain = Stabiliser(nao, BalanceGains(), heading_gain=1.0)
    plain.observe(Sensors(orientation=quat_axis_angle((0, 0, 1), 0.0)), 0.02)
    plain.observe(Sensors(orientation=quat_axis_angle((0, 0, 1), -0.1)), 0.02)
    assert [plain.turn_correction(0.0, 0.25, 1.0) for _ in range(3)] == [pytest.approx(0.1)] * 3
    assert plain.heading_integral == 0.0
    for bad in (-1.0, math.nan):
        with pytest.raises(GaitforgeError, match=rf"heading_ki must be a finite gain >= 0 .*, got {bad}"):
            Stabiliser(nao, BalanceGains(), heading_ki=bad)


def test_the_integral_removes_the_steady_error_of_a_steady_yaw_slip(nao):
    """A body that turns d rad/s by itself (a slipping foot), corrected once a step of T/2: P alone settles at
    e = d/k_p, P + I at e = 0 (the docstring's claim, in the loop the engine closes)."""
    d, half = 0.05, 0.25

    def settle(ki: float) -> float:
        stab, heading = Stabiliser(nao, BalanceGains(), heading_gain=1.0, heading_ki=ki), 0.0
        for _ in range(400):
            stab.observe(Sensors(orientation=quat_axis_angle((0, 0, 1), heading)), 0.02)
            heading += (d + stab.turn_correction(0.0, half, 0.6)) * half
        return heading

    assert settle(0.0) == pytest.approx(d / 1.0, rel=1e-6)
    assert abs(settle(0.5)) < 1e-6


def test_heading_wraps_through_pi(nao):
    stab = Stabiliser(nao, BalanceGains())
    stab.observe(Sensors(orientation=quat_axis_angle((0, 0, 1), 3.1)), 0.02)
    stab.observe(Sensors(orientation=quat_axis_angle((0, 0, 1), -3.1)), 0.02)
    assert stab.heading == pytest.approx(2 * math.pi - 6.2)
    assert stab.turn_correction(0.0) == pytest.approx(-(2 * math.pi - 6.2))


def test_heading_from_the_gyro_without_orientation(nao):
    stab = Stabiliser(nao, BalanceGains())
    for _ in range(50):
        stab.observe(Sensors(gyro=(0.0, 0.0, 0.2), accel=(0.0, 0.0, G)), 0.02)
    assert stab.heading == pytest.approx(0.2 * 0.02 * 49)  # the first reading sets the start
    assert stab.turn_correction(0.0) < 0


def test_summary_and_reset(nao):
    stab = Stabiliser(nao, BalanceGains())
    assert stab.summary() == {}
    for a in (0.1, -0.1, 0.1, -0.1):
        stab.observe(Sensors(orientation=quat_axis_angle((0, 1, 0), a)), 0.02)
    s = stab.summary()
    assert s["torso_pitch_rms_rad"] == pytest.approx(0.1)
    assert s["torso_pitch_max_rad"] == pytest.approx(0.1)
    assert s["torso_roll_max_rad"] == pytest.approx(0.0, abs=1e-12)
    stab.reset()
    assert stab.summary() == {} and stab.yaw is None


def test_a_leg_without_a_roll_joint_is_a_one_line_error():
    robot = load_robot("nao")
    # Turn the ankle roll axes into yaw axes: the leg then has no ankle roll joint.
    joints = tuple(
        dataclasses.replace(j, axis=(0.0, 0.0, 1.0)) if j.name.endswith("AnkleRoll") else j for j in robot.joints
    )
    broken = dataclasses.replace(robot, joints=joints)
    with pytest.raises(GaitforgeError) as info:
        feedback_joints(broken)
    assert "ankle roll" in str(info.value) and "\n" not in str(info.value)


@pytest.mark.parametrize("robot_name", ["nao", "K1"])
def test_corrected_angles_are_the_angles_plus_the_corrections_to_the_bit(robot_name):
    """Each feedback target has a joint of its own, so adding the offsets into the angles' floats is the same
    one addition per joint as adding the corrections' array (clipped and unclipped, either load, none)."""
    robot = load_robot(robot_name)
    stab = Stabiliser(robot, BalanceGains(ankle_pitch_kp=0.5, ankle_pitch_kd=0.1, ankle_roll_kd=0.1,
                                          hip_pitch_kp=9.0, hip_roll_kp=1.0, hip_roll_kd=0.1))  # fmt: skip
    joints = [name for side in feedback_joints(robot).values() for name, _ in side.values()]
    assert len(set(joints)) == len(joints)
    rng = np.random.default_rng(2)
    for k in range(20):
        stab.observe(Sensors(orientation=quat_axis_angle((1, 1, 0), 0.02 * k - 0.2)), 0.02)
        angles = rng.normal(size=len(robot.leg_joint_names))
        cases = ((Sensors(gyro=(0.3, -0.2, 0.0)), (1.0, 0.0)), (Sensors(foot_force=(5.0, 9.0)), (0.0, 1.0)),
                 (Sensors(), (0.0, 0.0)))  # fmt: skip
        for sensors, load in cases:
            want = angles + stab.corrections(sensors, load)
            np.testing.assert_array_equal(stab.corrected(angles, sensors, load), want)


def test_an_array_s_corrections_are_the_list_s_to_the_bit_and_a_new_array(nao):
    """The array path (one addition of an offset row, −0.0 where nothing is corrected) against the list path
    (each corrected float's one addition), by their bytes: signed zeros among the angles stay as they were."""
    stab = Stabiliser(nao, BalanceGains(ankle_pitch_kp=0.5, ankle_pitch_kd=0.1, ankle_roll_kd=0.1,
                                        hip_pitch_kp=9.0, hip_roll_kp=1.0, hip_roll_kd=0.1))  # fmt: skip
    rng = np.random.default_rng(5)
    for k in range(20):
        stab.observe(Sensors(orientation=quat_axis_angle((1, -1, 0), 0.03 * k - 0.3)), 0.02)
        angles = rng.normal(size=stab.n)
        angles[::3], angles[1::5] = -0.0, 0.0
        before = angles.copy()
        cases = ((Sensors(gyro=(0.3, -0.2, 0.0)), (1.0, 0.0)), (Sensors(foot_force=(5.0, 9.0)), (0.0, 1.0)),
                 (Sensors(), (0.0, 0.0)), (Sensors(gyro=(-9.0, 9.0, 0.0)), (0.5, 0.5)))  # fmt: skip
        for sensors, load in cases:
            got = stab.corrected(angles, sensors, load)
            want = stab.corrected(angles.tolist(), sensors, load)
            assert got.tobytes() == want.tobytes() and got is not angles and got.dtype == np.float64
            assert angles.tobytes() == before.tobytes()  # the caller's row (the step's table) untouched
        got[:] = 7.0  # what the caller does with its copy does not reach the next cycle's
        assert stab.corrected(angles, Sensors(), (1.0, 1.0)).tobytes() == stab.corrected(
            angles.tolist(), Sensors(), (1.0, 1.0)).tobytes()  # fmt: skip


def test_feedback_joints_are_kept_per_robot_as_copies(nao):
    first = feedback_joints(nao)
    first["left"]["hip_roll"] = ("nothing", 0.0)
    again = feedback_joints(nao)
    assert again["left"]["hip_roll"][0] != "nothing" and again == feedback_joints(load_robot("nao"))
