"""CMA-ES: cma's default population, a start where asked, its options checked, the unit cube inside the box."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.optimize import Bounds, make_optimizer
from gaitforge.optimize.cma_es import CMAES, default_popsize


@pytest.mark.parametrize("d, expected", [(2, 6), (5, 8), (10, 10), (18, 12)])
def test_the_default_population_is_cmas_four_plus_three_ln_d(d, expected):
    assert default_popsize(d) == expected == 4 + math.floor(3 * math.log(d))
    box = Bounds(np.zeros(d), np.ones(d), tuple(f"p{k}" for k in range(d)))
    assert CMAES(box, budget=100 * expected, seed=0).popsize == expected


def test_a_given_start_centres_the_first_generation_there(box):
    x0 = [1.5, -1.5, 0.5, 1.0, 2.5]
    opt = make_optimizer("cma", box, seed=3, budget=8000, popsize=1000, x0=x0, sigma0=0.01)
    X = opt.ask()
    # σ0 = 1 % of the box width: the mean of 1000 samples lies within a few 0.01·width/sqrt(1000) of x0
    assert np.allclose(X.mean(axis=0), x0, atol=0.01 * box.width.max())
    assert np.all(box.contains(X))


@pytest.mark.parametrize("options, message", [
    ({"sigma0": 0.0}, "sigma0 (a fraction of the box width) must be in (0, 1], got 0.0"),
    ({"sigma0": 1.5}, "must be in (0, 1], got 1.5"),
    ({"x0": [9.0, 0, 0, 0, 0]}, "x0 [9.0, 0.0, 0.0, 0.0, 0.0] must be 5 values inside"),
    ({"x0": [0.0, 0.0]}, "must be 5 values inside"),
])
def test_bad_options_are_one_line_errors(box, options, message):
    with pytest.raises(GaitforgeError) as info:
        make_optimizer("cma", box, seed=0, budget=80, **options)
    assert message in str(info.value)


def test_one_parameter_is_refused_with_the_reason():
    line = Bounds(np.array([0.0]), np.array([1.0]), ("d_xs",))
    with pytest.raises(GaitforgeError, match="cma needs at least 2 parameters"):
        make_optimizer("cma", line, seed=0, budget=80)


def test_its_checkpoint_records_the_options_it_was_built_with(box):
    opt = make_optimizer("cma", box, seed=1, budget=80, sigma0=0.2, x0=[0.0] * 5)
    state = opt.state_dict()
    assert state["config"] == {"sigma0": 0.2, "x0": [0.0] * 5} and state["popsize"] == 8
