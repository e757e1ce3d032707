"""Arm swing: the shoulders' pitch against the legs, so that the arms take up the legs' turn about the vertical.

A leg that swings forward at a lateral offset from the body's middle carries angular momentum about the
vertical, H_z = Σ m_i (x_i ẏ_i − y_i ẋ_i); the other leg, moving back relative to the hip on the other
side, adds to it. The stance foot's friction has to hold the reaction (a left swing spins the whole
``nao-simspark`` model +9° on a μ = 1 floor, docs/engine.md). People swing the opposite arm forward for
that; with both legs' fore-aft spread Δ = x_L − x_R (the ankles, in the hip's heading frame)::

    H_legs ≈ −m_l·(w/2)·c_l·Δ̇            (legs of mass m_l at ±w/2, their centre at c_l of the ankle's motion)
    H_arms ≈ +m_a·y_s·r_a·(δ̇_L − δ̇_R)    (arms of mass m_a at ±y_s, their centre r_a below the shoulder)

so shoulder pitches δ_L = k·Δ/2, δ_R = −k·Δ/2 (the left arm back as the left foot goes forward) cancel
it at k = m_l·w·c_l / (2·m_a·y_s·r_a): for SimSpark's Nao (m_l 1.2 kg, w 0.11 m, c_l ½, m_a 0.455 kg,
y_s 0.098 m, r_a ≈ 0.1 m) k ≈ 7 rad/m. The offset of each arm is bounded by ``arm_swing_max`` and turned
into each joint's own sense by the sign of its axis' lateral part (a pitch axis along +y moves a hanging
arm back for a positive angle), about the robot's rest pose.

Where a gait file's ``extra`` sets ``arm_swing`` k > 0 the engine drives the two shoulder pitch joints too
(found by name in the robot description, one per side); off (the default) it drives the legs alone, as
before, to the bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gaitforge.engine.extra_keys import Number, check_settings, read_settings
from gaitforge.engine.frame import PatternFrame
from gaitforge.errors import GaitParamsError
from gaitforge.robot.schema import Robot

#: The gait-file keys of this stage (``extra``).
KEYS = (
    Number("arm_swing", "gain", 0.0, what="a gain (rad) per m of the feet's fore-aft spread"),
    Number("arm_swing_max", "max_offset", 0.0, closed=False, high=1.5, what="an angle (rad)"),
)
WHERE = "arm swing: extra"


@dataclass(frozen=True)
class ArmSwingSettings:
    """k (rad/m, 0: off) and the bound of each arm's offset from its rest angle (rad)."""

    gain: float = 0.0
    max_offset: float = 0.6

    def __post_init__(self) -> None:
        check_settings(self, KEYS, WHERE)

    @classmethod
    def from_extra(cls, extra) -> ArmSwingSettings:
        return read_settings(cls, extra, KEYS, WHERE)


def shoulder_pitch_joints(robot: Robot, stage: str = "arm_swing") -> tuple[str, str]:
    """The (left, right) shoulder pitch joints: a joint named ``*shoulder*pitch*`` per side (``left``/``right`` in
    its name, else its first letter ``L``/``R``: Nao's ``LShoulderPitch``, K1's ``ALeft_Shoulder_Pitch``);
    an error naming the ``stage`` that needs them, the robot and its joints where there is not exactly one a side."""
    found: dict[str, list[str]] = {"L": [], "R": []}
    for joint in robot.joints:
        name = joint.name.lower().replace("_", "")
        if "shoulder" in name and "pitch" in name:
            side = "L" if "left" in name else "R" if "right" in name else {"l": "L", "r": "R"}.get(name[0])
            if side:
                found[side].append(joint.name)
    if len(found["L"]) != 1 or len(found["R"]) != 1:
        names = ", ".join(j.name for j in robot.joints)
        raise GaitParamsError(f"{stage} needs one shoulder pitch joint a side in robot "
                              f"{robot.name!r}, found {found['L']} and {found['R']} (joints: {names})")  # fmt: skip
    return found["L"][0], found["R"][0]


@dataclass(frozen=True)
class Shoulders:
    """A robot's (left, right) shoulder pitch joints as the arm stages drive them: their ``names``, ``rest``
    angles, ``back`` (+1 where a positive angle moves a hanging arm back, an axis along +y; −1 along −y) and
    ranges (``low``, ``high``)."""

    names: tuple[str, str]
    rest: np.ndarray
    back: np.ndarray
    low: np.ndarray
    high: np.ndarray

    @classmethod
    def of(cls, robot: Robot, stage: str = "arm_swing") -> Shoulders:
        """The robot's shoulders (:func:`shoulder_pitch_joints`; an error naming ``stage`` where it has none)."""
        names = shoulder_pitch_joints(robot, stage)
        joints = {j.name: j for j in robot.joints}
        return cls(names, np.array([float(robot.rest_pose.get(n, 0.0)) for n in names]),
                   np.array([math.copysign(1.0, float(joints[n].axis[1]) or 1.0) for n in names]),
                   np.array([float(joints[n].range[0]) for n in names]),
                   np.array([float(joints[n].range[1]) for n in names]))  # fmt: skip

    def moved(self, angles: np.ndarray, back: np.ndarray | float) -> np.ndarray:
        """``angles`` (…, 2) with each arm moved ``back`` rad toward the back (negative: forward), each joint in its
        own sense and within its range."""
        return np.clip(angles + self.back * back, self.low, self.high)


class ArmSwing:
    """The shoulder pitch angles of a stretch of the pattern (see the module docstring)."""

    def __init__(self, robot: Robot, settings: ArmSwingSettings) -> None:
        self.settings = settings
        self.joints = Shoulders.of(robot)
        self.names = self.joints.names

    def angles(self, frame: PatternFrame) -> np.ndarray:
        """(n, 2) left and right shoulder pitch at the frame's instants: rest ± k·Δ/2, each offset bounded."""
        c, s = np.cos(frame.hip_yaw), np.sin(frame.hip_yaw)
        d = frame.lankle[:, :2] - frame.rankle[:, :2]
        spread = c * d[:, 0] + s * d[:, 1]  # Δ along the hip's heading
        top = self.settings.max_offset
        offset = np.clip(0.5 * self.settings.gain * spread, -top, top)
        return self.joints.moved(self.joints.rest, np.column_stack((offset, -offset)))


def arm_swing(robot: Robot, params) -> ArmSwing | None:
    """The arm swing stage where the gait's ``extra["arm_swing"]`` is > 0, else None."""
    settings = ArmSwingSettings.from_extra(params.extra)
    return ArmSwing(robot, settings) if settings.gain > 0.0 else None
