"""One path from a planned walk to its 12 leg angles: the method choice, the IK call, the clipping.

Every caller that turns a Cartesian trajectory into leg angles goes through
:func:`solve_legs`: :func:`~gaitforge.kinematics.joints.joint_trajectory`
(``plan``, ``export``, the figures) adds the velocities and the limit checks on
top of it; :func:`~gaitforge.sim.numeric_ik.walk_angles` (the MuJoCo playback,
the RoboCup agent's ``--player program``) hands it MuJoCo's numerical solver;
the walk engine's :func:`~gaitforge.engine.leg_ik.leg_ik_for` picks its solver
by the same :func:`leg_method`.

Methods
-------
* ``"analytic"`` — the exact six-joint solution of each leg
  (:func:`~gaitforge.kinematics.ik.trajectory_ik`: the closed form where the
  leg has the Nao's structure, Newton steps on the FK Jacobian otherwise),
  HipYawPitch as ``hip_yaw_pitch`` says (free, shared, zero or an angle).
* ``"numeric"`` — the same free-leg pose by a numerical solver: the caller's
  (``numeric``, :class:`NumericLegSolver`), else Newton steps
  (:func:`~gaitforge.kinematics.ik_newton.newton_leg_ik`).
* ``"shared"`` — the Nao's one HipYawPitch motor: both joints held at 0, each
  leg's five other joints placing the ankle point and the sole's normal
  exactly, the foot's turn about that normal left free (measured, by FK, as
  :attr:`LegAngles.foot_yaw`): the caller's numerical solver with the two
  joints locked and the foot's yaw dropped, else the closed form held at 0
  (:func:`~gaitforge.kinematics.ik_closed_form.held_leg_ik`; the two solve one
  problem, 1.8e-10 rad apart on the default Nao gaits).
* ``"auto"`` — ``shared`` where the legs have both HipYawPitch joints, else
  ``analytic`` where the closed form fits both legs, else ``numeric``.

Clipping: an angle beyond its joint's range (by more than 1e-9 rad) is clipped
to it and its sample counted (``clipped``; ``max_error`` is then the largest
excess, rad); a numerical solver stays within the ranges itself and reports
its own error left and the samples it could not meet.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from gaitforge.errors import GaitforgeError, UnknownChoiceError
from gaitforge.kinematics.fk import forward_kinematics
from gaitforge.kinematics.ik import LegTargets, leg_targets, trajectory_ik
from gaitforge.kinematics.leg_model import leg_model
from gaitforge.robot.schema import SIDES, Robot

#: The Nao's HipYawPitch pair, one motor on the real robot.
HIP_YAW_PITCH = ("LHipYawPitch", "RHipYawPitch")
#: The methods of :func:`solve_legs` (see the module docstring).
METHODS = ("auto", "analytic", "numeric", "shared")
#: A joint this far beyond its range (rad) counts as clipped.
RANGE_TOL = 1e-9


class NumericLegSolver(Protocol):
    """A numerical IK of both legs: targets → (angles (n, 12) within the ranges, the largest error left
    (m or rad), the samples whose error stays above the solver's tolerance). ``locked`` holds leg joints
    at given angles; ``free_yaw`` drops the foot's turn about the sole's normal from the target."""

    def __call__(self, robot: Robot, targets: LegTargets, *, locked: Mapping[str, float] | None,
                 free_yaw: bool) -> tuple[np.ndarray, float, int]: ...  # fmt: skip


@dataclass(frozen=True)
class LegAngles:
    """Leg angles (n, 12) in ``robot.leg_joint_names`` order, the ``method`` used, and how far the result
    is from the plan: ``max_error`` (m or rad; 0 for an exact solution within the ranges), ``clipped``
    samples whose pose needed a joint beyond its range (the closest pose within the ranges, or the
    clipped one, is used), and ``foot_yaw`` the largest foot yaw (rad) the shared method leaves."""

    angles: np.ndarray
    method: str
    max_error: float = 0.0
    clipped: int = 0
    foot_yaw: float = 0.0


def closed_form_legs(robot: Robot) -> bool:
    """Whether the closed-form Nao-leg IK (:func:`~gaitforge.kinematics.leg_model.leg_model`) fits both legs."""
    try:
        return all(leg_model(robot, side).closed_form for side in SIDES)
    except GaitforgeError:
        return False


def hip_yaw_pitch_pair(robot: Robot) -> bool:
    """Whether both legs start with a HipYawPitch joint (:data:`HIP_YAW_PITCH`), the Nao's shared motor."""
    names = set(robot.leg_joint_names)
    return all(n in names for n in HIP_YAW_PITCH)


def leg_method(robot: Robot, method: str = "auto") -> str:
    """The method :func:`solve_legs` uses for ``method`` on ``robot`` (``auto`` resolved, see the module
    docstring); an unknown name, or ``shared`` for legs without the pair, is an error naming it."""
    if method not in METHODS:
        raise UnknownChoiceError("IK method", method, METHODS)
    if method == "auto":
        return "shared" if hip_yaw_pitch_pair(robot) else ("analytic" if closed_form_legs(robot) else "numeric")
    if method == "shared" and not hip_yaw_pitch_pair(robot):
        raise GaitforgeError(f"robot {robot.name!r} has no shared joints {' and '.join(HIP_YAW_PITCH)}")
    return method


def joint_ranges(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper limits (12,) of the leg joints, in ``robot.leg_joint_names`` order (rad)."""
    names = robot.leg_joint_names
    return (np.array([robot.joint(n).range[0] for n in names]), np.array([robot.joint(n).range[1] for n in names]))


def clip_to_ranges(robot: Robot, angles: np.ndarray) -> tuple[np.ndarray, int, float]:
    """(angles clipped to the ranges, samples with a joint beyond one by :data:`RANGE_TOL`, the largest
    excess in rad, 0 when none). The excess is max(low − min q, max q − high) over the joints, so a walk
    within its ranges (the usual case) costs two reductions and comes back as it is."""
    if not len(angles):
        return angles.copy(), 0, 0.0
    lows, highs = joint_ranges(robot)
    least, most = angles.min(axis=0), angles.max(axis=0)
    if (least >= lows).all() and (most <= highs).all():
        return angles, 0, 0.0
    excess = max(float(np.max(lows - least)), float(np.max(most - highs)), 0.0)
    outside = (angles < lows - RANGE_TOL) | (angles > highs + RANGE_TOL)
    return np.clip(angles, lows, highs), int(outside.any(axis=1).sum()), excess


def solve_legs(robot: Robot, traj, method: str = "auto", *, hip_yaw_pitch: str | float = "free",
               numeric: NumericLegSolver | None = None, clip: bool = True) -> LegAngles:  # fmt: skip
    """The 12 leg angles of a :class:`~gaitforge.plan.CartesianTrajectory`, by ``method`` (module docstring).

    ``hip_yaw_pitch`` (``analytic`` only) as in :func:`~gaitforge.kinematics.ik.legs_ik`; ``numeric``
    the numerical solver of ``numeric`` and ``shared`` (default: this package's). With ``clip`` (the
    default) the angles are within the ranges; without, they are the solver's, the clipped samples
    still counted (:func:`~gaitforge.kinematics.joints.joint_trajectory` checks the limits itself).
    """
    method = leg_method(robot, method)
    if method != "analytic" and hip_yaw_pitch != "free":
        raise GaitforgeError(f"hip_yaw_pitch {hip_yaw_pitch!r} applies to the analytic IK method, not {method!r}")
    if numeric is None or method == "analytic":
        if method == "shared":
            angles = trajectory_ik(robot, traj, "zero")
        else:
            angles = trajectory_ik(robot, traj, hip_yaw_pitch, method="newton" if method == "numeric" else "auto")
        within, clipped, max_error = clip_to_ranges(robot, angles)
        angles = within if clip else angles
    else:
        locked = dict.fromkeys(HIP_YAW_PITCH, 0.0) if method == "shared" else None
        angles, max_error, clipped = numeric(robot, leg_targets(robot, traj), locked=locked,
                                             free_yaw=method == "shared")  # fmt: skip
    yaw = foot_yaw(robot, angles) if method == "shared" else 0.0
    return LegAngles(angles, method, max_error, clipped, yaw)


def foot_yaw(robot: Robot, angles: np.ndarray) -> float:
    """The largest |yaw| (rad) of either foot in the root frame, by FK of the (n, 12) leg angles."""
    poses = forward_kinematics(robot, {n: angles[:, i] for i, n in enumerate(robot.leg_joint_names)})
    worst = 0.0
    for side in SIDES:
        rot = poses.rotation[robot.joint(robot.legs[side][-1]).child]
        worst = max(worst, float(np.abs(np.arctan2(rot[:, 1, 0], rot[:, 0, 0])).max(initial=0.0)))
    return worst
