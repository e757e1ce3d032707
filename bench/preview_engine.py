"""The walk engine's cost per control cycle with the spline pattern against the preview-control pattern.

    .venv/bin/python bench/preview_engine.py [--repeats 3] [--seconds 60] [--robots nao,nao-simspark] [--dt 0.01,0.02]

For each control period (``--dt``, s, comma-separated: 10 ms by default, 20 ms the RoboCup servers'), robot
and walk (a straight walk at the gait's speed 2·Ds/T, then random commands every 2 s from seed 0), a fresh
``WalkEngine(robot, params, pattern=…)`` is stepped at that period (``--seconds`` s,
closed-loop gains, constant sensors) with the spline and the preview pattern *interleaved* in one
process, ``--repeats`` times each; it prints the mean wall and CPU (``time.process_time``, the steadier
figure on a shared machine) ms per ``WalkEngine.step`` (best of the repeats) and the 99th percentile of
the wall times (the step boundaries, where each pattern re-plans), and the preview pattern's extra cost.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import gaitforge as gf
from gaitforge.engine import DEFAULT_GAINS, Sensors, WalkCommand, WalkEngine, walk_limits
from gaitforge.engine.navigate import RandomCommands

SENSORS = Sensors(gyro=(0.01, -0.02, 0.0), accel=(0.1, 0.0, 9.8), orientation=(1.0, 0.0, 0.0, 0.0),
                  foot_force=(20.0, 25.0), velocity=(0.1, 0.0, 0.0))  # fmt: skip


def cycle_cost(robot, params, pattern: str, walk: str, seconds: float, dt: float) -> tuple[float, float, float]:
    """(mean wall ms, mean CPU ms, p99 wall ms) of one ``WalkEngine.step`` of ``dt`` s over ``seconds`` of ``walk``."""
    engine = WalkEngine(robot, params, gains=DEFAULT_GAINS, pattern=pattern)
    source = RandomCommands(walk_limits(robot, params), seed=0) if walk == "random" else None
    straight = WalkCommand(2 * params.step_length / params.period, 0.0, 0.0)
    cycles = int(round(seconds / dt))
    walls = np.empty(cycles)
    cpu0 = time.process_time()
    for k in range(cycles):
        command = source(k * dt, None) if source is not None else straight
        start = time.perf_counter()
        engine.step(dt, command, SENSORS)
        walls[k] = time.perf_counter() - start
    cpu = time.process_time() - cpu0
    return 1e3 * float(walls.mean()), 1e3 * cpu / cycles, 1e3 * float(np.percentile(walls, 99))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--robots", default="nao,nao-simspark")
    parser.add_argument("--dt", default="0.01", help="control periods (s), comma-separated, e.g. 0.01,0.02")
    args = parser.parse_args()
    periods = [float(v) for v in args.dt.split(",")]
    if not all(0.0 < dt <= 0.1 for dt in periods):
        parser.error(f"--dt: each control period must be in (0, 0.1] s, got {args.dt!r}")
    print("dt ms  robot         walk      pattern   wall ms/cycle  CPU ms/cycle  p99 wall ms")
    for dt in periods:
        for name in args.robots.split(","):
            robot = gf.load_robot(name)
            params = gf.default_params(robot)
            for walk in ("straight", "random"):
                report(name, walk, dt, compare(robot, params, walk, args.seconds, dt, args.repeats))


def compare(robot, params, walk: str, seconds: float, dt: float, repeats: int) -> dict[str, tuple]:
    """Best (by CPU) of ``repeats`` costs per pattern, the spline and the preview run interleaved."""
    best: dict[str, tuple[float, float, float]] = {}
    for _ in range(repeats):
        for pattern in ("spline", "preview"):  # interleaved: the machine's load falls on both alike
            cost = cycle_cost(robot, params, pattern, walk, seconds, dt)
            best[pattern] = min(best.get(pattern, cost), cost, key=lambda c: c[1])
    return best


def report(name: str, walk: str, dt: float, best: dict[str, tuple]) -> None:
    for pattern, (wall, cpu, p99) in best.items():
        print(f"{1e3 * dt:<6.0f} {name:<13} {walk:<9} {pattern:<9} {wall:>13.3f} {cpu:>13.3f} {p99:>12.3f}")
    extra = best["preview"][1] - best["spline"][1]
    print(f"{1e3 * dt:<6.0f} {name:<13} {walk:<9} preview − spline: {extra:+.3f} ms CPU per cycle", flush=True)


if __name__ == "__main__":
    main()
