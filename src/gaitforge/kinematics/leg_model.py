"""One leg's geometry as the inverse kinematics reads it from a robot description.

The closed form (:mod:`gaitforge.kinematics.ik_closed_form`) needs the Nao's
structure in each leg chain (``robot.legs[side]``, hip to ankle), which
:func:`leg_model` reads from the description (``LegModel.closed_form``):

====  ===============  =====================  ===============================
 i     joint            axis (parent, q = 0)   origin (in its parent)
====  ===============  =====================  ===============================
 1     HipYawPitch      any unit axis *a*      the hip point *h* (root frame)
 2     HipRoll          ±x                     0 (same point)
 3     HipPitch         ±y                     0 (same point)
 4     KneePitch        ±y                     *k* (thigh: the knee from the hip)
 5     AnklePitch       ±y                     *n* (shank: the ankle from the knee)
 6     AnkleRoll        ±x                     *r* (ankle roll below the pitch axis)
====  ===============  =====================  ===============================

*k*, *n* and *r* may have any x and z components (the simulated Nao's knee is
5 mm forward of the hip, its ankle roll axis 5 mm below the pitch axis). The
Nao's HipYawPitch axis is (0, 1, −1)/√2 on the left and (0, 1, 1)/√2 on the right.
Other six-joint chains are solved by Newton steps (:mod:`gaitforge.kinematics.ik_newton`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from gaitforge.errors import GaitforgeError
from gaitforge.robot.schema import SIDES, Robot

_AXIS_TOL = 1e-9


@dataclass(frozen=True)
class LegModel:
    """One leg's geometry as the IK reads it (see the module docstring).

    ``names`` and ``links`` are the six joints and their child links (pelvis,
    hip, thigh, shank, ankle, foot); ``origins`` and ``axes`` (6, 3) the
    joints' origins and axes; ``ankle_point`` the ankle point in the foot
    frame (minus the last joint's origin: the point on the ankle pitch axis
    at q = 0). ``closed_form`` says whether the chain has the Nao structure;
    then ``hip`` is the hip point in the root frame, ``yaw_axis`` the first
    joint's axis, ``knee``, ``ankle`` and ``roll`` the origins k, n, r and
    ``signs`` the axis signs of joints 2–6 (+1 for +x, +y, +y, +y, +x).
    ``why_not`` says what keeps another chain from the closed form.
    """

    side: str
    names: tuple[str, ...]
    links: tuple[str, ...]
    origins: np.ndarray
    axes: np.ndarray
    ranges: np.ndarray
    ankle_point: np.ndarray
    closed_form: bool
    why_not: str
    hip: np.ndarray
    yaw_axis: np.ndarray
    knee: np.ndarray
    ankle: np.ndarray
    roll: np.ndarray
    signs: np.ndarray

    @property
    def reach(self) -> tuple[float, float]:
        """Shortest and longest distance from the hip point to the ankle roll point (m), Nao structure."""
        k, n = np.hypot(self.knee[0], self.knee[2]), np.hypot(self.ankle[0], self.ankle[2])
        return abs(k - n), k + n


def _nao_structure(robot: Robot, names: tuple[str, ...], joints) -> tuple[str, list[float]]:
    """('', axis signs) if the chain fits the closed form, else (reason, [])."""
    if joints[0].parent != robot.root:
        return f"its first joint {names[0]!r} does not hang from the root {robot.root!r}", []
    signs = []
    for i, axis_name in ((1, "x"), (2, "y"), (3, "y"), (4, "y"), (5, "x")):
        axis = np.asarray(joints[i].axis, dtype=float)
        dot = float(axis @ np.eye(3)["xyz".index(axis_name)])
        if abs(abs(dot) - 1.0) > _AXIS_TOL:
            return f"joint {names[i]!r} turns about {np.round(axis, 6).tolist()}, not ±{axis_name}", []
        signs.append(float(np.sign(dot)))
    for i in (1, 2):
        if np.linalg.norm(joints[i].origin) > 1e-12:
            return f"joint {names[i]!r} is offset {list(joints[i].origin)} from the hip point", []
    return "", signs


@lru_cache(maxsize=64)
def leg_model(robot: Robot, side: str) -> LegModel:
    """Read the ``side`` leg ('left' or 'right') of ``robot`` for the IK.

    Raises :class:`GaitforgeError` if the six joints are not a chain.
    """
    if side not in SIDES:
        raise GaitforgeError(f"leg side must be 'left' or 'right', got {side!r}")
    names = tuple(robot.legs[side])
    joints = [robot.joint(n) for n in names]
    for parent, child in zip(joints, joints[1:]):
        if child.parent != parent.child:
            raise GaitforgeError(
                f"robot {robot.name!r}: {side} leg joints {parent.name!r} and {child.name!r} are not a chain"
            )
    why_not, signs = _nao_structure(robot, names, joints)
    origins = np.array([j.origin for j in joints], dtype=float)
    return LegModel(
        side=side,
        names=names,
        links=tuple(j.child for j in joints),
        origins=origins,
        axes=np.array([j.axis for j in joints], dtype=float),
        ranges=np.array([j.range for j in joints], dtype=float),
        ankle_point=-origins[5],
        closed_form=not why_not,
        why_not=why_not,
        hip=robot.joint_anchor(names[0]),
        yaw_axis=np.asarray(joints[0].axis, dtype=float),
        knee=origins[3],
        ankle=origins[4],
        roll=origins[5],
        signs=np.asarray(signs if signs else [1.0] * 5),
    )
