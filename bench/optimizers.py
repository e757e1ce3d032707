"""Which optimiser finds the best hip parameters? Every optimiser on both objectives, equal budget, 10 seeds.

The problem is ``gaitforge optimize``'s (:mod:`gaitforge.optimize.hip_problem`):
the five hip parameters of ``nao-thesis``'s default gait (the thesis' Table 3-1
gait) in the closed box (4.11), one periodic gait cycle judged by the
vectorised ``CycleEvaluator``. Objectives: ``thesis-J`` (J with the ZMP-outside
and hand-over constraints as penalties, m²) and ``min-margin`` (the cycle's
smallest ZMP margin, m). Optimisers: ``pso`` (the thesis' adaptive PSO,
40 × 50), ``cma`` (CMA-ES, λ = 8), ``pyswarms`` (constriction global-best PSO,
40 particles), ``random`` (uniform), plus ``pso-literal`` (the thesis PSO
without the velocity clamp, eq. 4.9 as printed). Each gets the same budget
(2000 evaluations) and seeds 0…9.

Reported per objective and optimiser (over the seeds):

* best score: median and IQR (25th–75th percentile, linear interpolation);
* evals to 99 %: the evaluations after which the best-so-far first reached
  b_end − 0.01·(b_end − b_1), b_1 the best after the first generation, b_end
  the run's final best (median and IQR): how fast a run gets to 99 % of its own
  gain, not of the global optimum;
* J (m²) and min margin (mm) of the best point (medians), and in how many runs the
  best point keeps the ZMP inside the support region over the whole cycle;
* wall: median seconds per run (driver + objective; the evaluator's one-off
  set-up is timed separately).

Then the performance goal: the thesis PSO, 2000 evaluations of thesis-J,
≤ 1 s wall (best and median of repeats), and a Mann–Whitney U test of pso
against each other optimiser on the best scores.

    PYTHONPATH=src python bench/optimizers.py [--seeds 10] [--budget 2000] [--repeats 5]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import math
import os
import statistics
import tempfile
import time

import numpy as np
from scipy.stats import mannwhitneyu

from gaitforge.cli import build_parser
from gaitforge.jobs.optimize import evaluations_to_within, execute
from gaitforge.optimize import make_optimizer, run
from gaitforge.optimize.hip_problem import hip_problem
from gaitforge.plan.params import default_params
from gaitforge.robot import load_robot

OPTIMIZERS: dict[str, tuple[str, dict]] = {
    "pso": ("pso", {}),
    "cma": ("cma", {}),
    "pyswarms": ("pyswarms", {}),
    "random": ("random", {}),
    "pso-literal": ("pso", {"v_max_frac": None}),
}
OBJECTIVES = ("thesis-J", "min-margin")


def quartiles(values: list[float]) -> tuple[float, float, float]:
    q25, q50, q75 = np.percentile(np.asarray(values, dtype=float), [25, 50, 75])
    return float(q25), float(q50), float(q75)


def one_run(problem, name: str, options: dict, seed: int, budget: int) -> dict:
    opt = make_optimizer(name, problem.bounds, seed=seed, budget=budget, **options)
    res = run(problem, opt, progress=False)
    figs = problem.objective.evaluate(res.best_x[None])
    return {
        "best": res.best_score,
        "evals": res.evaluations,
        "to99": evaluations_to_within(res.history, 0.01),
        "wall": res.wall_s,
        "x": res.best_x,
        "J": float(figs.J[0]),
        "min_margin": float(figs.min_margin[0]),
    }


def fmt_score(objective: str, v: float) -> str:
    return f"{v * 1e3:.2f} mm" if objective == "min-margin" else f"{v:.4f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--budget", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=5, help="repeats of the timed thesis PSO run")
    ap.add_argument("--robot", default="nao-thesis")
    args = ap.parse_args()

    robot = load_robot(args.robot)
    params = default_params(robot)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"# Optimisers on the hip problem: {robot.name}, budget {args.budget} evaluations, seeds 0..{args.seeds - 1} "
          f"({os.cpu_count()} CPUs, load average {load:.1f})\n")
    results: dict[tuple[str, str], list[dict]] = {}
    setup: dict[str, float] = {}
    t_all = time.perf_counter()
    for objective in OBJECTIVES:
        t0 = time.perf_counter()
        problem = hip_problem(robot, params, objective)
        setup[objective] = time.perf_counter() - t0
        for label, (name, options) in OPTIMIZERS.items():
            results[objective, label] = [one_run(problem, name, options, s, args.budget) for s in range(args.seeds)]

    print("| objective | optimizer | best score: median | IQR | worst | evals to 99 %: median | IQR "
          "| evals used | J of best (m²) | min margin of best (mm) | ZMP inside | wall/run (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for (objective, label), rows in results.items():
        b25, b50, b75 = quartiles([r["best"] for r in rows])
        e25, e50, e75 = quartiles([r["to99"] for r in rows])
        used = sorted({r["evals"] for r in rows})
        used_txt = str(used[0]) if len(used) == 1 else f"{min(used)}–{max(used)}"
        inside = sum(r["min_margin"] >= 0 for r in rows)
        print(f"| {objective} | {label} | {fmt_score(objective, b50)} | {fmt_score(objective, b25)} – "
              f"{fmt_score(objective, b75)} | {fmt_score(objective, min(r['best'] for r in rows))} | {e50:.0f} | "
              f"{e25:.0f} – {e75:.0f} | {used_txt} | {statistics.median(r['J'] for r in rows):.4f} | "
              f"{statistics.median(r['min_margin'] for r in rows) * 1e3:.2f} | {inside}/{len(rows)} | "
              f"{statistics.median(r['wall'] for r in rows):.3f} |")
    print("\nevals to 99 %: evaluations after which the best so far first reached b_end - 0.01*(b_end - b_1) "
          "(b_1: best after the first generation, b_end: the run's final best). IQR: 25th-75th percentile. "
          "Evaluator set-up (once per objective): "
          + ", ".join(f"{k} {v * 1e3:.0f} ms" for k, v in setup.items()) + ".")

    print("\nMann-Whitney U (two-sided) of pso's best scores against each other optimiser's:")
    for objective in OBJECTIVES:
        pso = [r["best"] for r in results[objective, "pso"]]
        parts = []
        for label in OPTIMIZERS:
            if label == "pso":
                continue
            other = [r["best"] for r in results[objective, label]]
            p = mannwhitneyu(pso, other, alternative="two-sided").pvalue
            better = "pso higher" if statistics.median(pso) > statistics.median(other) else f"{label} higher"
            parts.append(f"{label} p = {p:.3g} ({better})")
        print(f"  {objective}: " + "; ".join(parts))

    print("\nBest point per optimiser (seed with the median best score, hip parameters in m):")
    for (objective, label), rows in results.items():
        order = sorted(rows, key=lambda r: r["best"])
        r = order[len(order) // 2]
        print(f"  {objective:10s} {label:11s} ({', '.join(f'{v:.4f}' for v in r['x'])}) "
              f"score {fmt_score(objective, r['best'])}, J {r['J']:.4f} m², min margin {r['min_margin'] * 1e3:.2f} mm")
    print(f"\nwhole comparison: {time.perf_counter() - t_all:.1f} s")

    # -- the performance goal -------------------------------------------------------------
    walls, totals = [], []
    for rep in range(args.repeats):
        t0 = time.perf_counter()
        problem = hip_problem(robot, params, "thesis-J")
        opt = make_optimizer("pso", problem.bounds, seed=rep, budget=args.budget)
        res = run(problem, opt, progress=False)
        totals.append(time.perf_counter() - t0)
        walls.append(res.wall_s)
    print(f"\nthesis PSO, {res.evaluations} evaluations ({opt.popsize} particles x {opt.generation} generations) of "
          f"thesis-J for {robot.name}: run {min(walls):.3f} s best, {statistics.median(walls):.3f} s median "
          f"of {args.repeats}; with the evaluator's set-up {min(totals):.3f} s best, {statistics.median(totals):.3f} s "
          f"median (goal <= 1 s: {'met' if statistics.median(totals) <= 1.0 else 'NOT met'})")
    # the same run through the command (checkpoint after every generation; no pictures)
    cli_walls = []
    for rep in range(args.repeats):
        with tempfile.TemporaryDirectory() as tmp, contextlib.redirect_stdout(io.StringIO()):
            ns = build_parser().parse_args(["optimize", "--robot", args.robot, "--budget", str(args.budget),
                                            "--seed", str(rep), "--no-plots", "--out", tmp])
            cli_walls.append(execute(ns, progress=False)["wall_s"])
    print(f"the same through `gaitforge optimize` (summary wall_s: the loop with a checkpoint per generation): "
          f"{min(cli_walls):.3f} s best, {statistics.median(cli_walls):.3f} s median of {args.repeats}")
    if not math.isfinite(res.best_score):  # pragma: no cover
        raise SystemExit("the timed run found no finite score")


if __name__ == "__main__":
    main()
