"""Inverse kinematics of any six-joint leg chain by Newton steps on the FK Jacobian, vectorised.

For legs without the Nao structure (:mod:`gaitforge.kinematics.leg_model`),
and as an independent check of the closed form. All samples iterate at once:
each step builds the geometric Jacobian of every sample,

    J[:, i] = (aᵢ × (p − oᵢ), aᵢ)   (world axis aᵢ, anchor oᵢ, ankle point p),

and solves the damped normal equations (JᵀJ + 1e-12 I) dq = Jᵀ e for the
position error and rotation vector e, the step scaled so no joint moves more
than 0.5 rad.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from gaitforge.errors import GaitParamsError
from gaitforge.kinematics.fk import forward_kinematics
from gaitforge.kinematics.leg_model import LegModel, leg_model
from gaitforge.kinematics.rotations import rotation_vector_between, transposed, wrap_angle
from gaitforge.robot.schema import Robot

#: Newton iteration: stop when position (m) and orientation (rad) errors are below this.
NEWTON_TOL = 1e-13
NEWTON_MAX_ITER = 50


def chain_base(robot: Robot, model: LegModel) -> tuple[np.ndarray, np.ndarray]:
    """Pose of the chain's first parent link in the root frame (other joints at 0)."""
    parent = robot.joint(model.names[0]).parent
    poses = forward_kinematics(robot, {}, np.zeros((1, 3)))
    return poses.position[parent][0], poses.rotation[parent][0]


class LegChain:
    """Leg chains' forward kinematics for Newton, vectorised over the legs, their samples *and* their joints.

    With each joint's cross-product matrices Kᵢ, Kᵢ² (Rodrigues: Rᵢ = I + sin qᵢ·Kᵢ + (1 − cos qᵢ)·Kᵢ²) all six
    rotations of every sample of every leg are built in one pass; the chain's rotations are the running products
    r₀ = base, rᵢ₊₁ = rᵢ·Rᵢ (six batched matrix products) and its anchors the running sums
    oᵢ = base_p + Σ_{k≤i} r_k·originₖ. Some twenty array operations per evaluation for both legs, where a
    joint-by-joint loop pays a dozen per joint and leg: at a step's ~15 samples numpy's per-call cost, not the
    arithmetic, is what an agent's 20 ms cycle pays for.

    The samples of leg ``l`` of ``models`` are rows ``l·n … (l+1)·n − 1`` of every array (n samples a leg).
    """

    def __init__(self, models: Sequence[LegModel]) -> None:
        self.models = tuple(models)
        axes = np.stack([m.axes for m in self.models])  # (L, 6, 3)
        k = np.zeros(axes.shape[:2] + (3, 3))
        x, y, z = axes[..., 0], axes[..., 1], axes[..., 2]
        k[..., 0, 1], k[..., 0, 2], k[..., 1, 0], k[..., 1, 2], k[..., 2, 0], k[..., 2, 1] = -z, y, z, -x, -y, x
        self.k, self.k2 = k[:, None], (k @ k)[:, None]  # (L, 1, 6, 3, 3): one per leg, broadcast over samples
        self.axes = axes
        self.origins = np.stack([m.origins for m in self.models])
        self.ankle_points = np.stack([m.ankle_point for m in self.models])
        self.eye = np.eye(3)

    def fk(self, base_p: np.ndarray, base_r: np.ndarray, q: np.ndarray):
        """Ankle points (L·n, 3), foot rotations (L·n, 3, 3), joint anchors and world axes (L·n, 6, 3) at ``q``
        (L·n, 6) from the chains' base poses ``base_p`` (L·n, 3), ``base_r`` (L·n, 3, 3)."""
        legs = len(self.models)
        q = q.reshape(legs, -1, 6)
        rot = self.eye + np.sin(q)[..., None, None] * self.k + (1.0 - np.cos(q))[..., None, None] * self.k2
        frames = [base_r.reshape(legs, -1, 3, 3)]
        for i in range(6):
            frames.append(frames[-1] @ rot[:, :, i])
        chain = np.stack(frames[:6], axis=2)  # (L, n, 6, 3, 3)
        offsets = np.einsum("lnkij,lkj->lnki", chain, self.origins)
        start = base_p.reshape(legs, -1, 1, 3)
        anchors = np.cumsum(np.concatenate([start, offsets], axis=2), axis=2)[:, :, 1:]
        axes = np.einsum("lnkij,lkj->lnki", chain, self.axes)
        point = anchors[:, :, 5] + np.einsum("lnij,lj->lni", frames[6], self.ankle_points)
        total = q.shape[0] * q.shape[1]
        return (point.reshape(total, 3), frames[6].reshape(total, 3, 3), anchors.reshape(total, 6, 3),
                axes.reshape(total, 6, 3))  # fmt: skip


def initial_guess(model: LegModel, n: int) -> np.ndarray:
    """A crouch: the knee bent 0.6 rad into its range, hip and ankle pitch undoing half each."""
    guess = np.zeros((n, 6))
    low, high = model.ranges[3]
    knee = 0.6 if high >= -low else -0.6
    guess[:, 3] = knee
    knee_axis = model.axes[3]
    for i in (0, 1, 2, 4):
        dot = float(model.axes[i] @ knee_axis)
        if abs(dot) > 0.99:
            guess[:, i] = -0.5 * knee * np.sign(dot)
            if i < 3:
                break
    return guess


def newton_iterate(fk: Callable[[np.ndarray], tuple], ankle: np.ndarray, foot_rot: np.ndarray, q: np.ndarray, *,
                   last_step_below: float | None = None) -> tuple[np.ndarray, np.ndarray | None]:  # fmt: skip
    """The Newton steps of the module docstring from ``q`` (n, 6), ``fk(q)`` giving the ankle point,
    foot rotation, joint anchors and world axes: (q, None) once every sample is within
    :data:`NEWTON_TOL`, else (q, each sample's worst error) after :data:`NEWTON_MAX_ITER` steps.

    ``last_step_below`` (m and rad) ends the iteration one step after every sample's error is below it, without
    evaluating the chain again to check: Newton's error then falls quadratically, e ↦ ≈ C·e² with C ≈ 2 on these
    legs (measured on K1: 3.6e-4 → 2.7e-7 → 1.9e-13), so from 1e-5 the step lands within ~1e-9 — far inside what a
    servo tracks, and below the 1e-4° (1.7e-6 rad) the agents write — for one chain evaluation less per solve."""
    n = ankle.shape[0]
    damping = 1e-12 * np.eye(6)
    for _ in range(NEWTON_MAX_ITER):
        point, rot, anchors, axes = fk(q)
        error = np.empty((n, 6))
        error[:, :3] = ankle - point
        error[:, 3:] = rotation_vector_between(foot_rot, rot)
        worst = np.abs(error).max(axis=1)
        largest = worst.max()
        if largest < NEWTON_TOL:
            return q, None
        final = last_step_below is not None and largest < last_step_below
        jac = np.empty((n, 6, 6))
        lever = point[:, None, :] - anchors  # (n, 6, 3): each joint's anchor to the ankle point
        for row, (i, j) in enumerate(((1, 2), (2, 0), (0, 1))):  # (a × d)_row = a_i d_j − a_j d_i
            jac[:, row, :] = axes[..., i] * lever[..., j] - axes[..., j] * lever[..., i]
        jac[:, 3:, :] = np.swapaxes(axes, 1, 2)
        jt = transposed(jac)
        step = np.linalg.solve(jt @ jac + damping, np.einsum("nij,nj->ni", jt, error)[..., None])[..., 0]
        biggest = np.abs(step).max(axis=1, keepdims=True)
        q = q + step * np.minimum(1.0, 0.5 / np.maximum(biggest, 1e-300))
        if final:
            return q, None
    return q, worst


def newton_leg_ik(
    robot: Robot,
    side: str,
    ankle: np.ndarray,
    foot_rot: np.ndarray,
    root_position: np.ndarray,
    root_rotation: np.ndarray | None = None,
    *,
    times: np.ndarray | None = None,
    initial: np.ndarray | None = None,
) -> np.ndarray:
    """Joint angles (n, 6) of any six-joint leg chain by Newton steps on the FK Jacobian, vectorised.

    From ``initial`` (n, 6) or a crouch, each step solves J dq = e (damped by
    1e-12) for the position error and rotation vector e of every sample at
    once, until both are below :data:`NEWTON_TOL`. For chains without the
    Nao structure, and as a check of the closed form.
    """
    model = leg_model(robot, side)
    ankle = np.atleast_2d(np.asarray(ankle, dtype=float))
    n = ankle.shape[0]
    foot_rot = np.asarray(foot_rot, dtype=float).reshape(n, 3, 3)
    root_position = np.broadcast_to(np.asarray(root_position, dtype=float), (n, 3))
    root_rotation = (
        np.tile(np.eye(3), (n, 1, 1)) if root_rotation is None
        else np.broadcast_to(np.asarray(root_rotation, dtype=float), (n, 3, 3))
    )
    rel_p, rel_r = chain_base(robot, model)
    base_p = root_position + np.einsum("nij,j->ni", root_rotation, rel_p)
    base_r = root_rotation @ rel_r
    q = initial_guess(model, n) if initial is None else np.array(initial, dtype=float)
    chain = LegChain([model])
    q, worst = newton_iterate(lambda q: chain.fk(base_p, base_r, q), ankle, foot_rot, q)
    if worst is not None:
        i = int(np.argmax(worst))
        when = f" at t = {times[i]:.3f} s" if times is not None else f" at sample {i}"
        raise GaitParamsError(
            f"{robot.name}: the {side} leg's IK did not converge{when} (error {worst[i]:.2e}): "
            f"the foot target is probably out of reach"
        )
    return wrap_angle(q)
