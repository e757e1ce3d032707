"""Simulation speed: the measuring loop against the raw ``mj_step`` rate of the same model.

Goals (issue 6): the Nao walk runs ≥ 50× real time on one core, and the
simulation loop (servo targets, contact forces and CoP, steps, falls, energy
every physics step) reaches ≥ 85 % of the raw rate: a bare loop that only
sets the same servo targets each control tick and calls ``mj_step``.
Both play the same walk (C1 joins: it walks without falling, so both do the
same physics), best of 5 interleaved runs of 60 s simulated time each (plus
the 1 s settle), timed in CPU seconds of this process (``time.process_time``)
so that other work on the machine does not blur the ratio; "x real time" is
simulated seconds per CPU second on one core.
Run: ``.venv/bin/python bench/sim_speed.py``
"""

from __future__ import annotations

import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from gaitforge.plan import default_params  # noqa: E402
from gaitforge.robot import load_robot  # noqa: E402
from gaitforge.sim.program import walk_program  # noqa: E402
from gaitforge.sim.runner import Simulator  # noqa: E402

DURATION = 60.0
REPEATS = 5


def raw_rate(sim: Simulator, table: np.ndarray, settle_ticks: int) -> float:
    """Simulated seconds (settle included) per CPU second of the bare loop."""
    m, d = sim.model, sim.data
    start = time.process_time()
    sim.put_down(table[0])
    for _ in range(settle_ticks):
        mujoco.mj_step(m, d, nstep=sim.substeps)
    ctrl = d.ctrl
    for row in table:
        ctrl[:] = row
        mujoco.mj_step(m, d, nstep=sim.substeps)
    return (len(table) + settle_ticks) * sim.control_dt / (time.process_time() - start)


def loop_rate(sim: Simulator, program) -> tuple[float, object]:
    """Simulated seconds (settle included) per CPU second of :meth:`Simulator.run`, and its result."""
    start = time.process_time()
    result = sim.run(program, DURATION)
    return (DURATION + 1.0) / (time.process_time() - start), result


def main() -> None:
    for name in ("nao", "nao-thesis", "nao-simspark"):
        robot = load_robot(name)
        walk = walk_program(robot, default_params(robot, smoothness="C1"))
        sim = Simulator(robot)
        ticks = int(round(DURATION / sim.control_dt))
        table = np.tile(sim.rest, (ticks, 1))
        columns = [sim.act_index[n] for n in walk.program.names]
        table[:, columns] = walk.program.at(np.arange(ticks) * sim.control_dt)
        if sim.shared:
            table[:, sim.shared[0]] = table[:, sim.shared[1]]
        raws, ours = [], []
        for _ in range(REPEATS):  # interleaved, so both see the same machine
            raws.append(raw_rate(sim, table, int(round(1.0 / sim.control_dt))))
            rate, r = loop_rate(sim, walk.program)
            ours.append(rate)
        raw, ours = max(raws), max(ours)
        print(
            f"{name:<13} {DURATION:.0f} s walk, control {sim.control_dt * 1000:.0f} ms: loop {ours:6.1f}x real time "
            f"(goal >= 50x) | raw mj_step {raw:6.1f}x | loop/raw {ours / raw:6.1%} (goal >= 85%) | "
            f"{r.steps} steps, {r.falls} falls, {r.speed_mps:.3f} m/s"
        )


if __name__ == "__main__":
    main()
