"""The legs as the IK reads them (gaitforge.kinematics.leg_model): structure, signs, reach, refusals."""

import json
from importlib import resources

import numpy as np
import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.kinematics.leg_model import leg_model
from gaitforge.robot import load_robot, preset_names
from gaitforge.robot.schema import robot_from_dict


def _nao_data():
    return json.loads(resources.files("gaitforge.robot").joinpath("presets", "nao.json").read_text())


@pytest.mark.parametrize("name", preset_names())
def test_presets_have_the_nao_structure_mirrored(name):
    robot = load_robot(name)
    left, right = leg_model(robot, "left"), leg_model(robot, "right")
    assert left.closed_form and right.closed_form and left.why_not == ""
    assert left.names == tuple(robot.legs["left"]) and len(left.links) == 6
    np.testing.assert_allclose(left.hip * [1, -1, 1], right.hip, atol=1e-12)  # mirrored hip points
    np.testing.assert_allclose(left.ankle_point, -left.origins[5])
    assert set(np.abs(left.signs)) == {1.0}
    shortest, longest = left.reach
    geometry = robot.leg_geometry()
    assert 0 <= shortest < longest
    assert longest == pytest.approx(np.hypot(*left.knee[[0, 2]]) + np.hypot(*left.ankle[[0, 2]]))
    assert longest == pytest.approx(geometry.thigh + geometry.shank, abs=2e-3)


def test_leg_model_is_cached_per_robot():
    robot = load_robot("nao")
    assert leg_model(robot, "left") is leg_model(robot, "left")


def test_an_offset_hip_roll_leaves_the_closed_form_and_says_why():
    data = _nao_data()
    for joint in data["joints"]:
        if joint["name"] == "LHipRoll":
            joint["origin"] = [0.0, 0.01, -0.01]
        if joint["name"] == "RHipRoll":
            joint["origin"] = [0.0, -0.01, -0.01]
    model = leg_model(robot_from_dict(data), "left")
    assert not model.closed_form
    assert "LHipRoll" in model.why_not and "offset" in model.why_not


def test_a_tilted_axis_leaves_the_closed_form():
    data = _nao_data()
    for joint in data["joints"]:
        if joint["name"] in ("LKneePitch", "RKneePitch"):
            joint["axis"] = [0.0, 0.8, 0.6]
    model = leg_model(robot_from_dict(data), "left")
    assert not model.closed_form and "not ±y" in model.why_not


def test_bad_side_is_a_one_line_error():
    with pytest.raises(GaitforgeError, match="'left' or 'right', got 'middle'"):
        leg_model(load_robot("nao"), "middle")
