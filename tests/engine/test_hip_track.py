"""The hip's track of one step and the thesis' periodic end state (engine/hip_track.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitforge.engine.footsteps import Pose2
from gaitforge.engine.hip_track import ZERO_TRACK, HipSegment, periodic_end_state, to_frame
from gaitforge.plan import default_params
from gaitforge.plan.splines import periodic_spline
from gaitforge.robot import load_robot


def test_periodic_end_state_is_the_thesis_periodic_spline():
    """The end state of a step at the gait's own advance is the thesis' periodic lateral spline at T/2."""
    robot = load_robot("nao-thesis")
    params = default_params(robot)
    width = robot.leg_geometry().hip_width
    (x, vx, ax), (y, vy, ay) = periodic_end_state(params, params.step_length, width, 1.0)
    assert x == pytest.approx(params.d_xs)
    assert y == pytest.approx(-params.d_ys)
    assert vx > 0  # moving forward through the end of the step
    # Advancing zero: the hip x rests (0 velocity) and only the lateral sway remains.
    (x0, vx0, ax0), _ = periodic_end_state(params, 0.0, width, 1.0)
    assert (x0, vx0, ax0) == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)
    # Mirrored support: y mirrored.
    _, (ym, vym, aym) = periodic_end_state(params, params.step_length, width, -1.0)
    assert (ym, vym, aym) == pytest.approx((-y, -vy, -ay))
    # Cross-check the lateral velocity with a periodic spline built here from 3.18's key points.
    k1, k2 = params.key_times[0], params.key_times[1]
    h = width / 2
    T = params.period
    values = [-h + params.d_ys, h - params.d_ym, h - params.d_ye, h - params.d_ys, -h + params.d_ym,
              -h + params.d_ye, -h + params.d_ys]  # fmt: skip
    spline = periodic_spline(T * np.array([0.0, k1, k2, 0.5, 0.5 + k1, 0.5 + k2, 1.0]), values)
    assert vy == pytest.approx(float(spline(T / 2, 1)))



def test_a_segment_states_are_its_splines_in_the_world():
    """A segment in a turned frame: its world state is the local splines' rotated and shifted, to_frame undoes it."""
    frame = Pose2(0.3, -0.1, math.pi / 2)
    x = HipSegment(0.0, 1.0, frame, ZERO_TRACK, ZERO_TRACK, ZERO_TRACK)
    (px, vx, ax), (py, vy, ay), (yaw, _, _) = x.state(0.5)
    assert (px, py, yaw) == pytest.approx((0.3, -0.1, math.pi / 2)) and (vx, vy, ax, ay) == pytest.approx((0, 0, 0, 0))
    world = ((1.0, 0.2, 0.0), (2.0, 0.0, 0.1), (0.5, 0.0, 0.0))
    local = to_frame(world, frame)
    # (1, 2) seen from (0.3, -0.1) facing +y: 2.1 ahead, 0.7 to the right; rates rotated alike
    assert local[0][0] == pytest.approx(2.1) and local[1][0] == pytest.approx(-0.7)
    assert (local[0][1], local[1][1]) == pytest.approx((0.0, -0.2)) and local[2][0] == pytest.approx(0.5 - math.pi / 2)
