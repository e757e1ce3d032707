"""Numerical leg IK for robots without a closed form (Booster's K1: hip pitch → roll → yaw with offsets).

Damped least squares on MuJoCo's Jacobians of the model generated from the
robot description (:func:`gaitforge.sim.model.load_model`), one sample at a
time, each warm-started from the previous sample's solution.

The target is the one of the closed-form IK (:mod:`gaitforge.kinematics.ik`):
per leg the *ankle point* (the foot link's point on the ankle pitch axis at
q = 0) and the foot's rotation, both relative to the root link, whose pose
is given. The root is held at the origin, unrotated, and the other joints
(arms, head, a waist) at 0; only the leg's six joints move.

Each iteration, with e = (Δp, w·Δθ) the position error (m) and the
rotation error (rad, the axis-angle of R_target·Rᵀ), and J the 6 × 6
Jacobian of the ankle point and the foot's rotation over the leg's joints::

    Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e,      q ← clip(q + Δq, joint range)

λ = :data:`DAMPING` (1e-4) keeps the steps bounded near a straight knee and
costs nothing at convergence: the error shrinks by λ²/(σ² + λ²) ≈ 1e-5 per
iteration once J is well conditioned, so a walk sample converges to
:data:`TOLERANCE` (1e-11 m and rad) in two or three iterations. The first
sample starts from a bent knee (a straight knee is a singularity whose
Jacobian cannot shorten the leg). A target the leg cannot reach, within
its joint ranges, leaves an error; above :data:`FAIL` (1e-6) it raises
:class:`GaitParamsError` naming the time and the leg.

:func:`walk_angles` is the planned walk's one path to leg angles
(:func:`gaitforge.kinematics.leg_angles.solve_legs`: the method choice, the
targets, the clipping) with this solver (:func:`mujoco_legs`) for its
``numeric`` and ``shared`` methods.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from gaitforge.errors import GaitforgeError, GaitParamsError
from gaitforge.kinematics.ik import LegTargets, leg_targets
from gaitforge.kinematics.leg_angles import METHODS, LegAngles, closed_form_legs, solve_legs
from gaitforge.robot.schema import SIDES, Robot

DAMPING = 1e-4
TOLERANCE = 1e-11
FAIL = 1e-6
MAX_ITERATIONS = 100
KNEE_GUESS = 0.5  # rad, the first sample's knee bend


@dataclass(frozen=True)
class NumericIKResult:
    """Joint angles (n, 12) in ``robot.leg_joint_names`` order, and per sample and leg (n, 2):
    the final position error (m), rotation error (rad) and iterations used."""

    angles: np.ndarray
    position_error: np.ndarray
    rotation_error: np.ndarray
    iterations: np.ndarray

    @property
    def max_error(self) -> float:
        """The largest position or rotation error left (m or rad)."""
        if self.angles.size == 0:
            return 0.0
        return float(max(self.position_error.max(), self.rotation_error.max()))


class LegSolver:
    """Damped-least-squares IK of one robot's two legs on its MuJoCo model."""

    def __init__(self, robot: Robot) -> None:
        import mujoco  # noqa: PLC0415

        from gaitforge.sim.model import load_model  # noqa: PLC0415

        self.mj = mujoco
        self.robot = robot
        self.model = load_model(robot)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.qpos0 = np.zeros(m.nq)
        self.qpos0[3] = 1.0  # root at the origin, unrotated; every hinge at 0
        self.legs = {}
        for side in SIDES:
            names = robot.legs[side]
            ids = [m.joint(n).id for n in names]
            foot = robot.joint(names[-1]).child
            point = robot.joint_anchor(names[4]) - robot.joint_anchor(names[5])
            lows = np.array([robot.joint(n).range[0] for n in names])
            highs = np.array([robot.joint(n).range[1] for n in names])
            guess = np.zeros(6)
            knee = robot.joint(names[3])
            guess[3] = KNEE_GUESS if knee.range[1] >= -knee.range[0] else -KNEE_GUESS
            self.legs[side] = {
                "qpos": np.array([m.jnt_qposadr[i] for i in ids]),
                "dof": np.array([m.jnt_dofadr[i] for i in ids]),
                "body": m.body(foot).id,
                "point": point,
                "low": lows,
                "high": highs,
                "guess": np.clip(guess, lows, highs),
            }
        self.jacp = np.zeros((3, m.nv))
        self.jacr = np.zeros((3, m.nv))

    def solve_leg(
        self,
        side: str,
        ankle: np.ndarray,
        rotation: np.ndarray,
        q: np.ndarray,
        *,
        tol: float,
        max_iter: int,
        active: np.ndarray | None = None,
        free_yaw: bool = False,
    ) -> tuple[np.ndarray, float, float, int]:
        """One sample: (angles (6,), position error, rotation error, iterations) from the start ``q``.

        ``active`` (6 booleans) says which joints move (the others keep their
        value in ``q``); with ``free_yaw`` only the sole's normal is a target,
        not the foot's turn about it (the rotation error is then the angle
        between the normals).
        """
        mj, m, d = self.mj, self.model, self.data
        leg = self.legs[side]
        qpos = self.qpos0.copy()
        q = np.clip(np.asarray(q, dtype=float).copy(), leg["low"], leg["high"])
        cols = np.arange(6) if active is None else np.flatnonzero(active)
        eye = DAMPING**2 * np.eye(5 if free_yaw else 6)
        quat_t = np.zeros(4)
        mj.mju_mat2Quat(quat_t, np.ascontiguousarray(rotation).ravel())
        quat_c, quat_e, quat_ci, omega = np.zeros(4), np.zeros(4), np.zeros(4), np.zeros(3)
        body = leg["body"]
        dofs = leg["dof"][cols]
        pos_err = rot_err = np.inf
        for it in range(max_iter + 1):
            qpos[leg["qpos"]] = q
            d.qpos[:] = qpos
            mj.mj_kinematics(m, d)
            rot = d.xmat[body].reshape(3, 3)
            point = d.xpos[body] + rot @ leg["point"]
            dp = ankle - point
            mj.mju_mat2Quat(quat_c, d.xmat[body])
            mj.mju_negQuat(quat_ci, quat_c)
            mj.mju_mulQuat(quat_e, quat_t, quat_ci)
            mj.mju_quat2Vel(omega, quat_e, 1.0)
            if free_yaw:
                # Align the sole normals only: the rotation vector from the current normal to the
                # target's, in the two directions across the current normal (the foot's x and y).
                normal, target = rot[:, 2], rotation[:, 2]
                cross = np.cross(normal, target)
                size = float(np.linalg.norm(cross))
                angle = float(np.arctan2(size, float(normal @ target)))
                omega = cross * (angle / size) if size > 1e-300 else np.zeros(3)
                across = rot[:, :2].T  # (2, 3)
            pos_err = float(np.linalg.norm(dp))
            rot_err = float(np.linalg.norm(omega))
            if (pos_err < tol and rot_err < tol) or it == max_iter:
                return q, pos_err, rot_err, it
            mj.mj_comPos(m, d)
            mj.mj_jac(m, d, self.jacp, self.jacr, point, body)
            if free_yaw:
                jac = np.vstack([self.jacp[:, dofs], across @ self.jacr[:, dofs]])
                err = np.concatenate([dp, across @ omega])
            else:
                jac = np.vstack([self.jacp[:, dofs], self.jacr[:, dofs]])
                err = np.concatenate([dp, omega])
            q[cols] += jac.T @ np.linalg.solve(jac @ jac.T + eye, err)
            q = np.clip(q, leg["low"], leg["high"])
        return q, pos_err, rot_err, max_iter  # pragma: no cover - the loop returns

    def solve(
        self,
        root_position: np.ndarray,
        lankle: np.ndarray,
        lfoot_rot: np.ndarray,
        rankle: np.ndarray,
        rfoot_rot: np.ndarray,
        *,
        initial: np.ndarray | None = None,
        tol: float = TOLERANCE,
        max_iter: int = MAX_ITERATIONS,
        locked: Mapping[str, float] | None = None,
        free_yaw: bool = False,
    ) -> NumericIKResult:
        """Both legs for n samples; the root unrotated at ``root_position`` (n, 3), targets in the world.

        ``locked`` holds leg joints at given angles (the Nao's shared
        HipYawPitch); ``free_yaw`` drops the foot's yaw from the target
        (see :meth:`solve_leg`).
        """
        locked = dict(locked or {})
        unknown = sorted(set(locked) - set(self.robot.leg_joint_names))
        if unknown:
            raise GaitforgeError(f"robot {self.robot.name!r} has no leg joints {', '.join(unknown)} to lock")
        root_position = np.atleast_2d(np.asarray(root_position, dtype=float))
        n = root_position.shape[0]
        targets = {
            "left": (np.atleast_2d(lankle) - root_position, np.asarray(lfoot_rot, dtype=float).reshape(n, 3, 3)),
            "right": (np.atleast_2d(rankle) - root_position, np.asarray(rfoot_rot, dtype=float).reshape(n, 3, 3)),
        }
        angles = np.zeros((n, 12))
        pos_err = np.zeros((n, 2))
        rot_err = np.zeros((n, 2))
        iters = np.zeros((n, 2), dtype=int)
        for k, side in enumerate(SIDES):
            q = self.legs[side]["guess"] if initial is None else np.asarray(initial, dtype=float)[6 * k : 6 * k + 6]
            q = np.array(q, dtype=float)
            names = self.robot.legs[side]
            active = np.array([name not in locked for name in names])
            for j, name in enumerate(names):
                if name in locked:
                    q[j] = locked[name]
            ankle, rot = targets[side]
            for i in range(n):
                q, pe, re, it = self.solve_leg(
                    side, ankle[i], rot[i], q, tol=tol, max_iter=max_iter, active=active, free_yaw=free_yaw
                )
                angles[i, 6 * k : 6 * k + 6] = q
                pos_err[i, k], rot_err[i, k], iters[i, k] = pe, re, it
        return NumericIKResult(angles, pos_err, rot_err, iters)


@lru_cache(maxsize=16)
def leg_solver(robot: Robot) -> LegSolver:
    """The (cached) :class:`LegSolver` of ``robot``."""
    return LegSolver(robot)


def legs_ik_numeric(
    robot: Robot,
    root_position: np.ndarray,
    lankle: np.ndarray,
    lfoot_rot: np.ndarray,
    rankle: np.ndarray,
    rfoot_rot: np.ndarray,
    *,
    times: np.ndarray | None = None,
    tol: float = TOLERANCE,
    initial: np.ndarray | None = None,
    strict: bool = True,
    locked: Mapping[str, float] | None = None,
    free_yaw: bool = False,
) -> NumericIKResult:
    """The 12 leg angles for world targets (ankle points, foot rotations) and an upright root.

    Same arguments as :func:`gaitforge.kinematics.ik.legs_ik` (without a root
    rotation). With ``strict``, raises :class:`GaitParamsError` if a sample's
    error stays above :data:`FAIL` (out of reach or out of the joint ranges);
    otherwise returns the closest pose within the ranges and its errors.
    """
    result = leg_solver(robot).solve(
        root_position, lankle, lfoot_rot, rankle, rfoot_rot, initial=initial, tol=tol, locked=locked, free_yaw=free_yaw
    )
    worst = np.maximum(result.position_error, result.rotation_error)
    if strict and worst.size and worst.max() > FAIL:
        i, k = np.unravel_index(int(np.argmax(worst)), worst.shape)
        when = f"t = {times[i]:.3f} s" if times is not None else f"sample {i}"
        raise GaitParamsError(
            f"{robot.name}: the {SIDES[k]} leg cannot reach its foot target at {when} within its joint ranges "
            f"(numerical IK left {result.position_error[i, k]:.3g} m, {result.rotation_error[i, k]:.3g} rad)"
        )
    return result


def trajectory_ik_numeric(
    robot: Robot,
    traj,
    *,
    strict: bool = True,
    locked: Mapping[str, float] | None = None,
    free_yaw: bool = False,
) -> NumericIKResult:
    """Leg angles for a :class:`~gaitforge.plan.CartesianTrajectory` (its
    :func:`~gaitforge.kinematics.ik.leg_targets`), numerically (options as :func:`legs_ik_numeric`)."""
    aim = leg_targets(robot, traj)
    return legs_ik_numeric(robot, aim.root, aim.lankle, aim.lrot, aim.rankle, aim.rrot, times=aim.t, strict=strict,
                           locked=locked, free_yaw=free_yaw)  # fmt: skip


def mujoco_legs(robot: Robot, targets: LegTargets, *, locked: Mapping[str, float] | None,
                free_yaw: bool) -> tuple[np.ndarray, float, int]:  # fmt: skip
    """This module's solver as :func:`~gaitforge.kinematics.leg_angles.solve_legs` takes one
    (:class:`~gaitforge.kinematics.leg_angles.NumericLegSolver`): the closest pose within the ranges,
    its largest error, and the samples left above :data:`FAIL`."""
    result = legs_ik_numeric(robot, targets.root, targets.lankle, targets.lrot, targets.rankle, targets.rrot,
                             times=targets.t, strict=False, locked=locked, free_yaw=free_yaw)  # fmt: skip
    worst = np.maximum(result.position_error, result.rotation_error).max(axis=1)
    return result.angles, result.max_error, int((worst > FAIL).sum())


#: The former names of :mod:`gaitforge.kinematics.leg_angles`' record, choices and test, kept for callers.
WalkAngles = LegAngles
IK_METHODS = METHODS
has_closed_form = closed_form_legs


def walk_angles(robot: Robot, traj, method: str = "auto") -> LegAngles:
    """Leg angles for a Cartesian trajectory: :func:`~gaitforge.kinematics.leg_angles.solve_legs` with
    this module's MuJoCo solver for its ``numeric`` and ``shared`` methods (``auto``: ``shared`` for robots
    with both HipYawPitch joints, else ``analytic`` where the closed form applies, else ``numeric``).

    ``shared`` is for the Nao's shared HipYawPitch motor. The planned
    feet (pitched at toe-off and heel strike while the leg rolls with the
    lateral sway) need the two HipYawPitch joints at different angles,
    up to ±0.05 rad, which one motor cannot give. Both are held at 0 and
    each leg's five other joints place the ankle point exactly and turn the
    sole's normal exactly as planned (pitch and roll); the foot's turn about
    that normal is left free (a few hundredths of a radian,
    :attr:`~gaitforge.kinematics.leg_angles.LegAngles.foot_yaw`).
    """
    return solve_legs(robot, traj, method, numeric=mujoco_legs)
