"""What every export starts from: the rate checked, the walk planned at dt = 1 / rate, its joints solved."""

from __future__ import annotations

import json
from importlib import resources

import pytest

from gaitforge.export.common import MAX_RATE_HZ, ExportError, check_rate, export_walk
from gaitforge.plan import default_params
from gaitforge.robot import load_robot


@pytest.fixture(scope="module")
def nao():
    robot = load_robot("nao-thesis")
    return robot, default_params(robot, steps=4)


def test_no_rate_is_the_gaits_own_and_a_rate_sets_dt(nao):
    robot, params = nao
    assert check_rate(None, params) == pytest.approx(1.0 / params.dt)
    walk = export_walk(robot, params, 40.0)
    assert walk.params.dt == pytest.approx(0.025) and walk.params.steps == params.steps
    assert walk.joints.t[1] - walk.joints.t[0] == pytest.approx(0.025)
    assert len(walk.joints) == len(walk.joints.t) and tuple(walk.joints.names) == tuple(robot.leg_joint_names)


@pytest.mark.parametrize("rate, message", [
    (0.0, f"rate must be a number of Hz in (0, {MAX_RATE_HZ:g}], got 0.0"),
    (float("nan"), "rate must be a number of Hz"),
    (5000.0, "got 5000.0"),
    (0.5, "rate 0.5 Hz samples less than once per gait period"),
])
def test_a_bad_rate_is_one_line_naming_the_rate(nao, rate, message):
    with pytest.raises(ExportError) as info:
        check_rate(rate, nao[1])
    assert message in str(info.value) and "--" not in str(info.value)


def test_a_gait_beyond_the_joints_is_refused_naming_the_robot_not_the_plan_flag(nao, tmp_path):
    _, params = nao
    data = json.loads(resources.files("gaitforge.robot").joinpath("presets", "nao-thesis.json").read_text())
    for joint in data["joints"]:
        if joint["name"] == "LKneePitch":
            joint["range"] = [-0.087266, 1.2]  # the thesis gait bends it to 1.36 rad
    (tmp_path / "tight.json").write_text(json.dumps(data))
    with pytest.raises(ExportError) as info:
        export_walk(load_robot(str(tmp_path / "tight.json")), params, 50.0)
    message = str(info.value)
    assert "cannot follow this gait: LKneePitch reaches" in message and "clamp" not in message
