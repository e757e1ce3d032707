"""``gaitforge export --format csv``: leg joint angles and velocities at a chosen rate, for any robot and server.

Columns: ``t`` (s), then one angle column per leg joint, then one velocity
column per joint (``<name>_vel``). Names and signs are the robot's own
(``--names robot``, the default) or a server's (``--names rcssservermj``,
``--names rcssserver3d``): the server map of the robot description
(:func:`gaitforge.rcss.servermap.server_map`) gives each joint's effector
name and ``server = sign · q + offset``, so a velocity is ``sign · q̇``.
Angles in rad and rad/s, or (``--degrees``) in degrees, as the RoboCup
servers take them.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from gaitforge.export.common import Exported, ExportError

#: ``--names`` choices: the robot's own joint names, or a server's.
NAME_SOURCES = ("robot", "rcssservermj", "rcssserver3d")


def joint_columns(walk: Exported, names: str = "robot") -> tuple[list[str], np.ndarray, np.ndarray, np.ndarray]:
    """The exported joint names, and per joint ``sign`` and ``offset`` (server = sign·q + offset)."""
    robot_names = list(walk.joints.names)
    count = len(robot_names)
    if names == "robot":
        return robot_names, np.ones(count), np.zeros(count), np.zeros(count)
    if names not in NAME_SOURCES:
        raise ExportError(f"joint names must be one of {', '.join(NAME_SOURCES)}, got {names!r}")
    from gaitforge.rcss.servermap import server_map  # noqa: PLC0415 - only for server names

    mapping = server_map(walk.robot, names)
    missing = [n for n in robot_names if n not in mapping.joints]
    if missing:
        raise ExportError(f"the {names} map of robot {walk.robot.name!r} has no joints {missing[:4]}")
    joints = [mapping.joints[n] for n in robot_names]
    return ([j.effector for j in joints], np.array([float(j.sign) for j in joints]),
            np.array([float(j.offset) for j in joints]), np.zeros(count))


def write_joint_csv(path: str | Path, walk: Exported, names: str = "robot", degrees: bool = False) -> Path:
    """Write the CSV (see the module docstring); returns its path."""
    columns, sign, offset, _ = joint_columns(walk, names)
    angles = walk.joints.angles * sign + offset
    velocities = walk.joints.velocities * sign
    if degrees:
        angles, velocities = np.degrees(angles), np.degrees(velocities)
    header = ["t", *columns, *(f"{c}_vel" for c in columns)]
    data = np.column_stack([walk.joints.t, angles, velocities]) + 0.0  # + 0.0: no "-0.0" cells
    if not np.all(np.isfinite(data)):
        raise ExportError("the joint trajectory holds a non-finite value")
    path = Path(path)
    with path.open("w", newline="") as handle:
        handle.write(",".join(header) + "\n")
        lines = (",".join(repr(float(v)) if math.isfinite(v) else "nan" for v in row) for row in data)
        handle.write("\n".join(lines) + "\n")
    return path
