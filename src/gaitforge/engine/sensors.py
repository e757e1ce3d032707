"""What the body tells the walk: a plain :class:`Sensors` record, no simulator types.

Every field is optional, because bodies differ: MuJoCo gives everything,
rcssserver3d a gyro, an accelerometer, foot force resistance and joint
angles (no orientation), rcssservermj a gyro, an accelerometer and the
torso's ground-truth orientation; the torso's velocity where the body gives it
(MuJoCo's velocimeter; the capture-point step adjustment needs it). Units: rad/s (gyro, body frame), m/s²
(accelerometer, body frame), quaternion (w, x, y, z) of the torso in the
world, N (per-foot normal force), rad (joint angles, by joint name).

:class:`SensorGuard` keeps the walk going through bad readings: a NaN or a
missing value the body did provide before is replaced by the last good one,
and counted (``held``, by field), so ``summary.json`` can say how often.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from operator import attrgetter

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]

_VECTOR_FIELDS = ("gyro", "accel", "orientation", "foot_force", "velocity")
_vectors = attrgetter(*_VECTOR_FIELDS)


@dataclass(frozen=True)
class Sensors:
    """One control cycle's readings; None = the body has no such sensor (or it sent nothing)."""

    gyro: Vec3 | None = None
    accel: Vec3 | None = None
    orientation: Quat | None = None
    foot_force: tuple[float, float] | None = None
    joints: Mapping[str, float] = field(default_factory=dict)
    velocity: Vec3 | None = None  # the torso's linear velocity in its own frame (m/s), where the body knows it

    @classmethod
    def of(cls, gyro: Vec3 | None, accel: Vec3 | None, orientation: Quat | None,
           foot_force: tuple[float, float] | None, velocity: Vec3 | None = None, *,
           finite: bool = False) -> Sensors:  # fmt: skip
        """``Sensors(gyro=…, accel=…, orientation=…, foot_force=…, velocity=…)`` (no joint readings), made
        without the frozen dataclass' checked assignment of each field: a simulator's driver makes one
        every control tick. ``finite``: the caller has checked that every one of the five is given and all
        their values are finite floats (:class:`SensorGuard` then passes the record without its own check);
        a copy made by ``dataclasses.replace`` is checked again."""
        self = _new(cls)
        fields = self.__dict__
        fields["gyro"], fields["accel"], fields["orientation"] = gyro, accel, orientation
        fields["foot_force"], fields["joints"], fields["velocity"] = foot_force, {}, velocity
        if finite:
            fields[_FINITE] = True
        return self


_new = object.__new__
_FINITE = "_finite"  # Sensors.of(finite=True)'s mark: a key of the record's __dict__, not a field
NO_SENSORS = Sensors()


def _finite(values) -> bool:
    """Every value a finite int or float (a float's v − v is 0 exactly when it is finite)."""
    if values is None:
        return False
    for v in values:
        if type(v) is float:
            if v - v != 0.0:
                return False
        elif not (isinstance(v, (int, float)) and math.isfinite(v)):
            return False
    return True


class SensorGuard:
    """Replaces NaN or missing readings by the last good ones, and counts each replacement."""

    def __init__(self) -> None:
        self._last: dict[str, object] = {}
        self._good: Sensors | None = None  # a full good record not yet in _last
        self._joints: dict[str, float] = {}
        self.held: dict[str, int] = {}
        self.holds = 0  # readings replaced so far (the sum of ``held``), so a caller sees a change cheaply

    def _hold(self, name: str) -> None:
        self.held[name] = self.held.get(name, 0) + 1
        self.holds += 1

    def __call__(self, sensors: Sensors) -> Sensors:
        if _FINITE in sensors.__dict__ and not self._joints:  # its maker checked it: five vectors of finite floats
            self._good = sensors
            return sensors
        values = _vectors(sensors)
        if not sensors.joints and not self._joints:
            # A full record of plain floats (a simulator's, every tick): one sum of all its values is a plain
            # float, finite only if every value is (a NaN or ±inf carries through a sum; an overflow, a None
            # or a non-number sends the record to the check field by field below, which decides as before).
            try:
                gyro, accel, orientation, foot_force, velocity = values
                total = sum(gyro) + sum(accel) + sum(orientation) + sum(foot_force) + sum(velocity)
            except TypeError:
                total = None
            if type(total) is float and total - total == 0.0:
                self._good = sensors  # the last good readings, copied into _last when the check below needs them
                return sensors
        return self._check(sensors, values)

    def _check(self, sensors: Sensors, values: tuple) -> Sensors:
        """The guard field by field: each vector's readings, then the joints'."""
        changes: dict[str, object] = {}
        last = self._last
        if self._good is not None:
            last.update(zip(_VECTOR_FIELDS, _vectors(self._good)))
            self._good = None
        for name, value in zip(_VECTOR_FIELDS, values):
            if value is not None:
                try:  # plain floats: their sum is a plain float, finite unless one is not (or it overflows)
                    total = sum(value)
                except TypeError:  # (not numbers: _finite says so)
                    total = None
                if (type(total) is float and total - total == 0.0) or _finite(value):
                    last[name] = value
                    continue
            if name in last:
                changes[name] = last[name]
                self._hold(name)
            elif value is not None:
                changes[name] = None  # a bad first reading: as if the body had no such sensor
                self._hold(name)
        if not sensors.joints and not self._joints:  # no joint readings, now or before: nothing to hold
            return replace(sensors, **changes) if changes else sensors
        joints = dict(sensors.joints)
        for name, value in list(joints.items()):
            if isinstance(value, (int, float)) and math.isfinite(value):
                self._joints[name] = float(value)
                continue
            self._hold("joints")
            if name in self._joints:
                joints[name] = self._joints[name]
            else:  # a bad first reading: as if the body did not measure that joint
                del joints[name]
        for name in self._joints.keys() - joints.keys():
            joints[name] = self._joints[name]
            self._hold("joints")
        if joints != dict(sensors.joints):
            changes["joints"] = joints
        return replace(sensors, **changes) if changes else sensors

    @property
    def total_held(self) -> int:
        """Readings replaced so far, all fields together."""
        return sum(self.held.values())
