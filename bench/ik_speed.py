"""Cartesian planning + inverse kinematics: 100 steps at dt = 0.01 s, vectorised, beside a per-sample loop.

Goal (issue 3): ≤ 20 ms for planning plus the 12 joint angles of every sample.
The per-sample loop calls the same closed-form IK one sample at a time, as a
straightforward port would; the full joint trajectory (exact velocities and
the limit check) is timed as well, and the one plan-to-angles path
(``solve_legs``: the method choice, the IK, the clipping) beside the IK alone.
Run: ``.venv/bin/python bench/ik_speed.py``
"""

from __future__ import annotations

import time

import numpy as np

from gaitforge.kinematics import fk_residual, joint_trajectory, solve_legs, trajectory_ik
from gaitforge.kinematics.ik import foot_rotation, legs_ik, root_from_hip
from gaitforge.plan import default_params, plan_walk
from gaitforge.robot import load_robot


def best_of(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def plan_and_ik(robot, params) -> np.ndarray:
    """The benchmarked path: plan the walk, sample it, solve the IK for every sample."""
    return trajectory_ik(robot, plan_walk(robot, params).sample())


def per_sample_loop(robot, traj) -> np.ndarray:
    """The same IK called one sample at a time."""
    out = np.empty((len(traj), 12))
    for i in range(len(traj)):
        out[i] = legs_ik(
            robot,
            root_from_hip(robot, traj.hip[i : i + 1]),
            traj.lankle[i : i + 1],
            foot_rotation(traj.lfoot_pitch[i : i + 1]),
            traj.rankle[i : i + 1],
            foot_rotation(traj.rfoot_pitch[i : i + 1]),
        )[0]
    return out


def main() -> None:
    for name in ("nao-thesis", "nao"):
        try:
            robot = load_robot(name)
        except Exception as exc:  # noqa: BLE001 - a preset may be missing in a partial checkout
            print(f"{name}: skipped ({exc})")
            continue
        params = default_params(robot, steps=100, dt=0.01)
        plan = plan_walk(robot, params)
        traj = plan.sample()
        angles = plan_and_ik(robot, params)
        error_m, error_rad = fk_residual(robot, traj, angles)
        total = best_of(lambda robot=robot, params=params: plan_and_ik(robot, params), 20)
        ik_only = best_of(lambda robot=robot, traj=traj: trajectory_ik(robot, traj), 20)
        one_path = best_of(lambda robot=robot, traj=traj: solve_legs(robot, traj, "analytic"), 20)
        assert np.array_equal(solve_legs(robot, traj, "analytic").angles, angles)  # within the ranges: not clipped
        full = best_of(lambda robot=robot, params=params: joint_trajectory(plan_walk(robot, params)), 10)
        loop = best_of(lambda robot=robot, traj=traj: per_sample_loop(robot, traj), 1)
        assert np.allclose(per_sample_loop(robot, traj), angles, atol=1e-12)
        print(
            f"{name:<11} {len(traj)} samples: plan + IK {total * 1e3:6.2f} ms (goal <= 20 ms; IK alone "
            f"{ik_only * 1e3:5.2f} ms, by solve_legs {one_path * 1e3:5.2f} ms)"
            f" | per-sample IK loop {loop * 1e3:7.1f} ms | speed-up {loop / ik_only:5.0f}x "
            f"| with velocities + limit check {full * 1e3:6.2f} ms | FK(IK) error {error_m:.1e} m, {error_rad:.1e} rad"
        )


if __name__ == "__main__":
    main()
