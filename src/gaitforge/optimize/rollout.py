r"""One roll-out of a candidate gait in MuJoCo: a push, a fall ending it, its measurements and scores.

One roll-out
------------
* The robot stands in the program's first pose and settles for ``settle`` s;
  the clock then runs for ``horizon`` s (10 s by default).
* A push: a horizontal force on the torso of ``push`` × the robot's weight
  (10 % by default) × a factor uniform in [0.5, 1], in a uniformly random
  direction, for ``push_duration`` s (0.1 s) at a time uniform in
  [1 s, horizon − 1 s]; all drawn from ``numpy.random.default_rng([seed, r])``
  for roll-out r. ``push=0`` plays the same unperturbed walk every time.
* **A fall ends the roll-out** (the robot's fall rule, ``robot.fall``, that
  :class:`~gaitforge.sim.runner.Simulator` applies: for the presets the
  magmaChallenge rule, torso up-vector z below 0.6 or torso below half its
  standing height). Measured: the torso's forward
  advance ``d`` (x) until the end or the fall, the time of the fall, steps,
  mechanical energy Σ|τ·q̇|·dt, and the centre of pressure's margin.
* CoP margin, per control tick: the signed distance of the measured centre of
  pressure of the sole contacts to the edge of the support polygon, the
  convex hull of the floor projections of the corners of every sole that
  carries weight (normal force above 5 % of the weight), positive inside.
  Ticks with no sole loaded (flight) are left out. Reported: the minimum
  over the ticks (``min_margin_m``) and the ``margin_quantile`` quantile
  (``low_margin_m``, the 1st percentile by default), which the stability
  score uses: a single tick on a sole's edge (the support foot rolling on
  its outer edge for 10 ms at the start, the heel at a touch-down) makes the
  strict minimum 0 for nearly every walk, which would leave the optimiser
  nothing to climb. ``margin_quantile = 0`` scores the strict minimum.

Scores of one roll-out (H the horizon, t_f the fall time)
---------------------------------------------------------
``sim-speed``
    ``d / H`` (m/s); fallen: ``d_f / H − 1`` — the distance walked before the
    fall still counts (later, farther falls score higher), but the penalty of
    :data:`FALL_PENALTY` ``["speed"] = 1 m/s`` puts every fall below any walk
    that stays up (no gait here walks 1 m/s).
``sim-stability``
    the CoP margin (m, ``low_margin_m``); fallen: ``−0.1·(2 − t_f/H)`` (between −0.2 and −0.1 m,
    below any margin, a sole being less than 0.2 m wide or long).
``sim-energy``
    minus the cost of transport ``CoT = E / (m g d)``, capped at 20 (also
    for d ≤ 0); fallen: ``−20 − 20·(1 − t_f/H)``.
``sim-mix``
    ``w_speed·speed + w_stability·stability + w_energy·energy`` of the three
    scores above (fall penalties included), weights :data:`DEFAULT_WEIGHTS`
    (1, 10, 0.05: 10 mm of margin weigh as 0.1 m/s, a CoT of 1 as 0.05 m/s)
    unless given.

"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gaitforge.errors import GaitforgeError, UnknownChoiceError

__all__ = ["COT_CAP", "DEFAULT_WEIGHTS", "FALL_PENALTY", "Rollout", "RolloutSettings", "rollout"]

#: Penalties of a fall (see the module docstring), per score.
FALL_PENALTY = {"speed": 1.0, "stability": 0.1, "energy": 20.0}
COT_CAP = 20.0
DEFAULT_WEIGHTS = {"speed": 1.0, "stability": 10.0, "energy": 0.05}
CONTACT_FRACTION = 0.05  # of the weight: a sole carrying more counts as support (as the runner's steps)
GRAVITY = 9.81


@dataclass(frozen=True)
class RolloutSettings:
    """How a candidate is played (see the module docstring)."""

    horizon: float = 10.0
    rollouts: int = 3
    push: float = 0.1  # × weight (N)
    push_duration: float = 0.1  # s
    settle: float = 0.5  # s
    margin_quantile: float = 0.01
    speed_limits: bool = True
    weights: Mapping[str, float] = field(default_factory=lambda: dict(DEFAULT_WEIGHTS))

    def __post_init__(self) -> None:
        if not (math.isfinite(self.horizon) and self.horizon >= 1.0):
            raise GaitforgeError(f"horizon must be at least 1 s, got {self.horizon}")
        if isinstance(self.rollouts, bool) or not isinstance(self.rollouts, int) or self.rollouts < 1:
            raise GaitforgeError(f"rollouts must be a positive integer, got {self.rollouts!r}")
        if not (math.isfinite(self.push) and self.push >= 0):
            raise GaitforgeError(f"push must be a non-negative fraction of the weight, got {self.push}")
        if not (math.isfinite(self.push_duration) and self.push_duration > 0):
            raise GaitforgeError(f"push duration must be positive, got {self.push_duration}")
        if not 0.0 <= self.margin_quantile < 0.5:
            raise GaitforgeError(f"margin quantile must be in [0, 0.5), got {self.margin_quantile}")
        unknown = sorted(set(self.weights) - set(DEFAULT_WEIGHTS))
        if unknown:
            raise UnknownChoiceError("weight", unknown[0], DEFAULT_WEIGHTS)
        for k, v in self.weights.items():
            if not math.isfinite(float(v)):
                raise GaitforgeError(f"weight {k} must be finite, got {v}")
        object.__setattr__(self, "weights", {**DEFAULT_WEIGHTS, **{k: float(v) for k, v in self.weights.items()}})

    def to_dict(self) -> dict[str, Any]:
        return {**dataclasses.asdict(self), "weights": dict(self.weights)}


@dataclass(frozen=True)
class Rollout:
    """One roll-out's measurements (m, s, J); ``fall_time`` is None when it stayed up."""

    fell: bool
    fall_time: float | None
    time_s: float
    distance_m: float
    steps: int
    energy_j: float
    cot: float
    min_margin_m: float
    low_margin_m: float
    flight_fraction: float
    push: tuple[float, float, float]  # force (N), start time (s), direction (rad)

    def scores(self, horizon: float) -> dict[str, float]:
        """The three scores of the module docstring."""
        if self.fell:
            late = (self.fall_time or 0.0) / horizon
            return {
                "speed": self.distance_m / horizon - FALL_PENALTY["speed"],
                "stability": -FALL_PENALTY["stability"] * (2.0 - late),
                "energy": -COT_CAP - FALL_PENALTY["energy"] * (1.0 - late),
            }
        return {
            "speed": self.distance_m / horizon,
            "stability": self.low_margin_m,
            "energy": -min(self.cot, COT_CAP),
        }


class _Fell(Exception):
    def __init__(self, tick: int) -> None:
        super().__init__(tick)
        self.tick = tick


def _support_margin(sim, cop: np.ndarray, loaded: np.ndarray, sole_pos: np.ndarray, sole_mat: np.ndarray) -> np.ndarray:
    """Per tick: the CoP's signed distance to the hull of the loaded soles' corners (floor projection)."""
    # shapely's hulls once per roll-out, so that importing the objectives (optimize --help) does not load them
    from gaitforge.plan.support_region import convex_hull_rings  # noqa: PLC0415
    from gaitforge.stability.margin import polygon_margin  # noqa: PLC0415

    n = cop.shape[0]
    half = np.array([sim.model.geom_size[g] for g in sim.sole])  # (2, 3) half extents
    signs = np.array([[sx, sy, -1.0] for sx in (-1.0, 1.0) for sy in (-1.0, 1.0)])  # 4 bottom corners
    corners = np.empty((n, 2, 4, 2))
    for f in range(2):
        local = signs * half[f]  # (4, 3)
        rot = sole_mat[:, f].reshape(n, 3, 3)
        world = sole_pos[:, f, None, :] + np.einsum("nij,cj->nci", rot, local)
        corners[:, f] = world[..., :2]
    corners[~loaded] = np.nan
    vertices, degenerate, empty = convex_hull_rings(corners.reshape(n, 8, 2))
    return polygon_margin(vertices, degenerate, empty, cop)


def rollout(sim, program, settings: RolloutSettings, rng: np.random.Generator | None, controller=None) -> Rollout:
    """Play ``program`` once with a push from ``rng`` (None: no push); a fall ends it."""
    m = sim.model
    cdt = sim.control_dt
    horizon = settings.horizon
    ticks = int(round(horizon / cdt))
    root = sim.root
    soles = list(sim.sole)
    weight = sim.weight
    if rng is not None and settings.push > 0:
        force = settings.push * weight * rng.uniform(0.5, 1.0)
        t_push = rng.uniform(1.0, max(1.0, horizon - 1.0))
        angle = rng.uniform(-math.pi, math.pi)
    else:
        force, t_push, angle = 0.0, math.inf, 0.0
    push_on = int(round(t_push / cdt)) - 1 if force > 0 else -10
    push_off = push_on + max(1, int(round(settings.push_duration / cdt)))
    push_vec = (force * math.cos(angle), force * math.sin(angle))
    torso_x = np.zeros(ticks)
    sole_pos = np.zeros((ticks, 2, 3))
    sole_mat = np.zeros((ticks, 2, 9))
    start = [0.0]
    xfrc = None

    def control(k: int, d) -> None:
        if k == 0:
            start[0] = float(d.xpos[root, 0])
        if controller is not None:
            controller(k, d)

    def on_tick(k: int, d) -> None:
        nonlocal xfrc
        if d.time == 0.0:  # the runner stood the robot up again: it fell in this tick
            raise _Fell(k)
        torso_x[k] = d.xpos[root, 0]
        sole_pos[k] = d.geom_xpos[soles]
        sole_mat[k] = d.geom_xmat[soles]
        if k == push_on:
            xfrc = d.xfrc_applied
            xfrc[root, 0], xfrc[root, 1] = push_vec
        elif k == push_off and xfrc is not None:
            xfrc[root, :] = 0.0

    try:
        result = sim.run(program, horizon, settle=settings.settle, control=control, on_tick=on_tick)
    except _Fell as fell:
        k = fell.tick
        sim.data.xfrc_applied[:] = 0.0
        distance = float(torso_x[k - 1] - start[0]) if k > 0 else 0.0
        return Rollout(True, (k + 1) * cdt, (k + 1) * cdt, distance, -1, math.nan, math.nan, math.nan, math.nan,
                       math.nan, (force, t_push, angle))
    sim.data.xfrc_applied[:] = 0.0
    loaded = result.foot_force > CONTACT_FRACTION * weight
    any_load = loaded.any(axis=1)
    # only ticks with a sole loaded: a flight tick has no support polygon (and its empty hull mid-array
    # made the hull code raise, which scored the candidate as a failed simulation)
    margin = _support_margin(sim, result.cop[any_load], loaded[any_load], sole_pos[any_load], sole_mat[any_load])
    if margin.size:
        q = settings.margin_quantile
        min_margin = float(margin.min())
        low_margin = min_margin if q == 0 else float(np.quantile(margin, q))
    else:
        min_margin = low_margin = -math.inf
    distance = result.distance_m
    cot = result.energy_j / (float(m.body_subtreemass[root]) * GRAVITY * distance) if distance > 1e-3 else math.inf
    return Rollout(False, None, result.time_s, distance, result.steps, result.energy_j, cot, min_margin, low_margin,
                   float(1.0 - any_load.mean()), (force, t_push, angle))


