"""Planning speed: 100 steps at dt = 0.01 s, vectorised, beside a naive per-sample loop.

Goal (issue 2): ≤ 10 ms for the vectorised planner on this machine.
Run: ``.venv/bin/python bench/plan_speed.py``
"""

from __future__ import annotations

import time

import numpy as np

from gaitforge.plan import default_params, plan_walk
from gaitforge.plan.knee import knee_positions
from gaitforge.plan.walk import GaitPlan
from gaitforge.robot import load_robot


def best_of(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def naive_loop(robot, params) -> None:
    """The same planner evaluated one sample at a time, as a straightforward port would."""
    plan = GaitPlan(robot, params)
    g = plan.geometry
    half = np.array([0.0, g.hip_width / 2, 0.0])
    for t in plan.times():
        state = plan.evaluate(np.array([t]))
        knee_positions(state.hip + half, state.lankle, g.thigh, g.shank)
        knee_positions(state.hip - half, state.rankle, g.thigh, g.shank)


def main() -> None:
    for name in ("nao-thesis", "nao"):
        try:
            robot = load_robot(name)
        except Exception as exc:  # noqa: BLE001 - a preset may be missing in a partial checkout
            print(f"{name}: skipped ({exc})")
            continue
        params = default_params(robot, steps=100, dt=0.01)
        samples = len(plan_walk(robot, params).sample())
        fast = best_of(lambda robot=robot, params=params: plan_walk(robot, params).sample(), 20)
        slow = best_of(lambda robot=robot, params=params: naive_loop(robot, params), 2)
        print(
            f"{name:<12} 100 steps, {samples} samples: vectorised {fast * 1e3:7.2f} ms "
            f"(goal <= 10 ms) | per-sample loop {slow * 1e3:8.1f} ms | speed-up {slow / fast:6.1f}x"
        )


if __name__ == "__main__":
    main()
