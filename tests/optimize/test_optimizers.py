"""Behaviour every optimiser shares: it optimises, is deterministic, resumes exactly."""

from __future__ import annotations

import json
import logging
import os

import numpy as np
import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.optimize import Bounds, Problem, make_optimizer, optimizer_names, restore_optimizer, run

ALL = ("pso", "cma", "pyswarms", "random")
SPHERE_CENTRE = np.array([0.3, -0.7, 1.1, 0.0, -1.5])

# Best score each must reach (the optimum is 0) with seed 0: sphere in 2000
# evaluations, the Rosenbrock-10 valley in 4000. Random search reaches about
# −0.35 and −4.5: every tolerance is far inside that.
SPHERE_TOL = {"pso": 1e-6, "cma": 1e-9, "pyswarms": 1e-3}
ROSEN_TOL = {"pso": 0.1, "cma": 1e-6, "pyswarms": 0.1}


def drive(opt, objective, generations: int | None = None) -> None:
    """Plain ask/tell loop, as any evaluation backend would run it."""
    g = 0
    while not opt.done and (generations is None or g < generations):
        X = opt.ask()
        opt.tell(X, objective(X))
        g += 1


def test_registry_lists_the_four() -> None:
    assert optimizer_names() == ALL


@pytest.mark.parametrize("name", ["pso", "cma", "pyswarms"])
def test_maximises_sphere_and_beats_random(name, sphere) -> None:
    res = run(sphere, make_optimizer(name, sphere.bounds, seed=0, budget=2000), progress=False)
    rnd = run(sphere, make_optimizer("random", sphere.bounds, seed=0, budget=2000), progress=False)
    assert res.best_score >= -SPHERE_TOL[name]
    assert np.linalg.norm(res.best_x - SPHERE_CENTRE) <= 2 * np.sqrt(SPHERE_TOL[name])
    assert res.best_score > rnd.best_score
    assert np.all(sphere.bounds.contains(res.best_x))
    assert res.evaluations <= 2000 and not res.interrupted


@pytest.mark.parametrize("name", ["pso", "cma", "pyswarms"])
def test_maximises_rosenbrock(name, rosenbrock) -> None:
    res = run(rosenbrock, make_optimizer(name, rosenbrock.bounds, seed=0, budget=4000), progress=False)
    assert res.best_score >= -ROSEN_TOL[name]
    assert np.allclose(res.best_x, 1.0, atol=0.5)


def test_random_search_stays_in_bounds_and_improves_with_budget(sphere) -> None:
    small = run(sphere, make_optimizer("random", sphere.bounds, seed=1, budget=40), progress=False)
    big = run(sphere, make_optimizer("random", sphere.bounds, seed=1, budget=4000), progress=False)
    assert big.best_score >= small.best_score  # the same stream: the first 40 points are shared
    assert small.evaluations == 40 and big.evaluations == 4000


@pytest.mark.parametrize("name", ALL)
def test_same_seed_same_run_different_seed_different_run(name, sphere) -> None:
    def go(seed: int):
        opt = make_optimizer(name, sphere.bounds, seed=seed, budget=400)
        return run(sphere, opt, progress=False)

    a, b, c = go(7), go(7), go(8)
    assert a.history == b.history
    assert np.array_equal(a.best_x, b.best_x)
    assert a.history != c.history


@pytest.mark.parametrize("name", ALL)
def test_history_is_cumulative(name, sphere) -> None:
    opt = make_optimizer(name, sphere.bounds, seed=3, budget=1000)
    res = run(sphere, opt, progress=False)
    evals = [h.evaluations for h in res.history]
    best = [h.best_score for h in res.history]
    assert evals == [opt.popsize * (k + 1) for k in range(len(evals))]
    assert all(b2 >= b1 for b1, b2 in zip(best, best[1:]))
    assert all(h.mean_score <= h.best_score for h in res.history)
    assert best[-1] == res.best_score == float(sphere.objective(res.best_x[None])[0])


@pytest.mark.parametrize("name", ALL)
def test_resume_from_json_equals_uninterrupted(name, sphere) -> None:
    f = sphere.objective
    straight = make_optimizer(name, sphere.bounds, seed=11, budget=1200)
    drive(straight, f)

    first = make_optimizer(name, sphere.bounds, seed=11, budget=1200)
    drive(first, f, generations=10)
    text = json.dumps(first.state_dict(), allow_nan=False)  # strict JSON: no inf/nan leak out
    second = make_optimizer(name, sphere.bounds, seed=999, budget=1200)  # the seed comes from the state
    second.load_state_dict(json.loads(text))
    drive(second, f)

    assert second.history == straight.history
    assert second.evaluations == straight.evaluations
    assert np.array_equal(second.best_x, straight.best_x)
    assert second.best_score == straight.best_score
    if name != "cma":  # cma's state is a pickle, whose bytes need not repeat
        assert second.state_dict() == straight.state_dict()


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


@pytest.mark.parametrize("name", ALL)
def test_nan_and_inf_scores_are_worst(name, box) -> None:
    def poisoned(X: np.ndarray) -> np.ndarray:
        s = -np.sum((X - SPHERE_CENTRE) ** 2, axis=1)
        s[X[:, 0] > 0.5] = np.nan  # a region the objective cannot judge (next to the optimum)
        s[X[:, 1] > 1.0] = np.inf  # +inf is a bug in an objective, never a reward
        return s

    res = run(Problem(poisoned, box, "poisoned"), make_optimizer(name, box, seed=2, budget=800), progress=False)
    assert np.isfinite(res.best_score)
    assert res.best_x[0] <= 0.5 and res.best_x[1] <= 1.0
    assert all(np.isfinite(h.mean_score) for h in res.history)


@pytest.mark.parametrize("name", ALL)
def test_all_invalid_generation_does_not_break(name, box) -> None:
    opt = make_optimizer(name, box, seed=0, budget=400)
    X = opt.ask()
    opt.tell(X, np.full(len(X), np.nan))
    assert opt.best_score == -np.inf and opt.best_x is not None
    assert opt.history[-1].mean_score == -np.inf
    clone = restore_optimizer(json.loads(json.dumps(opt.state_dict(), allow_nan=False)))
    assert clone.best_score == -np.inf
    drive(opt, lambda X: -np.sum(X**2, axis=1))
    drive(clone, lambda X: -np.sum(X**2, axis=1))
    assert np.isfinite(opt.best_score)
    assert clone.history == opt.history


@pytest.mark.parametrize("name", ["cma", "pyswarms"])
def test_leaves_global_numpy_random_and_logging_alone(name, box, tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    root = logging.getLogger()
    handlers, level = list(root.handlers), root.level
    np.random.seed(1234)
    before = np.random.get_state(legacy=False)
    opt = make_optimizer(name, box, seed=0, budget=200)
    drive(opt, lambda X: -np.sum(X**2, axis=1))
    after = np.random.get_state(legacy=False)
    assert np.array_equal(before["state"]["key"], after["state"]["key"])
    assert before["state"]["pos"] == after["state"]["pos"]
    assert root.handlers == handlers and root.level == level
    assert os.listdir(tmp_path) == []  # no report.log, no outcmaes/


@pytest.mark.parametrize("name", ALL)
def test_ask_tell_misuse(name, box) -> None:
    opt = make_optimizer(name, box, seed=0, budget=opt_budget(name))
    with pytest.raises(GaitforgeError, match="without a pending ask"):
        opt.tell(np.zeros((opt.popsize, 5)), np.zeros(opt.popsize))
    X = opt.ask()
    assert np.array_equal(opt.ask(), X)  # asking twice gives the same batch
    with pytest.raises(GaitforgeError, match="differ from the last ask"):
        opt.tell(X + 1e-3, np.zeros(len(X)))
    with pytest.raises(GaitforgeError, match=r"shape \(3,\)"):
        opt.tell(X, np.zeros(3))
    opt.tell(X, np.zeros(len(X)))
    assert opt.done  # the budget paid for exactly one generation
    with pytest.raises(GaitforgeError, match="budget of"):
        opt.ask()


def opt_budget(name: str) -> int:
    """Exactly one population for each optimiser (cma: 4 + ⌊3 ln 5⌋ = 8)."""
    return 8 if name == "cma" else 40


def test_checkpoint_from_another_optimizer_is_refused(box) -> None:
    state = make_optimizer("pso", box, seed=0, budget=400).state_dict()
    with pytest.raises(GaitforgeError, match="optimizer 'pso'"):
        make_optimizer("random", box, seed=0, budget=400).load_state_dict(state)
    with pytest.raises(GaitforgeError, match="budget 400"):
        make_optimizer("pso", box, seed=0, budget=800).load_state_dict(state)
    other = Bounds(box.low, box.high + 1.0, box.names)
    with pytest.raises(GaitforgeError, match="bounds"):
        make_optimizer("pso", other, seed=0, budget=400).load_state_dict(state)
