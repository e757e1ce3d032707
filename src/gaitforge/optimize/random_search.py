"""Uniform random search: the baseline every other optimiser must beat.

Each generation draws ``popsize`` points independently and uniformly from the
box, x ~ U[low, high)^d, from one seeded ``numpy.random.Generator``; nothing is
learnt from the scores except the best seen (kept by the base class). With the
same budget it is the fair "no optimisation" reference for the thesis PSO.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from gaitforge.optimize.base import Optimizer, rng_state, set_rng_state
from gaitforge.optimize.problem import Bounds

__all__ = ["RandomSearch"]


class RandomSearch(Optimizer):
    """Uniform sampling in the bounds, ``popsize`` (default 40) points per generation."""

    name = "random"

    def __init__(self, bounds: Bounds, *, budget: int, seed: int, popsize: int = 40) -> None:
        super().__init__(bounds, budget=budget, popsize=popsize, seed=seed)
        self._rng = np.random.default_rng(self.seed)

    def _ask(self) -> np.ndarray:
        return self._rng.uniform(self.bounds.low, self.bounds.high, size=(self.popsize, self.dim))

    def _tell(self, X: np.ndarray, scores: np.ndarray) -> None:
        pass  # nothing to learn; the base class keeps the best

    def _config(self) -> dict[str, Any]:
        return {}

    def _state(self) -> dict[str, Any]:
        return {"rng": rng_state(self._rng)}

    def _load_state(self, state: Mapping[str, Any]) -> None:
        set_rng_state(self._rng, state["rng"])
