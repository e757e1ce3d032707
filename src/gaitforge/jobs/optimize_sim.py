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
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from gaitforge.errors import GaitforgeError
from gaitforge.jobs.explicit import resolve
from gaitforge.jobs.resume import checkpoint_of, load_checkpoint, robot_and_gait
from gaitforge.jobs.rollout_runs import (
    check_backend_options,
    check_eval_duration,
    check_seed_and_budget,
    compare_to_checkpoint,
    confirm_top,
    new_optimizer,
    result_lines,
    summary_fields,
    write_before_after,
)
from gaitforge.optimize import Bounds, Optimizer, Problem, restore_optimizer
from gaitforge.optimize.backends import BACKENDS, Backend, BackendObjective, make_backend
from gaitforge.optimize.checkpoint import drive_with_checkpoints
from gaitforge.optimize.param_bounds import load_param_bounds
from gaitforge.optimize.rollout import DEFAULT_WEIGHTS, RolloutSettings
from gaitforge.optimize.sim_objectives import SIM_OBJECTIVES, SimObjective
from gaitforge.optimize.sim_space import vector_of
from gaitforge.optimize.simulator_cache import simulator_for
from gaitforge.plan.params import GaitParams
from gaitforge.results import prepare_out_dir, write_summary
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
    group.add_argument("--confirm-top", type=int, metavar="K",
                       help="walk the search's K best candidates for --eval-duration s each and call the one with "
                       "the fewest falls, then the fastest, best (default 0: the best score)")


def wants_sim(args: argparse.Namespace) -> bool:
    """Is this a physics run (by ``--objective``, or by the checkpoint being resumed)?"""
    objective = getattr(args, "objective", None)
    if objective is None and getattr(args, "resume", None):
        objective = load_checkpoint(args.resume, ())["config"].get("objective")
    sim = objective in SIM_OBJECTIVES
    if not sim:
        for flag in ("backend", "address", "workers", "param_bounds", "horizon", "rollouts", "push", "weights",
                     "eval_duration", "ignore_speed_limits", "confirm_top"):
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
    checkpoint = checkpoint_of(args, SIM_CONFIG_KEYS)
    saved = checkpoint["config"] if checkpoint else None

    def pick(name: str) -> Any:
        return resolve(args, name, saved, (saved or {}).get("settings"), default=SIM_DEFAULTS[name])

    robot_source, robot, params = robot_and_gait(args, saved, SIM_DEFAULTS["robot"])
    objective = args.objective or saved["objective"]
    name, budget, seed = pick("optimizer"), pick("budget"), pick("seed")
    check_seed_and_budget(seed, budget)
    weights = parse_weights(args.weights) if args.weights else (saved["settings"]["weights"] if saved else
                                                                parse_weights(None))
    if args.ignore_speed_limits:
        speed_limits = False
    else:
        speed_limits = bool(saved["settings"]["speed_limits"]) if saved else True
    settings = RolloutSettings(horizon=float(pick("horizon")), rollouts=int(pick("rollouts")), push=float(pick("push")),
                               weights=weights, speed_limits=speed_limits)
    eval_duration = check_eval_duration(float(pick("eval_duration")))
    if args.param_bounds or saved is None:
        bounds = load_param_bounds(args.param_bounds, robot, params)
    else:
        bounds = Bounds.from_dict(saved["bounds"])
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
        "confirm_top": confirm_top(args, saved),
    }
    if checkpoint is not None:
        compare_to_checkpoint(saved, config, SIM_CONFIG_KEYS, str(args.resume))
        optimizer = restore_optimizer(checkpoint["state"])
        wall_before = float(checkpoint.get("wall_s") or 0.0)
    else:
        optimizer = new_optimizer(name, bounds, params, seed, budget // settings.rollouts, settings.rollouts)
        wall_before = 0.0
    out = prepare_out_dir(args.out or args.resume)
    return robot, params, bounds, settings, config, optimizer, out, wall_before, checkpoint is not None


# ---------------------------------------------------------------------------------------
# The run
# ---------------------------------------------------------------------------------------


def execute(args: argparse.Namespace, *, on_generation: Callable[[Optimizer], None] | None = None,
            progress: bool = True) -> dict[str, Any]:
    """Set up, run (or resume) on the chosen backend, evaluate before/after, write every file."""
    check_backend_options(args, ("horizon", "push", "eval_duration"))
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


def write_outputs(out: Path, robot: Robot, params: GaitParams, score: SimObjective, optimizer: Optimizer,
                  config: Mapping[str, Any], backend: Backend, *, wall_s: float, interrupted: bool, plots: bool,
                  resumed_at: int | None) -> dict[str, Any]:
    """Every file of the run (:func:`~gaitforge.jobs.rollout_runs.write_before_after`) and its summary."""
    files, before, after, eval_s = write_before_after(out, robot, params, score, optimizer, config, plots,
                                                      evaluate_walk)  # fmt: skip
    fields = summary_fields(optimizer, config, backend, wall_s=wall_s, eval_s=eval_s, interrupted=interrupted,
                            resumed_at=resumed_at, before=before, after=after)
    return write_summary(out, "optimize", robot.name, files, **fields,
                         objective_definition="see gaitforge.optimize.sim_objectives (docs/physics_optimisation.md)")


#: The before/after columns of the printed summary: key, width, decimals.
COLUMNS = (("speed_mps", 8, 3), ("falls", 5, 0), ("steps", 5, 0), ("cot", 4, 2), ("objective_score", 0, 4))


def summary_text(summary: Mapping[str, Any], out: Path) -> str:
    """What the command prints: the run, then speed, falls, steps, CoT and score before and after."""
    state = "interrupted" if summary["interrupted"] else "done"
    lines = [
        f"{summary['optimizer']} on {summary['objective']} for {summary['robot']}: {state} after "
        f"{summary['evaluations']} of {summary['budget']} roll-outs ({summary['candidates']} candidates, "
        f"{summary['generations']} generations) on {summary['backend']['name']} x{summary['backend']['workers']} "
        f"in {summary['wall_s']:.1f} s → {out}",
        f"  over {summary['eval_duration_s']:g} s:   speed (m/s)  falls  steps  CoT   objective",
    ]
    return "\n".join(lines + result_lines(summary, COLUMNS, out))


def run(args: argparse.Namespace) -> int:
    outcome = execute(args)
    return 130 if outcome["interrupted"] else 0


__all__ = ["SIM_DEFAULTS", "add_sim_arguments", "evaluate_walk", "execute", "parse_weights", "run", "wants_sim"]
