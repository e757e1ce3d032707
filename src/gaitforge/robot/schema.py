"""The robot description: one schema read by every stage.

A robot is a kinematic tree of rigid links joined by hinge joints, described at
its zero configuration in the robot frame (x forward, y left, z up; the root
link's frame is the origin). Each joint places its child link's frame at
``origin`` (metres, in the parent link's frame) and turns it about ``axis``
(a unit vector, in the parent frame at q = 0, which the child frame shares at
q = 0). Links carry mass, centre of mass and inertia about the centre of mass
in their own frame.

On top of the tree the description names the two six-joint leg chains (hip to
ankle, in kinematic order), the foot sole, when the robot counts as fallen
(``fall``: :class:`FallRule`, magmaChallenge's rule unless stated), and
per-server joint mappings (names, signs, offsets and PD gains) for the
simulators and RoboCup servers, and the ``rest_pose`` of the joints a walk does not drive (the
arms hang down), held alike by the simulator, the ZMP model and the agents.

``gait_defaults`` are gait values the planner takes instead of its scaling rules (a shipped gait file's
whole parameters where :func:`gaitforge.robot.load.with_default_gait` made it the default). ``fit_foot_pitch``
(MJCF robots: their files state no gait) asks for the default foot pitches to be fitted to the joint ranges
before walking (:func:`gaitforge.kinematics.foot_pitch.fit_foot_pitch`; a description only states it, since
fitting plans a walk).

Every number carries a source in ``sources`` (a free-form mapping from a
dotted field path or topic to its citation), so a reader can check it.

The geometry the planner needs (thigh, shank, hip width, ankle height) is
*derived* from the tree by :meth:`Robot.leg_geometry`, never stored twice, so
the planner, the ZMP model and the simulator cannot disagree.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gaitforge.errors import RobotDescriptionError

Vec3 = tuple[float, float, float]
SIDES = ("left", "right")


@dataclass(frozen=True)
class Link:
    """A rigid body: mass (kg), centre of mass (m, link frame), inertia about the CoM.

    ``inertia`` is ``(ixx, iyy, izz, ixy, ixz, iyz)`` in kg·m², link frame axes.
    ``geom`` optionally describes a collision shape for simulators:
    ``{"type": "box"|"capsule"|"sphere", "size": [...], "pos": [...]}``.
    """

    name: str
    mass: float
    com: Vec3 = (0.0, 0.0, 0.0)
    inertia: tuple[float, float, float, float, float, float] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    geom: Mapping[str, Any] | None = None


@dataclass(frozen=True)
class Joint:
    """A hinge joint from ``parent`` link to ``child`` link.

    ``range`` is (lower, upper) in rad; ``max_speed`` in rad/s; ``max_torque`` in N·m.
    """

    name: str
    parent: str
    child: str
    origin: Vec3
    axis: Vec3
    range: tuple[float, float]
    max_speed: float
    max_torque: float


@dataclass(frozen=True)
class Foot:
    """The sole rectangle, measured from the ankle point (the ankle pitch axis).

    Thesis Fig. 3-5: ``ankle_height`` = L_an (ankle above the sole),
    ``heel`` = L_ab (ankle projection to heel), ``toe`` = L_af (to toe).
    ``width`` is the sole width; ``lateral_offset`` shifts the sole centre
    outward from the ankle (positive = away from the body's midline).
    """

    length: float
    width: float
    heel: float
    toe: float
    ankle_height: float
    lateral_offset: float = 0.0


@dataclass(frozen=True)
class FallRule:
    """When the robot counts as fallen: the magmaChallenge rule.

    Fallen when the torso's up-vector has a z component below ``up`` (0.6:
    tilted more than acos 0.6 ≈ 53° from upright) or the torso is below
    ``height`` × its standing height (0.5: half).
    """

    up: float = 0.6
    height: float = 0.5

    def __post_init__(self) -> None:
        if not -1.0 < self.up < 1.0:
            raise RobotDescriptionError(f"fall.up: must be between -1 and 1 (an up-vector's z), got {self.up}")
        if not 0.0 < self.height < 1.0:
            raise RobotDescriptionError(
                f"fall.height: must be a fraction of the standing height in (0, 1), got {self.height}"
            )

    def reason(self, up_z: float, torso_z: float, standing_z: float) -> str | None:
        """``"tilt"`` or ``"height"`` when the torso (up-vector z ``up_z``, height ``torso_z`` m)
        has fallen from ``standing_z`` m, else None; a tilt is named first."""
        if up_z < self.up:
            return "tilt"
        if torso_z < self.height * standing_z:
            return "height"
        return None


@dataclass(frozen=True)
class ServerJoint:
    """How one robot joint appears to a server: names, sign and offset, PD gains.

    A server angle is ``sign * q + offset`` (rad) for the robot's angle ``q``.
    """

    effector: str
    perceptor: str
    sign: float = 1.0
    offset: float = 0.0
    kp: float | None = None
    kd: float | None = None


@dataclass(frozen=True)
class ServerMap:
    """A robot as one simulator or RoboCup server knows it."""

    server: str
    robot_type: str
    joints: Mapping[str, ServerJoint]
    notes: str = ""


@dataclass(frozen=True)
class LegGeometry:
    """The leg figures the planner uses, derived from the kinematic tree.

    ``hip_width`` is the distance between the two hip points (W_hip);
    ``hip_offset`` the hip point's position below the root frame, as
    (x, |y|, z) of the left hip; ``knee_offset`` and ``ankle_offset`` are the
    sagittal (x) offsets of knee and ankle from the hip point at q = 0 (the
    simulated Nao's are a few millimetres).
    """

    hip_width: float
    thigh: float
    shank: float
    ankle_height: float
    hip_offset: Vec3
    foot: Foot

    @property
    def leg_length(self) -> float:
        """Thigh + shank (m): the longest hip-to-ankle distance."""
        return self.thigh + self.shank

    @property
    def standing_hip_height(self) -> float:
        """Hip height above the ground with straight legs (m)."""
        return self.ankle_height + self.thigh + self.shank


@dataclass(frozen=True, eq=False)
class Robot:
    """A biped robot: kinematic tree, masses, legs, foot sole and server mappings.

    Robots compare (and hash) by identity, so derived data can be cached per robot.
    """

    name: str
    description: str
    root: str
    links: tuple[Link, ...]
    joints: tuple[Joint, ...]
    legs: Mapping[str, tuple[str, ...]]
    foot: Foot
    control_dt: float = 0.02
    gait_defaults: Mapping[str, Any] = field(default_factory=dict)
    servers: Mapping[str, ServerMap] = field(default_factory=dict)
    sources: Mapping[str, str] = field(default_factory=dict)
    model: str = "multibody"
    fall: FallRule = FallRule()
    fit_foot_pitch: bool = False
    rest_pose: Mapping[str, float] = field(default_factory=dict)

    # -- lookups -------------------------------------------------------------------------
    def link(self, name: str) -> Link:
        """The link called ``name``."""
        for link in self.links:
            if link.name == name:
                return link
        raise RobotDescriptionError(f"robot {self.name!r} has no link {name!r}")

    def joint(self, name: str) -> Joint:
        """The joint called ``name``."""
        for joint in self.joints:
            if joint.name == name:
                return joint
        raise RobotDescriptionError(f"robot {self.name!r} has no joint {name!r}")

    @property
    def leg_joint_names(self) -> tuple[str, ...]:
        """The 12 leg joints: left chain then right chain, each hip to ankle."""
        return tuple(self.legs["left"]) + tuple(self.legs["right"])

    @property
    def total_mass(self) -> float:
        """Sum of all link masses (kg)."""
        return float(sum(link.mass for link in self.links))

    # -- zero-configuration geometry -----------------------------------------------------
    def joint_anchor(self, name: str) -> np.ndarray:
        """Position of a joint's axis point in the root frame at q = 0 (m)."""
        position = np.zeros(3)
        joint = self.joint(name)
        # A chain without loops passes each joint at most once; a loop of joints
        # (link A -> B -> A, never reaching the root) would otherwise walk forever.
        for _ in range(len(self.joints)):
            position += np.asarray(joint.origin, dtype=float)
            parent = self.parent_joint(joint.parent)
            if parent is None:
                if joint.parent != self.root:
                    raise RobotDescriptionError(
                        f"robot {self.name!r}: joint {name!r} hangs from link {joint.parent!r}, "
                        f"which is not connected to the root {self.root!r}"
                    )
                return position
            joint = parent
        raise RobotDescriptionError(
            f"robot {self.name!r}: joint {name!r} is on a loop of joints that never reaches the root {self.root!r}"
        )

    def parent_joint(self, link_name: str) -> Joint | None:
        """The joint that carries link ``link_name`` (its child), or None for the root link."""
        for joint in self.joints:
            if joint.child == link_name:
                return joint
        return None

    def leg_geometry(self) -> LegGeometry:
        """Thigh, shank, hip width and ankle height from the left leg chain at q = 0.

        The hip point is the anchor of the hip pitch joint: among the chain's
        first three joints, the one whose axis is closest to ±y (for the Nao
        the third, HipPitch; for Booster's K1, hip pitch → roll → yaw with
        offsets, the first). The knee is the fourth joint, the ankle the fifth
        (ankle pitch). The right leg must mirror the left to 1 mm, or the
        description is rejected.
        """
        left = [self.joint_anchor(n) for n in self.legs["left"]]
        right = [self.joint_anchor(n) for n in self.legs["right"]]
        for a, b, n in zip(left, right, self.legs["left"]):
            if abs(a[0] - b[0]) > 1e-3 or abs(a[1] + b[1]) > 1e-3 or abs(a[2] - b[2]) > 1e-3:
                raise RobotDescriptionError(
                    f"robot {self.name!r}: right leg does not mirror the left at joint {n!r} "
                    f"(left {np.round(a, 4).tolist()}, right {np.round(b, 4).tolist()})"
                )
        pitch = max(range(3), key=lambda i: (abs(self.joint(self.legs["left"][i]).axis[1]), i))
        hip, knee, ankle = left[pitch], left[3], left[4]
        return LegGeometry(
            hip_width=float(left[pitch][1] - right[pitch][1]),
            thigh=float(np.linalg.norm(knee - hip)),
            shank=float(np.linalg.norm(ankle - knee)),
            ankle_height=self.foot.ankle_height,
            hip_offset=(float(hip[0]), float(hip[1]), float(hip[2])),
            foot=self.foot,
        )


# ---------------------------------------------------------------------------------------
# Parsing and validation
# ---------------------------------------------------------------------------------------


def _need(data: Mapping[str, Any], key: str, where: str) -> Any:
    if not isinstance(data, Mapping):
        raise RobotDescriptionError(f"{where}: expected an object, got {type(data).__name__}")
    if key not in data:
        raise RobotDescriptionError(f"{where}: missing field {key!r}")
    return data[key]


def _number(value: Any, where: str, *, positive: bool = False, nonneg: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise RobotDescriptionError(f"{where}: expected a number, got {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise RobotDescriptionError(f"{where}: must be finite, got {value!r}")
    if positive and number <= 0:
        raise RobotDescriptionError(f"{where}: must be positive, got {value!r}")
    if nonneg and number < 0:
        raise RobotDescriptionError(f"{where}: must not be negative, got {value!r}")
    return number


def _flag(value: Any, where: str) -> bool:
    if not isinstance(value, bool):
        raise RobotDescriptionError(f"{where}: expected true or false, got {value!r}")
    return value


def _vector(value: Any, n: int, where: str) -> tuple[float, ...]:
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise RobotDescriptionError(f"{where}: expected a list of {n} numbers, got {value!r}")
    return tuple(_number(v, f"{where}[{i}]") for i, v in enumerate(value))


def _parse_link(data: Mapping[str, Any], where: str) -> Link:
    name = str(_need(data, "name", where))
    where = f"{where} ({name})"
    inertia = _vector(data.get("inertia", [0.0] * 6), 6, f"{where}.inertia")
    if any(i < 0 for i in inertia[:3]):
        raise RobotDescriptionError(f"{where}.inertia: principal terms must not be negative, got {list(inertia)}")
    return Link(
        name=name,
        mass=_number(_need(data, "mass", where), f"{where}.mass", nonneg=True),
        com=_vector(data.get("com", [0.0, 0.0, 0.0]), 3, f"{where}.com"),  # type: ignore[arg-type]
        inertia=inertia,  # type: ignore[arg-type]
        geom=data.get("geom"),
    )


def _parse_joint(data: Mapping[str, Any], where: str) -> Joint:
    name = str(_need(data, "name", where))
    where = f"{where} ({name})"
    axis = np.asarray(_vector(_need(data, "axis", where), 3, f"{where}.axis"))
    norm = float(np.linalg.norm(axis))
    if norm < 1e-9:
        raise RobotDescriptionError(f"{where}.axis: must not be zero, got {axis.tolist()}")
    low, high = _vector(_need(data, "range", where), 2, f"{where}.range")
    if low >= high:
        raise RobotDescriptionError(f"{where}.range: lower {low} must be below upper {high}")
    return Joint(
        name=name,
        parent=str(_need(data, "parent", where)),
        child=str(_need(data, "child", where)),
        origin=_vector(_need(data, "origin", where), 3, f"{where}.origin"),  # type: ignore[arg-type]
        axis=tuple(float(a) for a in axis / norm),  # type: ignore[arg-type]
        range=(low, high),
        max_speed=_number(_need(data, "max_speed", where), f"{where}.max_speed", positive=True),
        max_torque=_number(_need(data, "max_torque", where), f"{where}.max_torque", positive=True),
    )


def _parse_foot(data: Mapping[str, Any], where: str) -> Foot:
    foot = Foot(
        length=_number(_need(data, "length", where), f"{where}.length", positive=True),
        width=_number(_need(data, "width", where), f"{where}.width", positive=True),
        heel=_number(_need(data, "heel", where), f"{where}.heel", nonneg=True),
        toe=_number(_need(data, "toe", where), f"{where}.toe", nonneg=True),
        ankle_height=_number(_need(data, "ankle_height", where), f"{where}.ankle_height", positive=True),
        lateral_offset=_number(data.get("lateral_offset", 0.0), f"{where}.lateral_offset"),
    )
    if abs(foot.heel + foot.toe - foot.length) > 1e-6:
        raise RobotDescriptionError(
            f"{where}: heel {foot.heel} + toe {foot.toe} must equal length {foot.length}"
        )
    return foot


def _parse_fall(data: Mapping[str, Any], where: str) -> FallRule:
    if not isinstance(data, Mapping):
        raise RobotDescriptionError(f"{where}: expected an object, got {type(data).__name__}")
    unknown = sorted(set(data) - {"up", "height"})
    if unknown:
        raise RobotDescriptionError(f"{where}: unknown field {unknown[0]!r} (expected 'up' and 'height')")
    default = FallRule()
    up = _number(data.get("up", default.up), f"{where}.up")
    height = _number(data.get("height", default.height), f"{where}.height")
    try:
        return FallRule(up=up, height=height)
    except RobotDescriptionError as exc:
        raise RobotDescriptionError(f"{where.rsplit('.', 1)[0]}.{exc}") from None


def _parse_rest_pose(data: Any, joints: tuple[Joint, ...], legs: Mapping[str, tuple[str, ...]], where: str) -> dict:
    """``{joint: angle}`` of the joints a walk does not drive: robot joints outside the legs, in range."""
    if not isinstance(data, Mapping):
        raise RobotDescriptionError(f"{where}: expected an object of joint angles, got {type(data).__name__}")
    by_name = {j.name: j for j in joints}
    leg_joints = {n for chain in legs.values() for n in chain}
    pose: dict[str, float] = {}
    for name, value in data.items():
        if name not in by_name or name in leg_joints:
            raise RobotDescriptionError(f"{where}: {name!r} is not a joint outside the legs")
        angle = _number(value, f"{where}.{name}")
        low, high = by_name[name].range
        if not low <= angle <= high:
            raise RobotDescriptionError(f"{where}.{name}: {angle} rad is outside the joint's range [{low}, {high}]")
        pose[str(name)] = angle
    return pose


def _parse_servers(data: Mapping[str, Any], joint_names: set[str], where: str) -> dict[str, ServerMap]:
    servers: dict[str, ServerMap] = {}
    for server, spec in data.items():
        here = f"{where}.{server}"
        joints: dict[str, ServerJoint] = {}
        for jname, jspec in _need(spec, "joints", here).items():
            if jname not in joint_names:
                raise RobotDescriptionError(f"{here}.joints: unknown joint {jname!r}")
            jhere = f"{here}.joints.{jname}"
            joints[jname] = ServerJoint(
                effector=str(_need(jspec, "effector", jhere)),
                perceptor=str(_need(jspec, "perceptor", jhere)),
                sign=_number(jspec.get("sign", 1.0), f"{jhere}.sign"),
                offset=_number(jspec.get("offset", 0.0), f"{jhere}.offset"),
                kp=None if jspec.get("kp") is None else _number(jspec["kp"], f"{jhere}.kp", nonneg=True),
                kd=None if jspec.get("kd") is None else _number(jspec["kd"], f"{jhere}.kd", nonneg=True),
            )
        servers[server] = ServerMap(
            server=server,
            robot_type=str(spec.get("robot_type", "")),
            joints=joints,
            notes=str(spec.get("notes", "")),
        )
    return servers


def robot_from_dict(data: Mapping[str, Any], where: str = "robot") -> Robot:
    """Build and validate a :class:`Robot` from its JSON form.

    Raises :class:`RobotDescriptionError` naming the field and value at fault.
    """
    version = _need(data, "schema_version", where)
    if version != 1:
        raise RobotDescriptionError(f"{where}.schema_version: unsupported version {version!r} (expected 1)")
    name = str(_need(data, "name", where))
    links = tuple(_parse_link(d, f"{where}.links[{i}]") for i, d in enumerate(_need(data, "links", where)))
    joints = tuple(_parse_joint(d, f"{where}.joints[{i}]") for i, d in enumerate(_need(data, "joints", where)))
    link_names = [link.name for link in links]
    joint_names = [joint.name for joint in joints]
    for kind, names in (("link", link_names), ("joint", joint_names)):
        dupes = sorted({n for n in names if names.count(n) > 1})
        if dupes:
            raise RobotDescriptionError(f"{where}: duplicate {kind} names {dupes}")
    root = str(_need(data, "root", where))
    if root not in link_names:
        raise RobotDescriptionError(f"{where}.root: no link called {root!r}")
    children: set[str] = set()
    for joint in joints:
        for end in (joint.parent, joint.child):
            if end not in link_names:
                raise RobotDescriptionError(f"{where}: joint {joint.name!r} refers to unknown link {end!r}")
        if joint.child in children or joint.child == root:
            raise RobotDescriptionError(f"{where}: link {joint.child!r} has more than one parent joint")
        children.add(joint.child)
    legs_data = _need(data, "legs", where)
    legs: dict[str, tuple[str, ...]] = {}
    for side in SIDES:
        chain = tuple(str(n) for n in _need(legs_data, side, f"{where}.legs"))
        if len(chain) != 6:
            raise RobotDescriptionError(f"{where}.legs.{side}: expected 6 joints, got {len(chain)}")
        for n in chain:
            if n not in joint_names:
                raise RobotDescriptionError(f"{where}.legs.{side}: unknown joint {n!r}")
        legs[side] = chain
    robot = Robot(
        name=name,
        description=str(data.get("description", "")),
        root=root,
        links=links,
        joints=joints,
        legs=legs,
        foot=_parse_foot(_need(data, "foot", where), f"{where}.foot"),
        control_dt=_number(data.get("control_dt", 0.02), f"{where}.control_dt", positive=True),
        gait_defaults={k: _number(v, f"{where}.gait_defaults.{k}") for k, v in data.get("gait_defaults", {}).items()},
        servers=_parse_servers(data.get("servers", {}), set(joint_names), f"{where}.servers"),
        sources={str(k): str(v) for k, v in data.get("sources", {}).items()},
        model=str(data.get("model", "multibody")),
        fall=_parse_fall(data.get("fall", {}), f"{where}.fall"),
        fit_foot_pitch=_flag(data.get("fit_foot_pitch", False), f"{where}.fit_foot_pitch"),
        rest_pose=_parse_rest_pose(data.get("rest_pose", {}), joints, legs, f"{where}.rest_pose"),
    )
    if robot.total_mass <= 0:
        raise RobotDescriptionError(f"{where}: robot has no mass (all link masses are 0)")
    geometry = robot.leg_geometry()
    for label, value in (("thigh", geometry.thigh), ("shank", geometry.shank), ("hip width", geometry.hip_width)):
        if value <= 1e-4:
            raise RobotDescriptionError(f"{where}: derived {label} must be positive, got {value:.6g} m")
    return robot
