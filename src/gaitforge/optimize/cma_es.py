"""CMA-ES (Hansen's ``cma`` package) in ask/tell form, as a strong modern reference.

The search runs in the unit cube: u = (x − low)/(high − low) ∈ [0, 1]^d, so one
step size σ fits every gait parameter whatever its units, and cma's ``bounds``
option ([0, 1], its default ``BoundTransform``) keeps every sample inside.
cma *minimises*, so it is told the cost −score. A non-finite score (−inf after
sanitising) becomes a cost one unit worse than the worst finite cost in its
generation: CMA-ES uses ranks only, so this is "worst" without feeding inf
into cma's bookkeeping.

Choices:

* popsize λ = 4 + ⌊3 ln d⌋ (cma's default; 8 for d = 5) unless given.
* Start: x0 uniform in the box from the seeded generator (a fair, seed-dependent
  start like the PSO's swarm), or ``x0`` given in problem units; σ0 = 0.3 of
  the box width (cma advises about a quarter to a third of the domain).
* Randomness: cma draws its normal samples through the ``randn`` option; we pass
  a small callable wrapping our own ``numpy.random.Generator`` (and ``seed=nan``,
  "do nothing", so cma never reseeds NumPy's global generator), so the run
  depends only on ``seed`` and does not disturb other code's random numbers.
* Termination: the budget (also passed as ``maxfevals``) or any of cma's own
  stopping criteria (``es.stop()``: tolfun, tolx, …), after which ``done`` is
  true early, except right after a generation with no finite score at all:
  that is flat for cma (its ``tolfun`` fires at once) but says nothing about
  convergence, and cma widens σ on flat fitness, so the search goes on.
  ``tolflatfitness`` is raised from 1 to 10 iterations for the same reason:
  a gait objective can have whole generations of infeasible candidates.
* Quiet: no console output, no ``outcmaes/`` log files, no signals file read.

Checkpoints: cma's ``CMAEvolutionStrategy`` has no JSON form, so
``state_dict()["algorithm"]["es"]`` is the *pickled* object (our generator
inside it) as base64 text. A resumed run is then exact. Unpickling runs code
named in the data: load only checkpoints you wrote. The pickle is also tied to
the installed cma version.
"""

from __future__ import annotations

import base64
import math
import pickle
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from gaitforge.errors import GaitforgeError
from gaitforge.optimize.base import Optimizer
from gaitforge.optimize.problem import Bounds

__all__ = ["CMAES", "default_popsize"]


def default_popsize(d: int) -> int:
    """cma's default λ = 4 + ⌊3 ln d⌋."""
    return 4 + int(3 * math.log(d))


def _import_cma() -> Any:
    try:
        import cma  # noqa: PLC0415 - an optional dependency, imported when a cma optimiser is built
    except ImportError as exc:  # an optional dependency (extra "opt")
        raise GaitforgeError("optimizer 'cma' needs the cma package: pip install 'gaitforge[opt]'") from exc
    return cma


class _Randn:
    """``randn(*shape)`` for cma's ``randn`` option, from a private Generator (picklable)."""

    def __init__(self, rng: np.random.Generator) -> None:
        self.rng = rng

    def __call__(self, *shape: int) -> np.ndarray:
        return self.rng.standard_normal(shape)


class CMAES(Optimizer):
    """CMA-ES on the unit-scaled box. Options: ``popsize``, ``sigma0`` (0.3), ``x0`` (random)."""

    name = "cma"

    def __init__(
        self,
        bounds: Bounds,
        *,
        budget: int,
        seed: int,
        popsize: int | None = None,
        sigma0: float = 0.3,
        x0: Sequence[float] | None = None,
    ) -> None:
        if bounds.dim < 2:
            raise GaitforgeError(f"cma needs at least 2 parameters (the cma package has no 1-D mode), got {bounds.dim}")
        lam = default_popsize(bounds.dim) if popsize is None else popsize
        super().__init__(bounds, budget=budget, popsize=lam, seed=seed)
        if not (math.isfinite(sigma0) and 0 < sigma0 <= 1):
            raise GaitforgeError(f"cma: sigma0 (a fraction of the box width) must be in (0, 1], got {sigma0}")
        rng = np.random.default_rng(self.seed)
        if x0 is None:
            u0 = rng.uniform(0.0, 1.0, size=self.dim)
            self._x0: list[float] | None = None
        else:
            x0_arr = np.asarray(x0, dtype=float).reshape(-1)
            if x0_arr.size != self.dim or not np.all(bounds.contains(x0_arr)):
                raise GaitforgeError(f"cma: x0 {x0_arr.tolist()} must be {self.dim} values inside {bounds}")
            u0 = bounds.to_unit(x0_arr)
            self._x0 = x0_arr.tolist()
        self.sigma0 = float(sigma0)
        cma = _import_cma()
        opts = {
            "bounds": [0.0, 1.0],
            "popsize": self.popsize,
            "maxfevals": self.budget,
            "randn": _Randn(rng),
            "seed": float("nan"),  # cma: "nan means do nothing" to numpy's global generator
            "tolflatfitness": 10,
            "verbose": -10,  # ≤ −10 also skips reading the signals file
            "verb_log": 0,
            "verb_disp": 0,
        }
        self.es = cma.CMAEvolutionStrategy(u0.tolist(), self.sigma0, opts)
        self._u: list[np.ndarray] | None = None  # cma's own sample arrays, handed back in tell
        self._blind = False  # the last generation had no finite score at all

    def _ask(self) -> np.ndarray:
        self._u = self.es.ask()
        return self.bounds.from_unit(np.array(self._u))

    def _tell(self, X: np.ndarray, scores: np.ndarray) -> None:
        cost = -scores
        bad = ~np.isfinite(cost)
        self._blind = bool(bad.all())
        if bad.any():
            finite = cost[~bad]
            cost[bad] = (finite.max() + 1.0) if finite.size else 0.0  # ranks are all CMA-ES uses
        assert self._u is not None
        self.es.tell(self._u, cost.tolist())
        self._u = None

    def _converged(self) -> bool:
        # A generation with no finite score is flat for cma (its tolfun fires at once), but it
        # says nothing about convergence: cma widens σ on flat fitness, so let it look further.
        return not self._blind and bool(self.es.stop())

    @property
    def stop_reasons(self) -> dict[str, Any]:
        """cma's termination conditions met so far (empty while running)."""
        return dict(self.es.stop())

    def _config(self) -> dict[str, Any]:
        return {"sigma0": self.sigma0, "x0": self._x0}

    def _state(self) -> dict[str, Any]:
        blob = pickle.dumps(self.es, protocol=pickle.HIGHEST_PROTOCOL)
        return {
            "es": base64.b64encode(blob).decode("ascii"),
            "u": None if self._u is None else [np.asarray(u).tolist() for u in self._u],
            "blind": self._blind,
        }

    def _load_state(self, state: Mapping[str, Any]) -> None:
        self.es = pickle.loads(base64.b64decode(state["es"]))  # noqa: S301 - own checkpoints only
        self._u = None if state["u"] is None else [np.asarray(u, dtype=float) for u in state["u"]]
        self._blind = bool(state["blind"])
