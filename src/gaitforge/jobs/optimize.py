"""``gaitforge optimize``: optimise the five hip parameters of a gait (thesis §4.3–4.5, Table 4-1, Fig. 4-4).

    gaitforge optimize --robot nao-thesis --objective thesis-J --optimizer pso \\
        --budget 2000 --seed 0 --out DIR [plan options] [--params FILE] [--bounds FILE]
    gaitforge optimize --resume DIR [same options, or none]

The problem (variables, the closed box (4.11), the objectives) is
:mod:`gaitforge.optimize.hip_problem`; the optimisers are
:mod:`gaitforge.optimize`. The budget counts objective evaluations; a run has
``budget // popsize`` full generations. Files in ``DIR``:

* ``best_gait.json`` — the starting gait with the best hip parameters found:
  a gait file every command reads with ``--params``; ``gait.json`` — the
  starting gait ("before");
* ``convergence.csv`` (``generation, evaluations, best_score, mean_score``) and
  ``convergence.png``;
* ``table_4_1.md`` — before/after beside the thesis' Table 4-1 (also printed);
* ``zmp_before.png``, ``zmp_after.png`` — the ZMP pictures of Fig. 4-4;
* ``checkpoint.json`` — optimiser state and run configuration, rewritten
  atomically after every generation; ``--resume DIR`` continues from it and
  ends exactly as an uninterrupted run would;
* ``summary.json`` — ``before``, ``after`` (``params``, ``J``, ``min_margin``,
  ``mean_margin``, …), ``evaluations``, ``wall_s``, ``optimizer``,
  ``objective``, ``seed``, ``interrupted`` and more.

Ctrl-C stops after the generation being evaluated is dropped, writes every
file from the best found so far (``interrupted: true``) and exits with 130.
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
from gaitforge.jobs import optimize_server, optimize_sim
from gaitforge.jobs.explicit import resolve
from gaitforge.jobs.options import add_plan_options
from gaitforge.jobs.resume import checkpoint_of, robot_and_gait
from gaitforge.optimize import Bounds, Generation, Optimizer, make_optimizer, optimizer_names, restore_optimizer
from gaitforge.optimize.checkpoint import CHECKPOINT, drive_with_checkpoints, first_difference
from gaitforge.optimize.convergence import write_convergence_csv, write_convergence_png
from gaitforge.optimize.hip_problem import (
    OBJECTIVES,
    THESIS_AFTER,
    THESIS_BEFORE,
    THESIS_J,
    figures,
    hip_problem,
    load_bounds,
    thesis_bounds,
)
from gaitforge.optimize.sim_objectives import SIM_OBJECTIVES
from gaitforge.plan.params import HIP_PARAMETERS, GaitParams, save_gait
from gaitforge.results import prepare_out_dir, write_summary
from gaitforge.robot.schema import Robot

PICTURES = ("convergence.png", "zmp_before.png", "zmp_after.png")
DEFAULTS: dict[str, Any] = {
    "robot": "nao-thesis", "objective": "thesis-J", "optimizer": "pso", "budget": 2000, "seed": 0,
}
#: Settings a resumed run must share with its checkpoint, in the order they are compared.
CONFIG_KEYS = ("robot", "objective", "optimizer", "budget", "seed", "bounds", "params")


# ---------------------------------------------------------------------------------------
# Command line
# ---------------------------------------------------------------------------------------


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_plan_options(parser)
    # None = "not given", so --resume can take what the command line leaves out from the checkpoint
    parser.set_defaults(robot=None)
    parser.add_argument("--objective", choices=(*OBJECTIVES, *SIM_OBJECTIVES, *optimize_server.OBJECTIVES),
                        default=None,
                        help="thesis-J: J with the ZMP-outside and hand-over constraints as penalties (default); "
                        "min-margin: the smallest ZMP margin of the cycle; "
                        "sim-speed|sim-stability|sim-energy|sim-mix: measured in MuJoCo physics (issue 8); "
                        "server-speed: measured in a real rcssserver3d/rcssservermj (issue 12)")
    parser.add_argument("--optimizer", choices=optimizer_names(), default=None,
                        help="pso: the thesis' adaptive PSO (default); cma: CMA-ES; pyswarms: constriction PSO; "
                        "random: uniform random search")
    parser.add_argument("--budget", type=int, default=None, metavar="N",
                        help=f"objective evaluations (default {DEFAULTS['budget']}); whole generations only")
    parser.add_argument("--seed", type=int, default=None, metavar="S", help="random seed (default 0)")
    parser.add_argument("--bounds", metavar="FILE",
                        help='JSON {"d_xs": [low, high], ...} replacing bounds of the thesis box (4.11)')
    parser.add_argument("--out", metavar="DIR", help="output folder (with --resume: defaults to the resumed folder)")
    parser.add_argument("--resume", metavar="DIR", help="continue the run whose checkpoint.json is in DIR")
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG pictures")
    # the physics objectives (gaitforge.jobs.optimize_sim)
    optimize_sim.add_sim_arguments(parser)
    # the real-server objective (gaitforge.jobs.optimize_server)
    optimize_server.add_server_arguments(parser)


def run(args: argparse.Namespace) -> int:
    outcome = execute(args)
    return 130 if outcome["interrupted"] else 0


# ---------------------------------------------------------------------------------------
# Configuration and checkpoints
# ---------------------------------------------------------------------------------------


def run_config(robot_source: str, robot: Robot, objective: str, optimizer: str, budget: int, seed: int,
               bounds: Bounds, params: GaitParams) -> dict[str, Any]:
    """What defines a run (saved in the checkpoint, compared on resume)."""
    return {
        "robot": robot.name,
        "robot_source": robot_source,
        "objective": objective,
        "optimizer": optimizer,
        "budget": budget,
        "seed": seed,
        "bounds": bounds.to_dict(),
        "params": params.to_dict(),
    }


def compare_config(saved: Mapping[str, Any], given: Mapping[str, Any], folder: str) -> None:
    """Raise a one-line GaitforgeError naming the first setting where ``given`` differs from ``saved``."""
    for key in CONFIG_KEYS:
        if key == "bounds":
            a, b = Bounds.from_dict(saved[key]), Bounds.from_dict(given[key])
            if a != b:
                where = next((f"bounds of {n}: checkpoint [{lo1!r}, {hi1!r}], command line [{lo2!r}, {hi2!r}]"
                              for n, lo1, hi1, lo2, hi2 in zip(a.names, a.low.tolist(), a.high.tolist(),
                                                               b.low.tolist(), b.high.tolist())
                              if (lo1, hi1) != (lo2, hi2)), f"bounds: checkpoint {a}, command line {b}")
                raise GaitforgeError(f"--resume {folder!r}: this run differs from the checkpoint's ({where})")
            continue
        diff = first_difference(saved.get(key), given.get(key), key)
        if diff:
            raise GaitforgeError(f"--resume {folder!r}: this run differs from the checkpoint's ({diff})")


def _setup(args: argparse.Namespace) -> tuple[Robot, GaitParams, dict[str, Any], Optimizer, Path, float, bool]:
    """Robot, base parameters, config, optimiser (fresh or restored), out folder, earlier wall time, resumed?"""
    checkpoint = checkpoint_of(args, CONFIG_KEYS)
    saved = checkpoint["config"] if checkpoint else None

    def pick(name: str) -> Any:
        return resolve(args, name, saved, default=DEFAULTS[name])

    robot_source, robot, params = robot_and_gait(args, saved, DEFAULTS["robot"])
    objective, name, budget, seed = pick("objective"), pick("optimizer"), pick("budget"), pick("seed")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise GaitforgeError(f"--seed must be a non-negative integer, got {seed}")
    if args.bounds:
        bounds = load_bounds(args.bounds, thesis_bounds(robot, params))
    elif saved is not None:
        bounds = Bounds.from_dict(saved["bounds"])
    else:
        bounds = thesis_bounds(robot, params)
    config = run_config(robot_source, robot, objective, name, budget, seed, bounds, params)

    if checkpoint is not None:
        compare_config(saved, config, str(args.resume))
        try:
            optimizer = restore_optimizer(checkpoint["state"])
        except GaitforgeError:
            raise
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise GaitforgeError(f"--resume {str(args.resume)!r}: {CHECKPOINT} holds a damaged optimizer state "
                                 f"({type(exc).__name__}: {exc})") from None
        wall_before = float(checkpoint.get("wall_s") or 0.0)
    else:
        optimizer = make_optimizer(name, bounds, seed=seed, budget=budget)
        wall_before = 0.0
    out = prepare_out_dir(args.out or args.resume)
    return robot, params, config, optimizer, out, wall_before, checkpoint is not None


# ---------------------------------------------------------------------------------------
# The run
# ---------------------------------------------------------------------------------------


def execute(args: argparse.Namespace, *, on_generation: Callable[[Optimizer], None] | None = None,
            progress: bool = True) -> dict[str, Any]:
    """Set up, run (or resume) and write every file; returns the summary.

    ``on_generation(optimizer)`` runs after each generation's checkpoint is
    written (tests raise KeyboardInterrupt there to play Ctrl-C).
    """
    # sim-* objectives (or resuming one) run in physics, on a backend
    if optimize_server.wants_server(args):
        return optimize_server.execute(args, on_generation=on_generation, progress=progress)
    if optimize_sim.wants_sim(args):
        return optimize_sim.execute(args, on_generation=on_generation, progress=progress)
    robot, params, config, optimizer, out, wall_before, resumed = _setup(args)
    setup_start = time.perf_counter()
    problem = hip_problem(robot, params, config["objective"], bounds=optimizer.bounds)
    setup_s = time.perf_counter() - setup_start
    start_generation = optimizer.generation
    result, wall_s = drive_with_checkpoints(problem, optimizer, out, config, wall_before, on_generation, progress)
    summary = write_outputs(out, robot, params, problem, optimizer, config, wall_s=wall_s, setup_s=setup_s,
                            interrupted=result.interrupted, plots=not args.no_plots,
                            resumed_at=start_generation if resumed else None)
    print(summary_text(summary, out))
    return summary


def evaluations_to_within(history: Sequence[Generation], fraction: float = 0.01) -> int | None:
    """Evaluations after which the best-so-far first came within ``fraction`` of the run's gain.

    With b_1 the best score after the first finite generation and b_end the
    final best, it is the evaluation count of the first generation whose best
    so far is ≥ b_end − fraction·(b_end − b_1) (the best of the first
    generation when b_end = b_1). ``None`` if no score was ever finite.
    """
    finite = [g for g in history if math.isfinite(g.best_score)]
    if not finite:
        return None
    first, final = finite[0].best_score, finite[-1].best_score
    target = final - fraction * (final - first)
    for g in finite:
        if g.best_score >= target:
            return g.evaluations
    return finite[-1].evaluations  # pragma: no cover - the last row always qualifies


def _point(params: Sequence[float] | np.ndarray, figs: Mapping[str, float]) -> dict[str, Any]:
    return {"params": dict(zip(HIP_PARAMETERS, (float(v) for v in params))), **figs}


def write_outputs(out: Path, robot: Robot, params: GaitParams, problem, optimizer: Optimizer, config: Mapping[str, Any],
                  *, wall_s: float, setup_s: float, interrupted: bool, plots: bool,
                  resumed_at: int | None) -> dict[str, Any]:
    """Every output file from the optimiser's current best; returns the summary."""
    files = ["checkpoint.json", "gait.json", "convergence.csv", "table_4_1.md"]
    for stale in PICTURES:  # redrawn below unless --no-plots: never leave an earlier run's picture behind
        (out / stale).unlink(missing_ok=True)
    save_gait(out / "gait.json", robot, params)
    before_x = np.asarray(params.hip_vector, dtype=float)
    best_x = optimizer.best_x
    rows = [before_x, np.asarray(THESIS_BEFORE), np.asarray(THESIS_AFTER)] + ([best_x] if best_x is not None else [])
    figs = figures(problem, np.vstack(rows))
    before = _point(before_x, figs[0])
    before["inside_bounds"] = bool(optimizer.bounds.contains(before_x)[0])
    after = None
    notes: list[str] = []
    if not before["inside_bounds"]:
        notes.append("the starting hip parameters lie outside the bounds; the search does not visit them")
    if best_x is not None:
        after = _point(best_x, figs[3])
        after["objective_score"] = float(optimizer.best_score)
        save_gait(out / "best_gait.json", robot, params.with_hip(tuple(best_x)))
        files.append("best_gait.json")
    else:
        (out / "best_gait.json").unlink(missing_ok=True)
    write_convergence_csv(out / "convergence.csv", optimizer.history)
    thesis = {
        "before": {**_point(THESIS_BEFORE, figs[1]), "J_thesis": THESIS_J["before"]},
        "after": {**_point(THESIS_AFTER, figs[2]), "J_thesis": THESIS_J["after"]},
    }
    table = table_4_1(before, after, thesis, config)
    (out / "table_4_1.md").write_text(table + "\n")
    if plots:
        files += write_plots(out, robot, params, best_x, optimizer.history, config, notes)
    summary = write_summary(
        out, "optimize", robot.name, files,
        optimizer=config["optimizer"],
        objective=config["objective"],
        objective_definition=OBJECTIVE_DEFINITIONS[config["objective"]],
        seed=config["seed"],
        budget=config["budget"],
        evaluations=optimizer.evaluations,
        generations=optimizer.generation,
        popsize=optimizer.popsize,
        wall_s=wall_s,
        setup_s=setup_s,
        interrupted=interrupted,
        resumed_at_generation=resumed_at,
        best_score=optimizer.best_score if best_x is not None else None,
        evaluations_to_within_1pct=evaluations_to_within(optimizer.history),
        before=before,
        after=after,
        thesis_table_4_1=thesis,
        bounds={n: [float(lo), float(hi)] for n, lo, hi in zip(optimizer.bounds.names, optimizer.bounds.low,
                                                               optimizer.bounds.high)},
        margins="over the periodic gait cycle, like J (m, positive inside the support region)",
        notes=notes,
    )
    summary["table"] = table
    return summary


OBJECTIVE_DEFINITIONS = {
    "thesis-J": "score = J - 10 m * (outside_m + handover_m) - 1 m^2 * flight_samples over one periodic cycle "
    "(J of eqs. 4.2-4.6 with the constraints 4.4, 4.5 as penalties; = J where they hold), maximised",
    "min-margin": "the smallest signed ZMP margin over one periodic cycle (m, positive inside), maximised",
}


def _fmt(value: Any, scale: float = 1.0, digits: int = 4) -> str:
    if value is None or not isinstance(value, (int, float)) or not math.isfinite(value):
        return "—"
    return f"{value * scale:.{digits}f}"


def table_4_1(before: Mapping[str, Any], after: Mapping[str, Any] | None, thesis: Mapping[str, Any],
              config: Mapping[str, Any]) -> str:
    """Table 4-1 as Markdown: this run's before/after beside the thesis' values."""
    head = ("| | d_xs | d_xe | d_ys | d_ym | d_ye | J (m²) | min margin (mm) | mean margin (mm) "
            "| ZMP outside | score |\n"
            "|---|---|---|---|---|---|---|---|---|---|---|")

    def row(label: str, point: Mapping[str, Any] | None, j: str | None = None, judged: bool = True) -> str:
        if point is None:
            return f"| {label} | " + " | ".join(["—"] * 10) + " |"
        p = point["params"]
        cells = [_fmt(p[n], digits=4) for n in HIP_PARAMETERS]
        if judged:
            outside = point.get("outside_samples")
            cells += [j or _fmt(point["J"]), _fmt(point["min_margin"], 1e3, 1), _fmt(point["mean_margin"], 1e3, 1),
                      "—" if outside is None or not math.isfinite(outside) else f"{int(outside)} samples",
                      _fmt(point["score"])]
        else:
            cells += [j or "—", "—", "—", "—", "—"]
        return f"| {label} | " + " | ".join(cells) + " |"

    b_j, a_j = before.get("J"), (after or {}).get("J")
    change = ""
    if a_j is not None and b_j and math.isfinite(a_j) and math.isfinite(b_j):
        change = f" J {b_j:.4f} → {a_j:.4f} m² ({100 * (a_j - b_j) / b_j:+.1f} %)."
    lines = [
        f"Table 4-1: before/after, {config['optimizer']} on {config['objective']}, {config['robot']}, "
        f"budget {config['budget']}, seed {config['seed']}. Parameters in m; J, margins and score over one "
        f"periodic gait cycle (docs/stability.md).{change}",
        "",
        head,
        row("before (this run's start)", before),
        row(f"after ({config['optimizer']}, best found)", after),
        row("thesis before (Table 4-1)", thesis["before"], f"{THESIS_J['before']} (thesis units)", judged=False),
        row("thesis after (Table 4-1)", thesis["after"], f"{THESIS_J['after']} (thesis units)", judged=False),
        row("thesis before, judged here", thesis["before"]),
        row("thesis after, judged here", thesis["after"]),
    ]
    return "\n".join(lines)


def write_plots(out: Path, robot: Robot, params: GaitParams, best_x: np.ndarray | None,
                history: Sequence[Generation], config: Mapping[str, Any], notes: list[str]) -> list[str]:
    """convergence.png, zmp_before.png, zmp_after.png (Fig. 4-4); a walk that cannot be planned is noted."""
    from gaitforge.plan.walk import plan_walk  # noqa: PLC0415 - SciPy's splines only when drawing
    from gaitforge.stability.judge import judge_plan  # noqa: PLC0415 - shapely only when drawing
    from gaitforge.viz.zmp_plot import write_zmp_png  # noqa: PLC0415 - matplotlib only when drawing

    written = []
    if history:
        write_convergence_png(out / "convergence.png", history, config)
        written.append("convergence.png")
    walks = [("zmp_before.png", "before", params)]
    if best_x is not None:
        label = f"after ({config['optimizer']}, {config['objective']})"
        walks.append(("zmp_after.png", label, params.with_hip(tuple(best_x))))
    for name, label, gait in walks:
        try:
            judgement = judge_plan(plan_walk(robot, gait))
        except GaitforgeError as exc:
            notes.append(f"{name} not drawn: {exc}")
            continue
        hip = ", ".join(f"{v:.4f}" for v in gait.hip_vector)
        write_zmp_png(judgement, out / name, title=f"{robot.name} {label}: hip ({hip}) m, "
                      f"cycle J = {judgement.objective.J:.4f} m²")
        written.append(name)
    return written


def summary_text(summary: Mapping[str, Any], out: Path) -> str:
    state = "interrupted" if summary["interrupted"] else "done"
    lines = [
        summary["table"],
        "",
        f"{summary['optimizer']} on {summary['objective']} for {summary['robot']}: {state} after "
        f"{summary['evaluations']} of {summary['budget']} evaluations ({summary['generations']} generations) "
        f"in {summary['wall_s']:.3f} s → {out}",
    ]
    if summary.get("best_score") is not None:
        lines.append(f"  best score {summary['best_score']:.6g}; within 1 % of the run's gain after "
                     f"{summary['evaluations_to_within_1pct']} evaluations")
    for note in summary.get("notes") or []:
        lines.append(f"  note: {note}")
    if summary["interrupted"]:
        lines.append(f"  best so far written; continue with: gaitforge optimize --resume {out}")
    return "\n".join(lines)
