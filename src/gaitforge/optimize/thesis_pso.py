r"""The thesis' adaptive particle swarm (§4.4, eqs. 4.9 and 4.10).

N particles move in the d-dimensional box of gait parameters. Particle i has
position x_i, velocity v_i and personal best p_i; the swarm's best is p_g. After
each generation is scored (maximised), for every particle i and dimension j:

    v_ij ← w·v_ij + c1_ij·r1_ij·(p_ij − x_ij) + c2_ij·r2_ij·(p_gj − x_ij)      (4.9)
    x_ij ← x_ij + v_ij

with r1, r2 ~ U[0, 1) drawn afresh per particle, dimension and generation, and

    c1_ij = 2 / (1 + exp(−|p_ij − x_ij| / d_max,j))                            (4.10)
    c2_ij = 2 / (1 + exp(−|p_gj − x_ij| / d_max,j))
    w_g   = w_max − (w_max − w_min)·g / (G − 1),   g = 0 … G−1
    d_max,j = max_i |p_gj − x_ij|  +  ε_j,          ε_j = 1e−12·(high_j − low_j)

Thesis settings (§4.5): N = 40, D = 5, T = 50 generations, w from 0.9 to 0.4,
c1 = c2 = 2 initially. Since |p − x| ≥ 0, the adaptive factors lie in [1, 2):
exactly 1 where a particle sits on the best it is pulled to (every particle
that just improved has p_i = x_i, so c1 = 1 there), rising towards 2 the
farther away it is. The effect is a stronger pull on stragglers.

Gaps the thesis leaves, and how this module fills them
-------------------------------------------------------
1. *Inertia schedule end point.* The thesis writes w(t) = 0.9 − 0.5·t/T with
   T = 50 and t the generation, which never reaches 0.4 if t runs 0…T−1.
   We use g/(G−1) so the first generation's update uses w_max = 0.9 and the
   last generation's uses exactly w_min = 0.4. G = budget // N. With G = 1
   there is nothing to interpolate and w = w_max.
2. *When "c1 = c2 = 2 initially" applies.* The thesis sets c1 = c2 = 2 as
   initial values and then adapts them "per eq. 4.10" in step (5). We apply
   c = 2 on the first velocity update (after generation 0 is scored) and the
   adaptive formula on every update after that.
3. *d_max.* Eq. 4.10 writes d_max = max(p_gj − x_ij) over i, without an
   absolute value, while the text calls it "the largest distance of any
   particle from the global best". We take the distance |p_gj − x_ij|, per
   dimension j (the equation carries the index j), plus ε_j = 1e−12·(high_j −
   low_j): when the whole swarm has collapsed onto p_g the max is 0, and the
   ε turns 0/0 into 0/ε = 0, so c = 2/(1 + e⁰) = 1 and never NaN.
4. *Initial velocities.* Step (1) says positions *and velocities* are random.
   Positions are uniform in the box; velocities are uniform in
   ±v0_frac·(high − low), v0_frac = 0.1 (option ``v0_frac``; 0 gives the
   zero-velocity start).
5. *Initial bests.* Step (1) sets p_i = x_i(0), p_g = x_i(0) and "all
   fitnesses 0", which would let a negative objective never replace the
   initial p_g. We start every fitness at −inf instead, so the first scored
   generation sets p_i = x_i(0) and p_g = the best of them.
6. *Ties and improvement.* p_i and p_g move only on a strict improvement
   (score > stored score); among equal scores the lowest particle index wins.
7. *Bounds.* The thesis writes open inequalities (4.11) and says nothing about
   particles that fly out. We treat the box as closed: after the position
   update, each coordinate outside [low_j, high_j] is clipped onto the bound
   and that coordinate's velocity is set to 0, so the particle does not keep
   pushing against the wall and can leave it on the next pull. An optimum on
   a bound is therefore reachable exactly.
8. *Velocity clamp.* Not in the thesis. Option ``v_max_frac``, **default
   0.2**: v_ij is clamped to ±0.2·(high_j − low_j) before the position update.
   Reason: with w = 0.9 and c up to 2 the early swarm is near the divergence
   edge of the PSO recurrence; without a clamp 5–15 % of all coordinates sat
   on a wall in generations 1–10 (5-D Rosenbrock in [−5, 5]^5, 10 seeds)
   against ≈ 0 % with it, and over 20 seeds × 2000 evaluations the median
   best was as good or better with it on sphere, Rosenbrock and Rastrigin
   (and one unclamped Rosenbrock run stalled at −117 against −4 at worst).
   A clamp is also the usual companion of the linearly decreasing inertia
   (Shi & Eberhart 1998) and of the MATLAB PSO templates of the thesis'
   time, which set Vmax next to the position limits. ``v_max_frac=None``
   gives the literal eq. 4.9.
9. *Invalid scores.* NaN/±inf scores count as −inf (the worst): such a
   particle keeps moving but never becomes a personal or global best.
10. *Randomness.* One seeded ``numpy.random.Generator`` (PCG64) draws the
    initial swarm and then, each update, r1 then r2, each of shape (N, d):
    the same seed gives the same run, and its state is saved in checkpoints.
11. *The last update.* The update after the final generation is computed
    (so its coefficients can be inspected) but never evaluated; it costs
    nothing measurable.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from gaitforge.errors import GaitforgeError
from gaitforge.optimize.base import Optimizer, decode_floats, encode_floats, rng_state, set_rng_state
from gaitforge.optimize.problem import Bounds

__all__ = ["ThesisPSO"]

#: The numerator of eq. 4.10: adaptive factors range over [1, C_SCALE).
C_SCALE = 2.0
#: d_max floor as a fraction of the box width (gap 3).
EPS_FRAC = 1e-12


class ThesisPSO(Optimizer):
    """Adaptive PSO of eqs. 4.9–4.10 (see the module docstring for every detail).

    Parameters: ``popsize`` N (40 particles), ``w_max``/``w_min`` (0.9/0.4),
    ``c_initial`` (2.0, used on the first update), ``v_max_frac`` (0.2 or
    ``None``), ``v0_frac`` (0.1).

    After every ``tell``, ``last_w``, ``last_c1`` and ``last_c2`` hold the
    coefficients the update used (diagnostics, not checkpointed).
    """

    name = "pso"

    def __init__(
        self,
        bounds: Bounds,
        *,
        budget: int,
        seed: int,
        popsize: int = 40,
        w_max: float = 0.9,
        w_min: float = 0.4,
        c_initial: float = 2.0,
        v_max_frac: float | None = 0.2,
        v0_frac: float = 0.1,
    ) -> None:
        super().__init__(bounds, budget=budget, popsize=popsize, seed=seed)
        if not (math.isfinite(w_max) and math.isfinite(w_min) and w_min <= w_max):
            raise GaitforgeError(f"pso: need finite w_min <= w_max, got w_min {w_min} and w_max {w_max}")
        if not (math.isfinite(c_initial) and c_initial > 0):
            raise GaitforgeError(f"pso: c_initial must be a positive number, got {c_initial}")
        if v_max_frac is not None and not (math.isfinite(v_max_frac) and v_max_frac > 0):
            raise GaitforgeError(f"pso: v_max_frac must be positive or None, got {v_max_frac}")
        if not (math.isfinite(v0_frac) and v0_frac >= 0):
            raise GaitforgeError(f"pso: v0_frac must be a non-negative number, got {v0_frac}")
        self.w_max, self.w_min, self.c_initial = float(w_max), float(w_min), float(c_initial)
        self.v_max_frac = None if v_max_frac is None else float(v_max_frac)
        self.v0_frac = float(v0_frac)

        self._rng = np.random.default_rng(self.seed)
        n, d, low, high, width = self.popsize, self.dim, bounds.low, bounds.high, bounds.width
        self.x = self._rng.uniform(low, high, size=(n, d))
        self.v = self._rng.uniform(-self.v0_frac * width, self.v0_frac * width, size=(n, d))
        self.p = self.x.copy()
        self.p_score = np.full(n, -np.inf)
        self.g = self.x[0].copy()  # replaced by the first tell (gap 5)
        self.g_score = -math.inf
        self.updates = 0
        self.last_w: float | None = None
        self.last_c1: np.ndarray | None = None
        self.last_c2: np.ndarray | None = None

    # -- schedule --------------------------------------------------------------
    def inertia(self, g: int) -> float:
        """w_g = w_max − (w_max − w_min)·g/(G − 1) for generation g = 0 … G−1 (gap 1)."""
        G = self.generations_planned
        if G <= 1:
            return self.w_max
        return self.w_max - (self.w_max - self.w_min) * min(g, G - 1) / (G - 1)

    def acceleration(self) -> tuple[np.ndarray, np.ndarray]:
        """(c1, c2), each (N, d), for the coming update: 2 on the first, eq. 4.10 after."""
        if self.updates == 0:
            c = np.full_like(self.x, self.c_initial)
            return c, c.copy()
        to_g = np.abs(self.g - self.x)
        d_max = to_g.max(axis=0) + EPS_FRAC * self.bounds.width  # per dimension, never 0 (gap 3)
        c1 = C_SCALE / (1.0 + np.exp(-np.abs(self.p - self.x) / d_max))
        c2 = C_SCALE / (1.0 + np.exp(-to_g / d_max))
        return c1, c2

    # -- ask / tell -----------------------------------------------------------
    def _ask(self) -> np.ndarray:
        return self.x.copy()

    def _tell(self, X: np.ndarray, scores: np.ndarray) -> None:
        self._update_bests(scores)
        self._move(self.inertia(self.generation))

    def _update_bests(self, scores: np.ndarray) -> None:
        """Steps (3) and (4): personal bests, then the global best, on strict improvement."""
        better = scores > self.p_score
        self.p[better] = self.x[better]
        self.p_score[better] = scores[better]
        k = int(np.argmax(self.p_score))
        if self.p_score[k] > self.g_score:
            self.g = self.p[k].copy()
            self.g_score = float(self.p_score[k])

    def _move(self, w: float) -> None:
        """Steps (5) and (6): coefficients, eq. 4.9, clamp, clip to the closed box."""
        c1, c2 = self.acceleration()
        r1 = self._rng.random(self.x.shape)
        r2 = self._rng.random(self.x.shape)
        v = w * self.v + c1 * r1 * (self.p - self.x) + c2 * r2 * (self.g - self.x)
        if self.v_max_frac is not None:
            v_max = self.v_max_frac * self.bounds.width
            v = np.clip(v, -v_max, v_max)
        x = self.x + v
        outside = (x < self.bounds.low) | (x > self.bounds.high)
        self.x = np.clip(x, self.bounds.low, self.bounds.high)
        v[outside] = 0.0  # gap 7: stop pushing into the wall
        self.v = v
        self.updates += 1
        self.last_w, self.last_c1, self.last_c2 = w, c1, c2

    # -- checkpoint -------------------------------------------------------------
    def _config(self) -> dict[str, Any]:
        return {"w_max": self.w_max, "w_min": self.w_min, "c_initial": self.c_initial,
                "v_max_frac": self.v_max_frac, "v0_frac": self.v0_frac}

    def _state(self) -> dict[str, Any]:
        return {
            "x": self.x.tolist(),
            "v": self.v.tolist(),
            "p": self.p.tolist(),
            "p_score": encode_floats(self.p_score),
            "g": self.g.tolist(),
            "g_score": encode_floats(self.g_score),
            "updates": self.updates,
            "rng": rng_state(self._rng),
        }

    def _load_state(self, state: Mapping[str, Any]) -> None:
        self.x = np.asarray(state["x"], dtype=float)
        self.v = np.asarray(state["v"], dtype=float)
        self.p = np.asarray(state["p"], dtype=float)
        self.p_score = decode_floats(state["p_score"])
        self.g = np.asarray(state["g"], dtype=float)
        self.g_score = float(decode_floats(state["g_score"]))
        self.updates = int(state["updates"])
        set_rng_state(self._rng, state["rng"])
        self.last_w = self.last_c1 = self.last_c2 = None
