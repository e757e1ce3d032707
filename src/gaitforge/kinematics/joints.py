"""Joint trajectories: the planned walk as the 12 leg joint angles, checked against the robot's limits.

:func:`joint_trajectory` turns a plan (or a Cartesian trajectory) into a
:class:`JointTrajectory` by the planned walk's one path to leg angles
(:func:`~gaitforge.kinematics.leg_angles.solve_legs`, its ``analytic`` method:
the closed form, or Newton steps for legs without one) and checks every
sample against each joint's ``range`` and ``max_speed`` (the Nao's 4.16
rad/s for HipYawPitch, HipRoll and AnkleRoll, 6.40 rad/s for the pitch
joints). A violation raises :class:`JointLimitError`, one line naming joint,
time and value; with ``clamp=True`` the angles are clipped to the range,
then rate-limited to the speed limit, and the violations are kept on the
result (``violations``) for ``summary.json``.

Velocities: from a :class:`~gaitforge.plan.GaitPlan`, the splines' exact
Cartesian rates pushed through the IK by a central difference of ±1 µs along
them (error ≈ 1e-9 rad/s); from a Cartesian trajectory or a CSV file, second-
order finite differences of the samples (``numpy.gradient``). A clamped
trajectory's velocities are first-order differences of its clamped angles, so
they respect the limits sample by sample.

``joints.csv`` holds ``t`` and the 12 angles (rad), columns named as the
robot's leg joints (``LHipYawPitch`` … ``RAnkleRoll``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gaitforge.csvfiles import read_time_series
from gaitforge.errors import GaitforgeError
from gaitforge.kinematics.leg_angles import solve_legs
from gaitforge.robot.schema import Robot

#: Relative tolerance on the limits (a value this close to a limit is within it).
LIMIT_TOL = 1e-9
#: Step of the directional difference for a plan's joint velocities (s).
VELOCITY_STEP = 1e-6


@dataclass(frozen=True)
class JointLimitViolation:
    """One episode of a joint beyond a limit: its peak ``value`` at time ``t``.

    ``kind`` is ``"lower"`` or ``"upper"`` (angle, rad) or ``"speed"`` (|velocity|, rad/s);
    ``start`` and ``end`` are the first and last violating sample times (s).
    """

    joint: str
    kind: str
    t: float
    value: float
    limit: float
    start: float
    end: float

    def message(self) -> str:
        """One line: "LKneePitch reaches 2.310 rad at t = 3.420 s, above its upper limit 2.113 rad"."""
        if self.kind == "speed":
            return (
                f"{self.joint} turns at {self.value:.3f} rad/s at t = {self.t:.3f} s, "
                f"above its speed limit {self.limit:.3f} rad/s"
            )
        where = "above its upper" if self.kind == "upper" else "below its lower"
        return f"{self.joint} reaches {self.value:.3f} rad at t = {self.t:.3f} s, {where} limit {self.limit:.3f} rad"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form, with the message."""
        return {
            "joint": self.joint,
            "kind": self.kind,
            "t_s": self.t,
            "value": self.value,
            "limit": self.limit,
            "start_s": self.start,
            "end_s": self.end,
            "message": self.message(),
        }


class JointLimitError(GaitforgeError):
    """A planned joint angle or speed is beyond the robot's limit; ``violations`` lists them all."""

    def __init__(self, violations: list[JointLimitViolation] | tuple[JointLimitViolation, ...]) -> None:
        self.violations = tuple(violations)
        first = self.violations[0].message()
        more = len(self.violations) - 1
        extra = f" (and {more} more violation{'s' if more > 1 else ''})" if more else ""
        hint = "; clamp_joints clamps the angles and reports the violations"
        if any(v.joint.endswith("HipYawPitch") and v.kind != "speed" for v in self.violations):
            hint += ", hip_yaw_pitch 'zero' (or 'shared') holds HipYawPitch and lets the foot yaw instead"
        super().__init__(f"{first}{extra}{hint}")


@dataclass(frozen=True)
class JointTrajectory:
    """Leg joint angles over a walk: ``t`` (n,), ``angles`` and ``velocities`` (n, 12), rad and rad/s.

    ``names`` are the columns (left chain then right chain); ``violations``
    the limit violations found before clamping (empty when none, or when not
    checked); ``clamped`` whether the angles were clamped; ``hip_yaw_pitch``
    how the IK treated HipYawPitch (``"free"``: exact foot orientation).
    """

    t: np.ndarray
    names: tuple[str, ...]
    angles: np.ndarray
    velocities: np.ndarray
    violations: tuple[JointLimitViolation, ...] = field(default=())
    clamped: bool = False
    hip_yaw_pitch: str | float = "free"

    def __len__(self) -> int:
        return int(self.t.size)

    def angle(self, name: str) -> np.ndarray:
        """The (n,) angle track of joint ``name``."""
        return self.angles[:, self._index(name)]

    def velocity(self, name: str) -> np.ndarray:
        """The (n,) velocity track of joint ``name``."""
        return self.velocities[:, self._index(name)]

    def as_dict(self) -> dict[str, np.ndarray]:
        """{joint name: (n,) angles}, the form :func:`~gaitforge.kinematics.forward_kinematics` takes."""
        return {name: self.angles[:, i] for i, name in enumerate(self.names)}

    def _index(self, name: str) -> int:
        try:
            return self.names.index(name)
        except ValueError:
            raise GaitforgeError(f"no joint {name!r} in this trajectory (joints: {', '.join(self.names)})") from None

    def write_csv(self, path: str | Path) -> Path:
        """Write ``joints.csv``: ``t`` and one column per joint (rad)."""
        path = Path(path)
        data = np.column_stack([self.t, self.angles])
        with path.open("w", newline="") as handle:
            handle.write(",".join(("t",) + tuple(self.names)) + "\n")
            handle.write("\n".join(",".join(f"{v:.12g}" for v in row) for row in data) + "\n")
        return path


# ---------------------------------------------------------------------------------------
# Limits
# ---------------------------------------------------------------------------------------


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) indices of each run of True in ``mask``."""
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1))


def check_joint_limits(
    robot: Robot,
    t: np.ndarray,
    angles: np.ndarray,
    velocities: np.ndarray | None = None,
    names: tuple[str, ...] | None = None,
) -> list[JointLimitViolation]:
    """Every episode of a joint beyond its range or speed limit, in time order.

    ``angles`` and ``velocities`` are (n, len(names)); ``names`` defaults to
    ``robot.leg_joint_names``.
    """
    names = tuple(names or robot.leg_joint_names)
    t = np.asarray(t, dtype=float)
    found: list[tuple[float, int, JointLimitViolation]] = []
    for j, name in enumerate(names):
        joint = robot.joint(name)
        low, high = joint.range
        q = angles[:, j]
        checks = [
            ("lower", low, low - q, q < low - LIMIT_TOL),
            ("upper", high, q - high, q > high + LIMIT_TOL),
        ]
        if velocities is not None:
            speed = np.abs(velocities[:, j])
            checks.append(("speed", joint.max_speed, speed, speed > joint.max_speed * (1 + LIMIT_TOL)))
        for kind, limit, excess, mask in checks:
            if not mask.any():
                continue
            for first, last in _runs(mask):
                peak = first + int(np.argmax(excess[first : last + 1]))
                value = float(np.abs(velocities[peak, j])) if kind == "speed" else float(q[peak])
                violation = JointLimitViolation(
                    name, kind, float(t[peak]), value, float(limit), float(t[first]), float(t[last])
                )
                found.append((float(t[first]), j, violation))
    found.sort(key=lambda item: (item[0], item[1]))
    return [v for _, _, v in found]


def clamp_to_limits(
    robot: Robot, t: np.ndarray, angles: np.ndarray, names: tuple[str, ...] | None = None
) -> np.ndarray:
    """Angles clipped to each joint's range, then rate-limited to its ``max_speed``.

    The rate limit walks forward in time (each sample moves at most
    max_speed·Δt from the previous one toward its target), so a clamped track
    lags the plan where it was too fast and catches up after.
    """
    names = tuple(names or robot.leg_joint_names)
    joints = [robot.joint(n) for n in names]
    low = np.array([j.range[0] for j in joints])
    high = np.array([j.range[1] for j in joints])
    speed = np.array([j.max_speed for j in joints])
    target = np.clip(angles, low, high)
    dt = np.diff(t)
    step = np.abs(np.diff(target, axis=0))
    too_fast = step > speed * dt[:, None]
    if not too_fast.any():
        return target
    out = target.copy()
    limit = speed * dt[:, None]
    for k in range(int(np.argmax(too_fast.any(axis=1))) + 1, len(t)):
        out[k] = out[k - 1] + np.clip(target[k] - out[k - 1], -limit[k - 1], limit[k - 1])
    return out


# ---------------------------------------------------------------------------------------
# From a plan
# ---------------------------------------------------------------------------------------


def _angles(robot: Robot, traj, hip_yaw_pitch: str | float = "free") -> np.ndarray:
    """The IK's angles (n, 12) of a Cartesian trajectory, not clipped: :func:`solve_legs`' analytic method."""
    return solve_legs(robot, traj, "analytic", hip_yaw_pitch=hip_yaw_pitch, clip=False).angles


def _plan_velocities(robot: Robot, plan, traj, hip_yaw_pitch: str | float = "free") -> np.ndarray:
    """Exact Cartesian rates of the plan, through the IK by a ±h directional difference."""
    rate = plan.evaluate(traj.t, nu=1)
    h = VELOCITY_STEP
    results = []
    for sign in (1.0, -1.0):
        moved = dataclasses.replace(
            traj,
            hip=traj.hip + sign * h * rate.hip,
            lankle=traj.lankle + sign * h * rate.lankle,
            lfoot_pitch=traj.lfoot_pitch + sign * h * rate.lfoot_pitch,
            rankle=traj.rankle + sign * h * rate.rankle,
            rfoot_pitch=traj.rfoot_pitch + sign * h * rate.rfoot_pitch,
        )
        results.append(_angles(robot, moved, hip_yaw_pitch))
    diff = results[0] - results[1]
    diff = (diff + np.pi) % (2 * np.pi) - np.pi
    return diff / (2 * h)


def sampled_velocities(t: np.ndarray, angles: np.ndarray, edge_order: int = 2) -> np.ndarray:
    """Joint velocities from samples by finite differences (second order inside)."""
    if len(t) < 3:
        edge_order = 1
    return np.gradient(angles, t, axis=0, edge_order=edge_order)


def joint_trajectory(
    plan_or_traj, robot: Robot | None = None, clamp: bool = False, hip_yaw_pitch: str | float = "free"
) -> JointTrajectory:
    """The 12 leg joint angles and velocities of a plan or Cartesian trajectory, checked against the limits.

    ``plan_or_traj`` is a :class:`~gaitforge.plan.GaitPlan` (``robot``
    defaults to its robot; velocities are exact to ≈ 1e-9 rad/s) or a
    :class:`~gaitforge.plan.CartesianTrajectory` (``robot`` required;
    velocities by finite differences). Raises :class:`JointLimitError` on a
    violation unless ``clamp``, which clips and rate-limits the angles and
    records the violations on the result. ``hip_yaw_pitch``: ``"free"``
    (exact foot orientation), ``"shared"``, ``"zero"`` or an angle — see
    :func:`~gaitforge.kinematics.ik.legs_ik` — or ``"auto"``, the first of
    free, shared, zero that keeps within the limits.
    """
    from gaitforge.plan.trajectory import CartesianTrajectory  # noqa: PLC0415
    from gaitforge.plan.walk import GaitPlan  # noqa: PLC0415

    if hip_yaw_pitch == "auto":
        return _first_within_limits(plan_or_traj, robot, clamp)
    if isinstance(plan_or_traj, GaitPlan):
        robot = robot or plan_or_traj.robot
        traj = plan_or_traj.sample()
        angles = _angles(robot, traj, hip_yaw_pitch)
        velocities = _plan_velocities(robot, plan_or_traj, traj, hip_yaw_pitch)
    elif isinstance(plan_or_traj, CartesianTrajectory):
        if robot is None:
            raise GaitforgeError("joint_trajectory: a Cartesian trajectory needs its robot")
        traj = plan_or_traj
        angles = _angles(robot, traj, hip_yaw_pitch)
        velocities = sampled_velocities(traj.t, angles)
    else:
        raise GaitforgeError(
            f"joint_trajectory: expected a GaitPlan or CartesianTrajectory, got {type(plan_or_traj).__name__}"
        )
    names = robot.leg_joint_names
    violations = check_joint_limits(robot, traj.t, angles, velocities, names)
    if violations and not clamp:
        raise JointLimitError(violations)
    clamped = bool(clamp and violations)
    if clamped:
        angles = clamp_to_limits(robot, traj.t, angles, names)
        velocities = sampled_velocities(traj.t, angles, edge_order=1)
    return JointTrajectory(traj.t.copy(), names, angles, velocities, tuple(violations), clamped, hip_yaw_pitch)


def _first_within_limits(plan_or_traj, robot: Robot | None, clamp: bool) -> JointTrajectory:
    """``auto``: the exact IK (``free``) if it keeps within the limits, else ``shared``, else ``zero``.

    A pitched foot on a leg rolled by the hip's sway needs a little HipYawPitch;
    robots whose range forbids it (``nao-simspark``: −90°..1°) walk with the
    joints held instead. When every mode breaks a limit, the exact IK's
    violations are raised (or, with ``clamp``, its angles clamped).
    """
    first_error: JointLimitError | None = None
    for mode in ("free", "shared", "zero"):
        try:
            return joint_trajectory(plan_or_traj, robot, clamp=False, hip_yaw_pitch=mode)
        except JointLimitError as exc:
            first_error = first_error or exc
        except GaitforgeError:
            if mode == "free":
                raise
            # a held HipYawPitch needs Nao-structure legs (K1's are not): the exact IK's violations are the answer
            break
    if clamp:
        return joint_trajectory(plan_or_traj, robot, clamp=True, hip_yaw_pitch="free")
    assert first_error is not None
    raise first_error


def joint_summary(robot: Robot, joints: JointTrajectory) -> dict[str, Any]:
    """The joint figures for ``summary.json``: violations, ranges used, peak speeds against the limits."""
    ranges: dict[str, Any] = {}
    speeds: dict[str, Any] = {}
    for i, name in enumerate(joints.names):
        joint = robot.joint(name)
        q = joints.angles[:, i]
        v = np.abs(joints.velocities[:, i])
        k = int(np.argmax(v))
        ranges[name] = {"min": float(q.min()), "max": float(q.max()), "lower": joint.range[0], "upper": joint.range[1]}
        speeds[name] = {
            "max_rad_s": float(v[k]),
            "t_s": float(joints.t[k]),
            "limit_rad_s": joint.max_speed,
            "fraction_of_limit": float(v[k] / joint.max_speed),
        }
    return {
        "hip_yaw_pitch": joints.hip_yaw_pitch,
        "joint_limit_violations": [v.to_dict() for v in joints.violations],
        "joints_clamped": joints.clamped,
        "joint_range_rad": ranges,
        "max_joint_speed": speeds,
        "max_joint_speed_fraction": max(s["fraction_of_limit"] for s in speeds.values()),
    }


# ---------------------------------------------------------------------------------------
# joints.csv
# ---------------------------------------------------------------------------------------


def read_joint_csv(path: str | Path, robot: Robot | None = None) -> JointTrajectory:
    """Read a ``joints.csv``; bad files raise :class:`GaitforgeError` naming row and column.

    With ``robot``, the columns must be its 12 leg joints (any order; returned
    in the robot's order). Velocities are finite differences of the samples.
    """
    name = Path(path).name

    def columns(header: list[str]) -> tuple[str, ...]:
        if "t" not in header:
            raise GaitforgeError(f"{name}: missing column t")
        wanted = robot.leg_joint_names if robot is not None else tuple(h for h in header if h != "t")
        if not wanted:
            raise GaitforgeError(f"{name}: no joint columns besides t")
        return ("t", *wanted)

    names, data, _ = read_time_series(path, "joint trajectory", columns)
    wanted = names[1:]
    t = data[:, 0]
    angles = data[:, 1:]
    return JointTrajectory(t, tuple(wanted), angles, sampled_velocities(t, angles))
