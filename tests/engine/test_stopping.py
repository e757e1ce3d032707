"""A stop ramped down (engine/stopping.py), in the engine and from the gait file."""

from __future__ import annotations

import pytest

from gaitforge.engine import STOP, WalkCommand, WalkEngine
from gaitforge.engine.stopping import AGENT_STOP, StopRamp, stop_settings
from gaitforge.errors import GaitParamsError
from gaitforge.plan import default_params
from gaitforge.robot import load_robot

DT = 0.02


def test_the_ramp_brings_the_last_command_down_then_steps_in_place_then_stops():
    ramp = StopRamp(1.0, 0.5)
    assert ramp(WalkCommand(0.4, 0.1, 0.0), 0.0, True, False) == WalkCommand(0.4, 0.1, 0.0)
    assert ramp(STOP, 1.0, True, False) == WalkCommand(0.4, 0.1, 0.0)
    half = ramp(STOP, 1.5, True, False)
    assert (half.vx, half.vy) == pytest.approx((0.2, 0.05))
    assert ramp(STOP, 2.0, True, False) == WalkCommand(0.0, 0.0, 0.0)  # ramped out, steps not yet in place
    assert ramp(STOP, 2.2, True, True) == WalkCommand(0.0, 0.0, 0.0)  # in place from 2.2 s: 0.5 s more
    assert ramp(STOP, 2.6, True, True) == WalkCommand(0.0, 0.0, 0.0)
    assert ramp(STOP, 2.7, True, True) == STOP
    assert ramp(STOP, 3.0, False, True) == STOP  # standing: nothing to ramp
    assert ramp(WalkCommand(0.1, 0.0, 0.0), 3.1, False, True) == WalkCommand(0.1, 0.0, 0.0)


def test_a_scaled_ramp_is_as_short_as_the_command_it_stops_from():
    from gaitforge.engine.command import WalkLimits  # noqa: PLC0415

    limits = WalkLimits(max_vx=0.4, max_vx_back=0.2, max_vy=0.2, max_vyaw=1.0, max_step_change_x=1.0,
                        max_step_change_y=1.0, max_step_change_yaw=1.0)
    full, slow = StopRamp(1.0, 0.5, limits), StopRamp(1.0, 0.5, limits)
    full(WalkCommand(0.4, 0.0, 0.0), 0.0, True, False)  # at the limit: the whole ramp, as unscaled
    assert full(STOP, 1.0, True, False) == WalkCommand(0.4, 0.0, 0.0) and full(STOP, 1.99, True, True).vx > 0
    slow(WalkCommand(-0.05, 0.05, 0.1), 0.0, True, False)  # s = max(0.25, 0.25, 0.1) = 0.25
    assert slow.share() == pytest.approx(0.25)
    assert slow(STOP, 1.0, True, False) == WalkCommand(-0.05, 0.05, 0.1)
    assert slow(STOP, 1.125, True, False).vy == pytest.approx(0.025)  # halfway through its 0.25 s ramp
    assert slow(STOP, 1.25, True, True) == WalkCommand(0.0, 0.0, 0.0)  # in place from 1.25 s: 0.125 s more
    assert slow(STOP, 1.37, True, True) == WalkCommand(0.0, 0.0, 0.0) and slow(STOP, 1.38, True, True) == STOP
    assert StopRamp(1.0, 0.5).share() == 1.0


def test_the_engine_scales_its_stop_only_where_the_gait_file_says_so():
    robot = load_robot("nao")
    base = default_params(robot)
    plain = WalkEngine(robot, base.replace(extra={"stop_ramp": 2.0}))
    scaled = WalkEngine(robot, base.replace(extra={"stop_ramp": 2.0, "stop_scaled": 1}))
    assert plain.stop_ramp.scale_by is None and scaled.stop_ramp.scale_by is scaled.limits
    with pytest.raises(Exception, match="extra: stop_scaled must be one of 0, 1, got 0.5"):
        WalkEngine(robot, base.replace(extra={"stop_ramp": 2.0, "stop_scaled": 0.5}))


def test_settings_come_from_the_gait_file_in_periods_and_a_bad_one_is_named():
    params = default_params(load_robot("nao"))
    assert stop_settings(params) is None and stop_settings(params, AGENT_STOP) == AGENT_STOP
    assert stop_settings(params.replace(extra={"stop_ramp": 4.0})) == (4.0, AGENT_STOP[1])
    with pytest.raises(GaitParamsError, match=r"stop_on_the_spot must be .* got -1"):
        stop_settings(params.replace(extra={"stop_on_the_spot": -1.0}))


def _stop_time(engine: WalkEngine, speed: float) -> tuple[float, int]:
    for _ in range(150):
        engine.step(DT, WalkCommand(speed, 0.0, 0.0))
    steps, t0 = len(engine.step_log), engine.time
    while engine.walking and engine.time - t0 < 20.0:
        engine.step(DT, STOP)
    assert engine.standing
    return engine.time - t0, len(engine.step_log) - steps


def test_a_gait_with_a_stop_ramp_slows_down_before_it_stops_in_the_engine_itself():
    robot = load_robot("nao-simspark")
    params = default_params(robot)
    speed = 2 * params.step_length / params.period
    plain_time, plain_steps = _stop_time(WalkEngine(robot, params), speed)
    ramped = WalkEngine(robot, params.replace(extra={"stop_ramp": 3.0, "stop_on_the_spot": 0.5}))
    ramp_time, ramp_steps = _stop_time(ramped, speed)
    assert ramp_time > plain_time + 2.5 * params.period and ramp_steps > plain_steps + 4
    advances = [step.advance[0] for _, step in ramped.step_log[-ramp_steps:]]
    assert all(b <= a + 1e-12 for a, b in zip(advances, advances[1:]))  # the steps only shorten
