"""The walk engine's cost per control cycle, and the MuJoCo loop with the engine against raw ``mj_step``.

    .venv/bin/python bench/engine.py [--repeats 3] [--seconds 30] [--mujoco-only]

Prints, for each robot (nao, nao-simspark, K1): the mean wall and CPU time
(``time.process_time``: this box is shared, so the CPU time is the steadier
figure) of one ``WalkEngine.step`` (20 ms cycle) over a 60 s straight walk and
over 60 s of random commands (every 2 s), with closed-loop sensors, and the
99th percentile of the wall times (the step boundaries); best of
``--repeats`` runs. Then, in the same process and interleaved with the plain
engine's runs: the extra cost per cycle of the capture-point step stabiliser
(``step_adjust``, ``--stabiliser step``: its check every cycle on an unpushed
walk), of the arm swing (nao-simspark, ``extra["arm_swing"]``: two more joints a cycle) and of
one 20 ms cycle of the ZMP preview controller
(:class:`~gaitforge.plan.preview.PreviewController`, the online step of the
preview pattern: the engine itself plans the thesis' splines and cannot run
that pattern, which is planned offline by :mod:`gaitforge.plan.preview_plan`).
Last, the simulated seconds per CPU second (and per wall second) of the MuJoCo loop, each best of
``--repeats`` interleaved runs: a bare ``mj_step`` loop (no Python per
physics step), the simulator playing a constant pose (``raw``: the runner's
per-step bookkeeping, no controller), the fixed-program player, and the walk
engine, and the engine's ratio to raw (and to the bare loop); beside them, the median over the rounds of
each engine run against the raw run just before it, and the engine's extra CPU µs per control tick (a load
that drifts between rounds moves both runs of a pair). ``--mujoco-only`` prints that table alone.
Goals (issues 11, 13): engine step ≤ 0.2 ms mean; the step stabiliser and the
preview step ≤ 0.1 ms extra per cycle; MuJoCo loop with the engine ≥ 80 % of
raw ``mj_step``.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time

import numpy as np

import gaitforge as gf
from gaitforge.engine import DEFAULT_GAINS, Sensors, WalkCommand, WalkEngine, walk_limits
from gaitforge.engine.navigate import RandomCommands
from gaitforge.sim.engine_driver import drive
from gaitforge.sim.program import constant_program, walk_program
from gaitforge.sim.runner import Simulator

SENSORS = Sensors(
    gyro=(0.01, -0.02, 0.0),
    accel=(0.1, 0.0, 9.8),
    orientation=(1.0, 0.0, 0.0, 0.0),
    foot_force=(20.0, 25.0),
    velocity=(0.1, 0.0, 0.0),
)
CYCLES = 3000  # 60 s at 20 ms


def engine_cost(robot_name: str, random: bool, step_adjust: bool = False,
                arm_swing: float = 0.0) -> tuple[float, float, float, int]:  # fmt: skip
    """(mean wall ms, mean CPU ms, p99 wall ms, pushes detected) of one 20 ms ``WalkEngine.step`` over a
    60 s walk. The sensors are :data:`SENSORS` with the torso's velocity as planned (the pattern's hip
    velocity of the last cycle, in the hip's heading): an unpushed walk, for the step stabiliser's check.
    ``arm_swing`` > 0: the engine also drives the shoulders (``extra["arm_swing"]``, engine/arm_swing.py)."""
    robot = gf.load_robot(robot_name)
    params = gf.default_params(robot)
    if arm_swing > 0.0:
        params = dataclasses.replace(params, extra={**params.extra, "arm_swing": arm_swing})
    engine = WalkEngine(robot, params, gains=DEFAULT_GAINS, step_adjust=step_adjust)
    source = RandomCommands(walk_limits(robot, params), seed=0) if random else None
    straight = WalkCommand(2 * params.step_length / params.period, 0.0, 0.0)
    commands = [source(k * 0.02, None) if source else straight for k in range(CYCLES)]
    wall, cpu = np.zeros(CYCLES), np.zeros(CYCLES)
    clock, process = time.perf_counter, time.process_time
    sensors, last = SENSORS, None
    for k, command in enumerate(commands):
        t0, c0 = clock(), process()
        engine.step(0.02, command, sensors)
        wall[k], cpu[k] = clock() - t0, process() - c0
        hip, yaw = engine.frame.hip[0], float(engine.frame.hip_yaw[0])
        if last is not None:
            vx, vy = (hip[0] - last[0]) / 0.02, (hip[1] - last[1]) / 0.02
            c, s = math.cos(yaw), math.sin(yaw)
            sensors = dataclasses.replace(SENSORS, velocity=(c * vx + s * vy, -s * vx + c * vy, 0.0))
        last = hip.copy()
    pushes = engine.report.pushes_detected
    return float(wall.mean() * 1e3), float(cpu.mean() * 1e3), float(np.quantile(wall, 0.99) * 1e3), pushes


def preview_cost(robot_name: str, cycles: int = CYCLES) -> float:
    """CPU ms of the preview controller's online steps per 20 ms cycle (two axes, the gait's dt, 1.6 s horizon;
    the hip height as the cart's, which the cost does not depend on)."""
    from gaitforge.plan.preview import PreviewController, preview_gains  # noqa: PLC0415

    robot = gf.load_robot(robot_name)
    params = gf.default_params(robot)
    gains = preview_gains(params.hip_height, params.dt)
    per_cycle = max(1, int(round(0.02 / params.dt)))
    rng = np.random.default_rng(0)
    window = rng.normal(scale=0.02, size=(gains.n_preview + 1, 2))
    controller = PreviewController(gains)
    t0 = time.process_time()
    for _ in range(cycles * per_cycle):
        controller.step(window)
    return (time.process_time() - t0) / cycles * 1e3


def best(runs: list[tuple[float, ...]]) -> tuple[float, ...]:
    return tuple(min(r[i] for r in runs) for i in range(len(runs[0])))


def bare_run(sim: Simulator, pose: np.ndarray, seconds: float) -> None:
    """``mj_step`` alone for ``seconds``, ``substeps`` at a time, the targets set once per tick."""
    import mujoco  # noqa: PLC0415

    m, d = sim.model, sim.data
    sim.put_down(pose)
    for _ in range(int(round(seconds / sim.control_dt))):
        d.ctrl[:] = pose
        mujoco.mj_step(m, d, nstep=sim.substeps)


def mujoco_rates(robot_name: str, seconds: float, repeats: int) -> dict[str, tuple[float, ...]]:
    """{bare mj_step, raw, program, engine: (simulated s per CPU s, per wall s)}, each the best of ``repeats``
    interleaved runs; and ``pairs``: (the median over the rounds of engine/raw per CPU s, of the engine's extra
    CPU µs per control tick over raw), each round's engine run against the raw run just before it (a load that
    drifts between rounds moves both)."""
    robot = gf.load_robot(robot_name)
    params = gf.default_params(robot)
    sim = Simulator(robot)
    stand = WalkEngine(robot, params).stand_angles()
    raw_program = constant_program(robot.leg_joint_names, stand)
    pose = sim._target_table(raw_program, 0)[0]
    program = walk_program(robot, params).program
    command = WalkCommand(2 * params.step_length / params.period)
    rates: dict[str, list[tuple[float, float]]] = {k: [] for k in ("bare", "raw", "program", "engine")}
    for _ in range(repeats):
        for player in ("bare", "program", "raw", "engine"):  # the engine right after raw: their ratio is paired
            c0, t0 = time.process_time(), time.perf_counter()
            if player == "bare":
                bare_run(sim, pose, seconds + 1.0)  # the runs below settle 1 s first
            elif player == "raw":
                sim.run(raw_program, seconds)
            elif player == "program":
                sim.run(program, seconds)
            else:
                drive(sim, WalkEngine(robot, params, gains=DEFAULT_GAINS), command, seconds)
            cpu, wall = time.process_time() - c0, time.perf_counter() - t0
            rates[player].append(((seconds + 1.0) / cpu, (seconds + 1.0) / wall))
    out: dict[str, tuple[float, ...]] = {k: (max(r[0] for r in v), max(r[1] for r in v)) for k, v in rates.items()}
    ticks = (seconds + 1.0) / sim.control_dt
    ratios = [e[0] / r[0] for e, r in zip(rates["engine"], rates["raw"])]
    extra = [(1.0 / e[0] - 1.0 / r[0]) * (seconds + 1.0) / ticks * 1e6 for e, r in zip(rates["engine"], rates["raw"])]
    out["pairs"] = (float(np.median(ratios)), float(np.median(extra)))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="runs of each case; the best is printed (3)")
    parser.add_argument("--seconds", type=float, default=30.0, help="simulated seconds per MuJoCo run (30)")
    parser.add_argument("--mujoco-only", action="store_true", help="only the MuJoCo loop's rates")
    args = parser.parse_args()
    if not args.mujoco_only:
        engine_costs(args.repeats)
    mujoco_table(args.seconds, args.repeats)


def engine_costs(repeats: int) -> None:
    """The engine's cycle, the step stabiliser's and the preview step's extra (the first two tables)."""
    print("walk engine, one 20 ms cycle (ms), best of", repeats, "[goal: mean <= 0.2]")
    print("  robot         commands          wall mean  CPU mean  p99 wall")
    for name in ("nao", "nao-simspark", "K1"):
        for random in (False, True):
            mean, cpu, p99, _ = best([engine_cost(name, random) for _ in range(repeats)])
            label = "random commands" if random else "straight"
            print(f"  {name:13s} {label:16s} {mean:9.3f} {cpu:9.3f} {p99:9.3f}")
    print("extra CPU ms per 20 ms cycle over the plain engine, same process, interleaved [goal: <= 0.1]")
    for name in ("nao", "nao-simspark"):
        plain, stepper, pushes = [], [], 0
        for _ in range(repeats):
            plain.append(engine_cost(name, False)[1])
            *_, cpu, _, pushes = engine_cost(name, False, step_adjust=True)
            stepper.append(cpu)
        extra = [s - p for s, p in zip(stepper, plain)]
        print(
            f"  {name:13s} step stabiliser (unpushed, straight, {pushes} pushes seen): +{np.median(extra):.3f} ms "
            f"median (runs {min(extra):+.3f} .. {max(extra):+.3f}; plain {min(plain):.3f}, with it "
            f"{min(stepper):.3f})"
        )
        if name == "nao-simspark":
            plain, swung = [], []
            for _ in range(repeats):
                plain.append(engine_cost(name, False)[1])
                swung.append(engine_cost(name, False, arm_swing=12.0)[1])
            extra = [s - p for s, p in zip(swung, plain)]
            print(f"  {name:13s} arm swing (extra.arm_swing 12): +{np.median(extra):.3f} ms median (runs "
                  f"{min(extra):+.3f} .. {max(extra):+.3f})")  # fmt: skip
        preview = [preview_cost(name) for _ in range(repeats)]
        print(
            f"  {name:13s} preview controller step: {min(preview):.3f} ms per cycle (best; the engine cannot run "
            f"the preview pattern, this is its online law alone)"
        )


def mujoco_table(seconds: float, repeats: int) -> None:
    """The MuJoCo loop's rates (the last table)."""
    print(
        f"MuJoCo loop, simulated s per CPU s (and per wall s), best of {repeats} interleaved {seconds:g} s "
        "runs [goal: engine/raw >= 0.80]; paired: the median over the rounds of each engine run against the raw "
        "run before it, and the engine's extra CPU µs per control tick"
    )
    print("  robot          bare mj_step  raw   program  engine  engine/raw  engine/bare  (wall: engine/raw, /bare)"
          "  paired engine/raw, extra µs/tick")  # fmt: skip
    for name in ("nao", "nao-simspark"):
        rates = mujoco_rates(name, seconds, repeats)
        (bare, bare_w), (raw, raw_w), (program, _), (engine, engine_w) = (rates[k] for k in ("bare", "raw", "program",
                                                                                             "engine"))  # fmt: skip
        ratio, extra = rates["pairs"]
        print(
            f"  {name:13s} {bare:10.1f} {raw:7.1f} {program:8.1f} {engine:7.1f} {engine / raw:10.2f} "
            f"{engine / bare:11.2f}   ({engine_w / raw_w:.2f}, {engine_w / bare_w:.2f})"
            f"                {ratio:.2f}, {extra:.0f}"
        )


if __name__ == "__main__":
    main()
