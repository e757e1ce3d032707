"""The sensor guard (engine/sensors.py): NaN and missing readings held at the last good value, and counted."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from gaitforge.engine.sensors import NO_SENSORS, SensorGuard, Sensors

NAN = math.nan
GOOD = Sensors(
    gyro=(0.1, 0.2, 0.3),
    accel=(0.0, 0.0, 9.81),
    orientation=(1.0, 0.0, 0.0, 0.0),
    foot_force=(10.0, 12.0),
    joints={"LKneePitch": 0.5, "RKneePitch": 0.6},
)


def test_good_readings_pass_unchanged():
    guard = SensorGuard()
    assert guard(GOOD) is GOOD
    assert guard.held == {} and guard.total_held == 0
    fresh = SensorGuard()
    assert fresh(NO_SENSORS) is NO_SENSORS  # a body without sensors is not a fault
    assert fresh.total_held == 0


def test_nan_holds_the_last_good_value_and_counts_it():
    guard = SensorGuard()
    guard(GOOD)
    bad = Sensors(gyro=(NAN, 0.0, 0.0), accel=(0.0, 1.0, 9.0), orientation=GOOD.orientation,
                  foot_force=(math.inf, 3.0), joints=dict(GOOD.joints))  # fmt: skip
    out = guard(bad)
    assert out.gyro == GOOD.gyro
    assert out.accel == (0.0, 1.0, 9.0)  # a good reading passes
    assert out.foot_force == GOOD.foot_force
    assert guard.held == {"gyro": 1, "foot_force": 1}
    out = guard(bad)
    assert out.gyro == GOOD.gyro
    assert guard.held == {"gyro": 2, "foot_force": 2} and guard.total_held == 4


def test_held_value_is_the_latest_good_one():
    guard = SensorGuard()
    guard(GOOD)
    newer = Sensors(gyro=(1.0, 1.0, 1.0))
    guard(newer)
    assert guard(Sensors(gyro=(NAN, NAN, NAN))).gyro == (1.0, 1.0, 1.0)


def test_missing_field_after_it_was_present_is_held():
    guard = SensorGuard()
    guard(GOOD)
    out = guard(Sensors(gyro=(0.0, 0.0, 0.0)))  # accel, orientation, feet, joints went missing
    assert out.accel == GOOD.accel
    assert out.orientation == GOOD.orientation
    assert out.foot_force == GOOD.foot_force
    assert dict(out.joints) == GOOD.joints
    assert guard.held["accel"] == 1 and guard.held["orientation"] == 1 and guard.held["foot_force"] == 1
    assert guard.held["joints"] == 2  # two joints missing
    assert "gyro" not in guard.held


def test_a_sensor_never_present_is_not_counted():
    guard = SensorGuard()
    for _ in range(3):
        out = guard(Sensors(gyro=(0.0, 0.0, 0.0)))
        assert out.accel is None and out.orientation is None
    assert guard.total_held == 0


def test_first_reading_bad_gives_none():
    guard = SensorGuard()
    out = guard(Sensors(gyro=(NAN, 0.0, 0.0), orientation=(NAN, 0.0, 0.0, 0.0)))
    assert out.gyro is None and out.orientation is None
    assert guard.held == {"gyro": 1, "orientation": 1}
    # then a good one is used, and a bad one after it is held
    guard(Sensors(gyro=(0.5, 0.0, 0.0)))
    assert guard(Sensors(gyro=(0.0, NAN, 0.0))).gyro == (0.5, 0.0, 0.0)


def test_bad_joint_angle_held_per_joint():
    guard = SensorGuard()
    guard(GOOD)
    out = guard(Sensors(joints={"LKneePitch": NAN, "RKneePitch": 0.7}))
    assert out.joints == {"LKneePitch": 0.5, "RKneePitch": 0.7}
    assert guard.held["joints"] == 1
    assert "gyro" in guard.held  # (the other fields went missing: held too)


def test_first_joint_reading_bad_is_dropped_and_counted():
    # As for the vector fields (a bad first reading = no such sensor, counted): a NaN joint angle with
    # nothing to hold must not reach the stabiliser as NaN, and summary.json must count it.
    guard = SensorGuard()
    out = guard(Sensors(joints={"LKneePitch": NAN, "RKneePitch": 0.2}))
    assert out.joints.get("RKneePitch") == 0.2
    assert "LKneePitch" not in out.joints or math.isfinite(out.joints["LKneePitch"])
    assert guard.held.get("joints", 0) == 1


def test_non_numbers_are_bad_readings():
    guard = SensorGuard()
    guard(GOOD)
    out = guard(Sensors(gyro=(None, 0.0, 0.0)))  # type: ignore[arg-type]
    assert out.gyro == GOOD.gyro


def test_sensors_of_is_the_dataclass_record():
    """The drivers' fast constructor makes the same record as the keyword constructor: equal, the same
    repr, its own empty joints, and still frozen."""
    args = ((0.1, 0.2, 0.3), (0.0, 0.0, 9.81), (1.0, 0.0, 0.0, 0.0), (10.0, 12.0), (0.1, 0.0, 0.0))
    fast = Sensors.of(*args)
    slow = Sensors(gyro=args[0], accel=args[1], orientation=args[2], foot_force=args[3], velocity=args[4])
    assert fast == slow and repr(fast) == repr(slow)
    assert fast.joints == {} and fast.joints is not Sensors.of(*args).joints
    assert dataclasses.replace(fast, gyro=None).accel == args[1]
    with pytest.raises(dataclasses.FrozenInstanceError):
        fast.gyro = (0.0, 0.0, 0.0)  # type: ignore[misc]


def test_ints_and_float_subclasses_are_good_readings_and_infinities_bad():
    guard = SensorGuard()
    out = guard(Sensors(gyro=(1, 0, 0), accel=(np.float64(0.5), 0.0, 9.0), foot_force=(True, 2.0)))
    assert out.gyro == (1, 0, 0) and out.accel == (0.5, 0.0, 9.0) and out.foot_force == (True, 2.0)
    assert guard.total_held == 0
    for bad in ((math.inf, 0.0, 0.0), (0.0, -math.inf, 0.0), (0.0, 0.0, NAN), (0.0, np.float64(NAN), 0.0),
                (np.float32(0.1), 0.0, 0.0), ("0.1", 0.0, 0.0)):  # fmt: skip
        assert guard(Sensors(gyro=bad)).gyro == (1, 0, 0), bad
    assert guard.held["gyro"] == 6


def test_full_records_of_plain_floats_pass_at_once_and_are_what_is_held():
    """A simulator's record (all five vectors, plain floats, no joints) takes the one-sum path: it passes as
    it is, and a later bad reading holds the latest such record's value, field by field."""
    guard = SensorGuard()
    records = [Sensors.of((0.1 * k, 0.2, 0.3), (0.0, 0.0, 9.81), (1.0, 0.0, 0.0, 0.0), (10.0 + k, 12.0),
                          (0.1, 0.0, 0.0)) for k in range(3)]  # fmt: skip
    for record in records:
        assert guard(record) is record
    assert guard.total_held == 0
    huge = Sensors.of((1e308, 1e308, 0.0), (0.0, 0.0, 9.81), (1.0, 0.0, 0.0, 0.0), (1e308, 1.0), (0.0, 0.0, 0.0))
    assert guard(huge) is huge and guard.total_held == 0  # finite values whose sum overflows are good
    bad = Sensors.of((NAN, 0.0, 0.0), None, (1.0, 0.0, 0.0, 0.0), (math.inf, 1.0), (0.0, 0.0, 0.0))
    out = guard(bad)
    assert out.gyro == huge.gyro and out.accel == huge.accel and out.foot_force == huge.foot_force
    assert out.orientation == bad.orientation and guard.held == {"gyro": 1, "accel": 1, "foot_force": 1}


def test_a_record_its_maker_checked_passes_as_it_is_and_is_what_is_held():
    """``Sensors.of(..., finite=True)`` (a driver that summed all its readings): the guard passes it without a
    look, as the same record; a later bad reading holds its values; the mark is no field (equal records, the
    same repr) and ``dataclasses.replace`` drops it, so a changed copy is checked."""
    args = ((0.1, 0.2, 0.3), (0.0, 0.0, 9.81), (1.0, 0.0, 0.0, 0.0), (10.0, 12.0), (0.1, 0.0, 0.0))
    checked = Sensors.of(*args, finite=True)
    assert checked == Sensors.of(*args) and repr(checked) == repr(Sensors.of(*args))
    guard = SensorGuard()
    assert guard(checked) is checked and guard.total_held == 0
    out = guard(Sensors.of((NAN, 0.0, 0.0), *args[1:]))
    assert out.gyro == args[0] and guard.held == {"gyro": 1}
    copy = dataclasses.replace(checked, accel=(NAN, 0.0, 0.0))
    assert guard(copy).accel == args[1] and guard.held == {"gyro": 1, "accel": 1}
