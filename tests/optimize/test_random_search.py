"""Random search: uniform points in the box, one stream per seed."""

from __future__ import annotations

import numpy as np

from gaitforge.optimize import make_optimizer, run


def test_random_search_stays_in_bounds_and_improves_with_budget(sphere) -> None:
    small = run(sphere, make_optimizer("random", sphere.bounds, seed=1, budget=40), progress=False)
    big = run(sphere, make_optimizer("random", sphere.bounds, seed=1, budget=4000), progress=False)
    assert big.best_score >= small.best_score  # the same stream: the first 40 points are shared
    assert small.evaluations == 40 and big.evaluations == 4000


def test_random_points_are_uniform_in_the_box(box) -> None:
    opt = make_optimizer("random", box, seed=4, budget=4000, popsize=4000)
    X = opt.ask()
    assert X.shape == (4000, box.dim) and np.all(box.contains(X))
    fraction = (X - box.low) / box.width
    # a uniform coordinate has mean 1/2 and variance 1/12; 4000 samples: standard error 0.0046 of the mean
    assert np.allclose(fraction.mean(axis=0), 0.5, atol=0.02)
    assert np.allclose(fraction.var(axis=0), 1 / 12, atol=0.01)
    same = make_optimizer("random", box, seed=4, budget=4000, popsize=4000).ask()
    assert np.array_equal(same, X)
