"""A trunk pitched forward: both hip pitch joints flexed by one angle, the legs' pose in the world unchanged.

Fast walkers lean into the walk. The thesis' pattern holds the trunk upright over the hip; a gait's
``extra["trunk_pitch"]`` θ (rad, forward positive, |θ| ≤ 0.3) turns it forward about the hips' pitch axis.
With both legs' hip pitch joint on one axis (their hip roll 0: the Nao family and Booster's legs), adding
−s·θ to both (s the sign of the joint axis' y, :func:`~gaitforge.engine.stabiliser.feedback_joints`)
rotates the trunk by θ about that axis and leaves each thigh, and so each foot, where the leg IK put it: the
pattern's feet and hip centre are kept, only the trunk above the hips turns. Exactly so where the hip pitch
is the leg's first joint (K1); where a hip roll φ comes before it (the Nao family) the two legs' axes part by
their rolls, and the feet move against each other by about Δφ·θ times the hip-to-ankle distance (2.2–2.4 mm
on the Nao's default walk at θ = 0.1 rad, tests/engine/test_trunk.py), far inside what the servos track.

The torso's pitch the stabiliser holds is then θ, not upright (:attr:`~gaitforge.engine.stabiliser.
Stabiliser.pitch_target`), so the attitude feedback does not pull the lean out again.

It acts on the joint targets, after the pattern: the simulators and both agents, which play those, lean; the
offline judges (``plan``'s ZMP, read from the pattern's Cartesian hip and feet with an upright trunk) do not see it.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from gaitforge.engine.extra_keys import Number
from gaitforge.engine.stabiliser import feedback_joints
from gaitforge.robot.schema import SIDES, Robot

#: The key of a gait file's ``extra`` this stage reads.
KEYS = (Number("trunk_pitch", "pitch", -0.3, high=0.3, what="the trunk's forward lean (rad)"),)
WHERE = "walk engine: extra"


def trunk_pitch(extra: Mapping[str, Any]) -> float:
    """The gait's trunk lean θ (rad, forward positive; 0 where absent), checked against its range."""
    return KEYS[0].value(extra, WHERE, 0.0)


def trunk_offsets(robot: Robot, pitch: float) -> np.ndarray | None:
    """The offsets (n_leg_joints,) in ``robot.leg_joint_names`` order that pitch the trunk forward by ``pitch``
    (−s·θ at each hip pitch joint, 0 elsewhere); None for an upright trunk."""
    if pitch == 0.0:
        return None
    names = list(robot.leg_joint_names)
    offsets = np.zeros(len(names))
    joints = feedback_joints(robot)
    for side in SIDES:
        name, sign = joints[side]["hip_pitch"]
        offsets[names.index(name)] = -sign * pitch
    offsets.flags.writeable = False
    return offsets
