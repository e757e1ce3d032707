"""pyswarms' global-best PSO: its strategies checked, its swarm the population, positions inside the box."""

from __future__ import annotations

import numpy as np
import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.optimize import make_optimizer


@pytest.mark.parametrize("option, value", [("bh_strategy", "shrink"), ("vh_strategy", "wobble")])
def test_unknown_strategies_are_one_line_errors(box, option, value):
    with pytest.raises(GaitforgeError, match=f"pyswarms: unknown {option} {value!r} \\(choose from "):
        make_optimizer("pyswarms", box, seed=0, budget=400, **{option: value})


def test_the_swarm_is_the_population_and_stays_in_the_box(box):
    opt = make_optimizer("pyswarms", box, seed=2, budget=300, popsize=15)
    assert opt.swarm.position.shape == (15, box.dim)
    for _ in range(20):
        if opt.done:
            break
        X = opt.ask()
        assert X.shape == (15, box.dim) and np.all(box.contains(X))
        opt.tell(X, -np.sum(X**2, axis=1))
    assert opt.evaluations == 300 and opt.best_score <= 0


def test_the_constriction_coefficients_are_the_default_and_recorded(box):
    opt = make_optimizer("pyswarms", box, seed=0, budget=400)
    assert opt.options == pytest.approx({"c1": 1.49618, "c2": 1.49618, "w": 0.7298})
    assert opt.state_dict()["config"]["bh_strategy"] == "intermediate"
