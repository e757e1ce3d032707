"""Backends give the same scores as a serial loop; bad addresses fail fast with one line."""

import time

import numpy as np
import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.optimize import Bounds, make_optimizer, run
from gaitforge.optimize.backends import BackendObjective, make_backend
from gaitforge.optimize.problem import Problem
from gaitforge.optimize.testfunctions import noisy_neg_sphere

X = np.random.default_rng(3).uniform(-1, 1, (9, 3))


def scores(backend_name, **kwargs):
    backend = make_backend(backend_name, **kwargs)
    try:
        return BackendObjective(noisy_neg_sphere, backend, seed=5)(X)
    finally:
        backend.close()


@pytest.mark.slow
def test_process_pool_matches_serial():
    np.testing.assert_array_equal(scores("process", workers=2), scores("serial"))


def test_seeds_follow_the_evaluation_count_not_the_batch():
    backend = make_backend("serial")
    whole = BackendObjective(noisy_neg_sphere, backend, seed=5)(X)
    split = BackendObjective(noisy_neg_sphere, backend, seed=5)
    parts = np.concatenate([split(X[:4]), split(X[4:])])
    np.testing.assert_array_equal(whole, parts)


@pytest.mark.slow
def test_a_whole_run_is_identical_on_serial_and_process():
    bounds = Bounds(np.full(3, -1.0), np.full(3, 1.0), ("a", "b", "c"))
    results = []
    for name in ("serial", "process"):
        backend = make_backend(name, workers=2)
        try:
            objective = BackendObjective(noisy_neg_sphere, backend, seed=1)
            opt = make_optimizer("pso", bounds, seed=1, budget=80, popsize=8)
            results.append(run(Problem(objective, bounds), opt, progress=False))
        finally:
            backend.close()
    np.testing.assert_array_equal(results[0].best_x, results[1].best_x)


def test_unknown_backend_is_named():
    with pytest.raises(GaitforgeError, match="unknown backend 'mpi'"):
        make_backend("mpi")


@pytest.mark.slow
def test_unreachable_ray_address_fails_fast():
    pytest.importorskip("ray")
    start = time.monotonic()
    with pytest.raises(GaitforgeError, match="no Ray cluster at ray://127.0.0.1:1"):
        make_backend("ray", address="ray://127.0.0.1:1")
    assert time.monotonic() - start < 10


@pytest.mark.slow
def test_ray_matches_serial():
    pytest.importorskip("ray")
    np.testing.assert_array_equal(scores("ray", workers=2), scores("serial"))
