"""Stability-objective speed: J of one walk cycle for a swarm of 40 hip parameter sets.

Goal (issue 4): for nao-thesis, one vectorised call for 40 parameter sets in
≤ 5 ms (≥ 10,000 evaluations/s), printed beside a one-at-a-time loop of the
planner-based evaluation (plan, ZMP, support, J per parameter set) in the
same run; the same figures for the multibody nao.
Run: ``.venv/bin/python bench/zmp_speed.py``
"""

from __future__ import annotations

import time

import numpy as np

from gaitforge.plan import default_params
from gaitforge.robot import load_robot
from gaitforge.stability import CycleEvaluator, cycle_score

SWARM = 40


def best_of(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def swarm(params, n: int) -> np.ndarray:
    """n parameter sets drawn uniformly in the thesis' bounds (4.11)."""
    ds = params.step_length
    low = np.array([0.10 * ds, 0.12 * ds, 0.0, 0.0, 0.0])
    high = np.array([0.60 * ds, 0.35 * ds, 0.05, 0.04, 0.05])
    return low + (high - low) * np.random.default_rng(0).random((n, 5))


def main() -> None:
    for name, repeats, loop_rows in (("nao-thesis", 50, SWARM), ("nao", 10, 10)):
        try:
            robot = load_robot(name)
        except Exception as exc:  # noqa: BLE001 - a preset may be missing in a partial checkout
            print(f"{name}: skipped ({exc})")
            continue
        params = default_params(robot)
        X = swarm(params, SWARM)
        setup = best_of(lambda robot=robot, params=params: CycleEvaluator(robot, params), 3)
        evaluator = CycleEvaluator(robot, params)
        evaluator(X)  # warm-up
        batch = best_of(lambda evaluator=evaluator, X=X: evaluator(X), repeats)
        rows = X[:loop_rows]

        def serial(robot=robot, params=params, rows=rows):
            return [cycle_score(robot, params.with_hip(x)) for x in rows]

        loop = best_of(serial, 2) / loop_rows * SWARM
        check = max(
            abs(float(evaluator.evaluate(X[i : i + 1]).score[0]) - cycle_score(robot, params.with_hip(X[i])).score)
            for i in range(3)
        )
        goal = " (goal <= 5 ms)" if name == "nao-thesis" else ""
        print(
            f"{name:<11} {evaluator.t.size} samples/cycle, {SWARM} sets: batch {batch * 1e3:7.2f} ms{goal} "
            f"= {SWARM / batch:8.0f} evals/s | one-at-a-time planner loop {loop * 1e3:8.1f} ms "
            f"= {SWARM / loop:6.0f} evals/s | speed-up {loop / batch:6.1f}x | set-up {setup * 1e3:.0f} ms "
            f"| max |batch - serial| {check:.1e}"
        )


if __name__ == "__main__":
    main()
