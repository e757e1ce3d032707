"""Optimisers by name: ``make_optimizer("pso", bounds, seed=1, budget=2000)``.

Names: ``pso`` (the thesis' adaptive PSO), ``cma`` (CMA-ES), ``pyswarms``
(constriction global-best PSO), ``random`` (uniform random search). Options are
the keyword arguments of each class; an unknown name or option is a
GaitforgeError naming it and listing the choices.
"""

from __future__ import annotations

import inspect
from collections.abc import Mapping
from typing import Any

from gaitforge.errors import UnknownChoiceError
from gaitforge.optimize.base import Optimizer
from gaitforge.optimize.cma_es import CMAES
from gaitforge.optimize.problem import Bounds
from gaitforge.optimize.pyswarms_pso import PySwarmsPSO
from gaitforge.optimize.random_search import RandomSearch
from gaitforge.optimize.thesis_pso import ThesisPSO

__all__ = ["OPTIMIZERS", "make_optimizer", "optimizer_names", "restore_optimizer"]

OPTIMIZERS: dict[str, type[Optimizer]] = {
    "pso": ThesisPSO,
    "cma": CMAES,
    "pyswarms": PySwarmsPSO,
    "random": RandomSearch,
}


def optimizer_names() -> tuple[str, ...]:
    return tuple(OPTIMIZERS)


def _options_of(cls: type[Optimizer]) -> tuple[str, ...]:
    params = inspect.signature(cls.__init__).parameters
    return tuple(n for n, p in params.items() if p.kind is p.KEYWORD_ONLY and n not in ("budget", "seed"))


def make_optimizer(name: str, bounds: Bounds, *, seed: int, budget: int, **options: Any) -> Optimizer:
    """Build the optimiser called ``name`` over ``bounds`` for ``budget`` evaluations.

    ``seed`` makes the run reproducible; ``options`` go to the class (e.g.
    ``popsize=40`` for ``pso``, ``sigma0=0.2`` for ``cma``; every optimiser takes ``popsize``).
    """
    key = str(name).strip().lower()
    if key not in OPTIMIZERS:
        raise UnknownChoiceError("optimizer", name, OPTIMIZERS)
    cls = OPTIMIZERS[key]
    allowed = _options_of(cls)
    for opt in options:
        if opt not in allowed:
            raise UnknownChoiceError("option", opt, allowed, f"optimizer {key}")
    return cls(bounds, seed=seed, budget=budget, **options)


def restore_optimizer(state: Mapping[str, Any]) -> Optimizer:
    """Rebuild an optimiser from its ``state_dict()`` alone (what a ``--resume`` needs)."""
    name = state.get("optimizer")
    cls = OPTIMIZERS.get(str(name))
    if cls is None:
        raise UnknownChoiceError("optimizer", name, OPTIMIZERS, "checkpoint")
    options = dict(state["config"])
    options["popsize"] = state["popsize"]
    bounds = Bounds.from_dict(state["bounds"])
    opt = make_optimizer(cls.name, bounds, seed=state["seed"], budget=state["budget"], **options)
    opt.load_state_dict(state)
    return opt
