"""Inverse kinematics of biped legs: hip and foot poses → the 12 leg joint angles, vectorised over samples.

:func:`leg_ik` picks the solver for one leg: the closed form for Nao-structure
legs (:mod:`gaitforge.kinematics.ik_closed_form`: exact, no iteration), Newton
steps on the FK Jacobian for any other six-joint chain
(:mod:`gaitforge.kinematics.ik_newton`), or the closed form with HipYawPitch
held (:func:`~gaitforge.kinematics.ik_closed_form.held_leg_ik`). The leg's
structure is read by :func:`~gaitforge.kinematics.leg_model.leg_model`.

The target
----------
The *ankle point* is the point of the foot link that lies on the ankle pitch
axis at q = 0 (``−r`` in the foot frame): the planner's ankle (thesis Fig.
3-5: L_an above the sole). A target is this point's position and the foot's
rotation, both in the world, with the root link's pose (the planner keeps the
trunk upright and un-yawed: rotation I, position from the hip centre by
:func:`root_from_hip`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gaitforge.errors import GaitforgeError
from gaitforge.kinematics.fk import LinkPoses, forward_kinematics
from gaitforge.kinematics.ik_closed_form import closed_leg_ik, held_leg_ik
from gaitforge.kinematics.ik_newton import newton_leg_ik
from gaitforge.kinematics.leg_model import leg_model
from gaitforge.kinematics.rotations import foot_rotation, rotation_angle_between
from gaitforge.robot.schema import SIDES, Robot


def root_from_hip(robot: Robot, hip_centre: np.ndarray, root_rotation: np.ndarray | None = None) -> np.ndarray:
    """Root link positions (n, 3) for hip-centre positions (n, 3).

    The hip centre is the midpoint of the two hip points, ``hip_offset``
    (x, ·, z) from the root frame (the thesis Nao: the root is the hip
    centre; the real Nao: its torso point 0.085 m above).
    """
    hx, _, hz = robot.leg_geometry().hip_offset
    offset = np.array([hx, 0.0, hz])
    hip_centre = np.atleast_2d(np.asarray(hip_centre, dtype=float))
    if root_rotation is None:
        return hip_centre - offset
    return hip_centre - np.einsum("nij,j->ni", np.asarray(root_rotation, dtype=float), offset)


def leg_ik(
    robot: Robot,
    side: str,
    ankle: np.ndarray,
    foot_rot: np.ndarray,
    root_position: np.ndarray,
    root_rotation: np.ndarray | None = None,
    *,
    times: np.ndarray | None = None,
    method: str = "auto",
    hip_yaw_pitch: np.ndarray | float | None = None,
) -> np.ndarray:
    """Joint angles (n, 6) of one leg, in ``robot.legs[side]`` order.

    ``ankle`` (n, 3): the ankle point in the world; ``foot_rot`` (n, 3, 3):
    the foot's world rotation; ``root_position`` (n, 3) and
    ``root_rotation`` (n, 3, 3, default I): the root link's pose. ``times``
    only names the sample in an error. ``method``: ``"closed"`` (the
    closed form, Nao structure only), ``"newton"`` (:func:`newton_leg_ik`,
    any six-joint chain) or ``"auto"`` (the closed form where it applies).

    ``hip_yaw_pitch`` (rad, scalar or (n,)) holds the first joint at that
    angle instead: the ankle point and the sole's normal (the foot's z axis)
    are still met exactly, the foot's yaw about that normal is what the leg
    gives (see :func:`held_leg_ik`).
    """
    model = leg_model(robot, side)
    ankle = np.atleast_2d(np.asarray(ankle, dtype=float))
    n = ankle.shape[0]
    foot_rot = np.asarray(foot_rot, dtype=float).reshape(n, 3, 3)
    root_position = np.broadcast_to(np.asarray(root_position, dtype=float), (n, 3))
    if method not in ("auto", "closed", "newton"):
        raise GaitforgeError(f"IK method must be auto, closed or newton, got {method!r}")
    if method == "closed" and not model.closed_form:
        raise GaitforgeError(
            f"robot {robot.name!r}: the {side} leg does not fit the closed-form Nao-leg IK: {model.why_not}"
        )
    if hip_yaw_pitch is not None:
        return held_leg_ik(robot, side, ankle, foot_rot, root_position, hip_yaw_pitch, root_rotation, times=times)
    if method == "newton" or not model.closed_form:
        return newton_leg_ik(robot, side, ankle, foot_rot, root_position, root_rotation, times=times)
    return closed_leg_ik(robot, side, ankle, foot_rot, root_position, root_rotation, times=times)


def legs_ik(
    robot: Robot,
    root_position: np.ndarray,
    lankle: np.ndarray,
    lfoot_rot: np.ndarray,
    rankle: np.ndarray,
    rfoot_rot: np.ndarray,
    root_rotation: np.ndarray | None = None,
    *,
    times: np.ndarray | None = None,
    hip_yaw_pitch: str | float = "free",
    method: str = "auto",
) -> np.ndarray:
    """The 12 leg joint angles (n, 12): left chain then right chain (``robot.leg_joint_names``).

    ``hip_yaw_pitch``: ``"free"`` (default: each leg's exact 6-joint solution,
    foot orientation met exactly), ``"shared"`` (both legs held at the mean of
    their free solutions: the real Nao's one motor), ``"zero"``, or a number
    (rad) to hold both at; held legs meet the ankle point and the sole's
    normal exactly and give up the foot's yaw (:func:`held_leg_ik`). ``method`` picks the
    solver of the free legs, as in :func:`leg_ik`.
    """
    args = (root_position, root_rotation)
    if hip_yaw_pitch == "free":
        left = leg_ik(robot, "left", lankle, lfoot_rot, *args, times=times, method=method)
        right = leg_ik(robot, "right", rankle, rfoot_rot, *args, times=times, method=method)
        return np.hstack([left, right])
    if hip_yaw_pitch == "shared":
        free_l = leg_ik(robot, "left", lankle, lfoot_rot, *args, times=times, method=method)[:, 0]
        free_r = leg_ik(robot, "right", rankle, rfoot_rot, *args, times=times, method=method)[:, 0]
        held = 0.5 * (free_l + free_r)
    elif hip_yaw_pitch == "zero":
        held = 0.0
    elif isinstance(hip_yaw_pitch, (int, float)) and not isinstance(hip_yaw_pitch, bool):
        held = float(hip_yaw_pitch)
    else:
        raise GaitforgeError(f"hip_yaw_pitch must be free, shared, zero or an angle in rad, got {hip_yaw_pitch!r}")
    left = held_leg_ik(robot, "left", lankle, lfoot_rot, root_position, held, root_rotation, times=times)
    right = held_leg_ik(robot, "right", rankle, rfoot_rot, root_position, held, root_rotation, times=times)
    return np.hstack([left, right])


@dataclass(frozen=True)
class LegTargets:
    """The IK's targets for a Cartesian trajectory, in the world: ``root`` (n, 3) the root link's
    position (upright, un-yawed), ``lankle``/``rankle`` (n, 3) the ankle points, ``lrot``/``rrot``
    (n, 3, 3) the feet's rotations; ``t`` (n,) names a sample in an error (None: its index)."""

    t: np.ndarray | None
    root: np.ndarray
    lankle: np.ndarray
    lrot: np.ndarray
    rankle: np.ndarray
    rrot: np.ndarray


def leg_targets(robot: Robot, traj) -> LegTargets:
    """The targets of a :class:`~gaitforge.plan.CartesianTrajectory`: the root at the planned hip
    centre minus ``hip_offset`` (:func:`root_from_hip`), the feet pitched as planned (no roll, no
    yaw); ``traj`` may be any record with those tracks (a planner's state: no ``t``). Every solver of a
    planned walk (this module's, the MuJoCo one of :mod:`gaitforge.sim.numeric_ik`) takes these."""
    return LegTargets(getattr(traj, "t", None), root_from_hip(robot, traj.hip), traj.lankle,
                      foot_rotation(traj.lfoot_pitch), traj.rankle, foot_rotation(traj.rfoot_pitch))  # fmt: skip


def trajectory_ik(robot: Robot, traj, hip_yaw_pitch: str | float = "free", *, method: str = "auto") -> np.ndarray:
    """Joint angles (n, 12) for a :class:`~gaitforge.plan.CartesianTrajectory` (its :func:`leg_targets`).

    ``hip_yaw_pitch`` as in :func:`legs_ik`, ``method`` as in :func:`leg_ik`.
    :func:`gaitforge.kinematics.leg_angles.solve_legs` is the path every planned walk takes to it.
    """
    aim = leg_targets(robot, traj)
    return legs_ik(robot, aim.root, aim.lankle, aim.lrot, aim.rankle, aim.rrot, times=aim.t,
                   hip_yaw_pitch=hip_yaw_pitch, method=method)  # fmt: skip


def angles_by_name(robot: Robot, angles: np.ndarray) -> dict[str, np.ndarray]:
    """The (n, 12) angle array as {joint name: (n,)}, for :func:`~gaitforge.kinematics.forward_kinematics`."""
    return {name: angles[:, i] for i, name in enumerate(robot.leg_joint_names)}


def ankle_poses(robot: Robot, poses: LinkPoses) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """From FK: {side: (ankle point (n, 3), foot rotation (n, 3, 3))}, the IK's target quantities."""
    out = {}
    for side in SIDES:
        model = leg_model(robot, side)
        foot = model.links[-1]
        out[side] = (poses.point(foot, model.ankle_point), poses.rotation[foot])
    return out


def hip_yaw_pitch_mismatch(robot: Robot, angles: np.ndarray) -> float:
    """Largest |LHipYawPitch − RHipYawPitch| (rad): the real Nao drives both with one motor."""
    return float(np.max(np.abs(angles[:, 0] - angles[:, 6]))) if len(angles) else 0.0


def fk_residual(robot: Robot, traj, angles: np.ndarray) -> tuple[float, float]:
    """Largest ankle-point distance (m) and foot-rotation angle (rad) between FK(angles) and ``traj``.

    ``traj`` is a :class:`~gaitforge.plan.CartesianTrajectory`; the root is
    placed as :func:`trajectory_ik` places it. The closed-form IK gives ≈ 1e-15.
    """
    poses = forward_kinematics(robot, angles_by_name(robot, angles), root_from_hip(robot, traj.hip))
    got = ankle_poses(robot, poses)
    worst_m = worst_rad = 0.0
    for side, ankle, pitch in (("left", traj.lankle, traj.lfoot_pitch), ("right", traj.rankle, traj.rfoot_pitch)):
        position, rotation = got[side]
        worst_m = max(worst_m, float(np.max(np.linalg.norm(position - ankle, axis=1))))
        worst_rad = max(worst_rad, float(np.max(rotation_angle_between(rotation, foot_rotation(pitch)))))
    return worst_m, worst_rad
