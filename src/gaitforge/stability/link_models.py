"""Link models: the planner's state (hip, ankles, foot pitches) → the CoM of every massive link.

Two models turn a walk's Cartesian tracks into link CoMs (thesis 3.28–3.30):

* ``robot.model == "seven-link"`` (the thesis' Nao, ``nao-thesis``):
  :class:`SevenLinkModel` — upper body at the hip centre plus the root link's
  CoM offset (0.14 m up, 3.28), thighs and shanks at the midpoints of hip
  joint–knee and knee–ankle (3.29, 3.30), feet at the foot link's CoM offset
  turned by the foot pitch. For the preset that offset is L_an straight down
  the sole normal: x = x_ankle − L_an sin q, z = z_ankle − L_an cos q with the
  planner's sign (q > 0 toe down, a rotation about +y). The thesis prints
  ``+ L_an sin q``; with its own toe-down-positive q (3.7) the point on the
  sole normal lies behind the ankle, so the sign here is the geometric one
  (the difference is at most L_an·sin(π/20) = 3 mm on a 0.158 kg foot).
  Upper-body mass = total mass − the leg links (thigh, shank, ankle, foot).
* every other model (``nao``, ``nao-simspark``): :class:`MultibodyModel` —
  every link's CoM through forward kinematics of the whole tree, with the
  leg joint angles from inverse kinematics of the hip, ankle and foot-pitch
  tracks, the trunk upright over the hip centre and the other joints (arms,
  head) held at the robot's rest pose (``Robot.rest_pose``: arms hanging down).

Both also give what the rotational ZMP terms need (:class:`LinkFrames`): the
seven-link model planar roll and pitch angles, the multibody model each link's
world rotation.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from gaitforge.errors import GaitforgeError
from gaitforge.kinematics.fk import axis_rotation, centres_of_mass, forward_kinematics
from gaitforge.kinematics.ik import angles_by_name, root_from_hip, trajectory_ik
from gaitforge.plan.state import PlanState
from gaitforge.robot.schema import Robot

#: Fixed angles (rad) of the non-leg joints for multibody robots: arms hanging
#: down beside the body (the Nao's shoulder pitch turns the arm from pointing
#: forward at 0 to pointing down at π/2). Joints a robot lacks are ignored.


@dataclass(frozen=True)
class LinkFrames:
    """Link CoMs (n, L, 3) and, for the rotational terms, what the model knows of their rotation.

    ``rotation`` (n, L, 3, 3) world orientation of each link (multibody), or
    ``angles`` (n, L, 2) planar roll (about x) and pitch (about y) angles (seven-link).
    """

    com: np.ndarray
    rotation: np.ndarray | None = None
    angles: np.ndarray | None = None
    reachable: np.ndarray | None = None


class LinkModel(Protocol):
    """Turns the planner's state (hip, ankles, foot pitches) into link CoMs."""

    robot: Robot
    names: tuple[str, ...]
    masses: np.ndarray
    inertias: np.ndarray  # (L, 3, 3) about the CoM in the link frame

    def frames(
        self, state: PlanState, knees: tuple[np.ndarray, np.ndarray] | None = None, *, rotation: bool = True
    ) -> LinkFrames: ...

    def angular_momentum_rate(self, frames: LinkFrames, first: LinkFrames, second: LinkFrames) -> np.ndarray: ...


def _inertia_matrix(values: tuple[float, ...]) -> np.ndarray:
    ixx, iyy, izz, ixy, ixz, iyz = values
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]], dtype=float)


def _require_mass(robot: Robot) -> None:
    if not robot.total_mass > 0:
        raise GaitforgeError(f"robot {robot.name!r} has no link masses: the ZMP needs them")


def _leg_links(robot: Robot) -> dict[str, tuple[str, str, str, str]]:
    """Per side: thigh, shank, ankle and foot links (around the knee, ankle pitch and ankle roll joints)."""
    out = {}
    for side in ("left", "right"):
        chain = [robot.joint(j) for j in robot.legs[side]]
        out[side] = (chain[3].parent, chain[3].child, chain[4].child, chain[5].child)
    return out


def knee_unchecked(hip: np.ndarray, ankle: np.ndarray, thigh: float, shank: float) -> tuple[np.ndarray, np.ndarray]:
    """Knee points (…, 3) by :func:`gaitforge.plan.knee.knee_positions`' geometry, without raising.

    The same construction (leg plane tilted by φ = atan(Δy/Δz), law of
    cosines at the hip, knee forward of the hip–ankle line) written with
    square roots instead of angles, so it is cheap on large batches; it
    agrees with ``knee_positions`` to rounding (tested). Returns (knee,
    reachable): ``reachable`` marks the rows the leg reaches; the others hold
    the knee of the nearest straight or folded pose. The batch evaluator uses
    it so that one row out of reach does not stop a whole swarm.
    """
    dx = hip[..., 0] - ankle[..., 0]
    dy = hip[..., 1] - ankle[..., 1]
    dz = hip[..., 2] - ankle[..., 2]
    rho = np.sqrt(dy * dy + dz * dz)  # hip above the ankle in the tilted leg plane (z')
    r2 = dx * dx + rho * rho
    r = np.sqrt(r2)
    reachable = (r <= (thigh + shank) * (1 + 1e-9)) & (r >= abs(thigh - shank))
    c = np.clip((r2 + thigh * thigh - shank * shank) / (2 * thigh * r), -1.0, 1.0)  # cos of the hip angle
    s = np.sqrt(1.0 - c * c)
    # swing = (hip–ankle line angle) + (hip angle); sin and cos by the addition formulas
    knee_x = dx + thigh * (s * rho - c * dx) / r
    knee_z = rho - thigh * (c * rho + s * dx) / r
    knee = np.stack(
        [knee_x + ankle[..., 0], knee_z * dy / rho + ankle[..., 1], knee_z * dz / rho + ankle[..., 2]], axis=-1
    )
    return knee, reachable


def _planar_angles(upper: np.ndarray, lower: np.ndarray) -> np.ndarray:
    """Roll (about +x) and pitch (about +y) of a link running from ``upper`` down to ``lower``: (…, 2)."""
    d = lower - upper
    return np.stack([np.arctan2(d[..., 1], -d[..., 2]), np.arctan2(-d[..., 0], -d[..., 2])], axis=-1)


class SevenLinkModel:
    """The thesis' seven-link model (3.28–3.30): upper body, two thighs, two shanks, two feet."""

    names = ("upper_body", "l_thigh", "l_shank", "l_foot", "r_thigh", "r_shank", "r_foot")

    def __init__(self, robot: Robot) -> None:
        _require_mass(robot)
        self.robot = robot
        geometry = robot.leg_geometry()
        self.geometry = geometry
        self.half_width = geometry.hip_width / 2
        legs = _leg_links(robot)
        self.links = {side: (legs[side][0], legs[side][1], legs[side][3]) for side in legs}
        leg_mass = {side: [robot.link(n).mass for n in legs[side]] for side in legs}
        thigh_m = {s: leg_mass[s][0] for s in legs}
        shank_m = {s: leg_mass[s][1] for s in legs}
        foot_m = {s: leg_mass[s][2] + leg_mass[s][3] for s in legs}
        upper = robot.total_mass - sum(sum(v) for v in leg_mass.values())
        self.masses = np.array(
            [upper]
            + [thigh_m["left"], shank_m["left"], foot_m["left"]]
            + [thigh_m["right"], shank_m["right"], foot_m["right"]]
        )
        root = robot.link(robot.root)
        hip = geometry.hip_offset
        self.upper_offset = np.array(root.com) - np.array([hip[0], 0.0, hip[2]])
        self.foot_offset = {s: np.array(robot.link(legs[s][3]).com) for s in legs}
        inertia = [_inertia_matrix(root.inertia)]
        for side in ("left", "right"):
            inertia += [_inertia_matrix(robot.link(n).inertia) for n in self.links[side]]
        self.inertias = np.array(inertia)

    def knees(self, state: PlanState) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Left and right knees (…, 3) and where both legs reach."""
        half = np.array([0.0, self.half_width, 0.0])
        g = self.geometry
        lknee, lok = knee_unchecked(state.hip + half, state.lankle, g.thigh, g.shank)
        rknee, rok = knee_unchecked(state.hip - half, state.rankle, g.thigh, g.shank)
        return lknee, rknee, lok & rok

    def frames(
        self, state: PlanState, knees: tuple[np.ndarray, np.ndarray] | None = None, *, rotation: bool = True
    ) -> LinkFrames:
        half = np.array([0.0, self.half_width, 0.0])
        hip = state.hip
        if knees is None:
            lknee, rknee, reachable = self.knees(state)
        else:
            lknee, rknee = knees
            reachable = np.ones(hip.shape[:-1], dtype=bool)
        com = [hip + self.upper_offset]
        angles = [np.zeros(hip.shape[:-1] + (2,))]
        for hip_joint, knee, ankle, pitch, offset in (
            (hip + half, lknee, state.lankle, state.lfoot_pitch, self.foot_offset["left"]),
            (hip - half, rknee, state.rankle, state.rfoot_pitch, self.foot_offset["right"]),
        ):
            c, s = np.cos(pitch), np.sin(pitch)
            foot = np.stack(  # ankle + R_y(q) · offset
                [
                    ankle[..., 0] + c * offset[0] + s * offset[2],
                    ankle[..., 1] + offset[1],
                    ankle[..., 2] - s * offset[0] + c * offset[2],
                ],
                axis=-1,
            )
            com += [(hip_joint + knee) / 2, (knee + ankle) / 2, foot]
            angles += [
                _planar_angles(hip_joint, knee),
                _planar_angles(knee, ankle),
                np.stack([np.zeros_like(pitch), pitch], axis=-1),
            ]
        return LinkFrames(
            com=np.stack(com, axis=-2), angles=np.stack(angles, axis=-2) if rotation else None, reachable=reachable
        )

    def angular_momentum_rate(self, frames: LinkFrames, first: LinkFrames, second: LinkFrames) -> np.ndarray:
        """Planar L̇ (…, L, 3): I_xx·φ̈ (roll) and I_yy·θ̈ (pitch) of each link."""
        ddot = second.angles
        ldot = np.zeros(ddot.shape[:-1] + (3,))
        ldot[..., 0] = self.inertias[:, 0, 0] * ddot[..., 0]
        ldot[..., 1] = self.inertias[:, 1, 1] * ddot[..., 1]
        return ldot


def multibody_frames(
    robot: Robot,
    angles: Mapping[str, np.ndarray],
    root_position: np.ndarray,
    root_rotation: np.ndarray | None = None,
) -> tuple[list[str], LinkFrames]:
    """CoMs and rotations of every massive link through FK of the whole tree.

    ``angles`` maps joint names to (n,) arrays (missing joints are 0);
    ``root_position`` (n, 3) and ``root_rotation`` (n, 3, 3) place the root link.
    Returns the link names (in the robot's order) and their frames (n, L, …).
    """
    poses = forward_kinematics(robot, dict(angles), root_position, root_rotation)
    coms = centres_of_mass(robot, poses)
    names = [link.name for link in robot.links if link.mass > 0]
    return names, LinkFrames(
        com=np.stack([coms[n] for n in names], axis=-2),
        rotation=np.stack([poses.rotation[n] for n in names], axis=-3),
    )


def rigid_body_momentum_rate(
    rotation: np.ndarray, rotation_dot: np.ndarray, rotation_ddot: np.ndarray, inertias: np.ndarray
) -> np.ndarray:
    """L̇ (…, L, 3) of rigid links from R, Ṙ, R̈ (…, L, 3, 3) and inertias (L, 3, 3) about the CoM.

    ω̂ = Ṙ Rᵀ, (ω̂)˙ = R̈ Rᵀ + Ṙ Ṙᵀ, I_w = R I Rᵀ and L̇ = I_w ω̇ + ω × I_w ω.
    """
    rt = np.swapaxes(rotation, -1, -2)
    w_hat = rotation_dot @ rt
    wdot_hat = rotation_ddot @ rt + rotation_dot @ np.swapaxes(rotation_dot, -1, -2)

    def vee(m: np.ndarray) -> np.ndarray:
        return 0.5 * np.stack(
            [m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]], axis=-1
        )

    omega, omega_dot = vee(w_hat), vee(wdot_hat)
    inertia_world = rotation @ inertias @ rt
    i_omega = np.einsum("...ij,...j->...i", inertia_world, omega)
    return np.einsum("...ij,...j->...i", inertia_world, omega_dot) + np.cross(omega, i_omega)


#: A leg IK: (robot, state) -> joint angles by name, each (n,).
LegIK = Callable[[Robot, PlanState], dict[str, np.ndarray]]


def plan_state_leg_angles(robot: Robot, state: PlanState) -> dict[str, np.ndarray]:
    """The 12 leg angles by the closed-form IK for a planner state: the one path's
    :func:`gaitforge.kinematics.ik.trajectory_ik` (the trunk upright and un-yawed over the hip centre,
    the feet at the planned pitch, no roll, no yaw). Out-of-reach targets raise GaitParamsError."""
    return angles_by_name(robot, trajectory_ik(robot, state))


class MultibodyModel:
    """Every link of the tree: CoMs by FK of the leg angles from IK, trunk upright over the hip centre.

    The trunk does not turn and the non-leg joints hold :attr:`pose`, so every
    link off the legs keeps a fixed offset from the root: those offsets come
    once from :func:`forward_kinematics` of the whole tree, and per sample
    only the two six-joint leg chains are composed (the same product of
    joint transforms; tested against the full-tree FK to rounding). A tree
    with more links below the legs than the chains uses the full-tree FK
    throughout.
    """

    def __init__(self, robot: Robot, leg_ik: LegIK | None = None, pose: Mapping[str, float] | None = None) -> None:
        _require_mass(robot)
        self.robot = robot
        self.geometry = robot.leg_geometry()
        self.leg_ik = leg_ik or plan_state_leg_angles
        joint_names = {j.name for j in robot.joints}
        self.pose = {k: float(v) for k, v in (robot.rest_pose if pose is None else pose).items() if k in joint_names}
        self.names = tuple(link.name for link in robot.links if link.mass > 0)
        self.masses = np.array([robot.link(n).mass for n in self.names])
        self.inertias = np.array([_inertia_matrix(robot.link(n).inertia) for n in self.names])
        self._chains = {side: [robot.joint(n) for n in robot.legs[side]] for side in ("left", "right")}
        below = set()
        for chain in self._chains.values():
            frontier = [chain[0].child]
            while frontier:
                link = frontier.pop()
                below.add(link)
                frontier += [j.child for j in robot.joints if j.parent == link]
        chain_links = {j.child for chain in self._chains.values() for j in chain}
        self.legs_only = below == chain_links and all(c[0].parent == robot.root for c in self._chains.values())
        rest = forward_kinematics(robot, {k: np.array([v]) for k, v in self.pose.items()}, np.zeros((1, 3)))
        self._body = {n: (rest.point(n, robot.link(n).com)[0], rest.rotation[n][0]) for n in self.names
                      if n not in below}

    def frames(
        self, state: PlanState, knees: tuple[np.ndarray, np.ndarray] | None = None, *, rotation: bool = True
    ) -> LinkFrames:
        shape = state.hip.shape[:-1]
        flat = PlanState(*(np.reshape(getattr(state, f), (-1,) + getattr(state, f).shape[len(shape):]) for f in
                           ("hip", "lankle", "rankle", "lfoot_pitch", "rfoot_pitch")))
        n = flat.hip.shape[0]
        legs = self.leg_ik(self.robot, flat)
        root = root_from_hip(self.robot, flat.hip)
        if self.legs_only:
            com, rot = self._leg_chain_frames(legs, root, rotation)
        else:
            angles = {k: np.full(n, v) for k, v in self.pose.items()}
            angles.update(legs)
            _, full = multibody_frames(self.robot, angles, root)
            com, rot = full.com, full.rotation if rotation else None
        return LinkFrames(
            com=com.reshape(shape + com.shape[1:]),
            rotation=None if rot is None else rot.reshape(shape + rot.shape[1:]),
        )

    def _leg_chain_frames(self, legs: dict[str, np.ndarray], root: np.ndarray, rotation: bool):
        """CoMs (n, L, 3) and rotations (n, L, 3, 3) or None: fixed body links plus the composed leg chains."""
        n = root.shape[0]
        com: dict[str, np.ndarray] = {}
        rot: dict[str, np.ndarray] = {}
        for name, (offset, r0) in self._body.items():
            com[name] = root + offset
            rot[name] = np.broadcast_to(r0, (n, 3, 3))
        for chain in self._chains.values():
            position, r = root, None
            for joint in chain:
                origin = np.asarray(joint.origin, dtype=float)
                position = position + (origin if r is None else r @ origin)
                turn = axis_rotation(np.asarray(joint.axis, dtype=float), legs[joint.name])
                r = turn if r is None else r @ turn
                link = self.robot.link(joint.child)
                if link.mass > 0:
                    com[link.name] = position + r @ np.asarray(link.com, dtype=float)
                    rot[link.name] = r
        coms = np.stack([com[name] for name in self.names], axis=1)
        rots = np.stack([rot[name] for name in self.names], axis=1) if rotation else None
        return coms, rots

    def angular_momentum_rate(self, frames: LinkFrames, first: LinkFrames, second: LinkFrames) -> np.ndarray:
        return rigid_body_momentum_rate(frames.rotation, first.rotation, second.rotation, self.inertias)


def link_model(robot: Robot, leg_ik: LegIK | None = None) -> SevenLinkModel | MultibodyModel:
    """The link model the robot description asks for (``robot.model``)."""
    if robot.model == "seven-link":
        return SevenLinkModel(robot)
    return MultibodyModel(robot, leg_ik)
