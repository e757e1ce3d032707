"""A body tipped about a stance sole's edge (engine/tipped.py): the tilt's rotation, the pivot, the planned point."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitforge.engine.tipped import reach_ground, sole_pivot, tilt_rotation
from gaitforge.robot import load_robot

ROBOT = load_robot("nao")


def test_tilt_rotation_pivot_and_reach_ground():
    rot = tilt_rotation(0.2, -0.1, 0.0)
    assert rot @ rot.T == pytest.approx(np.eye(3), abs=1e-12)
    up = rot @ np.array([0.0, 0.0, 1.0])
    assert up[0] > 0 and up[1] > 0  # tipped forward (θ > 0) and to the left (φ < 0): e's directions
    turned = tilt_rotation(0.2, 0.0, math.pi / 2)  # heading +y: tipped forward leans toward +y
    assert (turned @ np.array([0.0, 0.0, 1.0]))[:2] == pytest.approx([0.0, math.sin(0.2)], abs=1e-12)
    foot = ROBOT.leg_geometry().foot
    pivot = sole_pivot((0.1, 0.05, foot.ankle_height), 0.0, foot, "L", -0.1, -0.2)  # back and left: heel, outside
    assert pivot == pytest.approx([0.1 - foot.heel, 0.05 + foot.lateral_offset + foot.width / 2, 0.0])
    pivot = sole_pivot((0.1, -0.05, 0.0), 0.0, foot, "R", 0.1, 0.2)  # forward and right: toe, outside
    assert pivot == pytest.approx([0.1 + foot.toe, -0.05 - foot.lateral_offset - foot.width / 2, 0.0])
    target = np.array([0.05, -0.05, foot.ankle_height])
    planned = reach_ground(target, pivot, rot)
    assert pivot + rot @ (planned - pivot) == pytest.approx(target, abs=1e-12)  # the tipped body puts it there
    rolled = tilt_rotation(0.0, -0.13, 0.0)  # rolled left about the left sole's outer edge
    left_edge = np.array([0.0, 0.1, 0.0])
    assert reach_ground(target, left_edge, rolled)[2] < target[2] - 0.015  # the right foot planned lower
