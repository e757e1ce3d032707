"""Forward kinematics of a robot description's tree, vectorised over samples.

For joint j with parent frame (R_p, p_p), origin o_j and unit axis a_j (both in
the parent frame) and angle q_j::

    p_child = p_p + R_p · o_j
    R_child = R_p · Rot(a_j, q_j)        (Rodrigues: I + sin q [a]× + (1 − cos q) [a]×²)

The root link's pose is given per sample. Everything is computed for all n
samples at once (arrays of shape (n, 3) and (n, 3, 3)).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from gaitforge.errors import GaitforgeError
from gaitforge.robot.schema import Joint, Robot


def axis_rotation(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rotation matrices (n, 3, 3) about a fixed unit ``axis`` by ``angle`` (n,)."""
    x, y, z = axis
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    s = np.sin(angle)[:, None, None]
    c = np.cos(angle)[:, None, None]
    return np.eye(3) + s * k + (1.0 - c) * (k @ k)


@lru_cache(maxsize=64)
def joint_order(robot: Robot) -> tuple[Joint, ...]:
    """The robot's joints ordered so each parent link comes before its children."""
    placed = {robot.root}
    ordered: list[Joint] = []
    pending = list(robot.joints)
    while pending:
        ready = [j for j in pending if j.parent in placed]
        if not ready:
            names = ", ".join(j.name for j in pending)
            raise GaitforgeError(f"robot {robot.name!r}: joints {names} are not connected to the root {robot.root!r}")
        for joint in ready:
            ordered.append(joint)
            placed.add(joint.child)
            pending.remove(joint)
    return tuple(ordered)


@dataclass(frozen=True)
class LinkPoses:
    """World poses of every link: positions (n, 3) and rotations (n, 3, 3), by link name."""

    position: dict[str, np.ndarray]
    rotation: dict[str, np.ndarray]

    def point(self, link: str, local: np.ndarray | tuple[float, float, float]) -> np.ndarray:
        """World positions (n, 3) of a point fixed in ``link``'s frame."""
        return self.position[link] + np.einsum("nij,j->ni", self.rotation[link], np.asarray(local, dtype=float))


def forward_kinematics(
    robot: Robot,
    angles: dict[str, np.ndarray],
    root_position: np.ndarray | None = None,
    root_rotation: np.ndarray | None = None,
) -> LinkPoses:
    """Poses of all links for joint ``angles`` (rad, arrays of n; missing joints are 0).

    ``root_position`` (n, 3) and ``root_rotation`` (n, 3, 3) place the root
    link; by default it sits at the origin, unrotated.
    """
    n = _sample_count(angles, root_position)
    unknown = sorted(set(angles) - {j.name for j in robot.joints})
    if unknown:
        raise GaitforgeError(f"robot {robot.name!r} has no joints {', '.join(unknown)}")
    position = {robot.root: np.zeros((n, 3)) if root_position is None else np.asarray(root_position, float)}
    rotation = {
        robot.root: np.tile(np.eye(3), (n, 1, 1)) if root_rotation is None else np.asarray(root_rotation, float)
    }
    zero = np.zeros(n)
    for joint in joint_order(robot):
        r_parent = rotation[joint.parent]
        position[joint.child] = position[joint.parent] + r_parent @ np.asarray(joint.origin)
        q = np.asarray(angles.get(joint.name, zero), dtype=float)
        rotation[joint.child] = r_parent @ axis_rotation(np.asarray(joint.axis), np.broadcast_to(q, (n,)))
    return LinkPoses(position, rotation)


def centres_of_mass(robot: Robot, poses: LinkPoses) -> dict[str, np.ndarray]:
    """World centre of mass (n, 3) of every link with mass."""
    return {link.name: poses.point(link.name, link.com) for link in robot.links if link.mass > 0}


def _sample_count(angles: dict[str, np.ndarray], root_position: np.ndarray | None) -> int:
    if root_position is not None:
        return int(np.asarray(root_position).shape[0])
    for value in angles.values():
        return int(np.atleast_1d(value).shape[0])
    return 1
