"""Rotation matrices and angles, vectorised over samples: the IK's small vocabulary.

Every function takes arrays of angles (n,) or of rotations (n, 3, 3) and
loops over no sample. Conventions: right-handed frames, x forward, y left,
z up; a positive angle about an axis turns counter-clockwise seen from its
tip, so a positive pitch (about y) turns x toward −z (toe down).
"""

from __future__ import annotations

import numpy as np


def rot_x(angle: np.ndarray) -> np.ndarray:
    """Rotations (n, 3, 3) about x."""
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros(np.shape(angle) + (3, 3))
    out[..., 0, 0] = 1.0
    out[..., 1, 1], out[..., 1, 2] = c, -s
    out[..., 2, 1], out[..., 2, 2] = s, c
    return out


def rot_y(angle: np.ndarray) -> np.ndarray:
    """Rotations (n, 3, 3) about y (positive pitch turns x toward −z: toe down)."""
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros(np.shape(angle) + (3, 3))
    out[..., 1, 1] = 1.0
    out[..., 0, 0], out[..., 0, 2] = c, s
    out[..., 2, 0], out[..., 2, 2] = -s, c
    return out


def rot_z(angle: np.ndarray) -> np.ndarray:
    """Rotations (n, 3, 3) about z."""
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros(np.shape(angle) + (3, 3))
    out[..., 2, 2] = 1.0
    out[..., 0, 0], out[..., 0, 1] = c, -s
    out[..., 1, 0], out[..., 1, 1] = s, c
    return out


def foot_rotation(pitch: np.ndarray, roll: np.ndarray | float = 0.0, yaw: np.ndarray | float = 0.0) -> np.ndarray:
    """Foot rotations (n, 3, 3) = Rz(yaw) Ry(pitch) Rx(roll); positive pitch is toe down."""
    pitch = np.atleast_1d(np.asarray(pitch, dtype=float))
    if np.isscalar(roll) and np.isscalar(yaw) and roll == 0 and yaw == 0:
        return rot_y(pitch)
    shape = pitch.shape
    roll = np.broadcast_to(np.asarray(roll, dtype=float), shape)
    yaw = np.broadcast_to(np.asarray(yaw, dtype=float), shape)
    return rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)


def wrap_angle(angle: np.ndarray) -> np.ndarray:
    """Angles wrapped into [−π, π): (a + π) mod 2π − π."""
    return (angle + np.pi) % (2 * np.pi) - np.pi


def nearest_zero(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """Element by element, whichever of two candidate roots is nearer 0 (``first`` on a tie)."""
    return np.where(np.abs(first) <= np.abs(second), first, second)


def transposed(m: np.ndarray) -> np.ndarray:
    """Mᵀ of each matrix in a stack (…, 3, 3): the inverse of a rotation."""
    return np.swapaxes(m, -1, -2)


def rotation_angle_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angles (n,) of the rotations aᵀ b, accurate near 0 (from the skew part and the trace)."""
    rel = transposed(a) @ b
    skew = np.stack([rel[:, 2, 1] - rel[:, 1, 2], rel[:, 0, 2] - rel[:, 2, 0], rel[:, 1, 0] - rel[:, 0, 1]], axis=1)
    trace = rel[:, 0, 0] + rel[:, 1, 1] + rel[:, 2, 2]
    return np.arctan2(np.linalg.norm(skew, axis=1) / 2, (trace - 1) / 2)


def rotation_vector_between(target: np.ndarray, current: np.ndarray) -> np.ndarray:
    """The rotation vector (n, 3), world frame, that turns ``current`` into ``target``.

    With E = target · currentᵀ, v = vee(E − Eᵀ)/2 = sin φ · axis and
    cos φ = (tr E − 1)/2, the vector is axis · φ = v · φ / sin φ (v itself
    where sin φ ≈ 0).
    """
    rel = target @ transposed(current)
    v = 0.5 * np.stack([rel[:, 2, 1] - rel[:, 1, 2], rel[:, 0, 2] - rel[:, 2, 0], rel[:, 1, 0] - rel[:, 0, 1]], axis=1)
    sin = np.linalg.norm(v, axis=1)
    cos = (rel[:, 0, 0] + rel[:, 1, 1] + rel[:, 2, 2] - 1.0) / 2
    angle = np.arctan2(sin, cos)
    scale = np.where(sin > 1e-12, angle / np.maximum(sin, 1e-300), 1.0)
    return v * scale[:, None]
