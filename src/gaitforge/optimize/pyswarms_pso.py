"""A textbook global-best PSO built from ``pyswarms``' backend, in ask/tell form.

This is the constant-coefficient reference for the thesis' adaptive PSO:

    v ← w·v + c1·r1·(p_i − x) + c2·r2·(p_g − x),   x ← x + v,

with Clerc & Kennedy's constriction values w = 0.7298, c1 = c2 = 1.49618
(pyswarms' ``GlobalBestPSO`` options), computed by pyswarms itself:
``pyswarms.backend.generators.create_swarm`` makes the swarm, and
``pyswarms.backend.operators.compute_pbest`` and the ``Star`` topology's
``compute_gbest`` / ``compute_velocity`` / ``compute_position`` do each
generation. ``GlobalBestPSO.optimize`` owns its loop and calls the objective
itself, so we drive those same steps one generation at a time instead.

pyswarms 1.3 works with NumPy 2 (checked with NumPy 2.4: it uses none of the
removed aliases). Two of its habits are contained here:

* **Global random state.** pyswarms draws from NumPy's *global* legacy
  generator (``np.random.uniform`` / ``random_sample``). Each call into it
  runs inside a context that swaps in our own seeded ``RandomState`` and
  swaps the caller's global state back afterwards, so the run depends only on
  ``seed``, other code's random numbers are untouched, and the state (MT19937
  key and position) goes into checkpoints. The swap is not thread-safe: do
  not drive two pyswarms optimisers from different threads at once.
* **Logging takeover.** Every pyswarms ``Reporter`` (made at import and by
  each topology/handler constructor) calls ``logging.config.dictConfig`` to
  put INFO handlers on the *root* logger and to write ``report.log`` in the
  current directory. We import and construct pyswarms objects with
  ``dictConfig`` briefly replaced by a no-op, so neither happens.

Choices:

* The swarm lives in the unit cube u = (x − low)/(high − low), so pyswarms'
  default initial velocities (uniform in [0, 1) per coordinate) mean the
  same on every parameter whatever its units.
* Boundary strategy ``"intermediate"`` (a coordinate that flies out is put
  half-way between its previous value and the bound) instead of
  ``GlobalBestPSO``'s ``"periodic"``: wrapping round teleports a particle from
  one extreme gait to the other. Measured on 5-D sphere, Rosenbrock and an
  optimum on two bounds (30 seeds × 2000 evaluations): ``"nearest"``
  (clipping) lets the whole swarm collapse onto a wall in one dimension,
  where velocity, personal and global best all vanish and it never leaves
  (worst runs −0.25 and −0.81 where the median was ~1e−5); ``"periodic"``
  is orders of magnitude worse at the median; ``"reflective"`` was best on
  Rosenbrock (median −0.07 against −0.13) but cannot settle on a bound
  (median −0.018 there); ``"intermediate"`` was best on the sphere (worst
  −1.6e−4) and on the bound optimum (worst −3.3e−5). (We seed its memory with the start
  positions: pyswarms 1.3 skips the handling on the first call otherwise,
  leaving particles outside the box.) Velocity strategy ``"unmodified"``
  and no clamp, as in ``GlobalBestPSO``. Both are options.
* Scores are maximised, pyswarms minimises: its cost is −score, so a
  non-finite score (−inf) is an infinite cost, never a best.
"""

from __future__ import annotations

import logging.config
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from typing import Any

import numpy as np

from gaitforge.errors import GaitforgeError
from gaitforge.optimize.base import Optimizer, decode_floats, encode_floats
from gaitforge.optimize.problem import Bounds

__all__ = ["PySwarmsPSO"]

# "shrink" is left out: in pyswarms 1.3 it divides by zero (NaN positions) when a particle sits on a bound.
BOUNDARY_STRATEGIES = ("intermediate", "nearest", "reflective", "periodic", "random")
VELOCITY_STRATEGIES = ("unmodified", "adjust", "invert", "zero")


@contextmanager
def _no_logging_takeover() -> Iterator[None]:
    """Make ``logging.config.dictConfig`` a no-op while pyswarms builds its Reporters."""
    real = logging.config.dictConfig
    logging.config.dictConfig = lambda *args, **kwargs: None  # type: ignore[assignment]
    try:
        yield
    finally:
        logging.config.dictConfig = real


@contextmanager
def _as_global_rng(rs: np.random.RandomState) -> Iterator[None]:
    """Let pyswarms' ``np.random.*`` calls draw from ``rs``; restore the caller's stream after."""
    saved = np.random.get_state()
    np.random.set_state(rs.get_state())
    try:
        yield
    finally:
        rs.set_state(np.random.get_state())
        np.random.set_state(saved)


def _backend() -> Any:
    """Import pyswarms' backend quietly (see the module docstring)."""
    try:
        with _no_logging_takeover():
            # an optional dependency, imported when a pyswarms optimiser is built
            import pyswarms.backend as backend  # noqa: PLC0415
            import pyswarms.backend.handlers  # noqa: F401, PLC0415
            import pyswarms.backend.topology  # noqa: F401, PLC0415
    except ImportError as exc:  # an optional dependency (extra "opt")
        raise GaitforgeError("optimizer 'pyswarms' needs the pyswarms package: pip install 'gaitforge[opt]'") from exc
    return backend


def _mt_state_to_json(rs: np.random.RandomState) -> dict[str, Any]:
    name, key, pos, has_gauss, gauss = rs.get_state(legacy=True)
    return {"name": name, "key": key.tolist(), "pos": int(pos), "has_gauss": int(has_gauss), "gauss": float(gauss)}


def _mt_state_from_json(rs: np.random.RandomState, s: Mapping[str, Any]) -> None:
    rs.set_state((s["name"], np.asarray(s["key"], dtype=np.uint32), s["pos"], s["has_gauss"], s["gauss"]))


class PySwarmsPSO(Optimizer):
    """Global-best (star) PSO from pyswarms' backend, constriction coefficients by default; ``popsize`` particles."""

    name = "pyswarms"

    def __init__(
        self,
        bounds: Bounds,
        *,
        budget: int,
        seed: int,
        popsize: int = 40,
        c1: float = 1.49618,
        c2: float = 1.49618,
        w: float = 0.7298,
        bh_strategy: str = "intermediate",
        vh_strategy: str = "unmodified",
    ) -> None:
        super().__init__(bounds, budget=budget, popsize=popsize, seed=seed)
        if bh_strategy not in BOUNDARY_STRATEGIES:
            raise GaitforgeError(f"pyswarms: unknown bh_strategy {bh_strategy!r} "
                                 f"(choose from {', '.join(BOUNDARY_STRATEGIES)})")
        if vh_strategy not in VELOCITY_STRATEGIES:
            raise GaitforgeError(f"pyswarms: unknown vh_strategy {vh_strategy!r} "
                                 f"(choose from {', '.join(VELOCITY_STRATEGIES)})")
        self.options = {"c1": float(c1), "c2": float(c2), "w": float(w)}
        self.bh_strategy, self.vh_strategy = bh_strategy, vh_strategy
        backend = _backend()
        with _no_logging_takeover():
            self._top = backend.topology.Star()
            self._bh = backend.handlers.BoundaryHandler(strategy=bh_strategy)
            self._vh = backend.handlers.VelocityHandler(strategy=vh_strategy)
        self._compute_pbest = backend.operators.compute_pbest
        self._box = (np.zeros(self.dim), np.ones(self.dim))
        self._rs = np.random.RandomState(self.seed)
        with _as_global_rng(self._rs):
            self.swarm = backend.generators.create_swarm(
                n_particles=self.popsize, dimensions=self.dim, options=dict(self.options), bounds=self._box
            )
        # As GlobalBestPSO.optimize does: no personal best yet. Copy: pbest_pos defaults to position itself.
        self.swarm.pbest_pos = self.swarm.position.copy()
        self.swarm.pbest_cost = np.full(self.popsize, np.inf)
        self.swarm.best_cost = np.inf
        # pyswarms' "intermediate" handler returns the unhandled positions on its first call
        # (no memory yet), leaving particles outside the box: give it the start positions.
        self._bh.memory = self.swarm.position.copy()

    def _ask(self) -> np.ndarray:
        return self.bounds.from_unit(self.swarm.position)

    def _tell(self, X: np.ndarray, scores: np.ndarray) -> None:
        sw = self.swarm
        sw.current_cost = -scores  # −inf score → +inf cost
        sw.pbest_pos, sw.pbest_cost = self._compute_pbest(sw)
        sw.best_pos, sw.best_cost = self._top.compute_gbest(sw)
        if sw.best_pos.size == 0:  # every cost so far infinite: pyswarms leaves best_pos empty
            sw.best_pos = sw.pbest_pos[0]
        sw.best_pos = np.array(sw.best_pos)  # pyswarms returns a view into pbest_pos
        with _as_global_rng(self._rs):
            sw.velocity = self._top.compute_velocity(sw, None, self._vh, self._box)
            sw.position = self._top.compute_position(sw, self._box, self._bh)

    def _config(self) -> dict[str, Any]:
        return {**self.options, "bh_strategy": self.bh_strategy, "vh_strategy": self.vh_strategy}

    def _state(self) -> dict[str, Any]:
        sw = self.swarm
        return {
            "position": sw.position.tolist(),
            "velocity": sw.velocity.tolist(),
            "pbest_pos": sw.pbest_pos.tolist(),
            "pbest_cost": encode_floats(sw.pbest_cost),
            "best_pos": sw.best_pos.tolist(),
            "best_cost": encode_floats(sw.best_cost),
            "rng": _mt_state_to_json(self._rs),
            # "shrink"/"intermediate" boundaries and "adjust" velocities remember the last positions
            "bh_memory": None if self._bh.memory is None else np.asarray(self._bh.memory).tolist(),
            "vh_memory": None if self._vh.memory is None else np.asarray(self._vh.memory).tolist(),
        }

    def _load_state(self, state: Mapping[str, Any]) -> None:
        sw = self.swarm
        sw.position = np.asarray(state["position"], dtype=float)
        sw.velocity = np.asarray(state["velocity"], dtype=float)
        sw.pbest_pos = np.asarray(state["pbest_pos"], dtype=float)
        sw.pbest_cost = decode_floats(state["pbest_cost"])
        sw.best_pos = np.asarray(state["best_pos"], dtype=float)
        sw.best_cost = float(decode_floats(state["best_cost"]))
        _mt_state_from_json(self._rs, state["rng"])
        self._bh.memory = None if state["bh_memory"] is None else np.asarray(state["bh_memory"], dtype=float)
        self._vh.memory = None if state["vh_memory"] is None else np.asarray(state["vh_memory"], dtype=float)
