"""The thesis' PSO for the experiment's ``+pso`` variants: the hip parameters re-optimised for the robot.

40 particles × ``budget / 40`` generations of :class:`~gaitforge.optimize.thesis_pso.ThesisPSO`
(eqs. 4.9–4.10) on the ZMP objective ``thesis-J`` (J with the ZMP-outside and
hand-over constraints as penalties, :mod:`gaitforge.optimize.hip_problem`)
inside the box (4.11).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from gaitforge.errors import GaitforgeError
from gaitforge.optimize.base import run as drive
from gaitforge.optimize.hip_problem import figures, hip_problem
from gaitforge.optimize.registry import make_optimizer
from gaitforge.plan.params import HIP_PARAMETERS, GaitParams, save_gait
from gaitforge.results import prepare_out_dir, write_summary

__all__ = ["optimise_hip"]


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


