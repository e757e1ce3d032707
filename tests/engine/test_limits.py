"""The walk limits (engine/limits.py): scaled from the gait, the sideways limit from the legs' reach."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gaitforge.engine.command import WalkLimits
from gaitforge.engine.limits import side_step_legs, walk_limits
from gaitforge.errors import GaitforgeError
from gaitforge.plan import default_params
from gaitforge.robot import load_robot


@pytest.mark.parametrize("name", ["nao", "nao-simspark", "K1"])
def test_limits_scale_with_the_gait_and_the_side_step_fits_the_legs(name):
    robot = load_robot(name)
    params = default_params(robot)
    limits = walk_limits(robot, params)
    scaled = WalkLimits.for_gait(params.step_length, params.period, params.step_width or robot.leg_geometry().hip_width)
    assert limits.max_vx == scaled.max_vx and limits.max_vyaw == scaled.max_vyaw
    assert 0 < limits.max_vy <= scaled.max_vy
    advance = limits.max_vy * params.period / 2
    geometry = robot.leg_geometry()
    legs = side_step_legs(params, geometry.foot, params.step_width or geometry.hip_width, geometry.hip_width, advance)
    for roll, reach in legs.values():
        assert np.isfinite(roll).all() and reach.max() <= 0.97 * geometry.leg_length + 1e-9


def test_a_gait_files_limits_override_and_an_unknown_one_is_named():
    robot = load_robot("nao")
    params = default_params(robot)
    custom = dataclasses.replace(params, extra={"limit_max_vx": 0.05})
    assert walk_limits(robot, custom).max_vx == 0.05
    with pytest.raises(GaitforgeError, match="limit_max_speed"):
        walk_limits(robot, dataclasses.replace(params, extra={"limit_max_speed": 0.05}))


def test_a_side_step_opens_the_leading_leg_and_closes_the_other():
    robot = load_robot("nao")
    params = default_params(robot)
    geometry = robot.leg_geometry()
    legs = side_step_legs(params, geometry.foot, geometry.hip_width, geometry.hip_width, 0.02)
    (left_roll, _), (right_roll, _) = legs["L"], legs["R"]
    assert left_roll.max() > right_roll.max()  # the left foot leads the side step to the left
