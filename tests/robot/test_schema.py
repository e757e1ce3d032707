"""A broken robot description fails with a RobotDescriptionError that names the field and value."""

from __future__ import annotations

import copy
import json
import re
from importlib import resources

import pytest

from gaitforge.errors import RobotDescriptionError
from gaitforge.robot.catalog import PRESET_DIR
from gaitforge.robot.schema import FallRule, robot_from_dict


@pytest.fixture
def thesis() -> dict:
    """A fresh copy of the nao-thesis preset's JSON, to break one thing in."""
    text = resources.files("gaitforge.robot").joinpath("presets", "nao-thesis.json").read_text()
    return copy.deepcopy(json.loads(text))


def index(items: list[dict], name: str) -> int:
    return next(i for i, item in enumerate(items) if item["name"] == name)


def fails(data: dict, *patterns: str) -> str:
    with pytest.raises(RobotDescriptionError) as info:
        robot_from_dict(data)
    message = str(info.value)
    for pattern in patterns:
        assert re.search(pattern, message), f"{pattern!r} not in {message!r}"
    return message


def test_the_unbroken_copy_is_valid(thesis):
    assert robot_from_dict(thesis).name == "nao-thesis"


def test_missing_link_mass(thesis):
    i = index(thesis["links"], "l_thigh")
    del thesis["links"][i]["mass"]
    fails(thesis, rf"links\[{i}\] \(l_thigh\)", r"missing field 'mass'")


def test_missing_top_level_field(thesis):
    del thesis["legs"]
    fails(thesis, r"missing field 'legs'")


def test_missing_joint_axis(thesis):
    i = index(thesis["joints"], "LKneePitch")
    del thesis["joints"][i]["axis"]
    fails(thesis, rf"joints\[{i}\] \(LKneePitch\)", r"missing field 'axis'")


def test_missing_foot_field(thesis):
    del thesis["foot"]["ankle_height"]
    fails(thesis, r"foot", r"missing field 'ankle_height'")


def test_negative_mass(thesis):
    i = index(thesis["links"], "l_shank")
    thesis["links"][i]["mass"] = -0.423
    fails(thesis, r"\(l_shank\)\.mass", r"must not be negative", r"-0\.423")


def test_mass_that_is_not_a_number(thesis):
    thesis["links"][0]["mass"] = "heavy"
    fails(thesis, r"\(upper_body\)\.mass", r"expected a number", r"'heavy'")


def test_negative_principal_inertia(thesis):
    i = index(thesis["links"], "l_foot")
    thesis["links"][i]["inertia"][1] = -1e-4
    fails(thesis, r"\(l_foot\)\.inertia", r"must not be negative")


def test_zero_axis(thesis):
    i = index(thesis["joints"], "LHipRoll")
    thesis["joints"][i]["axis"] = [0, 0, 0]
    fails(thesis, rf"joints\[{i}\] \(LHipRoll\)\.axis", r"must not be zero", r"\[0\.0, 0\.0, 0\.0\]")


def test_axis_of_the_wrong_length(thesis):
    i = index(thesis["joints"], "LHipRoll")
    thesis["joints"][i]["axis"] = [1, 0]
    fails(thesis, r"\(LHipRoll\)\.axis", r"expected a list of 3 numbers")


@pytest.mark.parametrize("low, high", [(0.5, 0.5), (1.0, -1.0)])
def test_range_low_not_below_high(thesis, low, high):
    i = index(thesis["joints"], "LHipPitch")
    thesis["joints"][i]["range"] = [low, high]
    fails(thesis, r"\(LHipPitch\)\.range", rf"lower {low} must be below upper {high}")


def test_nonpositive_max_speed(thesis):
    i = index(thesis["joints"], "RKneePitch")
    thesis["joints"][i]["max_speed"] = 0
    fails(thesis, r"\(RKneePitch\)\.max_speed", r"must be positive", r"got 0")


def test_unknown_parent_link(thesis):
    i = index(thesis["joints"], "LHipRoll")
    thesis["joints"][i]["parent"] = "l_pelvic"
    fails(thesis, r"joint 'LHipRoll'", r"unknown link 'l_pelvic'")


def test_unknown_child_link(thesis):
    i = index(thesis["joints"], "RAnkleRoll")
    thesis["joints"][i]["child"] = "r_toe"
    fails(thesis, r"joint 'RAnkleRoll'", r"unknown link 'r_toe'")


def test_unknown_root(thesis):
    thesis["root"] = "pelvis"
    fails(thesis, r"root", r"'pelvis'")


def test_link_with_two_parents(thesis):
    i = index(thesis["joints"], "RHipYawPitch")
    thesis["joints"][i]["child"] = "l_pelvis"
    fails(thesis, r"link 'l_pelvis' has more than one parent joint")


def test_duplicate_link_names(thesis):
    thesis["links"].append(copy.deepcopy(thesis["links"][0]))
    fails(thesis, r"duplicate link names", r"upper_body")


def test_leg_chain_of_five_joints(thesis):
    thesis["legs"]["left"] = thesis["legs"]["left"][:5]
    fails(thesis, r"legs\.left", r"expected 6 joints, got 5")


def test_leg_chain_with_an_unknown_joint(thesis):
    thesis["legs"]["right"][3] = "RKnee"
    fails(thesis, r"legs\.right", r"unknown joint 'RKnee'")


def test_right_leg_that_does_not_mirror_the_left(thesis):
    i = index(thesis["joints"], "RKneePitch")
    thesis["joints"][i]["origin"] = [0, 0, -0.15]
    fails(thesis, r"right leg does not mirror the left", r"'LKneePitch'")


def test_foot_heel_and_toe_must_add_up(thesis):
    thesis["foot"]["toe"] = 0.10
    fails(thesis, r"foot", r"heel 0\.04 \+ toe 0\.1 must equal length 0\.16")


def test_unsupported_schema_version(thesis):
    thesis["schema_version"] = 2
    fails(thesis, r"schema_version", r"unsupported version 2")


def test_server_mapping_for_an_unknown_joint(thesis):
    thesis["servers"] = {"rcssserver3d": {"joints": {"LKnee": {"effector": "lle4", "perceptor": "llj4"}}}}
    fails(thesis, r"servers\.rcssserver3d\.joints", r"unknown joint 'LKnee'")


def test_server_mapping_without_a_perceptor(thesis):
    thesis["servers"] = {"rcssserver3d": {"joints": {"LKneePitch": {"effector": "lle4"}}}}
    fails(thesis, r"servers\.rcssserver3d\.joints\.LKneePitch", r"missing field 'perceptor'")


def test_a_loop_of_leg_joints_is_rejected_not_walked_forever(thesis):
    # LHipYawPitch now hangs from the left foot: the left leg is a ring that never reaches the root
    i = index(thesis["joints"], "LHipYawPitch")
    thesis["joints"][i]["parent"] = "l_foot"
    fails(thesis, r"'LHipYawPitch'|'LHipRoll'|'LHipPitch'", r"loop of joints", r"'upper_body'")


def test_a_leg_that_hangs_from_a_detached_link_is_rejected(thesis):
    thesis["links"].append({"name": "floating", "mass": 0.0})
    i = index(thesis["joints"], "LHipYawPitch")
    thesis["joints"][i]["parent"] = "floating"
    fails(thesis, r"link 'floating'", r"not connected to the root 'upper_body'")


def test_the_fall_rule_is_read_defaulted_and_checked(thesis):
    assert robot_from_dict(thesis).fall == FallRule(0.6, 0.5)
    del thesis["fall"]
    assert robot_from_dict(thesis).fall == FallRule()  # magmaChallenge's unless stated
    thesis["fall"] = {"up": 0.7}
    assert robot_from_dict(thesis).fall == FallRule(up=0.7, height=0.5)
    thesis["fall"] = {"up": 1.5}
    fails(thesis, r"robot\.fall\.up: must be between -1 and 1", "1.5")
    thesis["fall"] = {"height": 0}
    fails(thesis, r"robot\.fall\.height: must be a fraction", "got 0")
    thesis["fall"] = {"tilt": 0.5}
    fails(thesis, r"robot\.fall: unknown field 'tilt'")
    thesis["fall"] = 0.6
    fails(thesis, r"robot\.fall: expected an object")


def test_the_fall_rule_names_a_tilt_first_then_a_low_torso():
    rule = FallRule(up=0.6, height=0.5)
    assert rule.reason(0.99, 0.30, 0.32) is None
    assert rule.reason(0.59, 0.10, 0.32) == "tilt"
    assert rule.reason(0.61, 0.159, 0.32) == "height"
    assert rule.reason(0.61, 0.16, 0.32) is None  # at exactly half: still up


def test_parent_joint_is_the_joint_carrying_a_link_and_none_for_the_root(thesis):
    robot = robot_from_dict(thesis)
    for joint in robot.joints:
        assert robot.parent_joint(joint.child) is joint
    assert robot.parent_joint(robot.root) is None


def test_the_rest_pose_is_checked_against_the_joints(tmp_path):
    data = json.loads(resources.files("gaitforge.robot").joinpath(PRESET_DIR, "nao.json").read_text())
    assert robot_from_dict(data).rest_pose["LShoulderPitch"] == pytest.approx(1.5707963267948966)
    for pose, message in (({"LKneePitch": 0.0}, "'LKneePitch' is not a joint outside the legs"),
                          ({"Nope": 0.0}, "'Nope' is not a joint outside the legs"),
                          ({"LShoulderPitch": 9.0}, r"LShoulderPitch: 9.0 rad is outside the joint's range")):
        with pytest.raises(RobotDescriptionError, match=message):
            robot_from_dict({**data, "rest_pose": pose})
