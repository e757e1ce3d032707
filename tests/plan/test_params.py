"""Gait parameters: defaults by rule, the gait file, validation."""

import json
import math
import re

import pytest

from gaitforge.errors import GaitParamsError
from gaitforge.plan import default_params, load_gait, resolve_params, save_gait
from gaitforge.plan.params import check_extra_keys, known_extra_key, params_from_dict
from gaitforge.robot import load_robot, preset_names


def test_thesis_defaults_are_the_thesis_values():
    p = default_params(load_robot("nao-thesis"))
    assert (p.period, p.step_length, p.hip_height, p.dt) == (1.2, 0.10, 0.24, 0.01)
    assert p.toe_off_pitch == pytest.approx(math.pi / 20) and p.heel_strike_pitch == pytest.approx(math.pi / 20)
    assert p.hip_vector == (0.06, 0.018, 0.037, 0.030, 0.009)  # Table 4-1 "before"
    assert p.key_times == (0.1, 0.3, 0.5, 0.6)


@pytest.mark.parametrize("name", [n for n in preset_names() if n != "nao-thesis"])
def test_other_robots_get_scaled_defaults(name):
    robot = load_robot(name)
    g = robot.leg_geometry()
    p = default_params(robot)
    s = g.leg_length / 0.25
    assert p.hip_height == pytest.approx(g.standing_hip_height - 0.03 * s, abs=1e-6)
    assert p.step_length == pytest.approx(0.10 * s, abs=1e-6)
    assert p.period == pytest.approx(1.2 * math.sqrt(s), abs=1e-6)
    assert p.d_xs == pytest.approx(0.6 * p.step_length, abs=1e-6)
    assert p.d_ym == pytest.approx(0.75 * g.foot.width / 2, abs=1e-6)


def test_gait_file_round_trip(tmp_path):
    robot = load_robot("nao-thesis")
    params = default_params(robot, steps=7, period=1.0)
    path = save_gait(tmp_path / "gait.json", robot, params)
    doc = json.loads(path.read_text())
    assert doc["format"] == "gaitforge.gait" and doc["version"] == 1 and doc["robot"] == "nao-thesis"
    assert resolve_params(robot, path) == params
    assert resolve_params(robot, path, steps=3).steps == 3


def test_gait_file_may_hold_only_changes(tmp_path):
    path = tmp_path / "g.json"
    path.write_text(json.dumps({"format": "gaitforge.gait", "version": 1, "params": {"d_xs": 0.04}}))
    p = resolve_params(load_robot("nao-thesis"), path)
    assert p.d_xs == 0.04 and p.period == 1.2
    assert load_gait(path) == (None, {"d_xs": 0.04})


@pytest.mark.parametrize(
    "content, message",
    [
        ("{not json", "not valid JSON"),
        ('{"format": "other", "version": 1, "params": {}}', "'format' must be"),
        ('{"format": "gaitforge.gait", "version": 9, "params": {}}', "unsupported version 9"),
        ('{"format": "gaitforge.gait", "version": 1, "params": {"perod": 1}}', "unknown gait parameter 'perod'"),
        (
            '{"format": "gaitforge.gait", "version": 1, "params": {"period": "fast"}}',
            "expected a finite number, got 'fast'",
        ),
    ],
)
def test_bad_gait_files_are_named(tmp_path, content, message):
    path = tmp_path / "bad.json"
    path.write_text(content)
    with pytest.raises(GaitParamsError, match=message):
        resolve_params(load_robot("nao-thesis"), path)


@pytest.mark.parametrize(
    "change, message",
    [
        ({"period": -1}, "period must be positive, got -1"),
        ({"dt": 1.5}, "dt 1.5 must be smaller than the period 1.2"),
        ({"steps": 0}, "steps must be at least 1"),
        ({"lift": -0.01}, "lift must not be negative"),
        ({"key_times": [0.1, 0.05, 0.5, 0.6]}, "key times must satisfy"),
        ({"smoothness": "C3"}, "C1 or C2"),
    ],
)
def test_validation_names_the_value(change, message):
    base = default_params(load_robot("nao-thesis")).to_dict()
    base.update(change)
    with pytest.raises(GaitParamsError, match=message):
        params_from_dict(base)


def test_a_choice_in_extra_is_read_and_written_by_its_name(tmp_path):
    robot = load_robot("nao")
    params = params_from_dict({"extra": {"pattern": "preview", "heading_kp": 2}})
    assert params.extra == {"pattern": 1.0, "heading_kp": 2.0}
    assert params_from_dict({"extra": {"pattern": 1}}).extra["pattern"] == 1.0  # the index reads too
    path = save_gait(tmp_path / "gait.json", robot, default_params(robot).replace(extra=params.extra))
    assert json.loads(path.read_text())["params"]["extra"] == {"pattern": "preview", "heading_kp": 2.0}
    assert resolve_params(robot, path).extra == params.extra
    with pytest.raises(GaitParamsError, match=r"unknown pattern 'zmp' \(choose from spline, preview\)"):
        params_from_dict({"extra": {"pattern": "zmp"}})
    with pytest.raises(GaitParamsError, match="expected a finite number, got 'fast'"):
        params_from_dict({"extra": {"heading_kp": "fast"}})


@pytest.mark.parametrize(("key", "close"), [
    ("heading_kpp", "'heading_kp'"), ("slow_periodd", "'slow_period'"), ("limit_max_vz", "'limit_max_vy'"),
    ("back.perod", "'back.period'"), ("step_gian", "'step_gain'"), ("hip_strategy_onyl", "'hip_strategy_only'"),
])  # fmt: skip
def test_a_misspelt_extra_key_is_an_error_naming_it_and_the_closest_known_keys(tmp_path, key, close):
    with pytest.raises(GaitParamsError, match=rf"^params\.extra: unknown extra key '{re.escape(key)}', which nothing "
                                              rf"reads: did you mean {re.escape(close)}"):  # fmt: skip
        params_from_dict({"extra": {"heading_kp": 1.0, key: 1.0}})
    path = tmp_path / "typo.json"
    path.write_text(json.dumps({"format": "gaitforge.gait", "version": 1, "params": {"extra": {key: 1.0}}}))
    with pytest.raises(GaitParamsError, match=rf"^gait file '{re.escape(str(path))}': params\.extra: .*'{key}'"):
        resolve_params(load_robot("nao"), path)


def test_a_key_nothing_is_close_to_says_so_and_known_keys_pass():
    with pytest.raises(GaitParamsError, match="unknown extra key 'zzz', which nothing reads: no known key is close"):
        params_from_dict({"extra": {"zzz": 1.0}})
    known = {"heading_kp": 1.0, "limit_max_vx": 0.1, "side.period": 0.5, "nav_max_speed": 0.2, "step_gain": 0.5,
             "hip_strategy": 1, "fb_hip_roll_kp": 0.3}  # the last an old gait file's gain, the feedback's
    assert all(known_extra_key(key) for key in known) and not known_extra_key("heading")
    params = params_from_dict({"extra": known})
    assert set(params.extra) == set(known) - {"fb_hip_roll_kp"} and params.feedback.hip_roll_kp == 0.3
    check_extra_keys({}, "nothing")
