"""The ask/tell optimiser base class and the driver that runs one against a problem.

Every optimiser here is a state machine over *generations*:

    X = opt.ask()            # (popsize, d) candidates inside the bounds
    scores = objective(X)    # (popsize,) scores, maximised, by any backend
    opt.tell(X, scores)      # update; one generation done

Nothing inside an optimiser calls the objective, so the same optimiser runs
with a serial loop, a process pool or Ray, and can be stopped after any
``tell`` and resumed from :meth:`Optimizer.state_dict`, a JSON-serialisable
snapshot that includes the random generator's state: a resumed run draws the
same numbers and so continues *bit for bit* like an uninterrupted one.

The budget counts objective evaluations. A run has
``G = budget // popsize`` generations; evaluations left over (``budget mod
popsize``) are not spent, because every generation is a full population.

The base class keeps what every optimiser shares (evaluations, the best point
seen, the per-generation history, validation of ``tell``); a subclass supplies
``_ask``, ``_tell`` and its own state.
"""

from __future__ import annotations

import math
import os
import sys
import time
from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from gaitforge.errors import GaitforgeError
from gaitforge.optimize.problem import Bounds, Problem, sanitize_scores

__all__ = [
    "STATE_FORMAT",
    "Generation",
    "OptimizeResult",
    "Optimizer",
    "decode_floats",
    "encode_floats",
    "run",
]

STATE_FORMAT = "gaitforge.optimize.state/1"
#: How many of the best distinct candidates an optimiser keeps (:attr:`Optimizer.elite`).
ELITE = 8


# -- JSON helpers ---------------------------------------------------------------
# JSON has no inf/nan; scores are −inf before anything is found, so non-finite
# floats are written as the strings "inf", "-inf", "nan". Finite floats go out as
# Python's repr, which round-trips float64 exactly, so a resumed run is exact.


def encode_floats(values: Any) -> Any:
    """A float or array → a float or nested lists, JSON-safe: non-finite → "inf"/"-inf"/"nan"."""
    arr = np.asarray(values, dtype=float)
    if arr.ndim == 0:
        v = float(arr)
        return v if math.isfinite(v) else repr(v)
    return [encode_floats(row) for row in arr]


def decode_floats(values: Any) -> np.ndarray:
    """Inverse of :func:`encode_floats`, as a float64 array (0-d for a scalar)."""
    return np.asarray(values, dtype=object).astype(float)


def _json_rng_state(state: Mapping[str, Any]) -> dict[str, Any]:
    """A NumPy bit generator's state dict with any arrays turned into lists (ints stay exact)."""
    return {k: (_json_rng_state(v) if isinstance(v, Mapping) else v.tolist() if isinstance(v, np.ndarray) else v)
            for k, v in state.items()}


def rng_state(rng: np.random.Generator) -> dict[str, Any]:
    """JSON-ready state of a ``numpy.random.Generator`` (PCG64 state is two Python ints)."""
    return _json_rng_state(rng.bit_generator.state)


def set_rng_state(rng: np.random.Generator, state: Mapping[str, Any]) -> None:
    """Restore what :func:`rng_state` returned."""
    rng.bit_generator.state = dict(state)


# -- records --------------------------------------------------------------------


@dataclass(frozen=True)
class Generation:
    """One row of history, written after each ``tell``.

    ``evaluations``: objective evaluations so far (cumulative);
    ``best_score``: the best score seen so far (cumulative, −inf if none finite);
    ``mean_score``: the mean of this generation's *finite* scores (−inf if none).
    """

    evaluations: int
    best_score: float
    mean_score: float

    def to_json(self) -> list[Any]:
        return [self.evaluations, encode_floats(self.best_score), encode_floats(self.mean_score)]

    @classmethod
    def from_json(cls, row: Sequence[Any]) -> Generation:
        return cls(int(row[0]), float(decode_floats(row[1])), float(decode_floats(row[2])))


@dataclass
class OptimizeResult:
    """What :func:`run` returns.

    ``best_x`` is ``None`` only if nothing was evaluated (interrupted during the
    first generation). ``interrupted`` is true when Ctrl-C stopped the run; the
    optimiser is then left at its last complete generation, ready to resume.
    """

    best_x: np.ndarray | None
    best_score: float
    evaluations: int
    history: list[Generation]
    wall_s: float
    interrupted: bool = False
    optimizer: str = ""
    names: tuple[str, ...] = ()
    generations: int = 0

    @property
    def best_params(self) -> dict[str, float]:
        """``best_x`` keyed by dimension name (empty if there is none)."""
        if self.best_x is None:
            return {}
        return {n: float(v) for n, v in zip(self.names, self.best_x)}


# -- the base class ---------------------------------------------------------------


class Optimizer(ABC):
    """Ask/tell optimiser over a closed box, maximising, with a budget of evaluations.

    Subclasses set ``name``, call ``super().__init__`` and implement
    ``_ask() -> (popsize, d)``, ``_tell(X, scores)`` (scores already sanitised:
    non-finite → −inf), ``_config()`` (hyper-parameters, JSON), ``_state()`` /
    ``_load_state()`` (everything else that changes, JSON, RNG included).
    ``_converged()`` may end a run before the budget (CMA-ES does).
    """

    name: ClassVar[str] = "optimizer"

    def __init__(self, bounds: Bounds, *, budget: int, popsize: int, seed: int) -> None:
        if not isinstance(bounds, Bounds):
            raise GaitforgeError(f"{self.name}: bounds must be a Bounds, got {type(bounds).__name__}")
        popsize = _positive_int(popsize, "population size")
        budget = _positive_int(budget, "budget")
        if budget < popsize:
            raise GaitforgeError(f"budget {budget} is smaller than one population of {popsize}")
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
            raise GaitforgeError(f"{self.name}: seed must be an integer, got {seed!r}")
        self.bounds = bounds
        self.budget = budget
        self.popsize = popsize
        self.seed = int(seed)
        self.evaluations = 0
        self.generation = 0
        self.history: list[Generation] = []
        self._best_x: np.ndarray | None = None
        self._best_score = -math.inf
        self._elite: list[tuple[float, np.ndarray]] = []  # the ELITE best distinct candidates, best first
        self._pending: np.ndarray | None = None

    # -- read-only views ---------------------------------------------------------
    @property
    def dim(self) -> int:
        return self.bounds.dim

    @property
    def generations_planned(self) -> int:
        """G = budget // popsize: the number of full generations the budget pays for."""
        return self.budget // self.popsize

    @property
    def done(self) -> bool:
        """True once another full generation would exceed the budget (or the method converged)."""
        return self.evaluations + self.popsize > self.budget or self._converged()

    @property
    def best_x(self) -> np.ndarray | None:
        """The best candidate evaluated so far (a copy), ``None`` before the first ``tell``."""
        return None if self._best_x is None else self._best_x.copy()

    @property
    def best_score(self) -> float:
        """Its score; −inf before the first ``tell`` or while every score was non-finite."""
        return self._best_score

    @property
    def elite(self) -> list[tuple[float, np.ndarray]]:
        """The :data:`ELITE` best distinct candidates seen (score, x copy), best first (ties: the earlier);
        a noisy score's best is often lucky, so a run may walk these again before it names one best."""
        return [(score, x.copy()) for score, x in self._elite]

    # -- ask / tell --------------------------------------------------------------
    def ask(self) -> np.ndarray:
        """The next generation's candidates, shape ``(popsize, d)``, inside the bounds.

        Asking again before ``tell`` returns the same batch (so a backend that
        crashed mid-generation can simply ask again).
        """
        if self._pending is None:
            if self.done:
                raise GaitforgeError(
                    f"{self.name}: budget of {self.budget} evaluations is spent ({self.evaluations} done)"
                )
            X = np.array(self._ask(), dtype=float)
            if X.shape != (self.popsize, self.dim) or not np.all(np.isfinite(X)):
                raise AssertionError(f"{self.name}._ask returned {X.shape} or non-finite values, "
                                     f"expected finite {(self.popsize, self.dim)}")
            X = self.bounds.clip(X)  # the box is closed; guard against an algorithm's rounding
            self._pending = X
        return self._pending.copy()

    def tell(self, X: np.ndarray, scores: Any) -> None:
        """Report the scores of the batch from :meth:`ask` (maximised; NaN/inf → worst)."""
        if self._pending is None:
            raise GaitforgeError(f"{self.name}: tell() called without a pending ask()")
        X = np.asarray(X, dtype=float)
        if X.shape != self._pending.shape or not np.array_equal(X, self._pending):
            raise GaitforgeError(f"{self.name}: tell() got candidates that differ from the last ask()")
        s = sanitize_scores(scores, X.shape[0])
        X = self._pending
        self._pending = None
        self._tell(X, s)
        self._record(X, s)

    def _record(self, X: np.ndarray, s: np.ndarray) -> None:
        """Bookkeeping shared by all optimisers: counters, best so far, history."""
        self.evaluations += X.shape[0]
        self.generation += 1
        k = int(np.argmax(s))  # first of equal maxima: ties keep the earlier particle
        if self._best_x is None or s[k] > self._best_score:
            self._best_x, self._best_score = X[k].copy(), float(s[k])
        self._keep_elite(X, s)
        finite = s[np.isfinite(s)]
        mean = float(finite.mean()) if finite.size else -math.inf
        self.history.append(Generation(self.evaluations, self._best_score, mean))

    def _keep_elite(self, X: np.ndarray, s: np.ndarray) -> None:
        elite = self._elite
        for x, score in zip(X, s):
            if not math.isfinite(score) or any(np.array_equal(x, e) for _, e in elite):
                continue
            elite.append((float(score), x.copy()))
        elite.sort(key=lambda item: -item[0])  # stable: equal scores keep their order
        del elite[ELITE:]

    # -- checkpointing -------------------------------------------------------------
    def state_dict(self) -> dict[str, Any]:
        """A JSON-serialisable snapshot; ``load_state_dict`` on a fresh optimiser resumes exactly."""
        return {
            "format": STATE_FORMAT,
            "optimizer": self.name,
            "bounds": self.bounds.to_dict(),
            "budget": self.budget,
            "popsize": self.popsize,
            "seed": self.seed,
            "config": self._config(),
            "evaluations": self.evaluations,
            "generation": self.generation,
            "best_x": None if self._best_x is None else self._best_x.tolist(),
            "best_score": encode_floats(self._best_score),
            "elite": [[score, x.tolist()] for score, x in self._elite],
            "history": [g.to_json() for g in self.history],
            "pending": None if self._pending is None else self._pending.tolist(),
            "algorithm": self._state(),
        }

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        """Restore :meth:`state_dict` output into an optimiser built with the same settings.

        Raises GaitforgeError, naming the field and both values, when the snapshot
        came from a different optimiser, box, budget, population or configuration.
        """
        if state.get("format") != STATE_FORMAT:
            raise GaitforgeError(f"checkpoint format {state.get('format')!r} is not {STATE_FORMAT!r}")
        mine = {"optimizer": self.name, "budget": self.budget, "popsize": self.popsize, "config": self._config()}
        for key, value in mine.items():
            if state.get(key) != value:
                raise GaitforgeError(f"checkpoint {key} {state.get(key)!r} does not match this optimizer's {value!r}")
        if Bounds.from_dict(state["bounds"]) != self.bounds:
            raise GaitforgeError(f"checkpoint bounds {Bounds.from_dict(state['bounds'])} differ from {self.bounds}")
        self.seed = int(state["seed"])
        self.evaluations = int(state["evaluations"])
        self.generation = int(state["generation"])
        self._best_x = None if state["best_x"] is None else np.asarray(state["best_x"], dtype=float)
        self._best_score = float(decode_floats(state["best_score"]))
        # a checkpoint from before the elite was kept: its best alone
        elite = state.get("elite")
        if elite is None and self._best_x is not None and math.isfinite(self._best_score):
            elite = [[self._best_score, self._best_x.tolist()]]
        self._elite = [(float(score), np.asarray(x, dtype=float)) for score, x in (elite or [])]
        self.history = [Generation.from_json(row) for row in state["history"]]
        self._pending = None if state["pending"] is None else np.asarray(state["pending"], dtype=float)
        self._load_state(state["algorithm"])

    # -- subclass hooks ------------------------------------------------------------
    @abstractmethod
    def _ask(self) -> np.ndarray: ...

    @abstractmethod
    def _tell(self, X: np.ndarray, scores: np.ndarray) -> None: ...

    @abstractmethod
    def _config(self) -> dict[str, Any]: ...

    @abstractmethod
    def _state(self) -> dict[str, Any]: ...

    @abstractmethod
    def _load_state(self, state: Mapping[str, Any]) -> None: ...

    def _converged(self) -> bool:
        return False

    def __repr__(self) -> str:
        return (f"{type(self).__name__}(d={self.dim}, popsize={self.popsize}, budget={self.budget}, "
                f"seed={self.seed}, evaluations={self.evaluations})")


def _positive_int(value: Any, what: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise GaitforgeError(f"{what} must be a positive integer, got {value!r}")
    return int(value)


# -- the driver -------------------------------------------------------------------


def _show_progress(progress: bool) -> bool:
    """A bar only for a person at a terminal: asked for, stderr is a TTY, not CI."""
    if not progress or os.environ.get("CI"):
        return False
    isatty = getattr(sys.stderr, "isatty", None)
    return bool(isatty and isatty())


def run(
    problem: Problem,
    optimizer: Optimizer,
    *,
    budget: int | None = None,
    callback: Callable[[Optimizer], None] | None = None,
    progress: bool = True,
) -> OptimizeResult:
    """Drive ``optimizer`` on ``problem`` until the budget is spent; return the best found.

    ``budget`` is the *total* number of objective evaluations (those already done
    by a resumed optimiser count), at most the optimiser's own budget, which its
    schedules (the PSO's inertia) were planned for; ``None`` means the
    optimiser's budget. ``callback(optimizer)`` runs after every generation
    (write a checkpoint there). A tqdm bar (generations, best score) appears
    only when ``progress`` is true, stderr is a TTY and ``$CI`` is unset.

    Ctrl-C (KeyboardInterrupt) stops the run cleanly: the generation being
    evaluated is dropped (the optimiser still holds it as its pending ask, so
    a resume re-evaluates it) and the result has ``interrupted=True``.
    """
    total = optimizer.budget if budget is None else _positive_int(budget, "budget")
    if total < optimizer.popsize:
        raise GaitforgeError(f"budget {total} is smaller than one population of {optimizer.popsize}")
    if total > optimizer.budget:
        raise GaitforgeError(
            f"budget {total} exceeds the {optimizer.name} optimizer's budget of {optimizer.budget}; "
            "build it with the larger budget"
        )
    if problem.bounds != optimizer.bounds:
        raise GaitforgeError(f"problem {problem.name} has bounds {problem.bounds}, the optimizer {optimizer.bounds}")

    start = time.perf_counter()
    bar = None
    if _show_progress(progress):
        from tqdm import tqdm  # noqa: PLC0415 - the bar's import only when it is shown (not for --help)

        bar = tqdm(total=total // optimizer.popsize, initial=optimizer.generation, unit="gen",
                   desc=f"{optimizer.name} on {problem.name}", file=sys.stderr, dynamic_ncols=True)
    interrupted = False
    try:
        while not optimizer.done and optimizer.evaluations + optimizer.popsize <= total:
            X = optimizer.ask()
            scores = problem.evaluate(X)
            optimizer.tell(X, scores)
            if bar is not None:
                bar.update(1)
                bar.set_postfix(best=f"{optimizer.best_score:.6g}", refresh=False)
            if callback is not None:
                callback(optimizer)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if bar is not None:
            bar.close()
    return OptimizeResult(
        best_x=optimizer.best_x,
        best_score=optimizer.best_score,
        evaluations=optimizer.evaluations,
        history=list(optimizer.history),
        wall_s=time.perf_counter() - start,
        interrupted=interrupted,
        optimizer=optimizer.name,
        names=optimizer.bounds.names,
        generations=optimizer.generation,
    )
