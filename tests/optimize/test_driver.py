"""The run() driver, the registry and their error messages."""

from __future__ import annotations

import numpy as np
import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.optimize import Bounds, Problem, ThesisPSO, make_optimizer, run
from gaitforge.optimize import base as base_module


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


def test_unknown_optimizer_and_option(box) -> None:
    with pytest.raises(GaitforgeError, match=r"^unknown optimizer 'foo' \(choose from pso, cma, pyswarms, random\)$"):
        make_optimizer("foo", box, seed=0, budget=400)
    with pytest.raises(GaitforgeError, match="unknown option 'n_particles' for optimizer pso"):
        make_optimizer("pso", box, seed=0, budget=400, n_particles=10)  # one name for the population: popsize
    with pytest.raises(GaitforgeError, match="unknown bh_strategy 'shrink'"):
        make_optimizer("pyswarms", box, seed=0, budget=400, bh_strategy="shrink")
    assert make_optimizer(" PSO ", box, seed=0, budget=400, popsize=20).popsize == 20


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
