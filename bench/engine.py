"""The walk engine's cost per control cycle, and the MuJoCo loop with the engine against raw ``mj_step``.

    .venv/bin/python bench/engine.py

Prints, for each robot: the mean and the 99th-percentile wall time of one
``WalkEngine.step`` (20 ms cycle) over a 60 s straight walk and over 60 s of
random commands (every 2 s), with closed-loop sensors; then the simulated
seconds per wall second of the MuJoCo loop three ways in the same process —
raw ``mj_step`` (the simulator playing a constant pose, no controller), the
fixed-program player, and the walk engine — and the engine's ratio to raw.
Goals (issue 11): engine step ≤ 0.2 ms mean; MuJoCo loop with the engine
≥ 80 % of raw ``mj_step``.
"""

from __future__ import annotations

import time

import numpy as np

import gaitforge as gf
from gaitforge.engine import DEFAULT_GAINS, Sensors, WalkCommand, WalkEngine, walk_limits
from gaitforge.engine.navigate import RandomCommands
from gaitforge.sim.engine_driver import drive
from gaitforge.sim.program import constant_program, walk_program
from gaitforge.sim.runner import Simulator

SENSORS = Sensors(
    gyro=(0.01, -0.02, 0.0), accel=(0.1, 0.0, 9.8), orientation=(1.0, 0.0, 0.0, 0.0), foot_force=(20.0, 25.0)
)


def engine_cost(robot_name: str, random: bool) -> tuple[float, float]:
    robot = gf.load_robot(robot_name)
    params = gf.default_params(robot)
    engine = WalkEngine(robot, params, gains=DEFAULT_GAINS)
    source = RandomCommands(walk_limits(robot, params), seed=0) if random else None
    straight = WalkCommand(2 * params.step_length / params.period, 0.0, 0.0)
    times = np.zeros(3000)
    for k in range(times.size):
        command = source(k * 0.02, None) if source else straight
        t0 = time.perf_counter()
        engine.step(0.02, command, SENSORS)
        times[k] = time.perf_counter() - t0
    return float(times.mean() * 1e3), float(np.quantile(times, 0.99) * 1e3)


def mujoco_rates(robot_name: str, seconds: float = 30.0) -> tuple[float, float, float]:
    robot = gf.load_robot(robot_name)
    params = gf.default_params(robot)
    sim = Simulator(robot)
    stand = WalkEngine(robot, params).stand_angles()
    rates = []
    for player in ("raw", "program", "engine"):
        t0 = time.perf_counter()
        if player == "raw":
            sim.run(constant_program(robot.leg_joint_names, stand), seconds)
        elif player == "program":
            sim.run(walk_program(robot, params).program, seconds)
        else:
            engine = WalkEngine(robot, params, gains=DEFAULT_GAINS)
            drive(sim, engine, WalkCommand(2 * params.step_length / params.period), seconds)
        rates.append(seconds / (time.perf_counter() - t0))
    return tuple(rates)  # type: ignore[return-value]


def main() -> None:
    print("walk engine, one 20 ms cycle (ms):  mean  p99   [goal: mean <= 0.2]")
    for name in ("nao", "nao-simspark", "K1"):
        for random in (False, True):
            mean, p99 = engine_cost(name, random)
            print(f"  {name:13s} {'random commands' if random else 'straight       '}  {mean:.3f} {p99:.3f}")
    print("MuJoCo loop, simulated s per wall s:  raw mj_step  program  engine  engine/raw   [goal: >= 0.80]")
    for name in ("nao", "nao-simspark"):
        raw, program, engine = mujoco_rates(name)
        print(f"  {name:13s} {raw:10.1f} {program:8.1f} {engine:7.1f}  {engine / raw:9.2f}")


if __name__ == "__main__":
    main()
