"""The optimisers' base: behaviour every optimiser shares (it optimises, is deterministic, resumes exactly),
and the run() driver (budgets, callbacks, Ctrl-C, progress)."""

from __future__ import annotations

import json
import logging
import os

import numpy as np
import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.optimize import Bounds, Problem, ThesisPSO, make_optimizer, restore_optimizer, run
from gaitforge.optimize import base as base_module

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


def test_budget_smaller_than_a_population(box, sphere) -> None:
    with pytest.raises(GaitforgeError, match=r"^budget 10 is smaller than one population of 40$"):
        make_optimizer("pso", box, seed=0, budget=10)
    with pytest.raises(GaitforgeError, match="budget 10 is smaller than one population of 40"):
        ThesisPSO(box, budget=10, seed=0)
    with pytest.raises(GaitforgeError, match="budget 5 is smaller than one population of 8"):
        make_optimizer("cma", box, seed=0, budget=5)
    with pytest.raises(GaitforgeError, match="budget 10 is smaller than one population of 40"):
        run(sphere, make_optimizer("pso", box, seed=0, budget=400), budget=10, progress=False)
    with pytest.raises(GaitforgeError, match="budget 800 exceeds the pso optimizer's budget of 400"):
        run(sphere, make_optimizer("pso", box, seed=0, budget=400), budget=800, progress=False)
    with pytest.raises(GaitforgeError, match="budget must be a positive integer, got 0"):
        make_optimizer("random", box, seed=0, budget=0)


def test_callback_after_every_generation_and_partial_budget(sphere) -> None:
    opt = make_optimizer("pso", sphere.bounds, seed=0, budget=2000)
    seen: list[int] = []
    res = run(sphere, opt, budget=400, callback=lambda o: seen.append(o.evaluations), progress=False)
    assert seen == [40 * k for k in range(1, 11)]
    assert res.evaluations == 400 and res.generations == 10 and not opt.done
    res = run(sphere, opt, progress=False)  # continue the same optimiser to its own budget
    assert res.evaluations == 2000 and opt.done
    assert set(res.best_params) == set(sphere.bounds.names)


def test_keyboard_interrupt_returns_what_it_has_and_resumes_exactly(sphere) -> None:
    calls = {"n": 0}

    def flaky(X: np.ndarray) -> np.ndarray:
        calls["n"] += 1
        if calls["n"] == 4:
            raise KeyboardInterrupt
        return sphere.objective(X)

    opt = make_optimizer("pso", sphere.bounds, seed=1, budget=800)
    res = run(Problem(flaky, sphere.bounds, "flaky"), opt, progress=False)
    assert res.interrupted and res.evaluations == 120 and res.best_x is not None
    pending = opt.ask()  # the dropped generation is still the one asked for
    more = run(sphere, opt, progress=False)
    straight = run(sphere, make_optimizer("pso", sphere.bounds, seed=1, budget=800), progress=False)
    assert not more.interrupted
    assert more.history == straight.history
    fresh = make_optimizer("pso", sphere.bounds, seed=1, budget=800)
    run(sphere, fresh, budget=120, progress=False)
    assert np.array_equal(fresh.ask(), pending)


def test_interrupt_before_anything_is_evaluated(box) -> None:
    def stop(X: np.ndarray) -> np.ndarray:
        raise KeyboardInterrupt

    res = run(Problem(stop, box, "stop"), make_optimizer("random", box, seed=0, budget=400), progress=False)
    assert res.interrupted and res.best_x is None and res.evaluations == 0 and res.best_params == {}


def test_problem_and_optimizer_must_share_bounds(sphere) -> None:
    other = Bounds(sphere.bounds.low, sphere.bounds.high * 2, sphere.bounds.names)
    with pytest.raises(GaitforgeError, match="problem sphere has bounds"):
        run(sphere, make_optimizer("pso", other, seed=0, budget=400), progress=False)


def test_no_progress_bar_unless_a_person_is_watching(sphere, capsys, monkeypatch) -> None:
    run(sphere, make_optimizer("pso", sphere.bounds, seed=0, budget=400), progress=True)
    assert capsys.readouterr().err == ""  # pytest's stderr is not a TTY
    monkeypatch.setattr(base_module.sys.stderr, "isatty", lambda: True, raising=False)
    monkeypatch.setenv("CI", "1")
    assert not base_module._show_progress(True)
    monkeypatch.delenv("CI")
    assert base_module._show_progress(True)
    assert not base_module._show_progress(False)
    run(sphere, make_optimizer("pso", sphere.bounds, seed=0, budget=400), progress=True)
    assert "gen" in capsys.readouterr().err  # the tqdm bar, on stderr only


def test_objective_returning_the_wrong_shape(box) -> None:
    p = Problem(lambda X: np.zeros(3), box, "broken")
    with pytest.raises(GaitforgeError, match=r"objective returned scores of shape \(3,\), expected \(40,\)"):
        run(p, make_optimizer("pso", box, seed=0, budget=400), progress=False)


@pytest.mark.parametrize("name", ALL)
def test_the_elite_is_the_best_distinct_candidates_and_resumes(name, box) -> None:
    opt = make_optimizer(name, box, budget=60, popsize=12, seed=3)
    seen = []
    while not opt.done:
        X = opt.ask()
        scores = -np.sum(X**2, axis=1)
        scores[0] = np.nan  # a failed candidate is never elite
        opt.tell(X, scores)
        seen += [(s, tuple(x)) for s, x in zip(scores, X) if np.isfinite(s)]
    elite = opt.elite
    assert len(elite) == base_module.ELITE
    best_seen = sorted({x: s for s, x in seen}.items(), key=lambda kv: -kv[1])[: base_module.ELITE]
    assert [s for s, _ in elite] == pytest.approx([s for _, s in best_seen])
    assert elite[0][0] == opt.best_score and np.array_equal(elite[0][1], opt.best_x)
    assert len({tuple(x) for _, x in elite}) == len(elite)
    again = make_optimizer(name, box, budget=60, popsize=12, seed=3)
    again.load_state_dict(json.loads(json.dumps(opt.state_dict())))
    assert [(s, x.tolist()) for s, x in again.elite] == [(s, x.tolist()) for s, x in elite]
    state = opt.state_dict()
    del state["elite"]  # a checkpoint written before the elite was kept: its best alone
    old = make_optimizer(name, box, budget=60, popsize=12, seed=3)
    old.load_state_dict(state)
    assert len(old.elite) == 1 and np.array_equal(old.elite[0][1], opt.best_x)
