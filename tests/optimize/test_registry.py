"""The registry: the optimisers by name, their options checked, one rebuilt from its state alone."""

from __future__ import annotations

import json

import numpy as np
import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.optimize import (
    CMAES,
    OPTIMIZERS,
    PySwarmsPSO,
    RandomSearch,
    ThesisPSO,
    make_optimizer,
    optimizer_names,
    restore_optimizer,
)

ALL = ("pso", "cma", "pyswarms", "random")


def drive(opt, objective, generations: int | None = None) -> None:
    """Plain ask/tell loop, as any evaluation backend would run it."""
    g = 0
    while not opt.done and (generations is None or g < generations):
        X = opt.ask()
        opt.tell(X, objective(X))
        g += 1


def test_registry_lists_the_four() -> None:
    assert optimizer_names() == ALL


def test_each_name_builds_its_class_and_every_class_takes_popsize(box) -> None:
    assert OPTIMIZERS == {"pso": ThesisPSO, "cma": CMAES, "pyswarms": PySwarmsPSO, "random": RandomSearch}
    for name in ALL:
        opt = make_optimizer(name, box, seed=0, budget=60, popsize=6)
        assert type(opt) is OPTIMIZERS[name] and opt.popsize == 6 and opt.generations_planned == 10


def test_unknown_optimizer_and_option(box) -> None:
    with pytest.raises(GaitforgeError, match=r"^unknown optimizer 'foo' \(choose from pso, cma, pyswarms, random\)$"):
        make_optimizer("foo", box, seed=0, budget=400)
    with pytest.raises(GaitforgeError, match="optimizer pso: unknown option 'n_particles'"):
        make_optimizer("pso", box, seed=0, budget=400, n_particles=10)  # one name for the population: popsize
    with pytest.raises(GaitforgeError, match="unknown bh_strategy 'shrink'"):
        make_optimizer("pyswarms", box, seed=0, budget=400, bh_strategy="shrink")
    assert make_optimizer(" PSO ", box, seed=0, budget=400, popsize=20).popsize == 20


@pytest.mark.parametrize("name", ALL)
def test_restore_optimizer_needs_only_the_state(name, sphere) -> None:
    opt = make_optimizer(name, sphere.bounds, seed=5, budget=400)
    drive(opt, sphere.objective, generations=3)
    X = opt.ask()  # a checkpoint taken mid-generation keeps the pending batch
    clone = restore_optimizer(json.loads(json.dumps(opt.state_dict())))
    assert np.array_equal(clone.ask(), X)
    opt.tell(X, sphere.objective(X))
    clone.tell(X, sphere.objective(X))
    drive(opt, sphere.objective)
    drive(clone, sphere.objective)
    assert clone.history == opt.history


def test_a_checkpoint_naming_an_unknown_optimizer_is_refused(box) -> None:
    state = make_optimizer("random", box, seed=0, budget=80).state_dict()
    with pytest.raises(GaitforgeError, match=r"checkpoint: unknown optimizer 'annealing' \(choose from pso"):
        restore_optimizer({**state, "optimizer": "annealing"})
