"""Optimisers for gait parameters: the thesis' adaptive PSO and three references.

All are ask/tell state machines over a closed box (:class:`Bounds`), maximising
a batch objective, checkpointable to JSON and resumable bit for bit; :func:`run`
drives one against a :class:`Problem`. ``cma`` and ``pyswarms`` are optional
dependencies, imported only when those optimisers are built.
"""

from gaitforge.optimize.base import Generation, Optimizer, OptimizeResult, run
from gaitforge.optimize.cma_es import CMAES
from gaitforge.optimize.problem import BatchObjective, Bounds, Problem, sanitize_scores
from gaitforge.optimize.pyswarms_pso import PySwarmsPSO
from gaitforge.optimize.random_search import RandomSearch
from gaitforge.optimize.registry import OPTIMIZERS, make_optimizer, optimizer_names, restore_optimizer
from gaitforge.optimize.thesis_pso import ThesisPSO

__all__ = [
    "CMAES",
    "OPTIMIZERS",
    "BatchObjective",
    "Bounds",
    "Generation",
    "OptimizeResult",
    "Optimizer",
    "Problem",
    "PySwarmsPSO",
    "RandomSearch",
    "ThesisPSO",
    "make_optimizer",
    "optimizer_names",
    "restore_optimizer",
    "run",
    "sanitize_scores",
]
