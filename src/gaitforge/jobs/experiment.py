"""``gaitforge experiment``: the thesis' 300-second walking experiment (Table 5-2) in MuJoCo, and robustness runs.

    gaitforge experiment --robot nao --duration 300 --seed 0 --out DIR [plan options] [--params FILE]
        [--variants taiji-reconstruction,splines,...] [--pushes [--push-force N]]
        [--mass-scale X] [--friction-scale X] [--robustness [--seeds N]] [--pso-budget B] [--jobs J]

On the same robot, gait timing and seed, it walks each variant for
``--duration`` s of simulated time (falls are counted and the robot stood up
where it fell, the clock running on, as in the thesis):

``taiji-reconstruction``
    A reconstruction of the thesis' TAIJI3D_1.0 baseline ("no splines, no
    PSO"): the same key points joined by straight lines
    (:mod:`gaitforge.plan.linear`), the robot's default hip parameters.
``splines``
    The thesis' spline planner, the robot's default hip parameters.
``splines+pso``
    The spline planner with the five hip parameters re-optimised **for this
    robot** by the thesis' PSO (40 particles × 50 generations, ``--pso-budget``
    evaluations, seed ``--seed``) on the ZMP objective (the penalised J,
    ``thesis-J``: :mod:`gaitforge.optimize.hip_problem`) inside the bounds
    (4.11). Table 4-1's values belong to ``nao-thesis``.
``splines+closed-loop``, ``splines+pso+closed-loop``
    The same two with the IMU feedback of :mod:`gaitforge.sim.balance` at its
    default gains (gains in the gait file's ``extra`` take precedence).

Files in ``DIR``: one folder per variant with everything ``simulate`` writes
(``steps.csv``, ``timeseries.csv``, ``cop.png``, ``gait.json``,
``summary.json``); ``pso/`` (the optimised gait ``best_gait.json`` and the
PSO's figures); ``results.csv`` (``variant, time_s, steps, falls,
distance_m, speed_mps`` and more); ``results.md`` (the same beside the thesis'
Table 5-2, also printed); ``summary.json``. ``--robustness`` adds
``robustness.csv`` and ``robustness.md``: every variant over ``--seeds``
seeds (``--seed`` … ``--seed + N − 1``) with random pushes (every 5–10 s,
``--push-force`` N for 0.1 s on the torso, random direction), and with the
pushes plus mass or floor friction scaled by ±10 %, and each variant with mass
or friction ±10 % without pushes; falls per variant and condition.

``--pushes``, ``--mass-scale`` and ``--friction-scale`` change the main runs
the same way. Everything is deterministic for a seed (the PSO, the pushes,
the physics). A tqdm bar shows progress at a terminal, none otherwise.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from PIL import Image
from tqdm import tqdm

from gaitforge.errors import GaitforgeError
from gaitforge.jobs.options import add_plan_options, plan_inputs
from gaitforge.jobs.simulate import DEFAULT_PUSH_FORCE, SimOptions, add_physics_options, simulate_walk
from gaitforge.optimize import make_optimizer
from gaitforge.optimize import run as drive
from gaitforge.optimize.hip_problem import figures, hip_problem
from gaitforge.plan.params import HIP_PARAMETERS, GaitParams, params_from_dict, save_gait
from gaitforge.results import prepare_out_dir, write_summary
from gaitforge.robot import load_robot
from gaitforge.sim import render
from gaitforge.sim.balance import DEFAULT_GAINS, with_gains, without_gains
from gaitforge.sim.model import build_mjcf


@dataclass(frozen=True)
class Variant:
    """One row of Table 5-2: how the gait is made."""

    name: str
    planner: str  # "spline" or "linear"
    pso: bool
    closed_loop: bool
    what: str
    thesis: tuple[str, int, int] | None  # (thesis' row, steps, falls in 300 s)


VARIANTS: dict[str, Variant] = {
    v.name: v
    for v in (
        Variant("taiji-reconstruction", "linear", False, False,
                "reconstruction of TAIJI3D_1.0: key points joined by straight lines, default hip parameters",
                ("no splines, no PSO", 163, 25)),
        Variant("splines", "spline", False, False, "spline planner, default hip parameters", ("splines", 234, 17)),
        Variant("splines+pso", "spline", True, False,
                "spline planner, hip parameters by the thesis' PSO for this robot",
                ("splines + PSO", 276, 12)),
        Variant("splines+closed-loop", "spline", False, True, "splines with IMU feedback to the stance ankles and hips",
                None),
        Variant("splines+pso+closed-loop", "spline", True, True, "splines + PSO with IMU feedback", None),
    )
}
THESIS_SECONDS = 300.0
RESULT_COLUMNS = (
    "variant", "time_s", "steps", "falls", "distance_m", "speed_mps", "path_m", "lateral_drift_m",
    "heading_drift_rad", "energy_j", "torso_pitch_rms_rad", "torso_roll_rms_rad", "peak_torque_ratio",
    "torque_saturation_fraction", "planned_torque_ratio_max", "planned_over_limit", "cop_zmp_error_m",
    "planner", "closed_loop", *HIP_PARAMETERS,
)
ROBUSTNESS_COLUMNS = ("variant", "condition", "seed", "pushes", "push_force_n", "mass_scale", "friction_scale",
                      "time_s", "steps", "falls", "distance_m", "speed_mps")


# ---------------------------------------------------------------------------------------
# Configuration
# ---------------------------------------------------------------------------------------


@dataclass
class ExperimentConfig:
    """What :func:`run_experiment` runs (the command's options)."""

    duration: float = 300.0
    seed: int = 0
    variants: tuple[str, ...] = tuple(VARIANTS)
    pushes: bool = False
    push_force: float = DEFAULT_PUSH_FORCE
    mass_scale: float = 1.0
    friction_scale: float = 1.0
    robustness: bool = False
    seeds: int = 3
    robustness_duration: float | None = None
    pso_budget: int = 2000
    jobs: int = 1
    server: str | None = None  # run the variants in this RoboCup 3D server (launched privately) instead of MuJoCo
    gif: str | None = None  # write a GIF of this variant's walk (the first of gif_variant that runs)
    gif_variant: str | None = None
    gif_seconds: float = 10.0
    progress: bool = True

    def check(self) -> None:
        if not (math.isfinite(self.duration) and self.duration > 0):
            raise GaitforgeError(f"--duration must be positive, got {self.duration}")
        if self.duration > 100_000:
            raise GaitforgeError(f"--duration {self.duration} s is more than 100000 s")
        if not self.variants:
            raise GaitforgeError("--variants: name at least one variant")
        for name in self.variants:
            if name not in VARIANTS:
                raise GaitforgeError(f"unknown variant {name!r} (choose from {', '.join(VARIANTS)})")
        if len(set(self.variants)) != len(self.variants):
            raise GaitforgeError("--variants: a variant is named twice")
        for name in ("push_force", "mass_scale", "friction_scale"):
            value = getattr(self, name)
            if not math.isfinite(value) or value < 0 or (value == 0 and name != "push_force"):
                raise GaitforgeError(f"--{name.replace('_', '-')} must be positive, got {value}")
        if isinstance(self.seeds, bool) or not isinstance(self.seeds, int) or self.seeds < 1:
            raise GaitforgeError(f"--seeds must be a positive whole number, got {self.seeds}")
        if self.robustness_duration is not None and not (math.isfinite(self.robustness_duration)
                                                         and self.robustness_duration > 0):
            raise GaitforgeError(f"--robustness-duration must be positive, got {self.robustness_duration}")
        if isinstance(self.jobs, bool) or not isinstance(self.jobs, int) or self.jobs < 1:
            raise GaitforgeError(f"--jobs must be a positive whole number, got {self.jobs}")
        if self.pso_budget < 40 and any(VARIANTS[v].pso for v in self.variants):
            raise GaitforgeError(f"--pso-budget {self.pso_budget} is smaller than one swarm of 40 particles")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_plan_options(parser)
    for action in parser._actions:
        if action.dest == "robot":  # the experiment's robot is the MuJoCo Nao by default
            action.default = "nao"
            action.help = action.help.replace("(default nao-thesis)", "(default nao)")
    parser.add_argument("--duration", type=float, default=THESIS_SECONDS, metavar="S",
                        help="simulated seconds per variant (default 300, the thesis')")
    parser.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the PSO and the pushes (default 0)")
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")
    parser.add_argument("--variants", default=",".join(VARIANTS), metavar="LIST",
                        help=f"comma-separated variants (default all: {', '.join(VARIANTS)})")
    add_physics_options(parser, planner=False)
    parser.add_argument("--friction-scale", type=float, default=1.0, metavar="X",
                        help="scale the floor friction (default 1)")
    parser.add_argument("--robustness", action="store_true",
                        help="also run every variant with pushes and with mass and friction +-10%% over --seeds seeds")
    parser.add_argument("--seeds", type=int, default=3, metavar="N", help="seeds of the robustness runs (default 3)")
    parser.add_argument("--robustness-duration", type=float, metavar="S",
                        help="simulated seconds per robustness run (default --duration)")
    parser.add_argument("--pso-budget", type=int, default=2000, metavar="B",
                        help="evaluations of the thesis' PSO for the +pso variants (default 2000 = 40 x 50)")
    parser.add_argument("--jobs", type=int, default=1, metavar="J", help="simulations run in parallel (default 1)")
    parser.add_argument("--server", choices=("rcssserver3d", "rcssservermj"),
                        help="run Table 5-2 in this RoboCup 3D server (launched privately, ground truth) with the "
                        "agent, instead of MuJoCo: e.g. --server rcssserver3d --robot nao-simspark")


def config_from_args(args: argparse.Namespace) -> ExperimentConfig:
    if args.push_force is not None and not (args.pushes or args.robustness):
        raise GaitforgeError("--push-force needs --pushes or --robustness")
    variants = tuple(v.strip() for v in str(args.variants).split(",") if v.strip())
    return ExperimentConfig(
        duration=args.duration,
        seed=args.seed,
        variants=variants,
        pushes=args.pushes,
        push_force=DEFAULT_PUSH_FORCE if args.push_force is None else args.push_force,
        mass_scale=args.mass_scale,
        friction_scale=args.friction_scale,
        robustness=args.robustness,
        seeds=args.seeds,
        robustness_duration=args.robustness_duration,
        pso_budget=args.pso_budget,
        jobs=args.jobs,
        server=args.server,
    )


# ---------------------------------------------------------------------------------------
# The PSO for the +pso variants
# ---------------------------------------------------------------------------------------


def optimise_hip(robot, params: GaitParams, seed: int, budget: int, out: Path | None = None) -> dict[str, Any]:
    """The thesis' PSO on the ZMP objective (thesis-J) for ``robot``; returns its report
    (``params``: the gait with the best hip parameters). Writes ``best_gait.json`` and
    ``summary.json`` into ``out`` when given."""
    start = time.perf_counter()
    problem = hip_problem(robot, params, "thesis-J")
    optimizer = make_optimizer("pso", problem.bounds, seed=seed, budget=budget)
    result = drive(problem, optimizer, progress=False)
    if result.best_x is None:  # pragma: no cover - only when interrupted in the first generation
        raise GaitforgeError("the PSO found nothing")
    best = params.with_hip(result.best_x)
    before, after = figures(problem, [params.hip_vector, result.best_x])
    report = {
        "optimizer": "pso (thesis, eqs. 4.9-4.10)",
        "objective": "thesis-J (J with the ZMP-outside and hand-over constraints as penalties)",
        "seed": seed,
        "evaluations": result.evaluations,
        "bounds": problem.bounds.to_dict(),
        "before": {"hip": dict(zip(HIP_PARAMETERS, params.hip_vector)), **before},
        "after": {"hip": dict(zip(HIP_PARAMETERS, best.hip_vector)), **after},
        "wall_s": time.perf_counter() - start,
    }
    if out is not None:
        out = prepare_out_dir(out)
        save_gait(out / "best_gait.json", robot, best)
        write_summary(out, "experiment.pso", robot.name, ["best_gait.json"], **report)
    report["params"] = best
    return report


# ---------------------------------------------------------------------------------------
# Runs
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Job:
    """One simulation: a variant's gait under one condition, written to ``out``."""

    variant: str
    condition: str
    seed: int
    robot: str
    params: dict[str, Any]
    out: str
    duration: float
    planner: str
    push_force: float
    mass_scale: float
    friction_scale: float
    plots: bool = True
    series: bool = True
    frame_rate: float | None = None
    frame_until: float | None = None


def _execute(job: Job, progress: Callable[[float], None] | None = None) -> tuple[dict[str, Any], Any]:
    robot = load_robot(job.robot)
    params = params_from_dict(job.params)
    options = SimOptions(
        duration=job.duration,
        planner=job.planner,
        friction=job.friction_scale,
        mass_scale=job.mass_scale,
        push_force=job.push_force,
        seed=job.seed,
        plots=job.plots,
        torques=job.plots,
        progress=progress,
        progress_bar=False,
        frame_rate=job.frame_rate,
        frame_until=job.frame_until,
    )
    summary, result, _ = simulate_walk(robot, params, job.out, options)
    if not job.series:
        Path(job.out, "timeseries.csv").unlink(missing_ok=True)
        summary["files"] = [f for f in summary["files"] if f != "timeseries.csv"]
        Path(job.out, "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary, result


def _execute_in_server(job: Job, server: str) -> dict[str, Any]:
    """One variant walked by the agent in a launched RoboCup 3D server (:func:`gaitforge.rcss.trial.server_trial`)."""
    from gaitforge.rcss.trial import server_trial  # noqa: PLC0415

    robot = load_robot(job.robot)
    params = params_from_dict(job.params)
    return server_trial(server, robot, params, job.duration, job.out, planner=job.planner, label=job.variant)


def _execute_summary(job: Job) -> dict[str, Any]:
    return _execute(job)[0]


class _Progress:
    """A tqdm bar over simulated seconds, shown only at a terminal (and not under $CI)."""

    def __init__(self, total: float, enabled: bool) -> None:
        self.bar = None
        isatty = getattr(sys.stderr, "isatty", None)
        if enabled and isatty and isatty() and not os.environ.get("CI"):
            self.bar = tqdm(total=round(total), unit="sim s", desc="experiment", file=sys.stderr, dynamic_ncols=True)
        self.done = 0.0

    def label(self, text: str) -> None:
        if self.bar is not None:
            self.bar.set_postfix_str(text, refresh=False)

    def advance(self, seconds: float) -> None:
        self.done += seconds
        if self.bar is not None:
            self.bar.n = round(self.done)
            self.bar.refresh()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _run_jobs(jobs: list[Job], workers: int, bar: _Progress) -> list[dict[str, Any]]:
    """Summaries of ``jobs``, in order; ``workers`` > 1 runs them in processes (same results)."""
    if workers <= 1 or len(jobs) <= 1:
        out = []
        for job in jobs:
            bar.label(f"{job.variant} {job.condition}")
            summary = _execute_summary(job)
            bar.advance(job.duration)
            out.append(summary)
        return out
    results: list[dict[str, Any] | None] = [None] * len(jobs)
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = {pool.submit(_execute_summary, job): i for i, job in enumerate(jobs)}
        for future in as_completed(futures):
            i = futures[future]
            results[i] = future.result()
            bar.advance(jobs[i].duration)
    return [r for r in results if r is not None]


def variant_params(name: str, base: GaitParams, pso_params: GaitParams | None) -> GaitParams:
    """The gait of variant ``name``: ``base``, with the PSO's hip parameters and/or the feedback gains."""
    v = VARIANTS[name]
    params = pso_params if v.pso and pso_params is not None else base
    if v.closed_loop:
        return with_gains(params, DEFAULT_GAINS, keep=True)
    return without_gains(params)  # open loop, whatever the gait file says


def run_experiment(robot_name: str, params: GaitParams, out: str | Path, config: ExperimentConfig) -> dict[str, Any]:
    """Run the experiment (see the module docstring); returns the ``summary.json`` content."""
    config.check()
    robot = load_robot(robot_name)
    out = prepare_out_dir(out)
    wall0 = time.perf_counter()
    pso = None
    if any(VARIANTS[v].pso for v in config.variants):
        pso = optimise_hip(robot, params, config.seed, config.pso_budget, out / "pso")
    gaits = {v: variant_params(v, params, pso["params"] if pso else None) for v in config.variants}
    push_force = config.push_force if config.pushes else 0.0
    main_jobs = [
        Job(v, "main", config.seed, robot_name, gaits[v].to_dict(), str(out / v), config.duration,
            VARIANTS[v].planner, push_force, config.mass_scale, config.friction_scale,
            frame_rate=10.0 if config.gif and v == (config.gif_variant or config.variants[-1]) else None,
            frame_until=config.gif_seconds)
        for v in config.variants
    ]
    robust_jobs = _robustness_jobs(robot_name, gaits, out, config) if config.robustness else []
    total = sum(j.duration for j in main_jobs + robust_jobs)
    bar = _Progress(total, config.progress)
    gif_info = None
    try:
        summaries: dict[str, dict[str, Any]] = {}
        for job in main_jobs:  # in this process: the progress bar moves every simulated second
            bar.label(job.variant)
            done = [0.0]

            def tick(fraction: float, job: Job = job, done: list[float] = done) -> None:
                now = fraction * job.duration
                bar.advance(now - done[0])
                done[0] = now

            if config.server:
                summary, result = _execute_in_server(job, config.server), None
            else:
                summary, result = _execute(job, tick)
            bar.advance(job.duration - done[0])
            summaries[job.variant] = summary
            if job.frame_rate and config.gif:
                gif_info = write_gif(robot, result, config.gif, job)
        robust = _run_jobs(robust_jobs, config.jobs, bar)
    finally:
        bar.close()
    rows = [result_row(v, summaries[v], gaits[v]) for v in config.variants]
    _write_csv(out / "results.csv", RESULT_COLUMNS, rows)
    table = results_markdown(robot.name, config, rows, pso)
    (out / "results.md").write_text(table)
    files = ["results.csv", "results.md", *(f"{v}/" for v in config.variants)] + (["pso/"] if pso else [])
    extra: dict[str, Any] = {}
    if robust_jobs:
        robust_rows = [robustness_row(job, s) for job, s in zip(robust_jobs, robust)]
        _write_csv(out / "robustness.csv", ROBUSTNESS_COLUMNS, robust_rows)
        robust_md = robustness_markdown(robot.name, config, robust_rows, rows)
        (out / "robustness.md").write_text(robust_md)
        files += ["robustness.csv", "robustness.md"]
        extra["robustness"] = robustness_totals(robust_rows)
    if gif_info:
        extra["gif"] = gif_info
        gif_path = Path(config.gif).resolve()
        if gif_path.parent == out.resolve():
            files.append(gif_path.name)
    summary = write_summary(
        out,
        "experiment",
        robot.name,
        files,
        duration_s=config.duration,
        seed=config.seed,
        variants={r["variant"]: {k: r[k] for k in RESULT_COLUMNS if k != "variant"} for r in rows},
        what={v: VARIANTS[v].what for v in config.variants},
        thesis_table_5_2={v: {"row": VARIANTS[v].thesis[0], "steps": VARIANTS[v].thesis[1],
                              "falls": VARIANTS[v].thesis[2], "time_s": THESIS_SECONDS}
                          for v in config.variants if VARIANTS[v].thesis},
        pso={k: v for k, v in pso.items() if k != "params"} if pso else None,
        closed_loop_gains=DEFAULT_GAINS.to_extra(),
        pushes={"on": config.pushes, "force_n": push_force, "duration_s": 0.1, "interval_s": [5.0, 10.0]},
        mass_scale=config.mass_scale,
        friction_scale=config.friction_scale,
        wall_s=time.perf_counter() - wall0,
        **extra,
    )
    summary["results_md"] = table
    return summary


def _robustness_jobs(robot_name: str, gaits: dict[str, GaitParams], out: Path, config: ExperimentConfig) -> list[Job]:
    duration = config.robustness_duration or config.duration
    force = config.push_force
    jobs = []
    pushed = [("pushes", 1.0, 1.0), ("pushes, mass x0.9", 0.9, 1.0), ("pushes, mass x1.1", 1.1, 1.0),
              ("pushes, friction x0.9", 1.0, 0.9), ("pushes, friction x1.1", 1.0, 1.1)]
    still = [("mass x0.9", 0.9, 1.0), ("mass x1.1", 1.1, 1.0), ("friction x0.9", 1.0, 0.9), ("friction x1.1", 1.0, 1.1)]
    for v, params in gaits.items():
        for condition, mass, friction in still:
            folder = out / "robustness" / _slug(condition) / v
            jobs.append(Job(v, condition, config.seed, robot_name, params.to_dict(), str(folder), duration,
                            VARIANTS[v].planner, 0.0, mass * config.mass_scale, friction * config.friction_scale,
                            plots=False, series=False))
        for condition, mass, friction in pushed:
            for seed in range(config.seed, config.seed + config.seeds):
                folder = out / "robustness" / _slug(condition) / v / f"seed{seed}"
                jobs.append(Job(v, condition, seed, robot_name, params.to_dict(), str(folder), duration,
                                VARIANTS[v].planner, force, mass * config.mass_scale, friction * config.friction_scale,
                                plots=False, series=False))
    return jobs


def _slug(text: str) -> str:
    return "".join(c if c.isalnum() else "-" for c in text).replace("--", "-").strip("-")


# ---------------------------------------------------------------------------------------
# Tables
# ---------------------------------------------------------------------------------------


def result_row(variant: str, summary: dict[str, Any], params: GaitParams) -> dict[str, Any]:
    ratios = summary.get("planned_torque_ratio") or {}
    row = {
        "variant": variant,
        **{k: summary.get(k) for k in ("time_s", "steps", "falls", "distance_m", "speed_mps", "path_m",
                                        "lateral_drift_m", "heading_drift_rad", "energy_j", "torso_pitch_rms_rad",
                                        "torso_roll_rms_rad", "peak_torque_ratio", "torque_saturation_fraction",
                                        "cop_zmp_error_m")},
        "planned_torque_ratio_max": max(ratios.values()) if ratios else None,
        "planned_over_limit": len(summary.get("over_limit") or []),
        "planner": VARIANTS[variant].planner,
        "closed_loop": bool(summary.get("closed_loop")),
    }
    row.update(dict(zip(HIP_PARAMETERS, params.hip_vector)))
    return row


def robustness_row(job: Job, summary: dict[str, Any]) -> dict[str, Any]:
    return {
        "variant": job.variant,
        "condition": job.condition,
        "seed": job.seed,
        "pushes": len(summary.get("pushes") or []),
        "push_force_n": job.push_force,
        "mass_scale": job.mass_scale,
        "friction_scale": job.friction_scale,
        **{k: summary.get(k) for k in ("time_s", "steps", "falls", "distance_m", "speed_mps")},
    }


def robustness_totals(rows: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """{variant: {condition: {"falls": total, "runs": n, "per_seed": [...]}}}."""
    out: dict[str, dict[str, Any]] = {}
    for r in rows:
        cell = out.setdefault(r["variant"], {}).setdefault(r["condition"], {"falls": 0, "runs": 0, "per_seed": []})
        cell["falls"] += int(r["falls"])
        cell["runs"] += 1
        cell["per_seed"].append(int(r["falls"]))
    return out


def _fmt(value: Any, digits: int = 3) -> str:
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.{digits}f}"
    return str(value)


def _write_csv(path: Path, columns: Sequence[str], rows: list[dict[str, Any]]) -> None:
    with path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(columns), extrasaction="ignore")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: ("" if row.get(k) is None else row.get(k)) for k in columns})


def results_markdown(robot: str, config: ExperimentConfig, rows: list[dict[str, Any]], pso: dict | None) -> str:
    """Table 5-2 measured beside the thesis' numbers (Markdown)."""
    lines = [
        f"# Table 5-2 in {config.server or 'MuJoCo'}: {robot}, {config.duration:g} s per variant, seed {config.seed}",
        "",
        "| variant | steps | falls | distance (m) | speed (m/s) | path (m) | heading drift (rad) |"
        " torso pitch / roll RMS (rad) | planned torque peak / limit | thesis row | thesis steps (300 s) |"
        " thesis falls (300 s) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        thesis = VARIANTS[r["variant"]].thesis
        t_row, t_steps, t_falls = (thesis[0], str(thesis[1]), str(thesis[2])) if thesis else ("—", "—", "—")
        lines.append(
            f"| {r['variant']} | {r['steps']} | {r['falls']} | {_fmt(r['distance_m'], 2)} | "
            f"{_fmt(r['speed_mps'], 3)} | "
            f"{_fmt(r['path_m'], 1)} | {_fmt(r['heading_drift_rad'], 2)} | "
            f"{_fmt(r['torso_pitch_rms_rad'], 3)} / {_fmt(r['torso_roll_rms_rad'], 3)} | "
            f"{_fmt(r['planned_torque_ratio_max'], 2)} | {t_row} | {t_steps} | {t_falls} |"
        )
    conditions = []
    if config.pushes:
        conditions.append(f"random pushes of {config.push_force:g} N for 0.1 s every 5-10 s")
    if config.mass_scale != 1.0:
        conditions.append(f"masses x{config.mass_scale:g}")
    if config.friction_scale != 1.0:
        conditions.append(f"floor friction x{config.friction_scale:g}")
    lines += [
        "",
        f"Conditions: {', '.join(conditions) if conditions else 'flat floor, no pushes, nominal model'}. "
        f"The thesis' numbers are 300 s in rcssserver3d (SimSpark/ODE) with its simulated Nao; "
        f"`taiji-reconstruction` is a reconstruction of its baseline (no splines, no PSO), not the original code. "
        f"distance: the torso's x; path: its path from touch-down to touch-down (counts a walk that curves); "
        f"planned torque: the inverse dynamics' largest peak/limit over the joints (> 1: beyond a servo).",
    ]
    if pso:
        hip = ", ".join(f"{k} {v:.4f}" for k, v in pso["after"]["hip"].items())
        lines.append(
            f"PSO (thesis, {pso['evaluations']} evaluations, seed {pso['seed']}): {hip} m; "
            f"J {pso['after']['J']:.4f} m², "
            f"min ZMP margin {1000 * pso['after']['min_margin']:.1f} mm (default gait: J {pso['before']['J']:.4f} m², "
            f"{1000 * pso['before']['min_margin']:.1f} mm)."
        )
    return "\n".join(lines) + "\n"


def robustness_markdown(robot: str, config: ExperimentConfig, rows: list[dict[str, Any]],
                        main_rows: list[dict[str, Any]]) -> str:
    totals = robustness_totals(rows)
    duration = config.robustness_duration or config.duration
    conditions = list(dict.fromkeys(r["condition"] for r in rows))
    seeds = f"{config.seed}..{config.seed + config.seeds - 1}"
    lines = [
        f"# Robustness: {robot}, {duration:g} s per run, push seeds {seeds}",
        "",
        f"Falls per variant (pushes: every 5-10 s a horizontal {config.push_force:g} N force for 0.1 s on the torso, "
        f"random direction; a 'pushes' cell sums {config.seeds} seeds, per seed in brackets; the others are one run).",
        "",
        "| variant | flat (main run) | " + " | ".join(conditions) + " |",
        "|---|---|" + "---|" * len(conditions),
    ]
    main = {r["variant"]: r for r in main_rows}
    for variant, cells in totals.items():
        flat = main.get(variant, {}).get("falls", "—")
        parts = []
        for c in conditions:
            cell = cells.get(c)
            if cell is None:
                parts.append("—")
            elif cell["runs"] > 1:
                parts.append(f"{cell['falls']} ({', '.join(map(str, cell['per_seed']))})")
            else:
                parts.append(str(cell["falls"]))
        lines.append(f"| {variant} | {flat} | " + " | ".join(parts) + " |")
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------------------
# The GIF
# ---------------------------------------------------------------------------------------


def write_gif(robot, result, path: str | Path, job: Job) -> dict[str, Any]:
    """A GIF of ``result``'s frames: MuJoCo's offscreen renderer (EGL or OSMesa), or, if neither
    works, a matplotlib stick figure of the same frames (said in the returned info)."""
    path = Path(path)
    xml = build_mjcf(robot, friction=job.friction_scale, mass_scale=job.mass_scale)
    try:
        gl = render.render_video(xml, result.frames, result.frame_dt, path, width=320, height=240)
        return {"file": str(path), "variant": job.variant, "renderer": f"mujoco ({gl})", "frames": len(result.frames)}
    except GaitforgeError as exc:
        stick_figure_gif(xml, result.frames, result.frame_dt, path)
        return {"file": str(path), "variant": job.variant, "frames": len(result.frames),
                "renderer": f"matplotlib stick figure (offscreen OpenGL unavailable: {exc})"}


def stick_figure_gif(xml: str, frames, frame_dt: float, path: Path) -> None:
    """A side-view stick figure (bodies joined to their parents) of qpos ``frames``, as a GIF."""
    # pyplot only here, on the Agg backend, for the rare machine without offscreen OpenGL
    import matplotlib  # noqa: PLC0415

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    parents = model.body_parentid
    images = []
    fig, ax = plt.subplots(figsize=(4, 3), dpi=80)
    for qpos in frames:
        data.qpos[:] = qpos
        mujoco.mj_kinematics(model, data)
        ax.clear()
        centre = data.xpos[1, 0]
        for b in range(2, model.nbody):
            p, c = data.xpos[parents[b]], data.xpos[b]
            ax.plot([p[0], c[0]], [p[2], c[2]], "-o", color="tab:blue", ms=2, lw=2)
        ax.axhline(0.0, color="0.4", lw=1)
        ax.set_xlim(centre - 0.4, centre + 0.4)
        ax.set_ylim(-0.02, 0.6)
        ax.set_aspect("equal")
        ax.set_title("side view (stick figure)", fontsize=8)
        fig.canvas.draw()
        images.append(Image.fromarray(np.asarray(fig.canvas.buffer_rgba())[:, :, :3].copy()))
    plt.close(fig)
    images[0].save(path, save_all=True, append_images=images[1:], duration=int(round(frame_dt * 1000)), loop=0)


# ---------------------------------------------------------------------------------------
# Command
# ---------------------------------------------------------------------------------------


def run(args: argparse.Namespace) -> int:
    config = config_from_args(args)
    config.check()
    robot, params = plan_inputs(args)
    summary = run_experiment(args.robot, params, args.out, config)
    print(f"experiment: {summary['robot']}, {config.duration:g} s per variant → {args.out}")
    print(summary["results_md"], end="")
    if config.robustness:
        print()
        print(Path(args.out, "robustness.md").read_text(), end="")
    return 0
