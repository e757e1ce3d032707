"""One roll-out: its settings checked, its scores as the module docstring gives them, a pushed walk measured."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.optimize.rollout import COT_CAP, DEFAULT_WEIGHTS, FALL_PENALTY, Rollout, RolloutSettings, rollout
from gaitforge.optimize.sim_objectives import engine_controller
from gaitforge.plan.params import default_params
from gaitforge.robot import load_robot
from gaitforge.sim.program import constant_program
from gaitforge.sim.runner import Simulator


def _rollout(**changes) -> Rollout:
    base = dict(fell=False, fall_time=None, time_s=10.0, distance_m=1.5, steps=20, energy_j=30.0, cot=0.8,
                min_margin_m=0.002, low_margin_m=0.01, flight_fraction=0.0, push=(10.0, 4.0, 0.5))
    return Rollout(**{**base, **changes})


def test_a_walk_that_stays_up_scores_speed_margin_and_minus_the_cost_of_transport():
    scores = _rollout().scores(10.0)
    assert scores == {"speed": pytest.approx(0.15), "stability": 0.01, "energy": -0.8}
    assert _rollout(cot=math.inf).scores(10.0)["energy"] == -COT_CAP  # capped, also for no distance


def test_a_fall_scores_below_any_walk_later_falls_higher():
    early = _rollout(fell=True, fall_time=2.0, distance_m=0.3).scores(10.0)
    late = _rollout(fell=True, fall_time=8.0, distance_m=1.2).scores(10.0)
    assert early["speed"] == pytest.approx(0.03 - FALL_PENALTY["speed"])
    assert early["stability"] == pytest.approx(-0.1 * (2 - 0.2))
    assert early["energy"] == pytest.approx(-COT_CAP - 20 * (1 - 0.2))
    for key in ("speed", "stability", "energy"):
        assert early[key] < late[key] < _rollout(cot=COT_CAP, low_margin_m=-0.05, distance_m=0.0).scores(10.0)[key] \
            or key == "speed"
    assert late["speed"] < 0 < _rollout(distance_m=0.01).scores(10.0)["speed"]


@pytest.mark.parametrize("changes, message", [
    ({"horizon": 0.5}, "horizon must be at least 1 s, got 0.5"),
    ({"rollouts": 0}, "rollouts must be a positive integer, got 0"),
    ({"rollouts": True}, "rollouts must be a positive integer, got True"),
    ({"push": -0.1}, "push must be a non-negative fraction of the weight, got -0.1"),
    ({"margin_quantile": 0.5}, "margin quantile must be in [0, 0.5)"),
    ({"weights": {"comfort": 1.0}}, "unknown weight 'comfort'"),
    ({"weights": {"speed": math.nan}}, "weight speed must be finite"),
])
def test_bad_settings_are_one_line_errors_naming_the_setting(changes, message):
    with pytest.raises(GaitforgeError) as info:
        RolloutSettings(**changes)
    assert message in str(info.value) and "--" not in str(info.value)


def test_weights_not_given_keep_their_defaults():
    settings = RolloutSettings(weights={"energy": 0.1})
    assert settings.weights == {**DEFAULT_WEIGHTS, "energy": 0.1}
    assert settings.to_dict()["weights"] == settings.weights


@pytest.mark.slow
def test_a_pushed_roll_out_is_drawn_from_its_generator_and_measured():
    robot = load_robot("nao")
    params = default_params(robot)
    sim = Simulator(robot)
    program = constant_program(robot.leg_joint_names, np.zeros(len(robot.leg_joint_names)))
    settings = RolloutSettings(horizon=2.0, rollouts=1, push=0.1)
    controller = engine_controller(sim, robot, params)
    a = rollout(sim, program, settings, np.random.default_rng([5, 0]), controller())
    b = rollout(sim, program, settings, np.random.default_rng([5, 0]), controller())
    assert a == b  # the same generator: the same push, the same walk
    force, start, _ = a.push
    assert 0.5 * 0.1 * sim.weight <= force <= 0.1 * sim.weight and 1.0 <= start <= 1.0 + 1e-9  # horizon 2: at 1 s
    assert not a.fell and a.time_s == pytest.approx(2.0) and a.min_margin_m <= a.low_margin_m
    unpushed = rollout(sim, program, settings, None, controller())
    assert unpushed.push == (0.0, math.inf, 0.0)
