"""The experiment from start to end: the PSO, every variant's walk, the robustness runs, the tables, the summary."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from gaitforge.engine.stabiliser import DEFAULT_GAINS
from gaitforge.errors import GaitforgeError
from gaitforge.gaits import BEST_BEAMED_SERVER_GAITS, BEST_SERVER_GAITS, gait_path
from gaitforge.optimize.experiment.config import THESIS_SECONDS, VARIANTS, ExperimentConfig, variant_params
from gaitforge.optimize.experiment.gif import write_gif
from gaitforge.optimize.experiment.hip_pso import optimise_hip
from gaitforge.optimize.experiment.runs import (
    Job,
    Progress,
    execute_in_server,
    execute_job,
    main_jobs,
    robustness_jobs,
    run_jobs,
)
from gaitforge.optimize.experiment.tables import (
    RESULT_COLUMNS,
    ROBUSTNESS_COLUMNS,
    result_row,
    results_markdown,
    robustness_markdown,
    robustness_row,
    robustness_totals,
    write_csv,
)
from gaitforge.plan.params import GaitParams, load_gait, params_from_dict
from gaitforge.results import prepare_out_dir, write_summary
from gaitforge.robot import load_robot
from gaitforge.robot.schema import Robot

__all__ = ["run_experiment"]


def best_server_gait(server: str | None, robot_name: str, field_end: str = "stop") -> GaitParams:
    """The ``best`` variant's gait: the shipped file of :data:`~gaitforge.gaits.BEST_SERVER_GAITS` for the pair,
    or of :data:`~gaitforge.gaits.BEST_BEAMED_SERVER_GAITS` where the field end is beamed and it names one."""
    name = BEST_SERVER_GAITS.get((str(server), robot_name))
    if field_end == "beam":
        name = BEST_BEAMED_SERVER_GAITS.get((str(server), robot_name), name)
    if name is None:
        pairs = ", ".join(f"{r} on {s}" for s, r in BEST_SERVER_GAITS)
        raise GaitforgeError(f"variant best: no shipped gait for {robot_name} on {server} (there are: {pairs})")
    _, data = load_gait(gait_path(name))
    return params_from_dict(data, name)


def run_experiment(robot_name: str, params: GaitParams, out: str | Path, config: ExperimentConfig) -> dict[str, Any]:
    """Run the experiment (see :mod:`gaitforge.optimize.experiment`); returns the ``summary.json`` content."""
    config.check()
    robot = load_robot(robot_name)
    out = prepare_out_dir(out)
    wall0 = time.perf_counter()
    pso = None
    if any(VARIANTS[v].pso for v in config.variants):
        pso = optimise_hip(robot, params, config.seed, config.pso_budget, out / "pso")
    shipped = (best_server_gait(config.server, robot.name, config.field_end)
               if any(VARIANTS[v].shipped for v in config.variants) else None)
    gaits = {v: variant_params(v, params, pso["params"] if pso else None, shipped) for v in config.variants}
    runs = main_jobs(robot_name, gaits, out, config)
    robust_jobs = robustness_jobs(robot_name, gaits, out, config) if config.robustness else []
    summaries, robust, gif_info = play(robot, runs, robust_jobs, config)
    rows = [result_row(v, summaries[v], gaits[v]) for v in config.variants]
    write_csv(out / "results.csv", RESULT_COLUMNS, rows)
    table = results_markdown(robot.name, config, rows, pso)
    (out / "results.md").write_text(table)
    files = ["results.csv", "results.md", *(f"{v}/" for v in config.variants)] + (["pso/"] if pso else [])
    extra: dict[str, Any] = {}
    if robust_jobs:
        extra["robustness"] = write_robustness(out, robot.name, config, robust_jobs, robust, rows)
        files += ["robustness.csv", "robustness.md"]
    if gif_info:
        extra["gif"] = gif_info
        gif_path = Path(config.gif).resolve()
        if gif_path.parent == out.resolve():
            files.append(gif_path.name)
    summary = write_experiment_summary(out, robot.name, config, rows, pso, files,
                                       wall_s=time.perf_counter() - wall0, **extra)
    summary["results_md"] = table
    return summary


def play(robot: Robot, runs: list[Job], robust_jobs: list[Job],
         config: ExperimentConfig) -> tuple[dict[str, dict[str, Any]], list[dict[str, Any]], dict[str, Any] | None]:
    """Every main run in this process (the bar moves every simulated second), then the robustness runs on
    ``config.jobs`` workers. Returns the main runs' summaries by variant, the robustness summaries, the GIF's info."""
    bar = Progress(sum(j.duration for j in runs + robust_jobs), config.progress)
    gif_info = None
    try:
        summaries: dict[str, dict[str, Any]] = {}
        for job in runs:
            bar.label(job.variant)
            done = [0.0]

            def tick(fraction: float, job: Job = job, done: list[float] = done) -> None:
                now = fraction * job.duration
                bar.advance(now - done[0])
                done[0] = now

            if config.server:
                summary, result = execute_in_server(job, config.server, config.field_end), None
            else:
                summary, result = execute_job(job, tick)
            bar.advance(job.duration - done[0])
            summaries[job.variant] = summary
            if job.frame_rate and config.gif:
                gif_info = write_gif(robot, result, config.gif, job)
        robust = run_jobs(robust_jobs, config.jobs, bar)
    finally:
        bar.close()
    return summaries, robust, gif_info


def write_robustness(out: Path, robot_name: str, config: ExperimentConfig, jobs: list[Job],
                     summaries: list[dict[str, Any]], main_rows: list[dict[str, Any]]) -> dict[str, Any]:
    """``robustness.csv`` and ``robustness.md``; returns the falls per variant and condition."""
    rows = [robustness_row(job, s) for job, s in zip(jobs, summaries)]
    write_csv(out / "robustness.csv", ROBUSTNESS_COLUMNS, rows)
    (out / "robustness.md").write_text(robustness_markdown(robot_name, config, rows, main_rows))
    return robustness_totals(rows)


def write_experiment_summary(out: Path, robot_name: str, config: ExperimentConfig, rows: list[dict[str, Any]],
                             pso: dict[str, Any] | None, files: list[str], *, wall_s: float,
                             **extra: Any) -> dict[str, Any]:
    """The experiment's ``summary.json``: every variant's row, the thesis' Table 5-2, the PSO, the conditions."""
    push_force = config.push_force if config.pushes else 0.0
    return write_summary(
        out,
        "experiment",
        robot_name,
        files,
        duration_s=config.duration,
        seed=config.seed,
        variants={r["variant"]: {k: r[k] for k in RESULT_COLUMNS if k != "variant"} for r in rows},
        what={v: VARIANTS[v].what for v in config.variants},
        thesis_table_5_2={v: {"row": VARIANTS[v].thesis[0], "steps": VARIANTS[v].thesis[1],
                              "falls": VARIANTS[v].thesis[2], "time_s": THESIS_SECONDS}
                          for v in config.variants if VARIANTS[v].thesis},
        pso={k: v for k, v in pso.items() if k != "params"} if pso else None,
        closed_loop_gains=DEFAULT_GAINS.named(),
        pushes={"on": config.pushes, "force_n": push_force, "duration_s": 0.1, "interval_s": [5.0, 10.0]},
        mass_scale=config.mass_scale,
        friction_scale=config.friction_scale,
        **({"server": config.server, "field_end": config.field_end} if config.server else {}),
        wall_s=wall_s,
        **extra,
    )
