"""Optimisers for gait parameters: the thesis' adaptive PSO and three references.

All are ask/tell state machines over a closed box (:class:`Bounds`), maximising
a batch objective, checkpointable to JSON and resumable bit for bit; :func:`run`
drives one against a :class:`Problem`. ``cma`` and ``pyswarms`` are optional
dependencies, imported only when those optimisers are built.

The names are imported from their home modules on first use, so a module that needs one
piece (the checkpoint files, the bounds) does not load every optimiser and tqdm.
"""

from __future__ import annotations

from gaitforge.lazy import lazy_exports

#: Public name → the module it lives in (imported on first use).
_HOMES = {
    "Generation": "gaitforge.optimize.base",
    "Optimizer": "gaitforge.optimize.base",
    "OptimizeResult": "gaitforge.optimize.base",
    "run": "gaitforge.optimize.base",
    "CMAES": "gaitforge.optimize.cma_es",
    "BatchObjective": "gaitforge.optimize.problem",
    "Bounds": "gaitforge.optimize.problem",
    "Problem": "gaitforge.optimize.problem",
    "sanitize_scores": "gaitforge.optimize.problem",
    "PySwarmsPSO": "gaitforge.optimize.pyswarms_pso",
    "RandomSearch": "gaitforge.optimize.random_search",
    "OPTIMIZERS": "gaitforge.optimize.registry",
    "make_optimizer": "gaitforge.optimize.registry",
    "optimizer_names": "gaitforge.optimize.registry",
    "restore_optimizer": "gaitforge.optimize.registry",
    "ThesisPSO": "gaitforge.optimize.thesis_pso",
}

__getattr__, __dir__, __all__ = lazy_exports(__name__, _HOMES, globals())
