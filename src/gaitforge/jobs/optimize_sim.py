"""``gaitforge optimize --objective sim-*``: optimise a gait in physics, on any evaluation backend.

    gaitforge optimize --robot nao --objective sim-speed --optimizer cma|pso \\
        --backend serial|process|ray [--address auto|ray://HOST:PORT] [--workers N] \\
        --budget N --seed S --out DIR [--param-bounds FILE] [--horizon S] [--rollouts N] \\
        [--push F] [--eval-duration S] [--weights speed=1,stability=10,energy=0.05] [plan options]
    gaitforge optimize --resume DIR [--backend ...]

The objectives, the searched parameters and their default bounds are
:mod:`gaitforge.optimize.sim_objectives`. Here the **budget counts
roll-outs**: each candidate is played ``--rollouts`` times (each with its own
push), so the optimiser gets ``budget // rollouts`` candidates, in whole
generations. Seeds follow the evaluation count, so a run gives the same
result on every backend and with any number of workers; the backend is not
part of the run's identity and may change on ``--resume``.

Files in ``DIR``:

* ``checkpoint.json`` — optimiser state and run configuration, rewritten
  atomically after every generation (a kill loses at most the generation
  being evaluated); ``--resume DIR`` continues from it and ends as an
  uninterrupted run would;
* ``gait.json`` — the starting gait ("before"); ``best_gait.json`` — the best
  candidate's gait, for ``gaitforge simulate --params``;
* ``convergence.csv`` / ``convergence.png`` — best and mean score per generation;
* ``summary.json`` — ``before`` and ``after`` (each: ``params``, the searched
  ``vector``, ``speed_mps``, ``falls``, ``steps``, ``distance_m``, ``energy_j``,
  ``cot`` over ``--eval-duration`` s of unpushed walking, the robot stood up
  after each fall as in the thesis' 300 s experiment, and the objective's
  ``objective_score`` over pushed roll-outs), ``evaluations`` (roll-outs of
  the search), ``candidates``, ``wall_s``, ``backend``, the bounds, the
  settings, ``interrupted``.
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from gaitforge.errors import GaitforgeError
from gaitforge.jobs.options import plan_inputs
from gaitforge.jobs.resume import gait_flags_given, load_checkpoint
from gaitforge.optimize import Bounds, Optimizer, Problem, make_optimizer, restore_optimizer
from gaitforge.optimize.backends import BACKENDS, Backend, BackendObjective, make_backend
from gaitforge.optimize.checkpoint import CHECKPOINT, drive_with_checkpoints, first_difference
from gaitforge.optimize.cma_es import default_popsize
from gaitforge.optimize.convergence import write_convergence_csv, write_convergence_png
from gaitforge.optimize.param_bounds import load_param_bounds
from gaitforge.optimize.rollout import DEFAULT_WEIGHTS, RolloutSettings
from gaitforge.optimize.sim_objectives import SIM_OBJECTIVES, SimObjective
from gaitforge.optimize.sim_space import vector_of
from gaitforge.optimize.simulator_cache import simulator_for
from gaitforge.plan.params import GaitParams, params_from_dict, save_gait
from gaitforge.results import prepare_out_dir, write_summary
from gaitforge.robot import load_robot
from gaitforge.robot.schema import Robot

#: Defaults of a physics run (the ZMP command's defaults are ``optimize.DEFAULTS``).
SIM_DEFAULTS: dict[str, Any] = {
    "robot": "nao-thesis",
    "optimizer": "cma",
    "budget": 3000,
    "seed": 0,
    "horizon": 10.0,
    "rollouts": 3,
    "push": 0.1,
    "eval_duration": 300.0,
    "backend": "process",
}
#: Settings a resumed run must share with its checkpoint (not the backend: every backend gives the same result).
SIM_CONFIG_KEYS = ("robot", "objective", "optimizer", "budget", "seed", "bounds", "params", "settings")
#: Swarm / random-search population (CMA-ES: cma's default 4 + 3 ln d, 10 for the 10 default parameters).
POPSIZE = 12
CMA_SIGMA0 = 0.2  # of the box width: CMA-ES starts at the base gait and looks around it


# ---------------------------------------------------------------------------------------
# Command line (called from gaitforge.jobs.optimize)
# ---------------------------------------------------------------------------------------


def add_sim_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of the physics objectives, in their own group."""
    group = parser.add_argument_group("physics objectives (--objective sim-speed|sim-stability|sim-energy|sim-mix)")
    group.add_argument("--backend", choices=BACKENDS, default=None,
                       help="where roll-outs run: serial, process (local processes, default) or ray")
    group.add_argument("--address", metavar="ADDR",
                       help="Ray cluster: auto or ray://HOST:PORT (default: start a local Ray)")
    group.add_argument("--workers", type=int, metavar="N",
                       help="worker processes / local Ray CPUs (default: all cores)")
    group.add_argument("--param-bounds", metavar="FILE",
                       help='JSON {"step_length": [low, high], "lift": null, ...} over the default search box')
    group.add_argument("--horizon", type=float, metavar="S",
                       help=f"seconds per roll-out (default {SIM_DEFAULTS['horizon']:g})")
    group.add_argument("--rollouts", type=int, metavar="N",
                       help=f"pushed roll-outs per candidate, averaged (default {SIM_DEFAULTS['rollouts']})")
    group.add_argument("--push", type=float, metavar="F",
                       help=f"push force as a fraction of the robot's weight, for 0.1 s "
                       f"(default {SIM_DEFAULTS['push']:g})")
    group.add_argument("--ignore-speed-limits", action="store_true", default=None,
                       help="simulate candidates whose planned joint speeds exceed the joints' max_speed "
                       "(the simulated servos have no speed limit; the real motors do)")
    group.add_argument("--weights", metavar="SPEC",
                       help="sim-mix weights, e.g. speed=1,stability=10,energy=0.05 (the defaults)")
    group.add_argument("--eval-duration", type=float, metavar="S",
                       help=f"seconds of the before/after walks (default {SIM_DEFAULTS['eval_duration']:g})")


def wants_sim(args: argparse.Namespace) -> bool:
    """Is this a physics run (by ``--objective``, or by the checkpoint being resumed)?"""
    objective = getattr(args, "objective", None)
    if objective is None and getattr(args, "resume", None):
        objective = load_checkpoint(args.resume, ())["config"].get("objective")
    sim = objective in SIM_OBJECTIVES
    if not sim:
        for flag in ("backend", "address", "workers", "param_bounds", "horizon", "rollouts", "push", "weights",
                     "eval_duration", "ignore_speed_limits"):
            if getattr(args, flag, None) is not None:
                raise GaitforgeError(f"--{flag.replace('_', '-')} is for the physics objectives "
                                     f"({', '.join(SIM_OBJECTIVES)})")
    elif getattr(args, "bounds", None):
        raise GaitforgeError("--bounds is the ZMP objectives' hip box; physics objectives take --param-bounds FILE")
    return sim


def parse_weights(spec: str | None) -> dict[str, float]:
    """``speed=1,stability=10`` → a dict (the defaults for what is not named); one-line errors."""
    weights = dict(DEFAULT_WEIGHTS)
    if not spec:
        return weights
    for part in spec.split(","):
        key, sep, value = part.partition("=")
        key = key.strip()
        if not sep or key not in DEFAULT_WEIGHTS:
            raise GaitforgeError(f"--weights {spec!r}: expected NAME=NUMBER with NAME in {', '.join(DEFAULT_WEIGHTS)}")
        try:
            number = float(value)
        except ValueError:
            raise GaitforgeError(f"--weights {spec!r}: {value.strip()!r} is not a number") from None
        if not math.isfinite(number):
            raise GaitforgeError(f"--weights {spec!r}: weights must be finite")
        weights[key] = number
    return weights


# ---------------------------------------------------------------------------------------
# Configuration
# ---------------------------------------------------------------------------------------


def _setup(args: argparse.Namespace):
    saved = checkpoint = None
    if args.resume:
        checkpoint = load_checkpoint(args.resume, (*SIM_CONFIG_KEYS, "robot_source"))
        saved = checkpoint["config"]
    elif not args.out:
        raise GaitforgeError("--out DIR is required (or --resume DIR)")

    def pick(name: str) -> Any:
        value = getattr(args, name, None)
        if value is not None:
            return value
        if saved is not None:
            if name in saved:
                return saved[name]
            if name in saved.get("settings", {}):
                return saved["settings"][name]
        return SIM_DEFAULTS[name]

    robot_source = args.robot if args.robot is not None else (saved["robot_source"] if saved else SIM_DEFAULTS["robot"])
    args.robot = robot_source
    if saved is not None and not gait_flags_given(args):
        robot = load_robot(robot_source)
        params = params_from_dict(saved["params"], where=f"{CHECKPOINT} params")
    else:
        robot, params = plan_inputs(args)
    objective = args.objective or saved["objective"]
    name, budget, seed = pick("optimizer"), pick("budget"), pick("seed")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise GaitforgeError(f"--seed must be a non-negative integer, got {seed}")
    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 1:
        raise GaitforgeError(f"--budget must be a positive number of roll-outs, got {budget}")
    weights = parse_weights(args.weights) if args.weights else (saved["settings"]["weights"] if saved else
                                                                parse_weights(None))
    if args.ignore_speed_limits:
        speed_limits = False
    else:
        speed_limits = bool(saved["settings"]["speed_limits"]) if saved else True
    settings = RolloutSettings(horizon=float(pick("horizon")), rollouts=int(pick("rollouts")), push=float(pick("push")),
                               weights=weights, speed_limits=speed_limits)
    eval_duration = float(pick("eval_duration"))
    if not (math.isfinite(eval_duration) and 0 < eval_duration <= 100_000):
        raise GaitforgeError(f"--eval-duration must be in (0, 100000] s, got {eval_duration}")
    if args.param_bounds or saved is None:
        bounds = load_param_bounds(args.param_bounds, robot, params)
    else:
        bounds = Bounds.from_dict(saved["bounds"])
    if name not in ("cma", "pso", "pyswarms", "random"):
        raise GaitforgeError(f"unknown optimizer {name!r}")
    candidates = budget // settings.rollouts
    config = {
        "robot": robot.name,
        "robot_source": robot_source,
        "objective": objective,
        "optimizer": name,
        "budget": budget,
        "seed": seed,
        "bounds": bounds.to_dict(),
        "params": params.to_dict(),
        "settings": settings.to_dict(),
        "eval_duration": eval_duration,
    }
    if checkpoint is not None:
        for key in SIM_CONFIG_KEYS:
            diff = first_difference(saved.get(key), config.get(key), key)
            if diff:
                raise GaitforgeError(f"--resume {str(args.resume)!r}: this run differs from the checkpoint's ({diff})")
        optimizer = restore_optimizer(checkpoint["state"])
        wall_before = float(checkpoint.get("wall_s") or 0.0)
    else:
        optimizer = _new_optimizer(name, bounds, params, seed, candidates, settings)
        wall_before = 0.0
    out = prepare_out_dir(args.out or args.resume)
    return robot, params, bounds, settings, config, optimizer, out, wall_before, checkpoint is not None


def _new_optimizer(name: str, bounds: Bounds, params: GaitParams, seed: int, candidates: int,
                   settings: RolloutSettings) -> Optimizer:
    options: dict[str, Any] = {}
    if name == "cma":
        if bounds.dim < 2:
            raise GaitforgeError("cma needs at least 2 searched parameters; use --optimizer pso or random")
        x0 = np.clip(vector_of(params, bounds.names), bounds.low, bounds.high)
        options = {"x0": x0.tolist(), "sigma0": CMA_SIGMA0}
        popsize = default_popsize(bounds.dim)
    elif name in ("pso", "pyswarms"):
        popsize = POPSIZE
        options = {"popsize": popsize}
    else:
        popsize = POPSIZE
        options = {"popsize": popsize}
    if candidates < popsize:
        raise GaitforgeError(
            f"--budget {candidates * settings.rollouts}: one generation of {name} needs {popsize} candidates x "
            f"{settings.rollouts} roll-outs = {popsize * settings.rollouts} roll-outs"
        )
    return make_optimizer(name, bounds, seed=seed, budget=candidates, **options)


# ---------------------------------------------------------------------------------------
# The run
# ---------------------------------------------------------------------------------------


def execute(args: argparse.Namespace, *, on_generation: Callable[[Optimizer], None] | None = None,
            progress: bool = True) -> dict[str, Any]:
    """Set up, run (or resume) on the chosen backend, evaluate before/after, write every file."""
    for flag in ("horizon", "push", "eval_duration"):
        value = getattr(args, flag, None)
        if value is not None and not math.isfinite(value):
            raise GaitforgeError(f"--{flag.replace('_', '-')} must be finite, got {value}")
    if args.address and (args.backend or "ray") != "ray":
        raise GaitforgeError("--address names a Ray cluster; use it with --backend ray")
    if args.workers is not None and args.workers < 1:
        raise GaitforgeError(f"--workers must be at least 1, got {args.workers}")
    robot, params, bounds, settings, config, optimizer, out, wall_before, resumed = _setup(args)
    backend_name = args.backend or ("ray" if args.address else SIM_DEFAULTS["backend"])
    backend = make_backend(backend_name, args.workers, args.address)  # an unreachable cluster fails here, at once
    try:
        score = SimObjective(robot, params, bounds.names, config["objective"], settings)
        objective = BackendObjective(score, backend, seed=config["seed"], evaluations=optimizer.evaluations)
        problem = Problem(objective, bounds, f"{config['objective']} on {robot.name}")
        start_generation = optimizer.generation
        result, wall_s = drive_with_checkpoints(problem, optimizer, out, config, wall_before, on_generation, progress)
        summary = write_outputs(out, robot, params, score, optimizer, config, backend, wall_s=wall_s,
                                interrupted=result.interrupted, plots=not args.no_plots,
                                resumed_at=start_generation if resumed else None)
    finally:
        backend.close()
    print(summary_text(summary, out))
    return summary


def evaluate_walk(score: SimObjective, params: GaitParams, duration: float, seed: int) -> dict[str, Any]:
    """Before/after figures: an unpushed walk of ``duration`` s (robot stood up after a fall), plus the objective."""
    point: dict[str, Any] = {"params": params.to_dict(),
                             "vector": dict(zip(score.names, vector_of(params, score.names).tolist()))}
    judged = score.evaluate_params(params, seed)
    point["objective_score"] = judged.score
    point["objective_components"] = judged.components
    point["objective_falls"] = judged.falls
    point["plannable"] = judged.plannable
    point["reason"] = judged.reason
    point["max_joint_speed_ratio"] = judged.max_joint_speed_ratio
    if not judged.plannable:
        return point
    from gaitforge.engine import WalkCommand, WalkEngine  # noqa: PLC0415
    from gaitforge.sim.engine_driver import drive  # noqa: PLC0415

    sim = simulator_for(score.key, score.robot, score.sim_options)
    # The walk engine, as in the roll-outs and in `gaitforge simulate`, which then reproduces these figures.
    go = WalkCommand(2 * params.step_length / params.period, 0.0, 0.0)
    result, _ = drive(sim, WalkEngine(score.robot, params), go, duration)
    weight_distance = float(sim.model.body_subtreemass[sim.root]) * 9.81 * result.distance_m
    point.update({
        "duration_s": result.time_s,
        "speed_mps": result.speed_mps,
        "falls": result.falls,
        "steps": result.steps,
        "steps_per_s": result.steps / result.time_s,
        "distance_m": result.distance_m,
        "path_m": result.path_m,
        "lateral_drift_m": result.lateral_drift_m,
        "heading_drift_rad": result.heading_drift_rad,
        "energy_j": result.energy_j,
        "cot": result.energy_j / weight_distance if weight_distance > 0 else None,
        "peak_torque_ratio": result.peak_torque_ratio,
        "torque_saturation_fraction": result.saturation_fraction(),
        "fall_times_s": [f.t for f in result.fall_log],
        "planned_speed_mps": 2 * params.step_length / params.period,
    })
    return point


def write_before_after(out: Path, robot: Robot, params: GaitParams, score: Any, optimizer: Optimizer,
                       config: Mapping[str, Any], plots: bool,
                       evaluate: Callable[[Any, GaitParams, float, int], dict[str, Any]]) -> tuple[list[str], dict, dict | None, float]:  # noqa: E501
    """The files every physics optimisation writes (MuJoCo or a server: ``evaluate`` walks a gait there):
    gait.json, best_gait.json, the convergence CSV/PNG, and the before/after walks of
    ``eval_duration`` s. Returns (files, before, after or None, seconds the walks took)."""
    files = ["checkpoint.json", "gait.json", "convergence.csv"]
    (out / "convergence.png").unlink(missing_ok=True)
    save_gait(out / "gait.json", robot, params)
    duration = float(config["eval_duration"])
    eval_seed = int(config["seed"]) * 1_000_003 - 1  # not a seed the search used
    eval_start = time.perf_counter()
    before = evaluate(score, params, duration, eval_seed)
    before["inside_bounds"] = bool(optimizer.bounds.contains(vector_of(params, optimizer.bounds.names))[0])
    after = None
    if optimizer.best_x is not None:
        best = score.params(optimizer.best_x)
        after = evaluate(score, best, duration, eval_seed)
        after["search_score"] = float(optimizer.best_score)
        save_gait(out / "best_gait.json", robot, best)
        files.append("best_gait.json")
    else:
        (out / "best_gait.json").unlink(missing_ok=True)
    eval_s = time.perf_counter() - eval_start
    write_convergence_csv(out / "convergence.csv", optimizer.history)
    if plots and optimizer.history:
        write_convergence_png(out / "convergence.png", optimizer.history, config)
        files.append("convergence.png")
    return files, before, after, eval_s


def write_outputs(out: Path, robot: Robot, params: GaitParams, score: SimObjective, optimizer: Optimizer,
                  config: Mapping[str, Any], backend: Backend, *, wall_s: float, interrupted: bool, plots: bool,
                  resumed_at: int | None) -> dict[str, Any]:
    files, before, after, eval_s = write_before_after(out, robot, params, score, optimizer, config, plots,
                                                      evaluate_walk)  # fmt: skip
    duration = float(config["eval_duration"])
    best_x = optimizer.best_x
    rollouts = int(config["settings"]["rollouts"])
    bounds = optimizer.bounds
    return write_summary(
        out, "optimize", robot.name, files,
        optimizer=config["optimizer"],
        objective=config["objective"],
        seed=config["seed"],
        budget=config["budget"],
        evaluations=optimizer.evaluations * rollouts,
        evaluations_unit="roll-outs",
        candidates=optimizer.evaluations,
        rollouts_per_candidate=rollouts,
        generations=optimizer.generation,
        popsize=optimizer.popsize,
        wall_s=wall_s,
        eval_wall_s=eval_s,
        backend={"name": backend.name, "workers": backend.workers},
        interrupted=interrupted,
        resumed_at_generation=resumed_at,
        best_score=optimizer.best_score if best_x is not None else None,
        before=before,
        after=after,
        bounds={n: [float(lo), float(hi)] for n, lo, hi in zip(bounds.names, bounds.low, bounds.high)},
        settings=dict(config["settings"]),
        eval_duration_s=duration,
        objective_definition="see gaitforge.optimize.sim_objectives (docs/physics_optimisation.md)",
    )


def _fmt(point: Mapping[str, Any] | None, key: str, digits: int = 3) -> str:
    value = (point or {}).get(key)
    if value is None or not isinstance(value, (int, float)) or not math.isfinite(value):
        return "—"
    return f"{value:.{digits}f}" if isinstance(value, float) else str(value)


def summary_text(summary: Mapping[str, Any], out: Path) -> str:
    before, after = summary["before"], summary.get("after")
    state = "interrupted" if summary["interrupted"] else "done"
    lines = [
        f"{summary['optimizer']} on {summary['objective']} for {summary['robot']}: {state} after "
        f"{summary['evaluations']} of {summary['budget']} roll-outs ({summary['candidates']} candidates, "
        f"{summary['generations']} generations) on {summary['backend']['name']} x{summary['backend']['workers']} "
        f"in {summary['wall_s']:.1f} s → {out}",
        f"  over {summary['eval_duration_s']:g} s:   speed (m/s)  falls  steps  CoT   objective",
    ]
    for label, point in (("before", before), ("after ", after)):
        lines.append(f"  {label}           {_fmt(point, 'speed_mps'):>8}  {_fmt(point, 'falls', 0):>5}  "
                     f"{_fmt(point, 'steps', 0):>5}  {_fmt(point, 'cot', 2):>4}  {_fmt(point, 'objective_score', 4)}")
    for point in (before, after):
        if point and point.get("reason"):
            lines.append(f"  note: {point['reason']}")
    if summary["interrupted"]:
        lines.append(f"  best so far written; continue with: gaitforge optimize --resume {out}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    outcome = execute(args)
    return 130 if outcome["interrupted"] else 0


__all__ = ["SIM_DEFAULTS", "add_sim_arguments", "evaluate_walk", "execute", "parse_weights", "run", "wants_sim"]
