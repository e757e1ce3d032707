"""What the roll-out optimisations share: ``--objective sim-*`` (MuJoCo) and ``server-speed`` (a RoboCup 3D server).

In both the **budget counts roll-outs** (each candidate is played
``--rollouts`` times, so the optimiser gets ``budget // rollouts``
candidates, in whole generations), candidates are scored on an evaluation
backend, a run is resumable from its checkpoint, and the best gait is walked
for ``--eval-duration`` s beside the start ("before" and "after"). Here: the
checks of those options, the optimiser of a run, the files every such run
writes and the fields and lines of its summary.
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from gaitforge.errors import GaitforgeError
from gaitforge.optimize import Bounds, Optimizer, make_optimizer
from gaitforge.optimize.backends import Backend
from gaitforge.optimize.checkpoint import first_difference
from gaitforge.optimize.cma_es import default_popsize
from gaitforge.optimize.convergence import write_convergence_csv, write_convergence_png
from gaitforge.optimize.sim_space import vector_of
from gaitforge.plan.params import GaitParams, save_gait
from gaitforge.robot.schema import Robot

__all__ = ["CMA_SIGMA0", "POPSIZE", "check_backend_options", "check_eval_duration", "check_seed_and_budget",
           "compare_to_checkpoint", "confirm_top", "confirmed_best", "new_optimizer", "result_lines", "summary_fields",
           "write_before_after"]

#: Swarm / random-search population (CMA-ES: cma's default 4 + 3 ln d, 10 for the 10 default parameters).
POPSIZE = 12
CMA_SIGMA0 = 0.2  # of the box width: CMA-ES starts at the base gait and looks around it
OPTIMIZERS = ("cma", "pso", "pyswarms", "random")


def check_backend_options(args: argparse.Namespace, finite: Sequence[str]) -> None:
    """One-line errors for a non-finite option of ``finite``, ``--address`` without Ray, ``--workers`` below 1."""
    for flag in finite:
        value = getattr(args, flag, None)
        if value is not None and not math.isfinite(value):
            raise GaitforgeError(f"--{flag.replace('_', '-')} must be finite, got {value}")
    if args.address and (args.backend or "ray") != "ray":
        raise GaitforgeError("--address names a Ray cluster; use it with --backend ray")
    if args.workers is not None and args.workers < 1:
        raise GaitforgeError(f"--workers must be at least 1, got {args.workers}")


def check_seed_and_budget(seed: Any, budget: Any) -> None:
    """``--seed`` a whole number ≥ 0, ``--budget`` a whole number of roll-outs ≥ 1."""
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise GaitforgeError(f"--seed must be a non-negative integer, got {seed}")
    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 1:
        raise GaitforgeError(f"--budget must be a positive number of roll-outs, got {budget}")


def check_eval_duration(seconds: float) -> float:
    """``--eval-duration`` in (0, 100000] s."""
    if not (math.isfinite(seconds) and 0 < seconds <= 100_000):
        raise GaitforgeError(f"--eval-duration must be in (0, 100000] s, got {seconds}")
    return seconds


def confirm_top(args: argparse.Namespace, saved: Mapping[str, Any] | None) -> int:
    """``--confirm-top K`` (0 … :data:`~gaitforge.optimize.base.ELITE`), else the resumed run's, else 0."""
    from gaitforge.optimize.base import ELITE  # noqa: PLC0415

    value = getattr(args, "confirm_top", None)
    if value is None:
        return int((saved or {}).get("confirm_top") or 0)
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= ELITE:
        raise GaitforgeError(f"--confirm-top must be a whole number from 0 to {ELITE}, got {value}")
    return value


def compare_to_checkpoint(saved: Mapping[str, Any], config: Mapping[str, Any], keys: Sequence[str],
                          folder: str) -> None:
    """A one-line error naming the first of ``keys`` where this run's ``config`` differs from the checkpoint's."""
    for key in keys:
        diff = first_difference(saved.get(key), config.get(key), key)
        if diff:
            raise GaitforgeError(f"--resume {folder!r}: this run differs from the checkpoint's ({diff})")


def new_optimizer(name: str, bounds: Bounds, params: GaitParams, seed: int, candidates: int,
                  rollouts: int) -> Optimizer:
    """The optimiser of a fresh run: CMA-ES from the base gait (σ0 = :data:`CMA_SIGMA0` of the box), the
    swarms and random search with :data:`POPSIZE`; ``candidates`` must pay for one whole generation."""
    if name not in OPTIMIZERS:
        raise GaitforgeError(f"unknown optimizer {name!r}")
    options: dict[str, Any]
    if name == "cma":
        if bounds.dim < 2:
            raise GaitforgeError("cma needs at least 2 searched parameters; use --optimizer pso or random")
        x0 = np.clip(vector_of(params, bounds.names), bounds.low, bounds.high)
        options = {"x0": x0.tolist(), "sigma0": CMA_SIGMA0}
        popsize = default_popsize(bounds.dim)
    else:
        popsize, options = POPSIZE, {"popsize": POPSIZE}
    if candidates < popsize:
        raise GaitforgeError(f"--budget {candidates * rollouts}: one generation of {name} needs {popsize} "
                             f"candidates x {rollouts} roll-outs = {popsize * rollouts} roll-outs")
    return make_optimizer(name, bounds, seed=seed, budget=candidates, **options)


def write_before_after(out: Path, robot: Robot, params: GaitParams, score: Any, optimizer: Optimizer,
                       config: Mapping[str, Any], plots: bool,
                       evaluate: Callable[[Any, GaitParams, float, int], dict[str, Any]]) -> tuple[list[str], dict, dict | None, float]:  # noqa: E501
    """The files every roll-out optimisation writes (MuJoCo or a server: ``evaluate`` walks a gait there):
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
        top = int(config.get("confirm_top") or 0)
        best, after = confirmed_best(score, optimizer, evaluate, duration, eval_seed, top)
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


def confirmed_best(score: Any, optimizer: Optimizer, evaluate: Callable[[Any, GaitParams, float, int], dict[str, Any]],
                   duration: float, seed: int, top: int) -> tuple[GaitParams, dict[str, Any]]:
    """The gait to call best, and its walk of ``duration`` s (the summary's ``after``).

    ``top`` = 0: the search's best. Otherwise each of the search's ``top`` best distinct candidates
    (:attr:`~gaitforge.optimize.base.Optimizer.elite`) is walked for ``duration`` s and the one with the
    fewest falls, then the highest speed, is best (a search's best score over short roll-outs is often a
    lucky one: docs/rcss.md); ``after["confirmed"]`` lists every walk, ``after["confirmed_rank"]`` the chosen
    one's rank in the search (0: its best).
    """
    if top <= 0:
        best = score.params(optimizer.best_x)
        after = evaluate(score, best, duration, seed)
        after["search_score"] = float(optimizer.best_score)
        return best, after
    walks = []
    for rank, (search_score, x) in enumerate(optimizer.elite[:top]):
        params = score.params(x)
        walk = evaluate(score, params, duration, seed)
        walk["search_score"] = float(search_score)
        walks.append((rank, params, walk))
    walked = [w for w in walks if w[2].get("falls") is not None and w[2].get("speed_mps") is not None]
    # a server run under given commands ranks by its first command's score (command_score), else by speed
    rank, best, after = min(walked or walks, key=lambda w: (w[2].get("falls") or 0,
                                                            -(w[2].get("command_score", w[2].get("speed_mps")) or 0.0),
                                                            w[0]))  # fmt: skip
    after = dict(after)
    after["confirmed_rank"] = rank
    after["confirmed"] = [{"rank": r, "search_score": w["search_score"], "falls": w.get("falls"),
                           "speed_mps": w.get("speed_mps"), "command_score": w.get("command_score"),
                           "steps": w.get("steps"), "vector": w.get("vector")} for r, _, w in walks]  # fmt: skip
    return best, after


def summary_fields(optimizer: Optimizer, config: Mapping[str, Any], backend: Backend, *, wall_s: float,
                   eval_s: float, interrupted: bool, resumed_at: int | None, before: dict[str, Any],
                   after: dict[str, Any] | None,
                   extra: Mapping[str, Mapping[str, Any]] | None = None) -> dict[str, Any]:
    """The ``summary.json`` fields of a roll-out run, in their order; ``extra`` maps a field to the fields
    placed right after it (a server run's ``server`` after ``objective``…)."""
    rollouts = int(config["settings"]["rollouts"])
    bounds = optimizer.bounds
    fields = {
        "optimizer": config["optimizer"],
        "objective": config["objective"],
        "seed": config["seed"],
        "budget": config["budget"],
        "evaluations": optimizer.evaluations * rollouts,
        "evaluations_unit": "roll-outs",
        "candidates": optimizer.evaluations,
        "rollouts_per_candidate": rollouts,
        "generations": optimizer.generation,
        "popsize": optimizer.popsize,
        "wall_s": wall_s,
        "eval_wall_s": eval_s,
        "backend": {"name": backend.name, "workers": backend.workers},
        "interrupted": interrupted,
        "resumed_at_generation": resumed_at,
        "best_score": optimizer.best_score if optimizer.best_x is not None else None,
        "before": before,
        "after": after,
        "bounds": {n: [float(lo), float(hi)] for n, lo, hi in zip(bounds.names, bounds.low, bounds.high)},
        "settings": dict(config["settings"]),
        "eval_duration_s": float(config["eval_duration"]),
    }
    ordered: dict[str, Any] = {}
    for key, value in fields.items():
        ordered[key] = value
        ordered.update((extra or {}).get(key, {}))
    return ordered


def cell(point: Mapping[str, Any] | None, key: str, digits: int = 3) -> str:
    """A table cell of a before/after point: the number (``digits`` decimals for a float), or "—"."""
    value = (point or {}).get(key)
    if value is None or isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        return "—"
    return f"{value:.{digits}f}" if isinstance(value, float) else str(value)


def result_lines(summary: Mapping[str, Any], columns: Sequence[tuple[str, int, int]], out: Path) -> list[str]:
    """The before/after rows (``columns``: key, width, digits) and the notes and resume hint of a summary."""
    before, after = summary["before"], summary.get("after")
    lines = []
    for label, point in (("before", before), ("after ", after)):
        cells = [f"{cell(point, key, digits):>{width}}" for key, width, digits in columns]
        lines.append(f"  {label}           " + "  ".join(cells))
    for point in (before, after):
        if point and point.get("reason"):
            lines.append(f"  note: {point['reason']}")
    for row in (after or {}).get("confirmed") or ():
        chosen = "  <- best_gait.json" if row["rank"] == after.get("confirmed_rank") else ""
        lines.append(f"  confirm #{row['rank'] + 1} (search {cell(row, 'search_score', 4)}): "
                     f"{cell(row, 'speed_mps', 3)} m/s, {cell(row, 'falls', 0)} falls{chosen}")
    if summary["interrupted"]:
        lines.append(f"  best so far written; continue with: gaitforge optimize --resume {out}")
    return lines
