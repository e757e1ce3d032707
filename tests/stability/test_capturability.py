"""N-step capturability of the pendulum with finite feet (gaitforge.stability.capturability), checked against
an integration of the pendulum itself."""

from __future__ import annotations

import math

import pytest

import gaitforge as gf
from gaitforge.errors import GaitforgeError
from gaitforge.stability.capturability import (
    BipedReach,
    CaptureBound,
    Stage,
    capture_bound,
    capture_radius,
    impulse_for_offset,
    push_offset,
    support,
)
from gaitforge.stability.capture import dcm_offset

W = math.sqrt(9.81 / 0.25)
SOLE = ((-0.05, -0.04), (-0.05, 0.05), (0.10, -0.04), (0.10, 0.05))  # the left sole about its ankle
BOX = (-0.09, 0.18, 0.09, 0.19)


def pendulum(xi: float, stages: list[Stage], force: float = 0.0, push_s: float = 0.0, mass: float = 1.0,
             n: int = 2000) -> bool:
    """Integrate ξ̇ = ω(ξ − p) + F/(mω) through ``stages`` (the CoP on the edge toward ξ, the ankle moved by
    each step) and say whether ξ ends within the last foot's reach: captured."""
    t = 0.0
    for stage in stages[:-1]:
        h = stage.dt / n
        for _ in range(n):
            p = max(-1.0, min(stage.cop, xi))  # the CoP as far toward ξ as the foot allows
            push = force / (mass * W) if t < push_s else 0.0
            xi += h * (W * (xi - p) + push)
            t += h
        xi -= stage.step
    return xi <= stages[-1].cop + 1e-9


def test_the_radius_is_the_closed_form_and_the_pendulum_agrees():
    r, reach, dt = 0.08, 0.15, 0.2
    x = math.exp(-W * dt)
    assert capture_radius([Stage(r, reach, dt)], W) == r  # 0 steps: within the foot
    one = capture_radius([Stage(r, reach, dt), Stage(r, reach, dt)], W)
    assert one == pytest.approx(r + reach * x)
    many = capture_radius([Stage(r, reach, dt)] * 300, W)
    assert many == pytest.approx(r + reach * x / (1 - x))
    for count in (2, 3):
        stages = [Stage(r, reach, dt)] * count
        d = capture_radius(stages, W)
        assert pendulum(d - 1e-4, stages) and not pendulum(d + 1e-3, stages)


def test_a_step_against_the_push_is_not_taken_and_alternating_feet_are_followed():
    # a step that must go 9 cm the wrong way leaves the 0-step radius: stopping is always allowed
    assert capture_radius([Stage(0.05, -0.09, 0.18), Stage(0.04, 0.19, 0.18)], W) == 0.05
    alternating = [Stage(0.05, -0.09, 0.1), Stage(0.04, 0.19, 0.1), Stage(0.05, -0.09, 0.1)]
    d = capture_radius(alternating, W)
    assert d > 0.05 and pendulum(d - 1e-4, alternating) and not pendulum(d + 1e-3, alternating)


def test_a_push_over_a_tenth_of_a_second_is_the_offset_its_formula_gives():
    mass, tau, impulse = 5.3, 0.1, 3.0
    xi_j = push_offset(impulse, mass, W, tau)
    assert push_offset(impulse, mass, W, 0.0) == pytest.approx(impulse / (mass * W))  # the instant impulse
    assert xi_j < impulse / (mass * W)  # spread over 0.1 s it is easier to catch
    assert impulse_for_offset(xi_j, mass, W, tau) == pytest.approx(impulse)
    # the pushed pendulum from rest over the ankle and a free one from xi_j: the same capture point at τ
    xi, n = 0.0, 20000
    for _ in range(n):
        xi += tau / n * (W * xi + impulse / tau / (mass * W))
    assert xi == pytest.approx(xi_j * math.exp(W * tau), rel=1e-3)


def test_support_and_the_steady_walk_capture_point():
    assert support(SOLE, (1.0, 0.0)) == 0.10 and support(SOLE, (0.0, -1.0)) == 0.04
    assert support(SOLE, (math.sqrt(0.5), math.sqrt(0.5))) == pytest.approx(0.15 * math.sqrt(0.5))
    step, width, T = 0.05, 0.1, 0.2
    x0, y0 = dcm_offset(step, width, T, W, "L")  # the bound's walk: ξ at a left stance's start
    grow = math.exp(W * T)
    # a step later, ξ lies as far from the next (right) ankle, mirrored: the walk repeats
    assert x0 * grow - step == pytest.approx(x0)
    assert y0 * grow + width == pytest.approx(-y0)
    assert y0 < 0 < x0


def _bound(step_time: float = 0.18) -> CaptureBound:
    return CaptureBound(0.25, 5.3, BipedReach(SOLE, BOX, step_time), 0.1, step=0.02, width=0.12)


def test_the_bound_moves_with_the_steps_and_their_time():
    bound = _bound()
    for d in (0, 45, 90, 135, 180):
        one, two, many = (bound.impulse(d, n) for n in (1, 2, math.inf))
        assert 0 < one <= two <= many
        assert bound.impulse(d, adjust=False) <= many  # the planned steps catch less than the moved ones
        assert _bound(0.1).impulse(d) > many  # quicker steps catch more
    assert bound.impulse(90) == pytest.approx(bound.impulse(270))  # the feet mirror
    assert bound.impulse(90) < bound.impulse(0)  # the legs may not cross: sideways is the weak side
    assert bound.impulse(0, quantile=0.0) <= bound.impulse(0)  # the worst phase against the 10 % rule


def test_bad_inputs_name_the_value():
    bound = _bound()
    with pytest.raises(GaitforgeError, match="phase must be in"):
        bound.impulse_at(0, "L", 1.2)
    with pytest.raises(GaitforgeError, match="stance foot must be 'L' or 'R', got 'X'"):
        bound.impulse_at(0, "X", 0.5)
    with pytest.raises(GaitforgeError, match="quantile must be in"):
        bound.impulse(0, quantile=1.0)
    with pytest.raises(GaitforgeError, match="phases must be a whole number >= 1, got 0"):
        bound.impulse(0, phases=0)
    with pytest.raises(GaitforgeError, match="omega must be a positive"):
        capture_radius([Stage(0.1, 0.1, 0.1)], -1.0)
    with pytest.raises(GaitforgeError, match="each step time must be > 0 s, got 0.0"):
        capture_radius([Stage(0.1, 0.1, 0.0), Stage(0.1, 0.1, 0.1)], W)
    robot = gf.load_robot("nao")
    with pytest.raises(GaitforgeError, match="step_time must be a positive number of s, got -0.1"):
        capture_bound(robot, gf.default_params(robot), step_time=-0.1)
    with pytest.raises(GaitforgeError, match="push_duration must be a number of s >= 0, got -1"):
        capture_bound(robot, gf.default_params(robot), push_duration=-1)


def test_the_bound_of_a_robot_and_gait_comes_from_its_model():
    robot = gf.load_robot("nao")
    params = gf.default_params(robot)
    bound = capture_bound(robot, params)
    assert 0.2 < bound.z_c < 0.3 and bound.mass == pytest.approx(robot.total_mass)
    assert bound.reach.step_time == pytest.approx(params.period / 2)
    foot = robot.leg_geometry().foot
    assert support(bound.reach.sole_left, (1.0, 0.0)) == pytest.approx(foot.toe)
    summary = bound.summary([0.0, 90.0])
    assert set(summary["stepping_ns"]) == {"0", "90"} and set(summary["stepping_ns"]["0"]) == {"1", "2", "inf"}
