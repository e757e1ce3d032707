"""Walk commands and limits (engine/command.py): parsing, clamping per axis, reports once, validation."""

from __future__ import annotations

import math

import pytest

from gaitforge.engine.command import STOP, CommandClamp, WalkCommand, WalkLimits
from gaitforge.errors import GaitforgeError

LIMITS = WalkLimits(
    max_vx=0.2, max_vx_back=0.1, max_vy=0.05, max_vyaw=0.3,
    max_step_change_x=0.08, max_step_change_y=0.01, max_step_change_yaw=0.15, min_foot_gap=0.01,
)  # fmt: skip


@pytest.mark.parametrize(
    "text, expected",
    [
        ("0.1,0,0", (0.1, 0.0, 0.0)),
        ("-0.05, 0.02 ,-0.3", (-0.05, 0.02, -0.3)),
        ("0,0,0.5", (0.0, 0.0, 0.5)),
        ("1e-2,0,0", (0.01, 0.0, 0.0)),
    ],
)
def test_parse_good_strings(text, expected):
    command = WalkCommand.parse(text)
    assert command.as_tuple() == pytest.approx(expected)
    assert not command.stop


@pytest.mark.parametrize("text", ["stop", "STOP", "  Stop "])
def test_parse_stop(text):
    command = WalkCommand.parse(text)
    assert command.stop and command == STOP
    assert not command.moving


@pytest.mark.parametrize("text", ["", "0.1", "0.1,0", "0.1,0,0,0", "a,b,c", "0.1,nan,0", "inf,0,0", "0.1;0;0", "walk"])
def test_parse_bad_strings_is_one_line_error_naming_the_value(text):
    with pytest.raises(GaitforgeError) as info:
        WalkCommand.parse(text)
    message = str(info.value)
    assert "\n" not in message
    assert repr(text) in message
    assert "VX,VY,VYAW" in message


def test_moving():
    assert not WalkCommand().moving
    assert WalkCommand(0.0, 0.0, 0.1).moving
    assert WalkCommand(0.0, -0.01, 0.0).moving
    assert not WalkCommand(0.1, 0.0, 0.0, stop=True).moving


@pytest.mark.parametrize(
    "asked, expected",
    [
        ((0.5, 0.0, 0.0), (0.2, 0.0, 0.0)),  # forward beyond max_vx
        ((-0.5, 0.0, 0.0), (-0.1, 0.0, 0.0)),  # backwards limited by max_vx_back, not max_vx
        ((0.0, 0.2, 0.0), (0.0, 0.05, 0.0)),
        ((0.0, -0.2, 0.0), (0.0, -0.05, 0.0)),
        ((0.0, 0.0, 2.0), (0.0, 0.0, 0.3)),
        ((0.0, 0.0, -2.0), (0.0, 0.0, -0.3)),
        ((0.15, -0.04, 0.2), (0.15, -0.04, 0.2)),  # within: unchanged
        ((1.0, 1.0, -1.0), (0.2, 0.05, -0.3)),  # each axis alone
        ((math.nan, 0.01, 0.0), (0.0, 0.01, 0.0)),  # a NaN axis is no motion, not a NaN walk
    ],
)
def test_clamp_per_axis(asked, expected):
    got = LIMITS.clamp(WalkCommand(*asked))
    assert got.as_tuple() == pytest.approx(expected)
    assert all(math.isfinite(v) for v in got.as_tuple())


def test_clamp_keeps_a_stop():
    assert LIMITS.clamp(STOP) is STOP


def test_command_clamp_reports_each_axis_once():
    clamp = CommandClamp(LIMITS)
    assert clamp(WalkCommand(0.1, 0.0, 0.0)) == WalkCommand(0.1, 0.0, 0.0)
    assert clamp.reports == [] and clamp.clamped == 0
    clamp(WalkCommand(0.9, 0.0, 0.0))
    assert clamp.clamped == 1
    assert len(clamp.reports) == 1 and "vx=0.9" in clamp.reports[0] and "0.2" in clamp.reports[0]
    clamp(WalkCommand(0.8, 0.0, 0.0))  # vx again: counted, not reported again
    assert clamp.clamped == 2 and len(clamp.reports) == 1
    clamp(WalkCommand(-0.7, 0.3, -3.0))  # vx again (back), vy and vyaw new
    assert clamp.clamped == 3
    axes = [r.split("=")[0].split()[-1] for r in clamp.reports]
    assert axes == ["vx", "vy", "vyaw"]
    assert "rad/s" in clamp.reports[2]
    for _ in range(5):
        clamp(WalkCommand(1.0, 1.0, 1.0))
    assert len(clamp.reports) == 3 and clamp.clamped == 8
    assert all("\n" not in r for r in clamp.reports)
    clamp(STOP)
    assert clamp.clamped == 8


@pytest.mark.parametrize("name", ["max_vx", "max_vy", "max_step_change_yaw", "min_foot_gap"])
@pytest.mark.parametrize("bad", [-0.1, math.nan, math.inf, "0.1", None])
def test_limits_validation_names_the_field_and_value(name, bad):
    values = {
        "max_vx": 0.2, "max_vx_back": 0.1, "max_vy": 0.05, "max_vyaw": 0.3,
        "max_step_change_x": 0.08, "max_step_change_y": 0.01, "max_step_change_yaw": 0.15, "min_foot_gap": 0.01,
    }  # fmt: skip
    values[name] = bad
    with pytest.raises(GaitforgeError) as info:
        WalkLimits(**values)
    message = str(info.value)
    assert name in message and repr(bad) in message and "\n" not in message


def test_limits_for_gait_scale_with_the_gait():
    limits = WalkLimits.for_gait(step_length=0.1, period=1.2, hip_width=0.1)
    assert limits.max_vx == pytest.approx(1.5 * 0.1 / 0.6)
    assert limits.max_vx_back == pytest.approx(limits.max_vx / 2)
    assert limits.max_vy == pytest.approx(limits.max_vx / 2)
    assert 0 < limits.max_step_change_x <= 0.1  # the advance may change by at most the gait's step
    assert limits.min_foot_gap == pytest.approx(0.01)
    # The gait's own speed 2·Ds/T is within the limits.
    assert 2 * 0.1 / 1.2 < limits.max_vx


def test_with_overrides():
    limits = LIMITS.with_overrides({"limit_max_vx": 0.3, "max_vyaw": 0.5}, "gait file extra")
    assert limits.max_vx == 0.3 and limits.max_vyaw == 0.5 and limits.max_vy == LIMITS.max_vy
    with pytest.raises(GaitforgeError, match="gait file extra.*'limit_max_speed'"):
        LIMITS.with_overrides({"limit_max_speed": 1.0}, "gait file extra")
    with pytest.raises(GaitforgeError, match="max_vx"):
        LIMITS.with_overrides({"max_vx": -1.0}, "x")


def test_the_xy_budget_is_off_by_default_and_a_norm_of_at_least_one():
    assert LIMITS.xy_budget == 0.0
    for good in (0, 1, 2.0, 3.5):
        assert LIMITS.with_overrides({"limit_xy_budget": good}, "gait file extra").xy_budget == good
    for bad in (0.5, 1e-9, 0.999):
        with pytest.raises(GaitforgeError) as info:
            LIMITS.with_overrides({"limit_xy_budget": bad}, "gait file extra")
        message = str(info.value)
        assert "xy_budget" in message and repr(bad) in message and ">= 1" in message and "\n" not in message
    for bad in (-1.0, math.nan, math.inf, "2"):
        with pytest.raises(GaitforgeError, match="xy_budget must be a non-negative number"):
            LIMITS.with_overrides({"xy_budget": bad}, "x")


def test_the_xy_budget_comes_from_the_gait_file_extra():
    from gaitforge.engine import walk_limits  # noqa: PLC0415
    from gaitforge.plan import default_params  # noqa: PLC0415
    from gaitforge.robot import load_robot  # noqa: PLC0415

    robot = load_robot("nao-simspark")
    params = default_params(robot)
    assert walk_limits(robot, params).xy_budget == 0.0
    assert walk_limits(robot, params.replace(extra={**params.extra, "limit_xy_budget": 2})).xy_budget == 2


def test_max_reverse_step_is_unset_by_default_and_positive_when_set():
    assert LIMITS.max_reverse_step is None
    assert LIMITS.with_overrides({"limit_max_reverse_step": 0.02}, "gait file extra").max_reverse_step == 0.02
    for bad in (0, 0.0):
        with pytest.raises(GaitforgeError, match="max_reverse_step must be None or a positive number, got 0"):
            LIMITS.with_overrides({"limit_max_reverse_step": bad}, "gait file extra")
    for bad in (-0.01, math.nan, "0.02"):
        with pytest.raises(GaitforgeError, match="max_reverse_step must be a non-negative number"):
            LIMITS.with_overrides({"max_reverse_step": bad}, "x")
