"""A MuJoCo model (MJCF) generated from a robot description: one source of numbers.

:func:`build_mjcf` writes the robot description as MJCF, :func:`load_model`
compiles it. Every mass, centre of mass, inertia, joint axis, offset and range
comes from the :class:`~gaitforge.robot.schema.Robot`, the same numbers the
planner, the kinematics and the ZMP model read, so the simulated robot and
the planned one cannot disagree (``tests/sim/test_model.py`` checks every
link's centre of mass against :func:`gaitforge.kinematics.centres_of_mass`).

What the model holds
--------------------
* One body per link, named as the link, its frame at the joint anchor and
  aligned with the root frame at q = 0 (the schema's convention, so no body
  rotations are needed). The root has a free joint (``root``); every other
  joint is a hinge with the description's axis and range.
* ``inertial``: the link's mass, centre of mass and full inertia. MuJoCo
  rejects moving bodies without mass or with a singular inertia, so a
  massless link (the thesis Nao's pelvis and hip links: the joints stacked at
  one point) gets :data:`MASS_FLOOR` = 1e-9 kg at its frame origin, and any
  inertia whose smallest principal value is below :data:`INERTIA_FLOOR`
  (point masses, rods) is raised by the difference on the diagonal. The
  floors add at most 1e-8 kg to a robot (compiler ``balanceinertia`` fixes
  triangle-inequality round-off in published inertias).
* Collision geoms from each link's ``geom`` (``box``/``capsule``/``sphere``/
  ``cylinder``/``ellipsoid``, with ``size`` and ``pos`` or ``fromto``, optional
  ``quat``; a ``{"type": "group", "geoms": [...]}`` holds several). The two
  foot links (children of the legs' last joints) instead get one box built
  from ``robot.foot`` exactly, so the sole the planner assumes is the sole
  that touches the ground: heel/toe/width/lateral offset around the ankle
  point, its bottom ``ankle_height`` below it; the thickness is the link geom's
  box height where there is one, else 0.02 m, at most ``ankle_height``.
  Robot geoms collide with the floor only (no self-collision: the shapes are
  rough, and a straight walk keeps the legs apart). A link shape that would
  already touch the floor when the robot stands at q = 0 (the thesis Nao's
  shank capsules end 2 mm below the sole) cannot be a contact shape: it stays
  in the model for the picture, with collisions off (:func:`grounded_geoms`
  lists them).
* Joint dynamics (documented defaults, see :func:`servo_gains`): a position
  servo per joint with ``kp = max_torque / SATURATION_ERROR`` (it saturates at
  0.05 rad ≈ 3° of error), force range ±max_torque, ``kv = 2·kp/OMEGA``; an
  armature (reflected rotor inertia) of ``kp / OMEGA²`` with OMEGA = 100 rad/s,
  which bounds each servo's own bandwidth so the 2 ms step stays stable, and
  a passive damping of :data:`JOINT_DAMPING`. For the Nao (3.35 N·m) this
  gives kp 67 N·m/rad and 0.0067 kg·m², close to its motors' reflected rotor
  inertia (≈ 8e-8 kg·m² × gear ratio² ≈ 200²); for Booster's K1 (30–40 N·m)
  0.06–0.08 kg·m², next to the 0.03–0.1 of its own MJCF. A robot's
  ``servers["mujoco"]`` joint entries (``kp``, ``kd``) override kp and kv.
* The two Nao HipYawPitch joints, one motor on the real robot, are tied
  by ``<equality><joint joint1="RHipYawPitch" joint2="LHipYawPitch"
  polycoef="0 1 0 0 0"/>`` when both names are present.
* A floor plane (sliding friction 1.0 by default), an IMU site ``imu`` at the
  root origin with ``imu_gyro``, ``imu_acc``, ``imu_quat``, ``imu_pos``,
  ``imu_vel`` sensors; per foot a touch sensor over the sole
  (``left_touch``/``right_touch``) and force/torque sensors at the ankle roll
  joint (``left_force``, ``left_torque``, …); a camera ``track`` that follows
  the robot's centre of mass from the side; timestep 0.002 s, the
  ``implicitfast`` integrator (the servos' damping is integrated implicitly).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any
from xml.sax.saxutils import quoteattr

import numpy as np

from gaitforge.errors import RobotDescriptionError
from gaitforge.kinematics.fk import joint_order
from gaitforge.robot.schema import SIDES, Robot

TIMESTEP = 0.002
MASS_FLOOR = 1e-9  # kg, for massless links
INERTIA_FLOOR = 1e-10  # kg·m², smallest principal inertia MuJoCo gets
SATURATION_ERROR = 0.05  # rad: the servo's torque saturates at this position error
OMEGA = 100.0  # rad/s: servo bandwidth against its armature
JOINT_DAMPING = 0.01  # N·m·s/rad, passive (gear friction)
DEFAULT_SOLE_THICKNESS = 0.02  # m
FLOOR_FRICTION = 1.0
PRIMITIVES = ("box", "capsule", "sphere", "cylinder", "ellipsoid")
SHARED_JOINTS = ("LHipYawPitch", "RHipYawPitch")


@dataclass(frozen=True)
class ServoGains:
    """Per-joint servo parameters (N·m/rad, N·m·s/rad, kg·m², N·m)."""

    kp: float
    kv: float
    armature: float
    max_torque: float


def servo_gains(
    robot: Robot,
    kp: float | Mapping[str, float] | None = None,
    kv: float | Mapping[str, float] | None = None,
) -> dict[str, ServoGains]:
    """The servo parameters of every joint: explicit ``kp``/``kv`` (a number or per joint),
    else the robot's ``servers["mujoco"]`` gains, else the documented defaults."""
    server = robot.servers.get("mujoco")
    out = {}
    for joint in robot.joints:
        default_kp = joint.max_torque / SATURATION_ERROR
        spec = server.joints.get(joint.name) if server else None
        this_kp = _pick(kp, joint.name, spec.kp if spec and spec.kp is not None else default_kp)
        this_kv = _pick(kv, joint.name, spec.kd if spec and spec.kd is not None else 2.0 * this_kp / OMEGA)
        out[joint.name] = ServoGains(
            kp=float(this_kp), kv=float(this_kv), armature=float(default_kp / OMEGA**2), max_torque=joint.max_torque
        )
    return out


def _pick(value: float | Mapping[str, float] | None, name: str, default: float) -> float:
    if value is None:
        return default
    if isinstance(value, Mapping):
        return float(value.get(name, default))
    return float(value)


def shared_joints(robot: Robot) -> tuple[str, str] | None:
    """(follower, leader) for the Nao's shared HipYawPitch motor, or None."""
    names = {j.name for j in robot.joints}
    if all(n in names for n in SHARED_JOINTS):
        return ("RHipYawPitch", "LHipYawPitch")
    return None


def foot_links(robot: Robot) -> dict[str, str]:
    """{side: foot link name}: the child links of the legs' last joints."""
    return {side: robot.joint(robot.legs[side][-1]).child for side in SIDES}


def sole_box(robot: Robot, side: str) -> tuple[np.ndarray, np.ndarray]:
    """The sole box of one foot: (centre in the foot link frame, half sizes), from ``robot.foot``."""
    foot = robot.foot
    chain = robot.legs[side]
    ankle = robot.joint_anchor(chain[4])
    frame = robot.joint_anchor(chain[5])
    thickness = DEFAULT_SOLE_THICKNESS
    for geom in _geoms(robot.link(robot.joint(chain[5]).child).geom):
        if geom.get("type") == "box" and "size" in geom:
            thickness = 2.0 * float(geom["size"][2])
            break
    thickness = min(thickness, foot.ankle_height)
    sign = 1.0 if side == "left" else -1.0
    centre = (ankle - frame) + np.array(
        [(foot.toe - foot.heel) / 2.0, sign * foot.lateral_offset, -foot.ankle_height + thickness / 2.0]
    )
    return centre, np.array([foot.length / 2.0, foot.width / 2.0, thickness / 2.0])


def standing_height(robot: Robot) -> float:
    """Root height (m) that puts the soles on the ground at q = 0."""
    centre, half = sole_box(robot, "left")
    frame = robot.joint_anchor(robot.legs["left"][5])
    return float(-(frame[2] + centre[2] - half[2]))


def _geoms(spec: Any) -> list[Mapping[str, Any]]:
    if spec is None:
        return []
    if isinstance(spec, Mapping):
        if spec.get("type") == "group":
            return [g for g in spec.get("geoms", []) if isinstance(g, Mapping)]
        return [spec]
    if isinstance(spec, (list, tuple)):
        return [g for g in spec if isinstance(g, Mapping)]
    return []


def _rotation(quat: Iterable[float]) -> np.ndarray:
    w, x, y, z = np.asarray(list(quat), dtype=float) / np.linalg.norm(list(quat))
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def geom_lowest_z(geom: Mapping[str, Any]) -> float:
    """The lowest z of a primitive geom in its link frame at q = 0 (m; ellipsoids by their largest radius)."""
    kind = geom.get("type")
    size = [float(v) for v in geom.get("size", [0.0])]
    if "fromto" in geom:
        ends = np.asarray(geom["fromto"], dtype=float).reshape(2, 3)
        return float(ends[:, 2].min() - size[0])
    pos = np.asarray(geom.get("pos", (0.0, 0.0, 0.0)), dtype=float)
    rot = _rotation(geom["quat"]) if "quat" in geom else np.eye(3)
    if kind == "box":
        corners = np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)]) * size[:3]
        return float((pos + corners @ rot.T)[:, 2].min())
    if kind in ("capsule", "cylinder"):
        half = size[1] if len(size) > 1 else 0.0
        ends = pos + np.outer([-half, half], rot[:, 2])
        return float(ends[:, 2].min() - size[0])
    return float(pos[2] - max(size))


def grounded_geoms(robot: Robot) -> list[str]:
    """Names of non-foot link geoms that reach the floor (to 1 mm) when the robot stands at q = 0."""
    feet = set(foot_links(robot).values())
    height = standing_height(robot)
    out = []
    for link in robot.links:
        if link.name in feet:
            continue
        origin = height
        if link.name != robot.root:  # the root's frame is the robot frame; a link's is its joint's anchor
            origin += robot.joint_anchor(robot.parent_joint(link.name).name)[2]
        for i, geom in enumerate(_geoms(link.geom)):
            if geom.get("type") in PRIMITIVES and origin + geom_lowest_z(geom) < 1e-3:
                out.append(f"{link.name}_geom{i}")
    return out


def _num(values: Iterable[float]) -> str:
    return " ".join(f"{float(v):.12g}" for v in values)


def _inertial(robot: Robot, name: str) -> str:
    link = robot.link(name)
    mass = link.mass if link.mass > 0 else MASS_FLOOR
    ixx, iyy, izz, ixy, ixz, iyz = link.inertia
    tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]], dtype=float)
    smallest = float(np.linalg.eigvalsh(tensor).min())
    if smallest < INERTIA_FLOOR:
        tensor = tensor + (INERTIA_FLOOR - smallest) * np.eye(3)
    full = (tensor[0, 0], tensor[1, 1], tensor[2, 2], tensor[0, 1], tensor[0, 2], tensor[1, 2])
    return f'<inertial pos="{_num(link.com)}" mass="{mass:.12g}" fullinertia="{_num(full)}"/>'


def _geom_xml(name: str, geom: Mapping[str, Any], where: str, collide: bool = True) -> str:
    kind = str(geom.get("type", ""))
    if kind not in PRIMITIVES:
        raise RobotDescriptionError(f"{where}: geom type must be one of {', '.join(PRIMITIVES)}, got {kind!r}")
    attrs = [f'name={quoteattr(name)}', f'type="{kind}"', f'size="{_num(geom["size"])}"']
    if "fromto" in geom:
        attrs.append(f'fromto="{_num(geom["fromto"])}"')
    else:
        attrs.append(f'pos="{_num(geom.get("pos", (0, 0, 0)))}"')
        if "quat" in geom:
            attrs.append(f'quat="{_num(geom["quat"])}"')
    if not collide:
        attrs.append('conaffinity="0" rgba="0.85 0.6 0.6 1"')
    return f'<geom {" ".join(attrs)} class="robot"/>'


def build_mjcf(
    robot: Robot,
    *,
    kp: float | Mapping[str, float] | None = None,
    kv: float | Mapping[str, float] | None = None,
    friction: float = FLOOR_FRICTION,
    timestep: float = TIMESTEP,
    mass_scale: float = 1.0,
) -> str:
    """The MJCF text of ``robot`` standing on a floor (see the module docstring).

    ``kp``/``kv`` override the servo gains (one number, or per joint name);
    ``friction`` is the sliding friction of floor–robot contacts (MuJoCo takes
    the larger of the two geoms', and robot geoms have 0.1); ``mass_scale``
    scales every mass and inertia (robustness runs).
    """
    gains = servo_gains(robot, kp, kv)
    height = standing_height(robot)
    top = max(0.3, height * 1.6)
    root_lines = _body_lines(robot, gains, mass_scale)
    actuators = _actuator_lines(robot, gains)
    equality = _equality_xml(robot)
    sensors = _sensor_lines()
    cam_pos = (0.0, -2.6 * height - 0.5, 0.25 * height)
    # the template's three longest tags, built apart so that the source stays within the line length
    robot_default = (
        '<default class="robot"><geom contype="0" conaffinity="1" condim="3" friction="0.1 0.005 0.0001" '
        'rgba="0.85 0.85 0.9 1"/></default>'
    )
    grid_texture = (
        '<texture name="grid" type="2d" builtin="checker" rgb1="0.25 0.35 0.25" rgb2="0.3 0.42 0.3" '
        'width="512" height="512"/>'
    )
    floor = (
        '<geom name="floor" type="plane" size="0 0 0.05" material="grid" contype="1" conaffinity="0" condim="3" '
        f'friction="{friction:.9g} 0.005 0.0001"/>'
    )
    xml = f"""<mujoco model={quoteattr("gaitforge " + robot.name)}>
  <!-- generated by gaitforge.sim.model.build_mjcf from the robot description {robot.name!r} -->
  <compiler angle="radian" autolimits="true" balanceinertia="true"/>
  <option timestep="{timestep:.9g}" integrator="implicitfast"/>
  <visual><global offwidth="1280" offheight="720"/><quality shadowsize="2048"/></visual>
  <default>
    <joint damping="{JOINT_DAMPING}"/>
    {robot_default}
  </default>
  <asset>
    {grid_texture}
    <material name="grid" texture="grid" texrepeat="8 8" texuniform="true"/>
  </asset>
  <worldbody>
    <light name="sun" directional="true" pos="0 0 3" dir="-0.3 0.3 -1" diffuse="0.8 0.8 0.8"/>
    {floor}
    <body name={quoteattr(robot.root)} pos="0 0 {height:.12g}">
      <freejoint name="root"/>
      <site name="imu" pos="0 0 0" size="0.01" group="4"/>
      <camera name="track" mode="trackcom" pos="{_num(cam_pos)}" xyaxes="1 0 0 0 0.25 1"/>
      {chr(10).join("      " + line for line in root_lines).lstrip()}
    </body>
  </worldbody>
  {equality}
  <actuator>
    {chr(10).join("    " + a for a in actuators).lstrip()}
  </actuator>
  <sensor>
    {chr(10).join("    " + s for s in sensors).lstrip()}
  </sensor>
  <statistic center="0 0 {top / 2:.6g}" extent="{top:.6g}"/>
</mujoco>
"""
    return xml


def _body_lines(robot: Robot, gains: Mapping[str, ServoGains], mass_scale: float) -> list[str]:
    """The root body's contents, its child bodies nested: per link its inertial, then its geoms (a foot: the
    sole box and its sites), then one ``<body>`` with a hinge per child joint."""
    foot_side = {link: side for side, link in foot_links(robot).items()}
    children: dict[str, list] = {}
    for joint in joint_order(robot):
        children.setdefault(joint.parent, []).append(joint)
    scale_robot = robot if mass_scale == 1.0 else _scaled(robot, mass_scale)
    grounded = set(grounded_geoms(robot))

    def body(link_name: str) -> list[str]:
        lines = [_inertial(scale_robot, link_name)]
        side = foot_side.get(link_name)
        if side is not None:
            lines.extend(_sole_lines(robot, side))
        else:
            for i, geom in enumerate(_geoms(robot.link(link_name).geom)):
                gname = f"{link_name}_geom{i}"
                lines.append(_geom_xml(gname, geom, f"link {link_name!r}", gname not in grounded))
        for joint in children.get(link_name, []):
            g = gains[joint.name]
            lines.append(f'<body name={quoteattr(joint.child)} pos="{_num(joint.origin)}">')
            lines.append(
                f'  <joint name={quoteattr(joint.name)} type="hinge" axis="{_num(joint.axis)}" '
                f'range="{_num(joint.range)}" armature="{g.armature:.6g}"/>'
            )
            lines.extend("  " + line for line in body(joint.child))
            lines.append("</body>")
        return lines

    return body(robot.root)


def _sole_lines(robot: Robot, side: str) -> list[str]:
    """A foot's sole box (:func:`sole_box`), the touch sensor's site over it and the ankle's force site."""
    centre, half = sole_box(robot, side)
    touch = half + np.array([0.002, 0.002, 0.004])
    return [
        f'<geom name="{side}_sole" type="box" size="{_num(half)}" pos="{_num(centre)}" class="robot"/>',
        f'<site name="{side}_sole" type="box" size="{_num(touch)}" pos="{_num(centre)}" group="4"/>',
        f'<site name="{side}_ankle" pos="0 0 0" size="0.005" group="4"/>',
    ]


def _actuator_lines(robot: Robot, gains: Mapping[str, ServoGains]) -> list[str]:
    """One position servo per joint: its gains, the joint's range as control range, ±max torque."""
    actuators = []
    for joint in robot.joints:
        g = gains[joint.name]
        actuators.append(
            f'<position name={quoteattr(joint.name)} joint={quoteattr(joint.name)} kp="{g.kp:.9g}" kv="{g.kv:.9g}" '
            f'ctrlrange="{_num(joint.range)}" forcerange="{-g.max_torque:.9g} {g.max_torque:.9g}"/>'
        )
    return actuators


def _equality_xml(robot: Robot) -> str:
    """The Nao's shared HipYawPitch motor as a joint equality (q_R = q_L), or nothing."""
    shared = shared_joints(robot)
    if not shared:
        return ""
    return (
        f'<equality><joint name="hip_yaw_pitch" joint1="{shared[0]}" joint2="{shared[1]}" '
        f'polycoef="0 1 0 0 0"/></equality>'
    )


def _sensor_lines() -> list[str]:
    """The IMU at the root and, per foot, the sole's touch sensor and the ankle's force and torque."""
    sensors = [
        '<gyro name="imu_gyro" site="imu"/>',
        '<accelerometer name="imu_acc" site="imu"/>',
        '<framequat name="imu_quat" objtype="site" objname="imu"/>',
        '<framepos name="imu_pos" objtype="site" objname="imu"/>',
        '<velocimeter name="imu_vel" site="imu"/>',
    ]
    for side in SIDES:
        sensors += [
            f'<touch name="{side}_touch" site="{side}_sole"/>',
            f'<force name="{side}_force" site="{side}_ankle"/>',
            f'<torque name="{side}_torque" site="{side}_ankle"/>',
        ]
    return sensors


def _scaled(robot: Robot, factor: float) -> Robot:
    import dataclasses  # noqa: PLC0415

    links = tuple(
        dataclasses.replace(link, mass=link.mass * factor, inertia=tuple(i * factor for i in link.inertia))
        for link in robot.links
    )
    return dataclasses.replace(robot, links=links)


def load_model(robot: Robot, **options: Any):
    """The compiled :class:`mujoco.MjModel` of ``robot`` (options as :func:`build_mjcf`)."""
    import mujoco  # noqa: PLC0415

    xml = build_mjcf(robot, **options)
    try:
        return mujoco.MjModel.from_xml_string(xml)
    except ValueError as exc:
        message = " ".join(str(exc).split())
        raise RobotDescriptionError(f"robot {robot.name!r}: MuJoCo rejects the generated model: {message}") from None


__all__ = [
    "SHARED_JOINTS",
    "INERTIA_FLOOR",
    "MASS_FLOOR",
    "ServoGains",
    "TIMESTEP",
    "build_mjcf",
    "shared_joints",
    "foot_links",
    "geom_lowest_z",
    "grounded_geoms",
    "load_model",
    "servo_gains",
    "sole_box",
    "standing_height",
]
