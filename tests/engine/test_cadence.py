"""A cadence that follows the speed (engine/cadence.py) and the engine's steps under it."""

from __future__ import annotations

import numpy as np
import pytest

from gaitforge.engine import STOP, WalkCommand, WalkEngine
from gaitforge.engine.cadence import QUANTUM, Cadence
from gaitforge.errors import GaitforgeError, GaitParamsError
from gaitforge.plan import default_params
from gaitforge.robot import load_robot

DT = 0.02


@pytest.fixture(scope="module")
def robot():
    return load_robot("nao-simspark")


@pytest.fixture(scope="module")
def params(robot):
    base = default_params(robot)
    return base.replace(extra={**base.extra, "slow_period": 1.5 * base.period})


def _step_durations(engine: WalkEngine, command: WalkCommand, seconds: float) -> list[float]:
    for _ in range(int(round(seconds / DT))):
        engine.step(DT, command)
    times = [t for t, _ in engine.step_log]
    return list(np.diff(times))


def test_no_slow_period_is_the_thesis_single_period(robot):
    assert Cadence.from_params(default_params(robot)) is None


def test_period_falls_linearly_from_slow_to_the_gait_period(params):
    cadence = Cadence.from_params(params)
    ds = params.step_length
    assert cadence.period_for(0.0, ds) == pytest.approx(1.5 * params.period, abs=QUANTUM)
    assert cadence.period_for(ds, ds) == params.period
    assert cadence.period_for(-2 * ds, ds) == params.period
    half = cadence.period_for(ds / 2, ds)
    assert half == pytest.approx(1.25 * params.period, abs=QUANTUM / 2 + 1e-12)
    assert cadence.period_for(0.1 * ds, ds) > half > cadence.period_for(0.9 * ds, ds)


@pytest.mark.parametrize("slow", [-1.0, 0.0, float("nan"), 100.0])
def test_a_slow_period_outside_its_range_is_refused_by_value(robot, slow):
    base = default_params(robot)
    with pytest.raises(GaitParamsError, match="slow_period"):
        Cadence.from_params(base.replace(extra={"slow_period": slow}))


def test_slow_walk_takes_slower_and_longer_steps(robot, params):
    speed = 2 * params.step_length / params.period
    slow = WalkEngine(robot, params)
    durations = _step_durations(slow, WalkCommand(speed / 2, 0.0, 0.0), 6.0)
    steady = durations[3:]
    expected = slow.cadence.period_for(params.step_length / 2, params.step_length) / 2
    assert steady == pytest.approx([expected] * len(steady), abs=1e-9)
    plain = WalkEngine(robot, default_params(robot))
    plain_steps = _step_durations(plain, WalkCommand(speed / 2, 0.0, 0.0), 6.0)[3:]
    assert plain_steps == pytest.approx([params.period / 2] * len(plain_steps), abs=1e-9)
    # The same speed with slower steps: each step advances further.
    assert slow.step_log[-1][1].advance[0] > plain.step_log[-1][1].advance[0] * 1.2


def test_full_speed_keeps_the_gait_period_and_the_stop_slows_it(robot, params):
    speed = 2 * params.step_length / params.period
    engine = WalkEngine(robot, params)
    fast = _step_durations(engine, WalkCommand(speed, 0.0, 0.0), 4.0)[3:]
    assert fast == pytest.approx([params.period / 2] * len(fast), abs=1e-9)
    stop_step = None
    for _ in range(200):
        engine.step(DT, STOP)
        if engine.stopping and stop_step is None:
            stop_step = engine.pattern.segment.duration
    assert engine.standing
    # The stop step (half a cycle, then the rest of start_time cycles) at the slow cadence.
    slow = engine.cadence.slow_period
    assert stop_step == pytest.approx(slow / 2 + params.start_time * slow, abs=QUANTUM)


def test_a_walks_first_steps_are_slow_while_the_limits_keep_them_short(robot, params):
    speed = 2 * params.step_length / params.period
    limited = params.replace(extra={**params.extra, "limit_max_start_step": 0.25 * params.step_length,
                                    "limit_max_step_change_x": 0.25 * params.step_length})  # fmt: skip
    engine = WalkEngine(robot, limited)
    durations = _step_durations(engine, WalkCommand(speed, 0.0, 0.0), 8.0)
    assert durations[1] > durations[2] > durations[3]  # speeding up: the cadence too
    assert durations[-1] == pytest.approx(params.period / 2, abs=1e-9)


def test_cadence_walk_is_deterministic_and_finite(robot, params):
    runs = []
    for _ in range(2):
        engine = WalkEngine(robot, params)
        rows = [engine.step(DT, WalkCommand(0.05 * (k // 25 % 5), 0.0, 0.0)).angles for k in range(400)]
        runs.append(np.array(rows))
    assert np.isfinite(runs[0]).all()
    assert np.array_equal(runs[0], runs[1])


def test_cadence_needs_the_spline_pattern(robot, params):
    with pytest.raises(GaitforgeError, match="slow_period.*preview"):
        WalkEngine(robot, params, pattern="preview")


def test_at_the_gaits_own_speed_the_cadence_changes_nothing(robot, params):
    speed = 2 * params.step_length / params.period
    runs = []
    for gait in (params, default_params(robot)):
        engine = WalkEngine(robot, gait)
        runs.append(np.array([engine.step(DT, WalkCommand(speed, 0.0, 0.0)).angles for _ in range(300)]))
    assert np.array_equal(runs[0], runs[1])
