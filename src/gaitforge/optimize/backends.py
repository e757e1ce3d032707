"""Evaluation backends: run one candidate-scoring function over a batch, serially or in parallel.

An optimiser only asks and tells (:mod:`gaitforge.optimize.base`); a backend
turns a per-candidate function ``score(x, seed) -> float`` into the batch
objective the driver calls. Seeds are drawn from the candidate's position in
the run (``run seed``, evaluation index), never from the worker, so the same
seed gives the same result on every backend.

* ``serial``  — a plain loop in this process.
* ``process`` — a local process pool (``concurrent.futures``), all cores by default.
* ``ray``     — Ray tasks (``address`` = ``auto``, ``ray://HOST:PORT`` or
  ``HOST:PORT``; none starts a local Ray with ``workers`` CPUs). We use Ray
  rather than a home-made distributed layer: it schedules, retries and scales
  to a cluster with the same command.
"""

from __future__ import annotations

import concurrent.futures as futures
import multiprocessing
import os
import socket
from collections.abc import Callable, Sequence
from typing import Any, Protocol

import numpy as np

from gaitforge.errors import GaitforgeError, UnknownChoiceError

ScoreFn = Callable[[np.ndarray, int], float]
BACKENDS = ("serial", "process", "ray")


class Backend(Protocol):
    """Maps a picklable ``score(x, seed)`` over rows of ``X`` with matching ``seeds``; order kept."""

    name: str
    workers: int

    def map(self, score: ScoreFn, X: np.ndarray, seeds: Sequence[int]) -> np.ndarray: ...

    def close(self) -> None: ...


class SerialBackend:
    """Evaluate one candidate after another in this process."""

    name = "serial"
    workers = 1

    def map(self, score: ScoreFn, X: np.ndarray, seeds: Sequence[int]) -> np.ndarray:
        return np.array([score(x, int(s)) for x, s in zip(X, seeds)], dtype=float)

    def close(self) -> None:
        pass


def _call(args: tuple[ScoreFn, np.ndarray, int]) -> float:
    score, x, seed = args
    return float(score(x, seed))


def _call_flat(score: ScoreFn, x: np.ndarray, seed: int) -> float:
    # Ray resolves object references only when they are top-level arguments
    return float(score(x, seed))


class ProcessBackend:
    """A local pool of worker processes (spawned once, reused for every generation)."""

    name = "process"

    def __init__(self, workers: int | None = None) -> None:
        self.workers = int(workers or os.cpu_count() or 1)
        if self.workers < 1:
            raise GaitforgeError(f"workers must be at least 1, got {workers}")
        # spawn, not fork: MuJoCo and BLAS threads do not survive a fork safely
        self._pool = futures.ProcessPoolExecutor(self.workers, mp_context=multiprocessing.get_context("spawn"))

    def map(self, score: ScoreFn, X: np.ndarray, seeds: Sequence[int]) -> np.ndarray:
        jobs = [(score, x, int(s)) for x, s in zip(X, seeds)]
        return np.array(list(self._pool.map(_call, jobs)), dtype=float)

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)


def _check_reachable(address: str, timeout: float = 3.0) -> None:
    """Fail fast, with one line, when a Ray head is not listening (ray.init can hang)."""
    target = address.removeprefix("ray://")
    host, _, port = target.rpartition(":")
    if not host or not port.isdigit():
        raise GaitforgeError(f"Ray address {address!r}: expected auto, ray://HOST:PORT or HOST:PORT")
    try:
        with socket.create_connection((host, int(port)), timeout=timeout):
            pass
    except OSError as exc:
        raise GaitforgeError(f"no Ray cluster at {address}: {exc.strerror or exc}") from None


class RayBackend:
    """Ray remote tasks; a local Ray with ``workers`` CPUs unless ``address`` names a cluster."""

    name = "ray"

    def __init__(self, workers: int | None = None, address: str | None = None) -> None:
        try:
            import ray  # noqa: PLC0415
        except ImportError:
            raise GaitforgeError("the ray backend needs Ray: pip install 'gaitforge[dist]'") from None
        self._ray = ray
        if address and address != "auto":
            _check_reachable(address)
        kwargs: dict[str, Any] = {"ignore_reinit_error": True, "log_to_driver": False, "include_dashboard": False}
        if address:
            kwargs["address"] = address
            kwargs.pop("include_dashboard")
        else:
            kwargs["num_cpus"] = int(workers or os.cpu_count() or 1)
        try:
            ray.init(**kwargs)
        except (ConnectionError, RuntimeError) as exc:
            raise GaitforgeError(f"cannot connect to Ray at {address or 'a local cluster'}: {exc}") from None
        self.workers = int(ray.cluster_resources().get("CPU", 1))
        self._remote = ray.remote(_call_flat)

    def map(self, score: ScoreFn, X: np.ndarray, seeds: Sequence[int]) -> np.ndarray:
        score_ref = self._ray.put(score)
        refs = [self._remote.remote(score_ref, x, int(s)) for x, s in zip(X, seeds)]
        return np.array(self._ray.get(refs), dtype=float)

    def close(self) -> None:
        self._ray.shutdown()


def make_backend(name: str, workers: int | None = None, address: str | None = None) -> Backend:
    """The backend called ``name`` (serial, process or ray)."""
    if name == "serial":
        return SerialBackend()
    if name == "process":
        return ProcessBackend(workers)
    if name == "ray":
        return RayBackend(workers, address)
    raise UnknownChoiceError("backend", name, BACKENDS)


class BackendObjective:
    """A batch objective from ``score(x, seed)`` and a backend; seeds follow the evaluation count.

    Candidate k of the run (counting from 0 across generations) gets seed
    ``seed * 1_000_003 + k``: independent of the backend and of how the run
    was split by a resume, as long as the evaluation count is restored.
    """

    def __init__(self, score: ScoreFn, backend: Backend, seed: int = 0, evaluations: int = 0) -> None:
        self.score = score
        self.backend = backend
        self.seed = int(seed)
        self.evaluations = int(evaluations)

    def __call__(self, X: np.ndarray) -> np.ndarray:
        X = np.atleast_2d(np.asarray(X, dtype=float))
        seeds = [self.seed * 1_000_003 + self.evaluations + i for i in range(len(X))]
        self.evaluations += len(X)
        return self.backend.map(self.score, X, seeds)
