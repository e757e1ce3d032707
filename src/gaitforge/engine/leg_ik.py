"""One leg IK behind one protocol: the pattern's hip and feet → the 12 leg joint angles.

:class:`LegIK` is the contract: ``solve(frame) -> (n, 12)`` angles in
``robot.leg_joint_names`` order, within the joints' ranges. :func:`leg_ik_for`
picks the solver a robot's legs allow:

* :class:`NaoLegIK` — the Nao family (closed form, :mod:`gaitforge.kinematics.ik`).
  The two HipYawPitch joints are one motor on the real Nao, so both are held
  at one angle: 0 while the feet and the trunk share a heading (a straight
  walk: the thesis' pitched feet on a rolled leg would ask ±0.05 rad of
  the two legs, which one motor cannot give), else the mean of the two
  legs' exact solutions, clipped to the
  joint's range (SimSpark's Nao allows only −90°..1°, so it turns with its
  toes out, never in); the other five joints of each leg then place the
  ankle point and the sole's normal exactly (:func:`~gaitforge.kinematics.ik_closed_form.held_leg_ik`),
  and the foot's yaw about that normal is what the shared joint gives.
* :class:`NewtonLegIK` — any other six-joint leg (Booster's K1/T1: hip
  pitch → roll → yaw), by vectorised Newton steps on the FK Jacobian,
  warm-started from the previous solution.

The trunk is upright and yawed with the hip; the feet are rolled 0,
pitched and yawed as planned. Both solvers are vectorised over samples. A
foot target beyond a Nao-family leg's reach is pulled toward the hip (to
99.8 % of the longest reach) and counted, never an exception mid-walk; the
engine keeps its last angles (and counts it) if a solve still fails, as
Newton's does when a target is out of reach.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from gaitforge.engine.pattern import PatternFrame
from gaitforge.errors import GaitforgeError
from gaitforge.kinematics.ik import leg_ik
from gaitforge.kinematics.ik_closed_form import held_leg_ik
from gaitforge.kinematics.leg_model import leg_model
from gaitforge.kinematics.rotations import foot_rotation, rot_z
from gaitforge.robot.schema import SIDES, Robot

HIP_YAW_PITCH = ("LHipYawPitch", "RHipYawPitch")


class LegIK(Protocol):
    """Hip and feet (a :class:`PatternFrame`) → leg joint angles (n, 12), within the ranges."""

    robot: Robot

    def solve(self, frame: PatternFrame) -> np.ndarray: ...


REACH = 0.998  # of the leg's longest hip-to-ankle distance: a target beyond it is pulled in


def _within_reach(robot: Robot, side: str, ankle: np.ndarray, rot: np.ndarray, root: np.ndarray,
                  root_rot: np.ndarray) -> tuple[np.ndarray, int]:  # fmt: skip
    """The ankle targets pulled toward the hip where the leg cannot reach them; and how many were."""
    model = leg_model(robot, side)
    if not model.closed_form:  # its reach is not one number (offsets between the hip joints): Newton reports
        return ankle, 0
    hip = root + np.einsum("nij,j->ni", root_rot, model.hip)
    origin = ankle - np.einsum("nij,j->ni", rot, model.ankle_point)
    v = origin - hip
    length = np.linalg.norm(v, axis=1)
    longest = REACH * model.reach[1]
    far = length > longest
    if not far.any():
        return ankle, 0
    ankle = ankle.copy()
    pulled = hip[far] + v[far] * (longest / length[far])[:, None]
    ankle[far] = pulled + np.einsum("nij,j->ni", rot[far], model.ankle_point)
    return ankle, int(far.sum())


def _targets(robot: Robot, frame: PatternFrame, counter: _Ranges):
    root_rot = rot_z(frame.hip_yaw)
    # root_from_hip with the hip offset computed once per solver (it derives the legs' geometry each call)
    root = frame.hip - np.einsum("nij,j->ni", root_rot, counter.hip_offset)
    lrot = foot_rotation(frame.lpitch, 0.0, frame.lyaw)
    rrot = foot_rotation(frame.rpitch, 0.0, frame.ryaw)
    lankle, nl = _within_reach(robot, "left", frame.lankle, lrot, root, root_rot)
    rankle, nr = _within_reach(robot, "right", frame.rankle, rrot, root, root_rot)
    counter.pulled_in += nl + nr
    return root, root_rot, lankle, lrot, rankle, rrot


class _Ranges:
    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        self.low = np.array([robot.joint(n).range[0] for n in robot.leg_joint_names])
        self.high = np.array([robot.joint(n).range[1] for n in robot.leg_joint_names])
        self.clipped = 0  # samples that needed a joint beyond its range
        self.pulled_in = 0  # foot targets beyond the leg's reach, pulled toward the hip
        hx, _, hz = robot.leg_geometry().hip_offset
        self.hip_offset = np.array([hx, 0.0, hz])  # the hip centre in the root frame (kinematics.ik.root_from_hip)

    def clip(self, angles: np.ndarray) -> np.ndarray:
        outside = (angles < self.low - 1e-9) | (angles > self.high + 1e-9)
        self.clipped += int(outside.any(axis=1).sum())
        return np.clip(angles, self.low, self.high)


def _no_turn(frame: PatternFrame) -> bool:
    return bool(np.abs(frame.lyaw - frame.hip_yaw).max(initial=0.0) < 1e-9
                and np.abs(frame.ryaw - frame.hip_yaw).max(initial=0.0) < 1e-9)  # fmt: skip


class NaoLegIK(_Ranges):
    """Closed-form IK with the HipYawPitch pair held at one shared angle (see the module docstring)."""

    def __init__(self, robot: Robot) -> None:
        super().__init__(robot)
        names = robot.leg_joint_names
        self.hyp = [names.index(n) for n in HIP_YAW_PITCH]
        self.hyp_range = (max(self.low[self.hyp]), min(self.high[self.hyp]))

    def solve(self, frame: PatternFrame) -> np.ndarray:
        robot = self.robot
        root, root_rot, lankle, lrot, rankle, rrot = _targets(robot, frame, self)
        if _no_turn(frame):  # feet and trunk share one heading: the shared joint stays at 0
            held = np.clip(np.zeros(len(frame)), *self.hyp_range)
        else:
            free_l = leg_ik(robot, "left", lankle, lrot, root, root_rot, times=frame.t)[:, 0]
            free_r = leg_ik(robot, "right", rankle, rrot, root, root_rot, times=frame.t)[:, 0]
            held = np.clip(0.5 * (free_l + free_r), *self.hyp_range)
        left = held_leg_ik(robot, "left", lankle, lrot, root, held, root_rot, times=frame.t)
        right = held_leg_ik(robot, "right", rankle, rrot, root, held, root_rot, times=frame.t)
        return self.clip(np.hstack([left, right]))


class NewtonLegIK(_Ranges):
    """Newton IK for any six-joint legs, warm-started from the last solution."""

    def __init__(self, robot: Robot) -> None:
        super().__init__(robot)
        self._last: dict[str, np.ndarray] = {}

    def solve(self, frame: PatternFrame) -> np.ndarray:
        from gaitforge.kinematics.ik_newton import newton_leg_ik  # noqa: PLC0415

        robot = self.robot
        root, root_rot, lankle, lrot, rankle, rrot = _targets(robot, frame, self)
        out = []
        n = len(frame)
        for side, ankle, rot in (("left", lankle, lrot), ("right", rankle, rrot)):
            last = self._last.get(side)
            initial = None if last is None else np.tile(last, (n, 1))
            q = newton_leg_ik(robot, side, ankle, rot, root, root_rot, times=frame.t, initial=initial)
            self._last[side] = q[-1]
            out.append(q)
        return self.clip(np.hstack(out))


def leg_ik_for(robot: Robot) -> LegIK:
    """The IK a robot's legs allow: closed form with a shared HipYawPitch for the Nao family, else Newton."""
    names = set(robot.leg_joint_names)
    try:
        closed = all(leg_model(robot, side).closed_form for side in SIDES)
    except GaitforgeError:
        closed = False
    if closed and all(n in names for n in HIP_YAW_PITCH):
        return NaoLegIK(robot)
    return NewtonLegIK(robot)
