"""Read any MJCF biped with 6-DoF legs into a robot description.

:func:`robot_from_mjcf` compiles the file with MuJoCo and reads the compiled
model at its reference configuration (``qpos0``), so defaults, classes,
``fromto`` and ``inertiafromgeom`` are resolved the way MuJoCo resolves them.

How the file becomes a :class:`~gaitforge.robot.schema.Robot`
------------------------------------------------------------
* The root link is the body with the free joint (or, for a fixed-base
  model, the world's first child body); the robot frame is that body's frame.
* Every body with one hinge joint becomes a link whose frame is the joint's
  anchor, with the axes of the robot frame at q = 0 (the schema's
  convention); q = 0 is the MJCF's ``qpos0``. A body without joints is
  welded: its mass, inertia and geoms are merged into its parent's link.
  Slide and ball joints, and bodies with several joints, are rejected.
* Masses, centres of mass and inertias come from the compiled model
  (``body_mass``, ``body_ipos``, ``body_inertia`` with ``body_iquat``), turned
  into full inertia tensors about the link's centre of mass in the robot
  axes; merged bodies combine by the parallel-axis theorem.
* Collision geoms (``contype`` or ``conaffinity`` set) become the links'
  ``geom`` entries: boxes, spheres, capsules, cylinders and ellipsoids as
  they are (with ``pos`` and ``quat`` in the link frame); a mesh becomes its
  bounding box (MuJoCo's ``geom_aabb``); planes and height fields are dropped.
* Legs: the feet are the leaf links whose collision shapes reach the
  robot's lowest tenth (the lowest 10 % of the height from the lowest point
  to the root); a biped has exactly two. Each leg chain is the last six hinge
  joints on the path from the root to its foot (joints above them, such as
  Booster T1's waist, stay ordinary joints); left is the foot with positive y.
* Limits: the joint range (±π when unlimited); ``max_torque`` from the
  joint's ``actuatorfrcrange``, else an actuator's ``forcerange``, else a
  motor's ``gear × ctrlrange``, else :data:`FALLBACK_TORQUE_RULE` (the
  whole robot's weight at a leg's length); ``max_speed`` is
  :data:`DEFAULT_MAX_SPEED` (MJCF has no joint speed limits).
* The foot sole: the bounding box, in the ankle frame (the anchor of the
  leg's fifth joint, the ankle pitch), of the foot's lowest collision shapes
  (those whose bottom is within 2 mm of the lowest): length, width, heel and
  toe from the ankle, ``ankle_height`` from its bottom, ``lateral_offset``
  from its centre (positive outward). The right foot must mirror the left.

Gait defaults: the planner scales the thesis gait (``default_params``); its
rule d_ym = 0.75·W_foot/2 assumes feet about as wide as the hips are apart
(the thesis Nao: 0.08 and 0.10 m). Booster's K1 has 0.07 m feet 0.192 m
apart, and the rule swings its hip beyond the support ankle (and the stop
transition out of the legs' reach), so where 0.75·W_foot/2 is below
0.6·W_hip/2 the description states ``gait_defaults = {"d_ym": 0.6·W_hip/2}``
(the same fraction gives the thesis Nao its 0.03 m). The description also
states ``fit_foot_pitch``: where the default walk would take a leg joint
beyond its range (K1's ankle pitch reaches −0.90 rad at heel strike, its
limit is −0.87), the foot pitches at toe-off and heel strike are to shrink
from π/20 until it fits. Fitting plans a walk, which a reader does not do:
:func:`gaitforge.kinematics.foot_pitch.fit_foot_pitch` fits (K1: 0.137 rad;
T1: nothing fits, its ankle pitch at the stop step whatever the foot pitch),
and the commands fit the robot ``--robot`` names.

A file that is not a biped, lacks a leg joint or cannot be read raises
:class:`RobotDescriptionError` with one line naming the file and what is
wrong ("K1.xml: found 1 leg chain, a biped needs 2").
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from gaitforge.errors import RobotDescriptionError
from gaitforge.robot.schema import Robot, robot_from_dict

#: rad/s for every joint: MJCF has no speed limits (SimSpark's Nao: 6.1395; 2π is one turn per second).
DEFAULT_MAX_SPEED = 2 * math.pi
#: How a joint without any force limit gets its max_torque.
FALLBACK_TORQUE_RULE = "total mass × 9.81 m/s² × (thigh + shank)"
#: Bottom fraction of the robot's height where a leaf link's shapes must reach to count as a foot.
FOOT_BAND = 0.10
#: d_ym as a fraction of half the hip width, for robots whose feet are narrow for their hip width.
D_YM_HIP_FRACTION = 0.6
#: Collision shapes whose bottom is within this of the foot's lowest point make the sole (m).
SOLE_BAND = 0.002


def robot_from_mjcf(path: str | Path) -> Robot:
    """A :class:`Robot` from an MJCF file of a biped with 6-DoF legs (see the module docstring).

    Cached per file (path and modification time): the same file gives the same object.
    """
    path = Path(path)
    label = f"{path.parent.name}/{path.name}" if path.parent.name else path.name
    if not path.is_file():
        raise RobotDescriptionError(f"{label}: no such MJCF file ({path})")
    return _read_cached(str(path.resolve()), path.stat().st_mtime_ns)


@lru_cache(maxsize=16)
def _read_cached(resolved: str, mtime_ns: int) -> Robot:
    import mujoco  # noqa: PLC0415 - MuJoCo only for an MJCF file: presets load without it

    path = Path(resolved)
    label = f"{path.parent.name}/{path.name}" if path.parent.name else path.name
    try:
        model = mujoco.MjModel.from_xml_path(str(path))
    except ValueError as exc:
        first = " ".join(str(exc).split())
        raise RobotDescriptionError(f"{label}: MuJoCo cannot read it: {first}") from None
    return _Reader(model, path).robot()


class _Reader:
    def __init__(self, model: Any, path: Path) -> None:
        import mujoco  # noqa: PLC0415 - as above

        self.mj = mujoco
        self.m = model
        self.path = path
        self.label = f"{path.parent.name}/{path.name}" if path.parent.name else path.name
        self.d = mujoco.MjData(model)
        mujoco.mj_kinematics(model, self.d)

    # -- helpers ------------------------------------------------------------------------
    def fail(self, message: str) -> RobotDescriptionError:
        return RobotDescriptionError(f"{self.label}: {message}")

    def body_name(self, b: int) -> str:
        return self.m.body(b).name or f"body{b}"

    def to_robot(self, world_point: np.ndarray) -> np.ndarray:
        return self.r0.T @ (np.asarray(world_point) - self.p0)

    # -- the tree -------------------------------------------------------------------------
    def find_root(self) -> int:
        m = self.m
        free = [int(m.jnt_bodyid[j]) for j in range(m.njnt) if m.jnt_type[j] == self.mj.mjtJoint.mjJNT_FREE]
        hinges = [int(m.jnt_bodyid[j]) for j in range(m.njnt) if m.jnt_type[j] == self.mj.mjtJoint.mjJNT_HINGE]
        for b in free:
            if any(self.is_below(h, b) for h in hinges):
                return b
        tops = [b for b in range(1, m.nbody) if m.body_parentid[b] == 0]
        if not tops or not hinges:
            raise self.fail("no hinge joints: not a jointed robot")
        return max(tops, key=lambda b: sum(self.is_below(h, b) for h in hinges))

    def is_below(self, b: int, ancestor: int) -> bool:
        while b > 0:
            if b == ancestor:
                return True
            b = int(self.m.body_parentid[b])
        return False

    def robot(self) -> Robot:
        """The description: the tree, the links' mass and shapes, the legs, the joints, the sole."""
        self.read_tree()
        link_data = {}
        for link in self.links:
            members = [b for b in self.bodies if self.link_of[b] == link]
            link_data[link] = self.mass_properties(link, members, self.origin[link])
            link_data[link]["geoms"] = [g for b in members for g in self.collision_geoms(b, self.origin[link])]
        feet = self.find_feet(self.links, self.children, link_data, self.origin)
        chains, left, right = self.leg_chains(feet)
        leg_anchors = [self.origin[b] for b in chains[left]]
        hip = max(range(3), key=lambda i: (abs(self.axis(self.joint_of[chains[left][i]])[1]), i))
        leg_length = float(
            np.linalg.norm(leg_anchors[3] - leg_anchors[hip]) + np.linalg.norm(leg_anchors[4] - leg_anchors[3])
        )
        total_mass = float(sum(ld["mass"] for ld in link_data.values()))
        reader = f"MJCF compiled by MuJoCo {self.mj.__version__} and read by gaitforge.robot.mjcf"
        sources = {
            "robot": f"{self.path.name}: {reader}",
            "joints.max_speed": f"default {DEFAULT_MAX_SPEED:.4f} rad/s (MJCF has no joint speed limits)",
        }
        joints = self.joint_entries(total_mass * 9.81 * leg_length, sources)
        foot = self.sole(left, right, chains, link_data, self.origin)
        sources["foot"] = (
            f"bounding box of the lowest collision shapes of {self.body_name(left)!r} in the ankle frame"
        )
        sources["fit_foot_pitch"] = (
            "an MJCF file states no gait: the default foot pitches are fitted to the joint ranges "
            "(gaitforge.kinematics.foot_pitch)"
        )
        data = {
            "gait_defaults": _gait_defaults(leg_anchors[hip], foot),
            "fit_foot_pitch": True,
            "schema_version": 1,
            "name": self.model_name(),
            "description": f"read from {self.path.name} by gaitforge.robot.mjcf",
            "model": "multibody",
            "root": self.body_name(self.root),
            "control_dt": 0.02,
            "links": [self.link_entry(link, link_data[link]) for link in self.links],
            "joints": joints,
            "legs": {side: [self.joint_name(self.joint_of[b]) for b in chains[foot_link]]
                     for side, foot_link in (("left", left), ("right", right))},
            "foot": foot,
            "sources": sources,
        }
        return robot_from_dict(data, where=self.label)

    def read_tree(self) -> None:
        """The root, its bodies, and per body its link (a jointless body is welded to its parent's),
        the link frame's origin (the joint's anchor, in the robot frame) and its hinge."""
        m, d, mj = self.m, self.d, self.mj
        root = self.root = self.find_root()
        self.p0 = d.xpos[root].copy()
        self.r0 = d.xmat[root].reshape(3, 3).copy()
        bodies = self.bodies = [b for b in range(1, m.nbody) if self.is_below(b, root)]
        link_of: dict[int, int] = {}
        origin: dict[int, np.ndarray] = {}
        joint_of: dict[int, int] = {}
        for b in bodies:  # parents come before children in MuJoCo's body order
            if b == root:
                link_of[b], origin[b] = b, np.zeros(3)
                continue
            jnum, jadr = int(m.body_jntnum[b]), int(m.body_jntadr[b])
            if jnum == 0:
                link_of[b] = link_of[int(m.body_parentid[b])]
                continue
            if jnum > 1:
                raise self.fail(f"body {self.body_name(b)!r} has {jnum} joints; one hinge per body is supported")
            if m.jnt_type[jadr] != mj.mjtJoint.mjJNT_HINGE:
                kind = mj.mjtJoint(m.jnt_type[jadr]).name.replace("mjJNT_", "").lower()
                raise self.fail(f"joint {self.joint_name(jadr)!r} is a {kind} joint; only hinges are supported")
            link_of[b] = b
            origin[b] = self.to_robot(d.xanchor[jadr])
            joint_of[b] = jadr
        self.link_of, self.origin, self.joint_of = link_of, origin, joint_of
        self.links = sorted({link_of[b] for b in bodies}, key=bodies.index)
        self.children = {
            link: [c for c in self.links if c != root and link_of[int(m.body_parentid[c])] == link]
            for link in self.links
        }

    def leg_chains(self, feet: list[int]) -> tuple[dict[int, list[int]], int, int]:
        """Per foot the last six hinged links on its path from the root; and which foot is left (y > 0)."""
        chains = {}
        for foot in feet:
            path = []
            b = foot
            while b != self.root:
                if b in self.joint_of:
                    path.append(b)
                b = self.link_of[int(self.m.body_parentid[b])]
            path.reverse()
            if len(path) < 6:
                raise self.fail(
                    f"the leg to foot {self.body_name(foot)!r} has {len(path)} hinge joints, a 6-DoF leg needs 6 "
                    f"(missing a leg joint?)"
                )
            chains[foot] = path[-6:]
        y = {foot: self.origin[foot][1] for foot in feet}
        left, right = sorted(feet, key=lambda f: -y[f])
        if not (y[left] > 0 > y[right]):
            raise self.fail(
                f"feet {self.body_name(left)!r} and {self.body_name(right)!r} are not on either side of the root "
                f"(y = {y[left]:.4f}, {y[right]:.4f})"
            )
        return chains, left, right

    def joint_entries(self, fallback: float, sources: dict[str, str]) -> list[dict[str, Any]]:
        """The description's joints: frame offsets, axes, ranges from ``qpos0``, and the torque limits
        (``fallback`` N·m where the file has none), each limit's source added to ``sources``."""
        m = self.m
        joints = []
        for b in self.links:
            if b == self.root:
                continue
            j = self.joint_of[b]
            torque, how = self.max_torque(j)
            if torque is None:
                torque, how = fallback, f"fallback {FALLBACK_TORQUE_RULE}"
            sources[f"joints.{self.joint_name(j)}.max_torque"] = how
            low, high = (m.jnt_range[j] if m.jnt_limited[j] else (-math.pi, math.pi)) - m.qpos0[m.jnt_qposadr[j]]
            parent = self.link_of[int(m.body_parentid[b])]
            joints.append(
                {
                    "name": self.joint_name(j),
                    "parent": self.body_name(parent),
                    "child": self.body_name(b),
                    "origin": _tidy(self.origin[b] - self.origin[parent]),
                    "axis": self.axis(j).tolist(),
                    "range": [float(low), float(high)],
                    "max_speed": DEFAULT_MAX_SPEED,
                    "max_torque": float(torque),
                }
            )
        return joints

    def link_entry(self, link: int, data: dict[str, Any]) -> dict[str, Any]:
        """A link of the description: its merged mass properties and collision shapes."""
        return {
            "name": self.body_name(link),
            "mass": data["mass"],
            "com": data["com"],
            "inertia": data["inertia"],
            "geom": _geom_field(data["geoms"]),
        }

    def joint_name(self, j: int) -> str:
        return self.m.joint(j).name or f"{self.body_name(int(self.m.jnt_bodyid[j]))}_joint"

    def axis(self, j: int) -> np.ndarray:
        a = self.r0.T @ self.d.xaxis[j]
        a = a / np.linalg.norm(a)
        a[np.abs(a) < 1e-12] = 0.0
        return a

    def model_name(self) -> str:
        try:
            name = ET.parse(self.path).getroot().get("model")
        except (ET.ParseError, OSError):
            name = None
        return name or self.path.parent.name or self.path.stem

    def max_torque(self, j: int) -> tuple[float | None, str]:
        m = self.m
        if m.jnt_actfrclimited[j]:
            value = float(np.max(np.abs(m.jnt_actfrcrange[j])))
            if value > 0:
                return value, "joint actuatorfrcrange"
        best = None
        for a in range(m.nu):
            if m.actuator_trntype[a] != self.mj.mjtTrn.mjTRN_JOINT or m.actuator_trnid[a, 0] != j:
                continue
            if m.actuator_forcelimited[a]:
                value, how = float(np.max(np.abs(m.actuator_forcerange[a]))), "actuator forcerange"
            elif m.actuator_ctrllimited[a] and m.actuator_biastype[a] == 0:
                value = float(abs(m.actuator_gear[a, 0]) * np.max(np.abs(m.actuator_ctrlrange[a])))
                how = "motor gear × ctrlrange"
            else:
                continue
            if value > 0 and (best is None or value > best[0]):
                best = (value, how)
        return best if best else (None, "")

    # -- mass and shapes ------------------------------------------------------------------
    def mass_properties(self, link: int, members: list[int], link_origin: np.ndarray) -> dict[str, Any]:
        m, d = self.m, self.d
        masses, coms, tensors = [], [], []
        for b in members:
            mass = float(m.body_mass[b])
            rot = self.r0.T @ d.ximat[b].reshape(3, 3)
            masses.append(mass)
            coms.append(self.to_robot(d.xipos[b]) - link_origin)
            tensors.append(rot @ np.diag(m.body_inertia[b]) @ rot.T)
        total = float(sum(masses))
        com = sum(mi * ci for mi, ci in zip(masses, coms)) / total if total > 0 else np.zeros(3)
        inertia = np.zeros((3, 3))
        for mi, ci, ti in zip(masses, coms, tensors):
            r = ci - com
            inertia += ti + mi * (float(r @ r) * np.eye(3) - np.outer(r, r))
        return {
            "mass": total,
            "com": _tidy(com),
            "inertia": [float(inertia[0, 0]), float(inertia[1, 1]), float(inertia[2, 2]),
                        float(inertia[0, 1]), float(inertia[0, 2]), float(inertia[1, 2])],
        }

    def collision_geoms(self, b: int, link_origin: np.ndarray) -> list[dict[str, Any]]:
        m, d, mj = self.m, self.d, self.mj
        out = []
        for g in range(int(m.body_geomadr[b]), int(m.body_geomadr[b]) + int(m.body_geomnum[b])):
            if not (m.geom_contype[g] or m.geom_conaffinity[g]):
                continue
            kind = int(m.geom_type[g])
            rot = self.r0.T @ d.geom_xmat[g].reshape(3, 3)
            pos = self.to_robot(d.geom_xpos[g]) - link_origin
            size = np.asarray(m.geom_size[g], dtype=float)
            types = mj.mjtGeom
            if kind == types.mjGEOM_BOX:
                name, size = "box", size[:3]
            elif kind == types.mjGEOM_SPHERE:
                name, size = "sphere", size[:1]
            elif kind == types.mjGEOM_CAPSULE:
                name, size = "capsule", size[:2]
            elif kind == types.mjGEOM_CYLINDER:
                name, size = "cylinder", size[:2]
            elif kind == types.mjGEOM_ELLIPSOID:
                name, size = "ellipsoid", size[:3]
            elif kind == types.mjGEOM_MESH:
                aabb = np.asarray(m.geom_aabb[g], dtype=float)
                pos = pos + rot @ aabb[:3]
                name, size = "box", aabb[3:]
            else:
                continue
            quat = np.zeros(4)
            mj.mju_mat2Quat(quat, rot.flatten())
            entry: dict[str, Any] = {"type": name, "size": _tidy(size), "pos": _tidy(pos)}
            if np.abs(quat - np.array([1.0, 0, 0, 0])).max() > 1e-12:
                entry["quat"] = [float(q) for q in quat]
            entry["_corners"] = _corners(name, size) @ rot.T + pos
            out.append(entry)
        return out

    def find_feet(self, links, children, link_data, origin) -> list[int]:
        leaves = [link for link in links if not children[link]]
        lowest = {}
        for link in leaves:
            corners = [g["_corners"] for g in link_data[link]["geoms"]]
            lowest[link] = float(origin[link][2]) + (float(np.vstack(corners)[:, 2].min()) if corners else 0.0)
        floor = min(lowest.values())
        band = FOOT_BAND * max(-floor, 1e-6)
        feet = [link for link in leaves if lowest[link] <= floor + band]
        if len(feet) != 2:
            chains = "leg chain" if len(feet) == 1 else "leg chains"
            names = ", ".join(repr(self.body_name(f)) for f in feet)
            raise self.fail(f"found {len(feet)} {chains} ({names}), a biped needs 2")
        return feet

    def sole(self, left, right, chains, link_data, origin) -> dict[str, float]:
        boxes = {}
        for side, foot in (("left", left), ("right", right)):
            ankle = origin[chains[foot][4]]
            corners = [g["_corners"] + origin[foot] - ankle for g in link_data[foot]["geoms"]]
            if not corners:
                raise self.fail(f"foot {self.body_name(foot)!r} has no collision shapes to stand on")
            bottom = min(float(c[:, 2].min()) for c in corners)
            sole = np.vstack([c for c in corners if c[:, 2].min() <= bottom + SOLE_BAND])
            boxes[side] = (sole[:, 0].min(), sole[:, 0].max(), sole[:, 1].min(), sole[:, 1].max(), bottom)
        lx0, lx1, ly0, ly1, lz = boxes["left"]
        rx0, rx1, ry0, ry1, rz = boxes["right"]
        if max(abs(lx0 - rx0), abs(lx1 - rx1), abs(ly0 + ry1), abs(ly1 + ry0), abs(lz - rz)) > 1e-3:
            raise self.fail("the right foot's sole does not mirror the left one's (to 1 mm)")
        heel, toe = _tidy([-lx0, lx1])
        return {
            "length": heel + toe,
            "width": _tidy([ly1 - ly0])[0],
            "heel": heel,
            "toe": toe,
            "ankle_height": _tidy([-lz])[0],
            "lateral_offset": _tidy([(ly0 + ly1) / 2])[0],
        }


def _gait_defaults(hip: np.ndarray, foot: dict[str, float]) -> dict[str, float]:
    """Gait values this reader states instead of the planner's scaling rules (see the module docstring)."""
    half_hip = float(abs(hip[1]))
    if 0.75 * foot["width"] / 2 < D_YM_HIP_FRACTION * half_hip:
        return {"d_ym": round(D_YM_HIP_FRACTION * half_hip, 6)}
    return {}


def _tidy(values) -> list[float]:
    """Lengths rounded to 1e-12 m: MuJoCo's float sums leave ±1e-17 noise (0.0769999…) in offsets."""
    return [round(float(v), 12) + 0.0 for v in values]


def _corners(kind: str, size: np.ndarray) -> np.ndarray:
    """Corners (8, 3) of a primitive's bounding box in its own frame."""
    if kind == "box" or kind == "ellipsoid":
        half = size[:3]
    elif kind == "sphere":
        half = np.repeat(size[0], 3)
    elif kind == "capsule":
        half = np.array([size[0], size[0], size[1] + size[0]])
    else:  # cylinder
        half = np.array([size[0], size[0], size[1]])
    return np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)], dtype=float) * half


def _geom_field(geoms: list[dict[str, Any]]) -> dict[str, Any] | None:
    clean = [{k: v for k, v in g.items() if not k.startswith("_")} for g in geoms]
    if not clean:
        return None
    if len(clean) == 1:
        return clean[0]
    return {"type": "group", "geoms": clean}
