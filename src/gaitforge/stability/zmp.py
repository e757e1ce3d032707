"""The zero-moment point of a walk from the robot's link masses (thesis 2.6–2.12, 3.28–3.32).

For links i with mass m_i, centre of mass (x_i, y_i, z_i), CoM acceleration
(ẍ_i, ÿ_i, z̈_i) and rate of angular momentum about the CoM L̇_i, the point on
the ground where the moments of gravity and inertia forces have no horizontal
component is::

    F_z   = Σ m_i (z̈_i + g)
    x_zmp = (Σ m_i (z̈_i + g) x_i − Σ m_i ẍ_i z_i − Σ L̇_iy) / F_z
    y_zmp = (Σ m_i (z̈_i + g) y_i − Σ m_i ÿ_i z_i + Σ L̇_ix) / F_z

(:func:`zmp_from_masses`). The thesis drops the L̇ terms (``rotational=False``,
the default here). Its (2.7) writes both rotational terms with a minus sign
and pairs I_x with x; the signs above follow from the moment balance
Σ (r_i − p) × m_i (g − a_i) − Σ L̇_i = 0 about the ZMP p. F_z > 0 is the
no-flight condition (2.12).

Two link models turn a walk's Cartesian tracks into link CoMs:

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
  head) held at a fixed pose (:data:`DEFAULT_POSE`: arms hanging down).

Accelerations
-------------
``accel="spline"`` (default) is exact: the planner's tracks are analytic
(splines and the foot-rotation formulas), so :meth:`GaitPlan.evaluate` gives
exact first and second derivatives of hip, ankles and foot pitches. Link CoMs
are nonlinear functions c(s) of that state s (the knee by the law of
cosines, the multibody CoMs through IK and FK), so c̈ = J s̈ + ṡᵀ H ṡ. This is
computed without forming J and H: along the second-order Taylor path
s(τ) = s + τ ṡ + τ²/2 s̈, which agrees with the true track to second order,
c̈ = d²c(s(τ))/dτ² at τ = 0, exactly. A five-point central difference in τ
with h = :data:`JET_STEP` = 1e-3 s evaluates it to O(h⁴): against an
80-bit reference the knee accelerations of the thesis gait are within
1.2e-8 m/s² (the plain three-point difference at h = 1e-4 is off by up to
8e-7 m/s² where the leg is nearly straight and the knee is a stiff function
of the hip–ankle distance). The path is a polynomial in τ, so spline knots,
where the tracks' third derivative jumps, cost no accuracy — unlike a
central difference in time.

``accel="three-point"`` is the thesis' (3.32): (x₀ − 2x₁ + x₂)/h² on the
samples at dt; the first and last samples take their neighbour's value (as
in 3.32, where the end points use the same three samples).

Rotational terms (``rotational=True``) use the links' inertias about their
CoMs: for the seven-link model planar, I_xx·φ̈ and I_yy·θ̈ with φ, θ the roll
and pitch of each thigh and shank (from its end points) and the foot pitch;
for the multibody model the full rigid-body rate L̇ = I_w ω̇ + ω × I_w ω
with I_w = R I Rᵀ and ω, ω̇ from Ṙ, R̈.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from gaitforge.errors import GaitforgeError
from gaitforge.kinematics.fk import axis_rotation, centres_of_mass, forward_kinematics
from gaitforge.kinematics.ik import angles_by_name, foot_rotation, legs_ik, root_from_hip
from gaitforge.plan.trajectory import CartesianTrajectory
from gaitforge.plan.walk import GaitPlan, PlanState
from gaitforge.robot.schema import Robot

#: Gravity (m/s²). The thesis (3.7.1) states 9.80; 9.81 is the standard value.
G = 9.81
#: Step of the five-point central difference along the Taylor path (s).
JET_STEP = 1e-3
#: Offsets of the five-point stencil, in units of JET_STEP.
JET_OFFSETS = (-2.0, -1.0, 0.0, 1.0, 2.0)
ACCEL_MODES = ("spline", "three-point")

#: Fixed angles (rad) of the non-leg joints for multibody robots: arms hanging
#: down beside the body (the Nao's shoulder pitch turns the arm from pointing
#: forward at 0 to pointing down at π/2). Joints a robot lacks are ignored.
DEFAULT_POSE: Mapping[str, float] = {"LShoulderPitch": math.pi / 2, "RShoulderPitch": math.pi / 2}


# ---------------------------------------------------------------------------------------
# The ZMP core: a pure function of masses, positions and accelerations
# ---------------------------------------------------------------------------------------


def zmp_from_masses(
    masses: np.ndarray,
    positions: np.ndarray,
    accelerations: np.ndarray,
    g: float = G,
    angular_momentum_rate: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """ZMP (..., 2) and vertical force F_z = Σ m (z̈ + g) (..., ) (N) from link CoMs.

    ``masses`` (L,) in kg; ``positions`` and ``accelerations`` (..., L, 3) in m
    and m/s²; ``angular_momentum_rate`` (..., L, 3) or (..., 3), the rate of
    each link's angular momentum about its CoM (N·m), or None to drop the
    rotational terms (the thesis' choice). Where F_z ≤ 0 (flight) the ZMP is NaN.
    """
    m = np.asarray(masses, dtype=float)
    p = np.asarray(positions, dtype=float)
    a = np.asarray(accelerations, dtype=float)
    weight = m * (a[..., 2] + g)  # (..., L)
    fz = weight.sum(axis=-1)
    mx = (weight * p[..., 0]).sum(axis=-1) - (m * a[..., 0] * p[..., 2]).sum(axis=-1)
    my = (weight * p[..., 1]).sum(axis=-1) - (m * a[..., 1] * p[..., 2]).sum(axis=-1)
    if angular_momentum_rate is not None:
        ldot = np.asarray(angular_momentum_rate, dtype=float)
        if ldot.ndim == p.ndim:
            ldot = ldot.sum(axis=-2)
        mx = mx - ldot[..., 1]
        my = my + ldot[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        safe = np.where(fz > 0, fz, np.nan)
        zmp = np.stack([mx / safe, my / safe], axis=-1)
    return zmp, fz


def centre_of_mass(masses: np.ndarray, positions: np.ndarray) -> np.ndarray:
    """Centre of mass (..., 3) of links with ``masses`` (L,) at ``positions`` (..., L, 3)."""
    m = np.asarray(masses, dtype=float)
    return np.einsum("l,...lk->...k", m, np.asarray(positions, dtype=float)) / m.sum()


def three_point_derivatives(values: np.ndarray, t: np.ndarray, axis: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """First and second time derivatives along ``axis`` by three-point differences (3.32).

    Uniform steps give (x₂ − x₀)/2h and (x₀ − 2x₁ + x₂)/h²; uneven ones the
    standard non-uniform three-point formulas. The end samples take their
    neighbour's value (3.32 uses the same three samples at the ends).
    """
    values = np.moveaxis(np.asarray(values, dtype=float), axis, 0)
    t = np.asarray(t, dtype=float)
    if values.shape[0] < 3:
        raise GaitforgeError(f"three-point differences need at least 3 samples, got {values.shape[0]}")
    shape = (-1,) + (1,) * (values.ndim - 1)
    hm = (t[1:-1] - t[:-2]).reshape(shape)
    hp = (t[2:] - t[1:-1]).reshape(shape)
    back = (values[1:-1] - values[:-2]) / hm
    ahead = (values[2:] - values[1:-1]) / hp
    first = (back * hp + ahead * hm) / (hp + hm)
    second = 2 * (ahead - back) / (hp + hm)

    def ends(inner: np.ndarray) -> np.ndarray:
        return np.moveaxis(np.concatenate([inner[:1], inner, inner[-1:]], axis=0), 0, axis)

    return ends(first), ends(second)


def three_point_second_difference(values: np.ndarray, t: np.ndarray, axis: int = 0) -> np.ndarray:
    """The second derivative of :func:`three_point_derivatives` (the thesis' 3.32)."""
    return three_point_derivatives(values, t, axis)[1]


def stencil_derivatives(values: list[np.ndarray], h: float) -> tuple[np.ndarray, np.ndarray]:
    """First and second derivatives at 0 from values at τ = −2h, −h, 0, h, 2h (five-point, O(h⁴))."""
    fm2, fm1, f0, fp1, fp2 = values
    first = (fm2 - 8 * fm1 + 8 * fp1 - fp2) / (12 * h)
    second = (-fm2 + 16 * fm1 - 30 * f0 + 16 * fp1 - fp2) / (12 * h * h)
    return first, second


# ---------------------------------------------------------------------------------------
# Link models
# ---------------------------------------------------------------------------------------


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
    """The 12 leg angles by the closed-form IK (:func:`gaitforge.kinematics.ik.legs_ik`) for a planner state.

    The trunk is upright and un-yawed over the hip centre; the feet have the
    planned pitch, no roll, no yaw. Out-of-reach targets raise GaitParamsError.
    """
    angles = legs_ik(
        robot,
        root_from_hip(robot, state.hip),
        state.lankle,
        foot_rotation(state.lfoot_pitch),
        state.rankle,
        foot_rotation(state.rfoot_pitch),
    )
    return angles_by_name(robot, angles)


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
        self.pose = {k: float(v) for k, v in (DEFAULT_POSE if pose is None else pose).items() if k in joint_names}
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


# ---------------------------------------------------------------------------------------
# ZMP of a plan or of a sampled trajectory
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ZmpResult:
    """ZMP and centre of mass of a walk at sample times ``t``.

    ``zmp`` (n, 2) m; ``com`` (n, 3) m; ``com_acc`` (n, 3) m/s²; ``fz`` (n,) N,
    the vertical ground force Σ m (z̈ + g); ``links`` the link CoMs (n, L, 3).
    """

    t: np.ndarray
    zmp: np.ndarray
    com: np.ndarray
    com_acc: np.ndarray
    fz: np.ndarray
    links: np.ndarray
    names: tuple[str, ...]
    masses: np.ndarray
    accel: str = "spline"
    rotational: bool = False

    @property
    def no_flight(self) -> bool:
        """The no-flight condition (2.12): Σ m (z̈ + g) > 0 at every sample."""
        return bool(np.all(self.fz > 0))


def _jet_state(s0: PlanState, s1: PlanState, s2: PlanState, tau: float | np.ndarray) -> PlanState:
    """The second-order Taylor path s0 + τ s1 + τ²/2 s2 (τ scalar or broadcastable)."""
    fields = ("hip", "lankle", "rankle", "lfoot_pitch", "rfoot_pitch")
    out = {}
    for f in fields:
        a0, a1, a2 = getattr(s0, f), getattr(s1, f), getattr(s2, f)
        tt = tau if np.ndim(tau) == 0 or a0.ndim == np.ndim(tau) else np.expand_dims(tau, -1)
        out[f] = a0 + tt * a1 + 0.5 * tt * tt * a2
    return PlanState(**out)


def _frame_fields(frames: LinkFrames) -> tuple[str, ...]:
    return tuple(f for f in ("com", "rotation", "angles") if getattr(frames, f) is not None)


def jet_derivatives(
    model, s0: PlanState, s1: PlanState, s2: PlanState, *, h: float = JET_STEP, rotation: bool = True
) -> tuple[LinkFrames, LinkFrames, LinkFrames]:
    """Link frames at the state s0 and their exact first and second time derivatives.

    Five-point differences along the Taylor path s0 + τ s1 + τ²/2 s2 (see
    the module notes); ``reachable`` of the result is that of s0.
    """
    frames = [model.frames(_jet_state(s0, s1, s2, k * h), rotation=rotation) for k in JET_OFFSETS]
    first, second = {}, {}
    for name in _frame_fields(frames[2]):
        first[name], second[name] = stencil_derivatives([getattr(f, name) for f in frames], h)
    return frames[2], LinkFrames(**first), LinkFrames(**second)


def sample_derivatives(frames: LinkFrames, t: np.ndarray, axis: int = 0) -> tuple[LinkFrames, LinkFrames]:
    """First and second derivatives of sampled frames along the time ``axis`` (three-point, 3.32)."""
    first, second = {}, {}
    for name in _frame_fields(frames):
        first[name], second[name] = three_point_derivatives(getattr(frames, name), t, axis)
    return LinkFrames(**first), LinkFrames(**second)


def _check_accel(accel: str) -> None:
    if accel not in ACCEL_MODES:
        raise GaitforgeError(f"accel must be one of {', '.join(ACCEL_MODES)}, got {accel!r}")


def zmp_of_frames(model, frames: LinkFrames, first: LinkFrames, second: LinkFrames, *, rotational: bool, g: float = G):
    """ZMP (…, 2) and F_z (…) of link frames with their time derivatives."""
    ldot = model.angular_momentum_rate(frames, first, second) if rotational else None
    return zmp_from_masses(model.masses, frames.com, second.com, g, ldot)


def _result(model, t, frames: LinkFrames, first: LinkFrames, second: LinkFrames, accel, rotational, g) -> ZmpResult:
    zmp, fz = zmp_of_frames(model, frames, first, second, rotational=rotational, g=g)
    total = model.masses.sum()
    return ZmpResult(
        t=t,
        zmp=zmp,
        com=centre_of_mass(model.masses, frames.com),
        com_acc=np.einsum("l,...lk->...k", model.masses, second.com) / total,
        fz=fz,
        links=frames.com,
        names=tuple(model.names),
        masses=model.masses,
        accel=accel,
        rotational=rotational,
    )


def plan_zmp(
    plan: GaitPlan,
    t: np.ndarray | None = None,
    *,
    accel: str = "spline",
    rotational: bool = False,
    g: float = G,
    model=None,
) -> ZmpResult:
    """ZMP and CoM of a planned walk at times ``t`` (default: the plan's samples at dt).

    ``accel="spline"``: exact accelerations (see the module notes);
    ``"three-point"``: the thesis' differences (3.32) on the samples ``t``.
    """
    _check_accel(accel)
    model = model or link_model(plan.robot)
    t = plan.times() if t is None else np.atleast_1d(np.asarray(t, dtype=float))
    if accel == "spline":
        frames, first, second = jet_derivatives(model, *(plan.evaluate(t, nu) for nu in range(3)), rotation=rotational)
    else:
        frames = model.frames(plan.evaluate(t, 0), rotation=rotational)
        first, second = sample_derivatives(frames, t)
    return _result(model, t, frames, first, second, accel, rotational, g)


def trajectory_zmp(
    robot: Robot,
    traj: CartesianTrajectory,
    *,
    rotational: bool = False,
    g: float = G,
    model=None,
) -> ZmpResult:
    """ZMP and CoM of a sampled trajectory (e.g. a ``cartesian.csv``): three-point accelerations.

    The seven-link model takes the file's knees as they are.
    """
    model = model or link_model(robot)
    state = PlanState(traj.hip, traj.lankle, traj.rankle, traj.lfoot_pitch, traj.rfoot_pitch)
    if isinstance(model, SevenLinkModel):
        frames = model.frames(state, knees=(traj.lknee, traj.rknee), rotation=rotational)
    else:
        frames = model.frames(state, rotation=rotational)
    t = np.asarray(traj.t, dtype=float)
    first, second = sample_derivatives(frames, t)
    return _result(model, t, frames, first, second, "three-point", rotational, g)
