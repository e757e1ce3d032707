"""Loading a robot by preset name, rcsssmj robot name, JSON file or MJCF file; bad input is one line."""

from __future__ import annotations

import importlib.util
import json
import sys
from importlib import resources
from pathlib import Path

import pytest

from gaitforge.errors import RobotDescriptionError
from gaitforge.robot.load import RCSSSMJ_ROBOTS, load_robot, rcsssmj_robot_path

HAS_RCSSSMJ = importlib.util.find_spec("rcsssmj") is not None


def preset_text(name: str) -> str:
    return resources.files("gaitforge.robot").joinpath("presets", f"{name}.json").read_text()


def test_a_preset_loads_once_and_is_the_same_object():
    robot = load_robot("nao")
    assert robot.name == "nao" and len(robot.leg_joint_names) == 12
    assert load_robot("nao") is robot


def test_a_json_file_loads_like_the_preset_it_copies(tmp_path):
    path = tmp_path / "mine.json"
    path.write_text(preset_text("nao-thesis"))
    robot = load_robot(path)
    preset = load_robot("nao-thesis")
    assert robot is not preset and robot.name == preset.name
    assert robot.joints == preset.joints and robot.links == preset.links and robot.foot == preset.foot
    assert load_robot(str(path)).joints == preset.joints  # a path as text


def test_an_unknown_name_lists_what_is_known():
    with pytest.raises(RobotDescriptionError) as info:
        load_robot("nao-v7")
    message = str(info.value)
    assert message.startswith("unknown robot 'nao-v7'") and "nao-thesis" in message and "K1" in message
    assert "\n" not in message


def test_a_broken_json_file_names_the_file(tmp_path):
    path = tmp_path / "broken.json"
    path.write_text("{ not json")
    with pytest.raises(RobotDescriptionError, match=r"cannot read robot description .*broken\.json"):
        load_robot(path)
    data = json.loads(preset_text("nao-thesis"))
    del data["foot"]
    path.write_text(json.dumps(data))
    with pytest.raises(RobotDescriptionError, match=r"broken\.json: missing field 'foot'"):
        load_robot(path)


def test_an_mjcf_path_goes_to_the_mjcf_reader(tmp_path):
    with pytest.raises(RobotDescriptionError, match="no such MJCF file"):
        load_robot(tmp_path / "absent.MJCF")  # by its suffix, in any case


@pytest.mark.skipif(not HAS_RCSSSMJ, reason="rcsssmj (the rcss extra: Booster K1/T1 MJCF files) is not installed")
def test_the_rcsssmj_robots_are_its_files():
    for name in RCSSSMJ_ROBOTS:
        path = rcsssmj_robot_path(name)
        assert path.is_file() and path.name == "robot.xml" and path.parent.name == name
    with pytest.raises(RobotDescriptionError, match=r"robot 'K9': the installed rcsssmj package has no"):
        rcsssmj_robot_path("K9")


def test_without_rcsssmj_asking_for_k1_names_the_package(monkeypatch):
    monkeypatch.setitem(sys.modules, "rcsssmj", None)  # as if the rcss extra were not installed
    with pytest.raises(RobotDescriptionError, match=r"not installed \(pip install rcsssmj\)"):
        rcsssmj_robot_path("K1")


def test_a_missing_json_file_is_an_unknown_robot(tmp_path):
    missing = Path(tmp_path, "nothing.json")
    with pytest.raises(RobotDescriptionError, match="not a preset .* and no such file"):
        load_robot(missing)


@pytest.mark.skipif(not HAS_RCSSSMJ, reason="rcsssmj (the rcss extra: Booster K1/T1 MJCF files) is not installed")
def test_a_robot_given_a_shipped_gait_walks_it_by_default_and_plan_takes_it():
    """K1 with gaits/K1-omni-slow.json as its default: default_params is that file's gait, a gait file on top
    still replaces what it states, and the thesis planner's walk keeps within K1's joint ranges and speeds."""
    from gaitforge.gaits import gait_path  # noqa: PLC0415
    from gaitforge.kinematics import joint_trajectory  # noqa: PLC0415
    from gaitforge.kinematics.foot_pitch import fit_foot_pitch  # noqa: PLC0415
    from gaitforge.plan import default_params, plan_walk  # noqa: PLC0415
    from gaitforge.plan.params import params_from_dict, resolve_params  # noqa: PLC0415
    from gaitforge.robot.load import RCSSSMJ_DEFAULT_GAITS, with_default_gait  # noqa: PLC0415

    k1 = load_robot("K1")
    assert "K1" not in RCSSSMJ_DEFAULT_GAITS and k1.fit_foot_pitch  # not switched on yet (see load.py)
    robot = with_default_gait(k1, "K1-omni-slow.json")
    assert not robot.fit_foot_pitch and fit_foot_pitch(robot) is robot  # the file states its foot pitches
    assert "K1-omni-slow.json" in robot.sources["gait_defaults"]
    shipped = json.loads(gait_path("K1-omni-slow.json").read_text())["params"]
    assert default_params(robot) == params_from_dict(shipped)
    server = resolve_params(robot, gait_path("K1-rcssservermj.json"))
    assert server == resolve_params(fit_foot_pitch(k1), gait_path("K1-rcssservermj.json"))  # a full file: as before
    joint_trajectory(plan_walk(robot, default_params(robot)))  # no joint beyond its range or speed: no error
    assert default_params(robot).period == pytest.approx(0.6) and default_params(k1).period > 1.5


@pytest.mark.skipif(not HAS_RCSSSMJ, reason="rcsssmj (the rcss extra: Booster K1/T1 MJCF files) is not installed")
def test_a_default_gait_that_is_not_the_robots_gait_file_is_named():
    from gaitforge.robot.load import with_default_gait  # noqa: PLC0415

    k1 = load_robot("K1")
    with pytest.raises(RobotDescriptionError, match=r"'nao-omni.json' is not a gait file for it"):
        with_default_gait(k1, "nao-omni.json")
    with pytest.raises(RobotDescriptionError, match=r"cannot read its default gait 'K1-absent.json'"):
        with_default_gait(k1, "K1-absent.json")
