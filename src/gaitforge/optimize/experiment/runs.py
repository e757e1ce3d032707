"""The experiment's simulations: one :class:`Job` per variant and condition, run here or in a process pool.

Each job is plain data (the gait as a dict, the robot by name), so it pickles
to a worker process and plays the same there; results come back in the jobs'
order whatever the pool's. A tqdm bar counts simulated seconds at a terminal.
"""

from __future__ import annotations

import json
import os
import sys
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tqdm import tqdm

from gaitforge.optimize.experiment.config import VARIANTS, ExperimentConfig
from gaitforge.plan.params import GaitParams, params_from_dict
from gaitforge.robot import load_robot
from gaitforge.sim.playback import SimOptions, simulate_engine, simulate_walk

__all__ = ["Job", "Progress", "execute_in_server", "execute_job", "job_summary", "main_jobs", "robustness_jobs",
           "run_jobs", "slug"]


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


def execute_job(job: Job, progress: Callable[[float], None] | None = None) -> tuple[dict[str, Any], Any]:
    """Simulate one job in MuJoCo into ``job.out`` (:func:`~gaitforge.sim.playback.simulate_walk`);
    returns its summary and :class:`~gaitforge.sim.results.SimResult`."""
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
    if job.planner == "engine":
        options.planner, options.player = "spline", "engine"
        summary, result, _ = simulate_engine(robot, params, job.out, options)
    else:
        summary, result, _ = simulate_walk(robot, params, job.out, options)
    if not job.series:
        Path(job.out, "timeseries.csv").unlink(missing_ok=True)
        summary["files"] = [f for f in summary["files"] if f != "timeseries.csv"]
        Path(job.out, "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary, result


def execute_in_server(job: Job, server: str, field_end: str = "stop") -> dict[str, Any]:
    """One variant walked by the agent in a launched RoboCup 3D server (:func:`gaitforge.rcss.trial.server_trial`),
    stopping before each beam at the field end or beamed there at once (``field_end``, as ``agent --field-end``)."""
    from gaitforge.rcss.trial import server_trial  # noqa: PLC0415

    robot = load_robot(job.robot)
    params = params_from_dict(job.params)
    return server_trial(server, robot, params, job.duration, job.out, planner=job.planner, label=job.variant,
                        seed=job.seed, field_end=field_end)


def job_summary(job: Job) -> dict[str, Any]:
    """The summary of one job (a pool worker's entry point: module-level, so it pickles)."""
    return execute_job(job)[0]


class Progress:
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


def run_jobs(jobs: list[Job], workers: int, bar: Progress) -> list[dict[str, Any]]:
    """Summaries of ``jobs``, in order; ``workers`` > 1 runs them in processes (same results)."""
    if workers <= 1 or len(jobs) <= 1:
        out = []
        for job in jobs:
            bar.label(f"{job.variant} {job.condition}")
            summary = job_summary(job)
            bar.advance(job.duration)
            out.append(summary)
        return out
    results: list[dict[str, Any] | None] = [None] * len(jobs)
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = {pool.submit(job_summary, job): i for i, job in enumerate(jobs)}
        for future in as_completed(futures):
            i = futures[future]
            results[i] = future.result()
            bar.advance(jobs[i].duration)
    return [r for r in results if r is not None]


def main_jobs(robot_name: str, gaits: dict[str, GaitParams], out: Path, config: ExperimentConfig) -> list[Job]:
    """One run per variant under the main conditions, into ``out/<variant>``; the GIF's variant keeps frames."""
    push_force = config.push_force if config.pushes else 0.0
    gif_variant = config.gif_variant or config.variants[-1]
    return [
        Job(v, "main", config.seed, robot_name, gaits[v].to_dict(), str(out / v), config.duration,
            VARIANTS[v].planner, push_force, config.mass_scale, config.friction_scale,
            frame_rate=10.0 if config.gif and v == gif_variant else None,
            frame_until=config.gif_seconds)
        for v in config.variants
    ]


def robustness_jobs(robot_name: str, gaits: dict[str, GaitParams], out: Path, config: ExperimentConfig) -> list[Job]:
    """Every variant with mass or friction x0.9 / x1.1 (one run each), and pushed alone or with those scales
    over ``config.seeds`` seeds, under ``out/robustness/<condition>/<variant>[/seed<N>]``."""
    duration = config.robustness_duration or config.duration
    force = config.push_force
    jobs = []
    pushed = [("pushes", 1.0, 1.0), ("pushes, mass x0.9", 0.9, 1.0), ("pushes, mass x1.1", 1.1, 1.0),
              ("pushes, friction x0.9", 1.0, 0.9), ("pushes, friction x1.1", 1.0, 1.1)]
    still = [("mass x0.9", 0.9, 1.0), ("mass x1.1", 1.1, 1.0), ("friction x0.9", 1.0, 0.9), ("friction x1.1", 1.0, 1.1)]
    for v, params in gaits.items():
        for condition, mass, friction in still:
            folder = out / "robustness" / slug(condition) / v
            jobs.append(Job(v, condition, config.seed, robot_name, params.to_dict(), str(folder), duration,
                            VARIANTS[v].planner, 0.0, mass * config.mass_scale, friction * config.friction_scale,
                            plots=False, series=False))
        for condition, mass, friction in pushed:
            for seed in range(config.seed, config.seed + config.seeds):
                folder = out / "robustness" / slug(condition) / v / f"seed{seed}"
                jobs.append(Job(v, condition, seed, robot_name, params.to_dict(), str(folder), duration,
                                VARIANTS[v].planner, force, mass * config.mass_scale, friction * config.friction_scale,
                                plots=False, series=False))
    return jobs


def slug(text: str) -> str:
    """A folder name for a condition: "pushes, mass x0.9" → "pushes-mass-x0-9"."""
    return "".join(c if c.isalnum() else "-" for c in text).replace("--", "-").strip("-")


