r"""Objectives measured in physics: play a candidate gait in MuJoCo and score the walk.

Each objective is a picklable per-candidate function ``score(x, seed) -> float``
(maximised) for the evaluation backends (:mod:`gaitforge.optimize.backends`):
``x`` is one point of the search box
(:func:`~gaitforge.optimize.param_bounds.load_param_bounds`), ``seed`` picks
the perturbations, so the same ``(x, seed)`` gives the same score in any
process on any backend.

A candidate
-----------
``x`` names gait parameters (:data:`~gaitforge.optimize.sim_space.PARAMETERS`)
that replace those of a base gait (the robot's defaults, a gait file, flags). The candidate walks the walk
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

The roll-outs and their scores are :mod:`gaitforge.optimize.rollout`, the
searched parameters and their default box :mod:`gaitforge.optimize.sim_space`,
bounds files :mod:`gaitforge.optimize.param_bounds`.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import pickle
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from gaitforge.errors import GaitforgeError, UnknownChoiceError
from gaitforge.optimize.rollout import Rollout, RolloutSettings, rollout
from gaitforge.optimize.sim_space import apply_vector
from gaitforge.optimize.simulator_cache import simulator_for
from gaitforge.plan.params import GaitParams
from gaitforge.robot.schema import Robot

__all__ = ["IK_TOLERANCE", "SIM_OBJECTIVES", "WORST_SCORE", "CandidateResult", "SimObjective", "engine_controller"]

SIM_OBJECTIVES = ("sim-speed", "sim-stability", "sim-energy", "sim-mix")
#: The score of a candidate that cannot be planned (below every simulated score).
WORST_SCORE = -1000.0
IK_TOLERANCE = 1e-3  # m / rad: a larger IK error means the legs cannot reach the planned pose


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
            raise UnknownChoiceError("objective", objective, SIM_OBJECTIVES)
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
        from gaitforge.sim.program import constant_program  # noqa: PLC0415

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
    ``params`` (closed loop by its feedback gains) straight at the gait's own speed."""
    from gaitforge.engine import WalkCommand, WalkEngine  # noqa: PLC0415
    from gaitforge.sim.engine_driver import EngineDriver  # noqa: PLC0415

    go = WalkCommand(2 * params.step_length / params.period, 0.0, 0.0)
    return lambda: EngineDriver(sim, WalkEngine(robot, params), go)


