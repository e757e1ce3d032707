"""A body tipped rigidly about a stance sole's edge, and where a swing foot must be planned on it to land.

Pieces on numbers for the capture-point stepping's ``step_reach`` (:mod:`gaitforge.engine.capture_stepping`):
the tilt as a rotation in the engine's frame, the sole corner the body turns about, and the planned point a
tipped body carries onto a target.
"""

from __future__ import annotations

import math

import numpy as np


def tilt_rotation(pitch: float, roll: float, yaw: float) -> np.ndarray:
    """The body's tilt in the engine's frame: R = R_z(ψ)·R_y(θ)·R_x(φ)·R_z(−ψ) (ψ the planned heading; θ, φ the
    torso's pitch and roll, the convention of :class:`~gaitforge.engine.step_adjust.CaptureError`: θ > 0 tips
    it forward, φ > 0 to its right)."""
    cp, sp, cr, sr = math.cos(pitch), math.sin(pitch), math.cos(roll), math.sin(roll)
    tilt = np.array([[cp, sp * sr, sp * cr], [0.0, cr, -sr], [-sp, cp * sr, cp * cr]])
    c, s = math.cos(yaw), math.sin(yaw)
    turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return turn @ tilt @ turn.T


def sole_pivot(ankle, yaw: float, foot, side: str, pitch: float, roll: float) -> np.ndarray:
    """The point on the floor (z = 0) that a body tipped by (``pitch``, ``roll``) turns about: the corner of the
    stance sole (``foot``: a :class:`~gaitforge.robot.schema.Foot`, ``side`` "L" or "R", its ankle at ``ankle``
    with heading ``yaw``) toward the tilt, the toe when tipped forward (θ > 0) else the heel, its outer or
    inner edge by the roll's sign (φ < 0 tips the body to its left, +y)."""
    out = foot.lateral_offset if side == "L" else -foot.lateral_offset
    x = foot.toe if pitch > 0 else -foot.heel
    y = out + (foot.width / 2 if roll < 0 else -foot.width / 2)
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([ankle[0] + c * x - s * y, ankle[1] + s * x + c * y, 0.0])


def reach_ground(target, pivot: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """Where to plan a swing foot's ankle on a body tipped rigidly by ``rotation`` about ``pivot`` so that it
    reaches ``target`` (engine frame) all the same: the tipped body puts a planned point q at c + R(q − c), so
    the plan asks q′ = c + Rᵀ(target − c).

    Pushed sideways toward its stance foot, a Nao rolls about that sole's outer edge; the swing foot, planned on
    an upright body, then hangs centimetres above the floor (measured: 2.3 cm at 0.13 rad) and never takes the
    weight, so the stance foot can never lift for the capture step. Planned here, it lands."""
    return pivot + rotation.T @ (np.asarray(target, dtype=float) - pivot)
