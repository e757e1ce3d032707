"""The footstep sequence of a straight walk (plan/footsteps.py)."""

from __future__ import annotations

import pytest

from gaitforge.errors import GaitParamsError
from gaitforge.plan import default_params
from gaitforge.plan.footsteps import straight_walk
from gaitforge.robot import load_robot

HEEL, WIDTH = 0.03, 0.1


@pytest.fixture(scope="module")
def robot():
    return load_robot("nao-thesis")


@pytest.mark.parametrize("steps", [2, 3, 4, 7, 10])
def test_each_foots_travels_sum_to_n_minus_one_step_lengths(robot, steps):
    """The walk covers (N − 1)·Ds: each foot's swings add up to that, both feet's to twice it."""
    params = default_params(robot, steps=steps)
    walk = straight_walk(params, HEEL, WIDTH)
    assert len(walk) == steps
    for foot in "LR":
        travel = sum(s.travel for s in walk if s.foot == foot)
        assert travel == pytest.approx((steps - 1) * params.step_length, abs=1e-12), foot
    assert sum(s.travel for s in walk) == pytest.approx(2 * (steps - 1) * params.step_length, abs=1e-12)
    ds = params.step_length
    assert [s.travel for s in walk] == pytest.approx([ds] + [2 * ds] * (steps - 2) + [ds])


def test_feet_alternate_right_first_and_end_side_by_side(robot):
    params = default_params(robot, steps=6)
    walk = straight_walk(params, HEEL, WIDTH)
    assert [s.foot for s in walk] == ["R", "L", "R", "L", "R", "L"]
    assert [s.index for s in walk] == list(range(6))
    last = {s.foot: s.end for s in walk}
    assert last["L"][0] == pytest.approx(last["R"][0])  # the feet come together
    assert last["L"][0] == pytest.approx(HEEL + 5 * params.step_length)
    for s in walk:  # a straight walk: each foot keeps its side and lands straight
        assert s.start[1] == s.end[1] == (WIDTH / 2 if s.foot == "L" else -WIDTH / 2)
        assert s.yaw == 0.0


def test_each_swing_starts_where_that_foot_last_landed(robot):
    walk = straight_walk(default_params(robot, steps=8), HEEL, WIDTH)
    where = {"L": (HEEL, WIDTH / 2), "R": (HEEL, -WIDTH / 2)}
    for s in walk:
        assert s.start == pytest.approx(where[s.foot])
        where[s.foot] = s.end


def test_heel_offs_are_half_a_period_apart_after_the_standing_time(robot):
    params = default_params(robot, steps=5)
    walk = straight_walk(params, HEEL, WIDTH)
    expected = [params.start_time * params.period + k * params.period / 2 for k in range(5)]
    assert [s.heel_off for s in walk] == pytest.approx(expected)


def test_fewer_than_two_steps_is_a_one_line_error(robot):
    params = default_params(robot, steps=4).replace(steps=1)
    with pytest.raises(GaitParamsError, match="at least 2.*got 1"):
        straight_walk(params, HEEL, WIDTH)
