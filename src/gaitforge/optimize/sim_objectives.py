r"""Objectives measured in physics: play a candidate gait in MuJoCo and score the walk.

Each objective is a picklable per-candidate function ``score(x, seed) -> float``
(maximised) for the evaluation backends (:mod:`gaitforge.optimize.backends`):
``x`` is one point of the search box (:func:`sim_bounds`), ``seed`` picks the
perturbations, so the same ``(x, seed)`` gives the same score in any process
on any backend.

A candidate
-----------
``x`` names gait parameters (:data:`PARAMETERS`) that replace those of a base
gait (the robot's defaults, a gait file, flags). The candidate walks the walk
engine (:class:`gaitforge.engine.WalkEngine`, the one ``simulate`` and the agents
run), straight at the gait's own speed, first checked open loop for reach,
ranges and joint speeds, then played ``rollouts`` times, each with its own push. The score is
the mean over the roll-outs, so one lucky roll-out does not win.

A candidate that **cannot be planned** — the legs cannot reach a pose (IK
position error above :data:`IK_TOLERANCE`), a joint range is hit (IK clipped),
a planned joint speed exceeds the joint's ``max_speed`` (off with
``speed_limits=False``), a gait parameter is invalid (a planner error) — is
not simulated and scores :data:`WORST_SCORE` (−1000), below every score a
simulated walk can get; never an exception.

One roll-out
------------
* The robot stands in the program's first pose and settles for ``settle`` s;
  the clock then runs for ``horizon`` s (10 s by default).
* A push: a horizontal force on the torso of ``push`` × the robot's weight
  (10 % by default) × a factor uniform in [0.5, 1], in a uniformly random
  direction, for ``push_duration`` s (0.1 s) at a time uniform in
  [1 s, horizon − 1 s]; all drawn from ``numpy.random.default_rng([seed, r])``
  for roll-out r. ``push=0`` plays the same unperturbed walk every time.
* **A fall ends the roll-out** (the magmaChallenge rule of
  :class:`~gaitforge.sim.runner.Simulator`: torso up-vector z below 0.6 or
  torso below half its standing height). Measured: the torso's forward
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

Parameters and bounds
---------------------
:data:`PARAMETERS` lists what can be searched: the planner's ``step_length``,
``period``, ``lift``, ``hip_height``, the **double-support ratio**
``double_support`` (the fraction of the gait cycle with both feet down; it
sets the key times t1 = ds/2, t2 = (t1 + 0.5)/2, t3 = 0.5, t4 = 0.5 + t1, the
thesis' 0.1, 0.3, 0.5, 0.6 at ds = 0.2), the five hip parameters — the lateral
``d_ys, d_ym, d_ye`` in metres, the sagittal ones as fractions of the step
length, ``d_xs_ratio = d_xs / Ds`` and ``d_xe_ratio = d_xe / Ds`` (so a
candidate's step length and hip shift always agree, as in the box (4.11)) —
the foot pitches and the step width (off by default), and the closed-loop
feedback gains ``fb_ankle_pitch_kp`` … ``fb_hip_roll_kd`` of
:mod:`gaitforge.sim.balance` (off by default; stored in ``GaitParams.extra``,
so ``best_gait.json`` plays closed loop in ``gaitforge simulate``).
:func:`default_sim_bounds` gives the default box for a robot and base gait; a
JSON file ``{"step_length": [lo, hi], "lift": null, ...}`` replaces bounds
(``null`` takes a parameter out of the search, keeping the base value) and
adds optional ones (:func:`load_param_bounds`).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import pickle
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gaitforge.errors import GaitforgeError
from gaitforge.optimize.problem import Bounds, parse_bound_pair
from gaitforge.plan.params import GaitParams
from gaitforge.robot.schema import Robot
from gaitforge.sim import balance
from gaitforge.sim.runner import Simulator
from gaitforge.stability.support import _rings, polygon_margin

__all__ = [
    "DEFAULT_WEIGHTS",
    "FALL_PENALTY",
    "PARAMETERS",
    "SIM_OBJECTIVES",
    "WORST_SCORE",
    "CandidateResult",
    "Rollout",
    "RolloutSettings",
    "SimObjective",
    "apply_vector",
    "default_sim_bounds",
    "load_param_bounds",
    "param_bounds_from_mapping",
    "vector_of",
]

SIM_OBJECTIVES = ("sim-speed", "sim-stability", "sim-energy", "sim-mix")
#: The score of a candidate that cannot be planned (below every simulated score).
WORST_SCORE = -1000.0
#: Penalties of a fall (see the module docstring), per score.
FALL_PENALTY = {"speed": 1.0, "stability": 0.1, "energy": 20.0}
COT_CAP = 20.0
DEFAULT_WEIGHTS = {"speed": 1.0, "stability": 10.0, "energy": 0.05}
IK_TOLERANCE = 1e-3  # m / rad: a larger IK error means the legs cannot reach the planned pose
CONTACT_FRACTION = 0.05  # of the weight: a sole carrying more counts as support (as the runner's steps)
GRAVITY = 9.81

#: Search parameters: name → what it is. ``fb_*`` gains are accepted by prefix.
PARAMETERS: dict[str, str] = {
    "step_length": "Ds, the hip's advance per step (m)",
    "period": "T, one gait cycle = two steps (s)",
    "lift": "swing ankle apex height (m)",
    "hip_height": "constant hip height (m)",
    "double_support": "fraction of the cycle with both feet down (sets the key times)",
    "d_xs_ratio": "d_xs / Ds: hip ahead of the rear ankle at touch-down, as a fraction of the step length",
    "d_xe_ratio": "d_xe / Ds: hip behind the new support ankle at lift-off, as a fraction of the step length",
    "d_ys": "lateral hip parameter (m)",
    "d_ym": "lateral hip parameter (m)",
    "d_ye": "lateral hip parameter (m)",
    "toe_off_pitch": "foot pitch at toe-off (rad)",
    "heel_strike_pitch": "foot pitch at heel strike (rad)",
    "step_width": "lateral distance between the ankles (m, 0: the hip width)",
}
#: Searched unless a bounds file says ``null``; the others only when a file gives their bounds.
DEFAULT_SEARCH = ("step_length", "period", "lift", "hip_height", "double_support",
                  "d_xs_ratio", "d_xe_ratio", "d_ys", "d_ym", "d_ye")
FEEDBACK_PREFIX = "fb_"


# ---------------------------------------------------------------------------------------
# Parameters ↔ vectors
# ---------------------------------------------------------------------------------------


def key_times_for(double_support: float) -> tuple[float, float, float, float]:
    """Key times (fractions of T) for a double-support ratio ds: t1 = ds/2, apex midway, t3 = 0.5, t4 = 0.5 + t1."""
    t1 = 0.5 * float(double_support)
    return (t1, 0.5 * (t1 + 0.5), 0.5, 0.5 + t1)


def _value_of(params: GaitParams, name: str) -> float:
    if name == "double_support":
        return 2.0 * params.key_times[0]
    if name == "d_xs_ratio":  # rounded: 0.6·Ds / Ds is 0.6000000000000001 in floats, off the bound
        return round(params.d_xs / params.step_length, 9)
    if name == "d_xe_ratio":
        return round(params.d_xe / params.step_length, 9)
    if name.startswith(FEEDBACK_PREFIX):
        return float(params.extra.get(name, 0.0))  # a gain not set is 0: open loop
    return float(getattr(params, name))


def vector_of(params: GaitParams, names: Sequence[str]) -> np.ndarray:
    """The search vector of ``params`` for the parameters ``names``."""
    return np.array([_value_of(params, n) for n in names], dtype=float)


def apply_vector(base: GaitParams, names: Sequence[str], x: Sequence[float]) -> GaitParams:
    """``base`` with the parameters ``names`` set from ``x`` (validated: GaitParamsError if invalid)."""
    values = dict(zip(names, (float(v) for v in np.asarray(x, dtype=float).reshape(-1))))
    changes: dict[str, Any] = {}
    step = values.get("step_length", base.step_length)
    for name, value in values.items():
        if name == "double_support":
            changes["key_times"] = key_times_for(value)
        elif name == "d_xs_ratio":
            changes["d_xs"] = value * step
        elif name == "d_xe_ratio":
            changes["d_xe"] = value * step
        elif not name.startswith(FEEDBACK_PREFIX):
            changes[name] = value
    # the base's sagittal hip parameters keep their fraction of the step length when only Ds moves
    if "step_length" in values:
        changes.setdefault("d_xs", base.d_xs / base.step_length * step)
        changes.setdefault("d_xe", base.d_xe / base.step_length * step)
    gains = {n: v for n, v in values.items() if n.startswith(FEEDBACK_PREFIX)}
    if gains:
        changes["extra"] = {**dict(base.extra), **gains}
    return base.replace(**changes)


# ---------------------------------------------------------------------------------------
# Bounds
# ---------------------------------------------------------------------------------------


def feedback_gain_names() -> tuple[str, ...]:
    """The ``fb_*`` gains the balance controller reads (:data:`gaitforge.sim.balance.GAIN_NAMES`)."""
    return tuple(balance.GAIN_NAMES)


def _feedback_bounds() -> dict[str, tuple[float, float]]:
    """Default ranges of the feedback gains: ankle kp 0–3 rad/rad, kd 0–0.3 rad/(rad/s); hip kp
    0–1.5, kd 0–0.15 (the span of the balance module's tuning grid, ×1.5 for the hip)."""
    out = {}
    for name in feedback_gain_names():
        ankle = "_ankle_" in name
        high = (3.0 if ankle else 1.5) if name.endswith("_kp") else (0.3 if ankle else 0.15)
        out[name] = (0.0, high)
    return out


def default_sim_bounds(robot: Robot, params: GaitParams, *,
                       include_optional: bool = False) -> dict[str, tuple[float, float]]:
    """The default search box for ``robot`` around its base gait ``params`` (name → (low, high)).

    With s = leg length / 0.25 m (the thesis Nao's), W_hip, W_foot the hip and
    sole widths, and h_max the hip height with straight legs:

    * step_length ∈ [0.3, 1.6]·Ds₀ of the base gait; period ∈ [0.25, 1.1]·T₀;
    * lift ∈ [0.008·s, 0.045·s]; hip_height ∈ [h_max − 0.07·s, h_max − 0.004·s];
    * double_support ∈ [0.04, 0.5];
    * d_xs_ratio ∈ [0.1, 0.6], d_xe_ratio ∈ [0.12, 0.35] (the thesis box 4.11 as fractions of Ds);
      d_ym ∈ [0, W_foot/2] (4.11); d_ys, d_ye ∈ [0, 0.75·W_hip], wider than (4.11)'s W_hip/2:
      these are distances of the hip from the ankle lines (3.18), so d = W_hip/2 puts the hip on
      the midline at heel strike (no sway) and d > W_hip/2 already over the next support foot,
      which fast gaits want (searches in the thesis box end on its d_ys = W_hip/2 wall);
    * optional (``include_optional``, or named in a bounds file): toe_off_pitch and
      heel_strike_pitch ∈ [0.005, 0.35] rad, step_width ∈ [0.5, 1.5]·W_hip;
    * feedback gains (optional): :func:`_feedback_bounds`.
    """
    geometry = robot.leg_geometry()
    s = geometry.leg_length / 0.25
    h_max = geometry.standing_hip_height
    w_hip, w_foot = geometry.hip_width, geometry.foot.width
    r = lambda v: round(float(v), 6)  # noqa: E731 - short, round figures in files and messages
    box = {
        "step_length": (r(0.3 * params.step_length), r(1.6 * params.step_length)),
        "period": (r(0.25 * params.period), r(1.1 * params.period)),
        "lift": (r(0.008 * s), r(0.045 * s)),
        "hip_height": (r(h_max - 0.07 * s), r(h_max - 0.004 * s)),
        "double_support": (0.04, 0.5),
        "d_xs_ratio": (0.1, 0.6),
        "d_xe_ratio": (0.12, 0.35),
        "d_ys": (0.0, r(0.75 * w_hip)),
        "d_ym": (0.0, r(w_foot / 2)),
        "d_ye": (0.0, r(0.75 * w_hip)),
    }
    if include_optional:
        box.update(optional_bounds(robot))
    return box


def optional_bounds(robot: Robot) -> dict[str, tuple[float, float]]:
    """Default bounds of the parameters searched only on request (foot pitch, step width, gains)."""
    w_hip = robot.leg_geometry().hip_width
    out = {
        "toe_off_pitch": (0.005, 0.35),
        "heel_strike_pitch": (0.005, 0.35),
        "step_width": (round(0.5 * w_hip, 6), round(1.5 * w_hip, 6)),
    }
    out.update(_feedback_bounds())
    return out


def _pair(value: Any, name: str, where: str) -> tuple[float, float]:
    return parse_bound_pair(value, name, where, "[low, high] or null")


def param_bounds_from_mapping(data: Any, robot: Robot, params: GaitParams, where: str = "param bounds") -> Bounds:
    """The search box: :func:`default_sim_bounds` with ``data``'s entries applied (one-line errors).

    ``data`` maps a parameter to ``[low, high]`` (replace or add) or ``null``
    (do not search it). Unknown names, low ≥ high, non-numbers are errors.
    """
    if not isinstance(data, Mapping):
        raise GaitforgeError(f"{where}: expected a JSON object like {{\"step_length\": [0.03, 0.1]}}, "
                             f"got {type(data).__name__}")
    box = default_sim_bounds(robot, params)
    optional = optional_bounds(robot)
    known = [*PARAMETERS, *sorted(k for k in optional if k not in PARAMETERS)]
    for name, value in data.items():
        if name not in PARAMETERS and name not in optional:
            raise GaitforgeError(f"{where}: unknown parameter {name!r} (known: {', '.join(known)})")
        if value is None:
            box.pop(name, None)
            continue
        lo, hi = _pair(value, name, where)
        if not lo < hi:
            raise GaitforgeError(f"{where}: bounds for {name}: low {lo!r} must be below high {hi!r}")
        if lo < 0:
            raise GaitforgeError(f"{where}: bounds for {name}: low {lo!r} must not be negative "
                                 f"(gait parameters and feedback gains are >= 0)")
        box[name] = (lo, hi)
    if not box:
        raise GaitforgeError(f"{where}: every parameter is set to null; nothing left to search")
    order = [n for n in PARAMETERS if n in box] + sorted(n for n in box if n not in PARAMETERS)
    return Bounds.from_pairs({n: box[n] for n in order})


def load_param_bounds(path: str | Path | None, robot: Robot, params: GaitParams) -> Bounds:
    """The search box from a JSON bounds file over the defaults (``None``: the defaults)."""
    if path is None:
        return param_bounds_from_mapping({}, robot, params)
    path = Path(path)
    where = f"--param-bounds {str(path)!r}"
    try:
        data = json.loads(path.read_text())
    except OSError as exc:
        raise GaitforgeError(f"cannot read {where}: {exc.strerror}") from None
    except json.JSONDecodeError as exc:
        raise GaitforgeError(f"{where} is not valid JSON: {exc.msg} at line {exc.lineno}") from None
    return param_bounds_from_mapping(data, robot, params, where)


# ---------------------------------------------------------------------------------------
# Roll-outs
# ---------------------------------------------------------------------------------------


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
            raise GaitforgeError(f"--horizon must be at least 1 s, got {self.horizon}")
        if isinstance(self.rollouts, bool) or not isinstance(self.rollouts, int) or self.rollouts < 1:
            raise GaitforgeError(f"--rollouts must be a positive integer, got {self.rollouts!r}")
        if not (math.isfinite(self.push) and self.push >= 0):
            raise GaitforgeError(f"--push must be a non-negative fraction of the weight, got {self.push}")
        if not (math.isfinite(self.push_duration) and self.push_duration > 0):
            raise GaitforgeError(f"push duration must be positive, got {self.push_duration}")
        if not 0.0 <= self.margin_quantile < 0.5:
            raise GaitforgeError(f"margin quantile must be in [0, 0.5), got {self.margin_quantile}")
        unknown = sorted(set(self.weights) - set(DEFAULT_WEIGHTS))
        if unknown:
            raise GaitforgeError(f"unknown weight {unknown[0]!r} (known: {', '.join(DEFAULT_WEIGHTS)})")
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


@dataclass(frozen=True)
class CandidateResult:
    """A candidate's score, its roll-outs, and why it was not simulated (``reason``), if so."""

    score: float
    components: dict[str, float]
    rollouts: tuple[Rollout, ...]
    reason: str | None = None
    max_joint_speed_ratio: float | None = None

    @property
    def plannable(self) -> bool:
        return self.reason is None

    @property
    def falls(self) -> int:
        return sum(r.fell for r in self.rollouts)

    def to_dict(self) -> dict[str, Any]:
        return {
            "score": self.score,
            "components": self.components,
            "plannable": self.plannable,
            "reason": self.reason,
            "falls": self.falls,
            "max_joint_speed_ratio": self.max_joint_speed_ratio,
            "rollouts": [dataclasses.asdict(r) for r in self.rollouts],
        }


class _Fell(Exception):
    def __init__(self, tick: int) -> None:
        super().__init__(tick)
        self.tick = tick


#: Simulators per process, keyed by robot and servo options (built once per worker).
_SIMULATORS: dict[str, Any] = {}


def simulator_for(key: str, robot: Robot, options: Mapping[str, Any]) -> Simulator:
    """The process's :class:`~gaitforge.sim.runner.Simulator` for ``key`` (robot and servo options), built once."""
    sim = _SIMULATORS.get(key)
    if sim is None:
        sim = _SIMULATORS[key] = Simulator(robot, **dict(options))
    return sim


def _support_margin(sim, cop: np.ndarray, loaded: np.ndarray, sole_pos: np.ndarray, sole_mat: np.ndarray) -> np.ndarray:
    """Per tick: the CoP's signed distance to the hull of the loaded soles' corners (floor projection)."""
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
    vertices, degenerate, empty = _rings(corners.reshape(n, 8, 2))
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
    margin = _support_margin(sim, result.cop, loaded, sole_pos, sole_mat)[any_load]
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


# ---------------------------------------------------------------------------------------
# The objective
# ---------------------------------------------------------------------------------------


class SimObjective:
    """``score(x, seed)`` of a candidate gait in physics, maximised; picklable for any backend.

    ``robot`` and ``base`` fix everything that is not searched; ``names`` are
    the searched parameters (the bounds' names) in the order of ``x``;
    ``objective`` one of :data:`SIM_OBJECTIVES`; ``sim_options`` go to the
    :class:`~gaitforge.sim.runner.Simulator` (``kp``, ``kv``, ``friction``…).
    """

    def __init__(self, robot: Robot, base: GaitParams, names: Sequence[str], objective: str = "sim-speed",
                 settings: RolloutSettings | None = None, sim_options: Mapping[str, Any] | None = None,
                 ik: str = "auto") -> None:
        if objective not in SIM_OBJECTIVES:
            raise GaitforgeError(f"unknown objective {objective!r} (choose from {', '.join(SIM_OBJECTIVES)})")
        self.robot = robot
        self.base = base
        self.names = tuple(names)
        self.objective = objective
        self.settings = settings or RolloutSettings()
        self.sim_options = dict(sim_options or {})
        self.ik = ik
        self.key = hashlib.sha1(pickle.dumps((robot, sorted(self.sim_options.items())))).hexdigest()

    # -- the backend's entry point ------------------------------------------------------
    def __call__(self, x: np.ndarray, seed: int) -> float:
        return self.evaluate(x, seed).score

    def params(self, x: Sequence[float]) -> GaitParams:
        """The candidate's gait parameters (GaitParamsError if they are invalid)."""
        return apply_vector(self.base, self.names, x)

    def evaluate(self, x: Sequence[float], seed: int | None, *, horizon: float | None = None,
                 rollouts: int | None = None) -> CandidateResult:
        """Plan, play and score one candidate. ``seed=None`` plays unpushed; ``horizon``/``rollouts`` override."""
        settings = self.settings
        if horizon is not None or rollouts is not None:
            settings = dataclasses.replace(settings, horizon=horizon or settings.horizon,
                                           rollouts=rollouts or settings.rollouts)
        try:
            params = self.params(x)
        except GaitforgeError as exc:
            return self._worst(f"invalid parameters: {exc}")
        return self.evaluate_params(params, seed, settings)

    def evaluate_params(self, params: GaitParams, seed: int | None,
                        settings: RolloutSettings | None = None) -> CandidateResult:
        """Play and score given gait parameters (the base with ``x`` applied, or any other)."""
        settings = settings or self.settings
        planned = self._plan(params)
        if isinstance(planned, str):
            return self._worst(planned)
        program, speed_ratio = planned
        sim = simulator_for(self.key, self.robot, self.sim_options)
        try:
            controller = engine_controller(sim, self.robot, params)
        except GaitforgeError as exc:
            return self._worst(f"invalid parameters: {exc}", speed_ratio)
        results = []
        for r in range(settings.rollouts):
            rng = None if seed is None else np.random.default_rng([int(seed) & 0xFFFFFFFFFFFF, r])
            try:
                results.append(rollout(sim, program, settings, rng, controller()))
            except (GaitforgeError, FloatingPointError, ValueError) as exc:  # pragma: no cover - a blown-up sim
                return self._worst(f"simulation failed: {exc}", speed_ratio)
        per = [r.scores(settings.horizon) for r in results]
        components = {k: float(np.mean([p[k] for p in per])) for k in ("speed", "stability", "energy")}
        w = settings.weights
        mix = sum(w[k] * components[k] for k in components)
        score = {"sim-speed": components["speed"], "sim-stability": components["stability"],
                 "sim-energy": components["energy"], "sim-mix": mix}[self.objective]
        if not math.isfinite(score):
            score = WORST_SCORE
        return CandidateResult(float(score), components, tuple(results), None, speed_ratio)

    def _worst(self, reason: str, speed_ratio: float | None = None) -> CandidateResult:
        comps = {"speed": WORST_SCORE, "stability": WORST_SCORE, "energy": WORST_SCORE}
        return CandidateResult(WORST_SCORE, comps, (), reason, speed_ratio)

    def _plan(self, params: GaitParams):
        """(the engine's standing program, peak joint speed / max_speed) or the reason it cannot be planned.

        The roll-outs walk the walk engine (the same that ``simulate`` and the agents run) straight at
        the gait's own speed; here it is first run open loop for a few gait cycles (start included) to
        check the legs reach every pose within the joints' ranges and speeds.
        """
        from gaitforge.engine import WalkCommand, WalkEngine  # noqa: PLC0415
        from gaitforge.engine.offline import run_open_loop  # noqa: PLC0415
        from gaitforge.sim.runner import constant_program  # noqa: PLC0415

        try:
            with np.errstate(all="raise"):
                engine = WalkEngine(self.robot, params)
                go = WalkCommand(2 * params.step_length / params.period, 0.0, 0.0)
                dt = self.robot.control_dt
                walk = run_open_loop(engine, lambda t: go, params.period * (params.start_time + 3.0), dt)
        except (GaitforgeError, FloatingPointError, ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:
            return f"cannot be planned: {exc}"
        report = engine.report
        if report.ik_failures or report.ik_pulled_in:
            return f"out of reach: {report.ik_pulled_in} foot targets beyond the legs, {report.ik_failures} IK failures"
        if report.ik_clipped_samples:
            return f"joint limits: {report.ik_clipped_samples} samples clipped to a joint range"
        rate = np.abs(np.diff(walk.angles, axis=0)) / dt
        limits = np.array([self.robot.joint(n).max_speed for n in walk.names])
        ratio = float((rate.max(axis=0) / limits).max()) if rate.size else 0.0
        if self.settings.speed_limits and ratio > 1.0:
            worst = walk.names[int(np.argmax(rate.max(axis=0) / limits))]
            return f"joint speed limit: {worst} at {ratio:.2f} x its max speed"
        return constant_program(walk.names, walk.angles[0]), ratio

    def __repr__(self) -> str:
        return f"SimObjective({self.objective} on {self.robot.name}, {len(self.names)} parameters)"


def engine_controller(sim, robot: Robot, params: GaitParams):
    """A factory of fresh :class:`~gaitforge.sim.engine_driver.EngineDriver` hooks: the walk engine of
    ``params`` (closed loop by its ``fb_*`` gains) straight at the gait's own speed. A bad ``fb_`` name
    is a :class:`GaitforgeError` here, before any roll-out."""
    from gaitforge.engine import WalkCommand, WalkEngine  # noqa: PLC0415
    from gaitforge.sim.engine_driver import EngineDriver  # noqa: PLC0415

    balance.gains_of(params)  # GaitParamsError for an unknown fb_ name
    go = WalkCommand(2 * params.step_length / params.period, 0.0, 0.0)
    return lambda: EngineDriver(sim, WalkEngine(robot, params), go)


def make_controller(sim, params: GaitParams):
    """A factory of fresh :class:`gaitforge.sim.balance.BalanceController` for the gains in
    ``params.extra`` (``fb_*``), or None when every gain is 0 (open loop)."""
    if not any(str(k).startswith(FEEDBACK_PREFIX) for k in params.extra):
        return None
    gains = balance.gains_of(params)  # GaitParamsError for an unknown fb_ name
    if not gains.active:
        return None
    return lambda: balance.BalanceController(sim, gains)
