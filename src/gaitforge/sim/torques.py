"""The joint torques a planned walk needs (inverse dynamics), against the servos' limits, before simulating.

What is computed
----------------
The robot is taken to follow its plan **exactly**: the joints at the servo
targets the simulator will play (``JointProgram.at``, at the robot's control
interval h), the floating base (the root link) where the planner puts it —
upright, at :func:`~gaitforge.kinematics.ik.root_from_hip` of the planned hip
centre. Velocities and accelerations of every coordinate are central
differences at h (h = the control interval, 10 ms for ``nao``: the servos see
a new target every h, so a velocity jump in the plan shows as Δv/h, as the
servos meet it). MuJoCo's ``mj_inverse`` (constraints off: no contacts, no
equality) gives the generalized forces of that motion, ``qfrc_inverse`` =
M·q̈ + c(q, q̇) − passive (gravity, Coriolis, the rotors' armature and the
joints' damping included).

The six rows of the floating base cannot be supplied by a motor: the ground
must supply them through the feet. They are redistributed to the feet as
sole wrenches F_i (force and moment at the bottom centre of each sole), so
that the base rows of Σ J_iᵀ F_i equal the base rows of ``qfrc_inverse``;
each joint then needs τ = qfrc_inverse − Σ J_iᵀ F_i (its row).

* **Single support** (one foot on the ground in the plan, flat or on its toe
  or heel): the wrench of that foot is unique. This is exactly the inverse
  dynamics of the robot with its stance foot fixed to the ground.
* **Double support**: the split is not determined by rigid-body dynamics.
  The rule here: the load share of each foot follows the plan's own ZMP
  (computed from the same wrench: where the whole wrench would put the
  centre of pressure), projected on the segment between the sole centres —
  w_R = 0 with the ZMP over the left sole centre, 1 over the right, linear
  between, clipped to [0, 1]. The wrenches minimise Σ (|f_i|² + |m_i|²/L²)/w_i
  (L: the foot length) subject to the base rows: a weighted least-norm split.

Not modelled: whether the wrenches are feasible contact forces (CoP inside the
sole, friction cone, no pulling) — that is the ZMP criterion's job
(:mod:`gaitforge.stability`) — and the servo's own dynamics (its PD lag and
damping, ``kv·q̇``, which the real actuator adds on top when it tracks
imperfectly). The two shared Nao HipYawPitch joints are reported
separately, each against its own actuator (the simulated model has one
actuator per joint, tied by an equality).

:func:`planned_torques` returns a :class:`PlannedTorques` with the torques per
actuated joint over the program's start and one gait cycle (the part that
repeats), their peaks, the peak/limit ratios and the joints over their limit.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from gaitforge.robot.schema import SIDES, Robot

METHOD = (
    "mj_inverse on the planned motion (joints at the servo targets, base on the planned trunk, central "
    "differences at the control interval); base wrench moved to the stance sole (single support: exact; "
    "double support: split by the plan's ZMP between the soles)"
)


@dataclass
class PlannedTorques:
    """Torques the plan needs: ``torques`` (n, nu) N·m at times ``t`` (n,), per joint ``names``."""

    t: np.ndarray
    names: tuple[str, ...]
    torques: np.ndarray
    limits: np.ndarray
    weights: np.ndarray  # (n, 2) load share of the left and right foot
    base_residual: float  # largest |base row| left after the redistribution (N or N·m): ~0
    h: float

    @property
    def peak(self) -> dict[str, float]:
        """Largest |τ| per joint (N·m)."""
        return {n: float(v) for n, v in zip(self.names, np.abs(self.torques).max(axis=0))}

    @property
    def ratio(self) -> dict[str, float]:
        """Peak / limit per joint."""
        peaks = np.abs(self.torques).max(axis=0)
        return {n: float(v) for n, v in zip(self.names, peaks / self.limits)}

    @property
    def over_limit(self) -> list[str]:
        """Joints whose planned peak exceeds their servo's torque limit."""
        return [n for n, r in self.ratio.items() if r > 1.0]

    def time_over_limit(self) -> float:
        """Fraction of samples with any joint over its limit."""
        return float((np.abs(self.torques) > self.limits).any(axis=1).mean()) if len(self.t) else 0.0

    def summary(self) -> dict[str, Any]:
        """The figures ``simulate`` writes into ``summary.json``."""
        return {
            "planned_torque_peak": self.peak,
            "planned_torque_ratio": self.ratio,
            "over_limit": self.over_limit,
            "planned_torque_time_over_limit": self.time_over_limit(),
            "planned_torque_window_s": [float(self.t[0]), float(self.t[-1])] if len(self.t) else [],
            "planned_torque_h_s": self.h,
            "planned_torque_method": METHOD,
        }

    def describe(self, joints: Sequence[str] | None = None) -> str:
        """One line: the worst joints' peak/limit, and those over their limit."""
        ratio = self.ratio
        names = list(joints) if joints else list(self.names)
        worst = sorted(names, key=lambda n: -ratio[n])[:4]
        parts = ", ".join(f"{n} {self.peak[n]:.2f}/{self.limits[self.names.index(n)]:.2f} N·m" for n in worst)
        over = self.over_limit
        return f"planned torque peaks {parts}; over the limit: {', '.join(over) if over else 'none'}"


class InverseDynamics:
    """Inverse dynamics of ``robot``'s MuJoCo model, with the base wrench moved to the feet."""

    def __init__(self, robot: Robot, **model_options: Any) -> None:
        import mujoco  # noqa: PLC0415

        from gaitforge.sim.model import load_model, shared_joints  # noqa: PLC0415

        self.mj = mujoco
        self.robot = robot
        m = load_model(robot, **model_options)
        m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
        self.model = m
        self.data = mujoco.MjData(m)
        self.names = tuple(m.actuator(i).name for i in range(m.nu))
        joints = [int(m.actuator_trnid[i, 0]) for i in range(m.nu)]
        self.qpos_index = np.array([m.jnt_qposadr[j] for j in joints])
        self.dof_index = np.array([m.jnt_dofadr[j] for j in joints])
        self.limits = np.array([float(m.actuator_forcerange[i, 1]) for i in range(m.nu)])
        self.act_index = {n: i for i, n in enumerate(self.names)}
        shared = shared_joints(robot)
        self.shared = (self.act_index[shared[0]], self.act_index[shared[1]]) if shared else None
        self.sole = [m.geom(f"{side}_sole").id for side in SIDES]
        self.foot_body = [int(m.geom_bodyid[g]) for g in self.sole]
        self.length = float(robot.foot.length)
        self._jacp = np.zeros((3, m.nv))
        self._jacr = np.zeros((3, m.nv))

    # -- one sample ------------------------------------------------------------------------
    def set_state(self, qpos: np.ndarray, qvel: np.ndarray, qacc: np.ndarray) -> None:
        d = self.data
        d.qpos[:] = qpos
        d.qvel[:] = qvel
        d.qacc[:] = qacc

    def free(self, qpos: np.ndarray, qvel: np.ndarray, qacc: np.ndarray) -> np.ndarray:
        """``qfrc_inverse`` (nv,) of the motion, nothing touching the ground (the base supplied by magic)."""
        self.set_state(qpos, qvel, qacc)
        self.mj.mj_inverse(self.model, self.data)
        return self.data.qfrc_inverse.copy()

    def sole_point(self, foot: int) -> np.ndarray:
        """Bottom centre of a sole in the world (m), after a forward pass."""
        d, m, g = self.data, self.model, self.sole[foot]
        rot = d.geom_xmat[g].reshape(3, 3)
        return d.geom_xpos[g] - rot[:, 2] * m.geom_size[g][2]

    def foot_jacobian(self, foot: int) -> np.ndarray:
        """(6, nv): the sole point's translational rows over its foot body's rotational rows."""
        self.mj.mj_jac(self.model, self.data, self._jacp, self._jacr, self.sole_point(foot), self.foot_body[foot])
        return np.vstack([self._jacp, self._jacr])

    def supported(
        self, qpos: np.ndarray, qvel: np.ndarray, qacc: np.ndarray, feet: tuple[bool, bool] = (True, True)
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """Joint torques (nu,) with the base wrench taken by the feet on the ground (``feet``: left, right).

        Returns (torques per actuator, sole wrenches (2, 6), load shares (2,), base residual)."""
        qfrc = self.free(qpos, qvel, qacc)
        base = qfrc[:6]
        jac = [self.foot_jacobian(k) for k in range(2)]
        weights = np.array([1.0 if feet[0] else 0.0, 1.0 if feet[1] else 0.0])
        if weights.sum() == 0:
            weights[:] = 0.5
        if weights.all():
            weights = self._zmp_shares(jac, base)
        scale = np.array([1, 1, 1, self.length**2, self.length**2, self.length**2])
        blocks = [jac[k][:, :6].T for k in range(2)]  # (6 base rows, 6 wrench components)
        A = np.zeros((6, 6))
        for k in range(2):
            if weights[k] > 0:
                A += weights[k] * (blocks[k] * scale) @ blocks[k].T
        lam = np.linalg.solve(A, base)
        wrenches = np.zeros((2, 6))
        for k in range(2):
            if weights[k] > 0:
                wrenches[k] = weights[k] * scale * (blocks[k].T @ lam)
        total = qfrc - sum(jac[k].T @ wrenches[k] for k in range(2))
        residual = float(np.abs(total[:6]).max())
        return total[self.dof_index], wrenches, weights, residual

    def _zmp_shares(self, jac: list[np.ndarray], base: np.ndarray) -> np.ndarray:
        """Load shares from where the whole base wrench, put on the left sole, has its centre of pressure."""
        block = jac[0][:, :6].T
        wrench = np.linalg.solve(block, base)  # the unique wrench at the left sole point
        f, mom = wrench[:3], wrench[3:]
        left, right = self.sole_point(0), self.sole_point(1)
        if f[2] <= 1e-9:
            return np.array([0.5, 0.5])
        zmp = left[:2] + np.array([-mom[1] / f[2], mom[0] / f[2]])
        axis = right[:2] - left[:2]
        share = float(np.clip((zmp - left[:2]) @ axis / (axis @ axis), 0.0, 1.0))
        return np.array([1.0 - share, share])

    # -- a motion --------------------------------------------------------------------------
    def coordinates(self, root: np.ndarray, joints: np.ndarray, rest: np.ndarray | None = None) -> np.ndarray:
        """qpos rows (n, nq) for root positions (n, 3), upright, and actuator angles (n, nu)."""
        n = len(root)
        qpos = np.zeros((n, self.model.nq))
        qpos[:, 0:3] = root
        qpos[:, 3] = 1.0
        angles = np.array(joints, dtype=float)
        if self.shared:
            angles[:, self.shared[0]] = angles[:, self.shared[1]]
        qpos[:, self.qpos_index] = angles
        return qpos


def _velocity_rows(qpos: np.ndarray, qpos_index: np.ndarray, dof_index: np.ndarray, nv: int) -> np.ndarray:
    """Generalized positions in velocity space (the base upright: its rotation rows are 0)."""
    q = np.zeros((len(qpos), nv))
    q[:, 0:3] = qpos[:, 0:3]
    q[:, dof_index] = qpos[:, qpos_index]
    return q


def planned_torques(robot: Robot, walk: Any, *, h: float | None = None, **model_options: Any) -> PlannedTorques:
    """The torques ``walk`` (a :class:`~gaitforge.sim.program.WalkProgram`) needs, over its start and
    one gait cycle (or the whole program when it does not loop), every ``h`` s (default the
    robot's control interval). See the module docstring for what is and is not modelled."""
    from gaitforge.kinematics.ik import root_from_hip  # noqa: PLC0415

    inv = InverseDynamics(robot, **model_options)
    h = float(h or robot.control_dt)
    program, plan = walk.program, walk.plan
    end = program.loop[1] if program.loop is not None else float(program.t[-1])
    n = int(np.floor(end / h + 1e-9)) + 1
    times = np.arange(-1, n + 1) * h  # one sample beyond each end for the central differences
    angles = np.tile(np.zeros(len(inv.names)), (times.size, 1))
    for name, value in robot.rest_pose.items():
        angles[:, inv.act_index[name]] = value
    columns = [inv.act_index[name] for name in program.names]
    angles[:, columns] = program.at(times)
    hip = plan.evaluate(np.maximum(times, 0.0)).hip
    root = root_from_hip(robot, hip)
    qpos = inv.coordinates(root, angles)
    q = _velocity_rows(qpos, inv.qpos_index, inv.dof_index, inv.model.nv)
    qvel = (q[2:] - q[:-2]) / (2 * h)
    qacc = (q[2:] - 2 * q[1:-1] + q[:-2]) / h**2
    inner = times[1:-1]
    traj = plan.sample(np.maximum(inner, 0.0) + 1e-9)  # the phase a sample on a key time starts
    feet = np.column_stack([traj.lcontact != "S", traj.rcontact != "S"])
    torques = np.zeros((inner.size, len(inv.names)))
    weights = np.zeros((inner.size, 2))
    residual = 0.0
    for i in range(inner.size):
        tau, _, w, res = inv.supported(qpos[i + 1], qvel[i], qacc[i], (bool(feet[i, 0]), bool(feet[i, 1])))
        torques[i] = tau
        weights[i] = w
        residual = max(residual, res)
    return PlannedTorques(inner, inv.names, torques, inv.limits, weights, residual, h)


__all__ = ["METHOD", "InverseDynamics", "PlannedTorques", "planned_torques"]
