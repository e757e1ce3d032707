"""The thesis' adaptive PSO (eqs. 4.9, 4.10): schedule, coefficients, bounds, edge cases."""

from __future__ import annotations

import numpy as np
import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.optimize import Bounds, Problem, ThesisPSO, run


def sphere_at(c):
    c = np.asarray(c, dtype=float)
    return lambda X: -np.sum((X - c) ** 2, axis=1)


def test_thesis_defaults(box) -> None:
    opt = ThesisPSO(box, budget=2000, seed=0)
    assert opt.popsize == 40 and opt.generations_planned == 50
    assert (opt.w_max, opt.w_min, opt.c_initial) == (0.9, 0.4, 2.0)


def test_inertia_runs_linearly_from_09_at_the_first_generation_to_04_at_the_last(box) -> None:
    opt = ThesisPSO(box, budget=2000 + 39, seed=0)  # leftover evaluations do not add a generation
    f = sphere_at(np.zeros(5))
    used = []
    while not opt.done:
        X = opt.ask()
        opt.tell(X, f(X))
        used.append(opt.last_w)
    assert len(used) == 50
    assert used[0] == 0.9
    assert used[-1] == pytest.approx(0.4, abs=1e-15)
    assert np.allclose(used, np.linspace(0.9, 0.4, 50), rtol=0, atol=1e-15)
    assert opt.inertia(0) == 0.9 and opt.inertia(49) == pytest.approx(0.4, abs=1e-15)


def test_one_generation_budget_keeps_w_max(box) -> None:
    assert ThesisPSO(box, budget=40, seed=0).inertia(0) == 0.9


def test_first_update_uses_c_equal_2_then_adaptive_values_in_1_to_2(box) -> None:
    opt = ThesisPSO(box, budget=800, seed=4)
    f = sphere_at([0.3, -0.7, 1.1, 0.0, -1.5])
    X = opt.ask()
    opt.tell(X, f(X))
    assert np.all(opt.last_c1 == 2.0) and np.all(opt.last_c2 == 2.0)
    c1_above_1 = 0
    for _ in range(15):
        X = opt.ask()
        opt.tell(X, f(X))
        # 2/(1+e^{-r}) with r = |p − x|/d_max ≥ 0: exactly 1 where the particle sits on the best it
        # is pulled to (bests are updated before the coefficients, steps 3–5), below 2 always
        for c, best in ((opt.last_c1, opt.p), (opt.last_c2, np.broadcast_to(opt.g, X.shape))):
            assert np.all(c >= 1.0) and np.all(c < 2.0)
            assert np.all(c[best == X] == 1.0) and np.all(c[best != X] > 1.0)
        assert np.mean(opt.last_c2 > 1.0) > 0.9  # only p_g's own particle sits on p_g
        c1_above_1 += int(np.sum(opt.last_c1 > 1.0))
    assert c1_above_1 > 0  # particles that did not improve are pulled back harder


def test_update_is_equation_4_9_with_4_10(box) -> None:
    """Recompute one update by hand from the same random numbers."""
    opt = ThesisPSO(box, budget=400, seed=9, v_max_frac=None)
    f = sphere_at([0.3, -0.7, 1.1, 0.0, -1.5])
    for _ in range(3):
        X = opt.ask()
        opt.tell(X, f(X))
    X = opt.ask()
    s = f(X)
    v0, g_index = opt.v.copy(), opt.generation
    rng = np.random.default_rng()
    rng.bit_generator.state = opt._rng.bit_generator.state
    opt.tell(X, s)

    p, g = opt.p, opt.g  # after step (3)/(4) for this generation
    d_max = np.max(np.abs(g - X), axis=0) + 1e-12 * box.width
    c1 = 2 / (1 + np.exp(-np.abs(p - X) / d_max))
    c2 = 2 / (1 + np.exp(-np.abs(g - X) / d_max))
    w = 0.9 - 0.5 * g_index / (opt.generations_planned - 1)
    r1, r2 = rng.random(X.shape), rng.random(X.shape)
    v = w * v0 + c1 * r1 * (p - X) + c2 * r2 * (g - X)
    x = X + v
    out = (x < box.low) | (x > box.high)
    v[out] = 0.0
    assert np.array_equal(opt.x, np.clip(x, box.low, box.high))
    assert np.array_equal(opt.v, v)
    assert np.array_equal(opt.last_c1, c1) and opt.last_w == w


def test_velocity_clamp(box) -> None:
    opt = ThesisPSO(box, budget=4000, seed=1, v_max_frac=0.05)
    f = sphere_at([0.3, -0.7, 1.1, 0.0, -1.5])
    while not opt.done:
        X = opt.ask()
        opt.tell(X, f(X))
        assert np.all(np.abs(opt.v) <= 0.05 * box.width)


def test_particles_clipped_to_closed_bounds_with_velocity_zeroed(box) -> None:
    target = np.array([5.0, -9.0, 1.1, 0.0, 3.0])  # outside the box in d_xs, d_xe, and d_ye on its bound
    opt = ThesisPSO(box, budget=2000, seed=3)
    f = sphere_at(target)
    while not opt.done:
        X = opt.ask()
        opt.tell(X, f(X))
        assert np.all(box.contains(opt.x))
        on_wall = (opt.x == box.low) | (opt.x == box.high)
        assert np.all(opt.v[on_wall] == 0.0)
    best = opt.best_x
    # the constrained optimum is on the bounds, and it is reached exactly
    assert best[0] == box.high[0] and best[1] == box.low[1] and best[4] == box.high[4]
    assert np.allclose(best[2:4], [1.1, 0.0], atol=1e-3)


def test_linear_objective_ends_exactly_in_the_corner(box) -> None:
    res = run(Problem(lambda X: X.sum(axis=1), box, "linear"), ThesisPSO(box, budget=800, seed=0), progress=False)
    assert np.array_equal(res.best_x, box.high)


def test_d_max_never_zero_when_the_swarm_sits_on_the_global_best(box) -> None:
    opt = ThesisPSO(box, budget=400, seed=0)
    f = sphere_at(np.zeros(5))
    X = opt.ask()
    opt.tell(X, f(X))
    # collapse the whole swarm onto p_g: every |p − x| and |p_g − x| is 0, so is max |p_g − x|
    opt.x[:] = opt.g
    opt.p[:] = opt.g
    opt.v[:] = 0.0
    c1, c2 = opt.acceleration()
    assert np.all(c1 == 1.0) and np.all(c2 == 1.0)
    X = opt.ask()
    opt.tell(X, f(X))
    assert np.all(np.isfinite(opt.x)) and np.all(np.isfinite(opt.v))
    assert np.array_equal(opt.x, X)  # no pull, no inertia: the swarm stays put


def test_constant_objective_gives_no_nan(box) -> None:
    res = run(Problem(lambda X: np.zeros(len(X)), box, "flat"), ThesisPSO(box, budget=800, seed=0), progress=False)
    assert res.best_score == 0.0 and np.all(np.isfinite(res.best_x))


def test_narrow_dimension_is_scaled_per_dimension() -> None:
    """Gait parameters differ by orders of magnitude (cm vs m): d_max is per dimension."""
    b = Bounds(np.array([0.0, 0.0]), np.array([1e-3, 100.0]), ("tiny", "huge"))
    target = np.array([3e-4, 71.0])
    f = lambda X: -np.sum(((X - target) / b.width) ** 2, axis=1)  # noqa: E731
    res = run(Problem(f, b, "scaled"), ThesisPSO(b, budget=1600, seed=0), progress=False)
    assert np.allclose(res.best_x, target, rtol=1e-3)


def test_bad_options_are_refused(box) -> None:
    with pytest.raises(GaitforgeError, match="w_min 0.9 and w_max 0.4"):
        ThesisPSO(box, budget=400, seed=0, w_max=0.4, w_min=0.9)
    with pytest.raises(GaitforgeError, match="v_max_frac must be positive or None, got 0"):
        ThesisPSO(box, budget=400, seed=0, v_max_frac=0)
    with pytest.raises(GaitforgeError, match="seed must be an integer, got 1.5"):
        ThesisPSO(box, budget=400, seed=1.5)
