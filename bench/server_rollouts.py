"""Server roll-out throughput: roll-outs per second with 1 and 2 server workers (issue 12: ≥ 1.6×).

Each roll-out is one :class:`gaitforge.optimize.server_objectives.ServerObjective`
roll-out of the default ``nao-simspark`` gait (closed loop) on rcssserver3d: a
fresh agent connection, beam with the seed's jitter, 1.5 s stand, ``--horizon``
s of walking (4 s by default: the default gait stays up that long, so every
roll-out does the same work, 275 cycles). The roll-outs run on the process
backend, one server per worker, exactly as in ``gaitforge optimize
--objective server-speed``. A warm-up batch launches the workers and their
servers first; then batches of ``--rollouts`` are timed in wall seconds,
alternating 1 and 2 workers ``--repeats`` times; the best batch of each counts
(other work on the machine only ever slows a batch down). The load average is
printed beside it: on a machine shared with other jobs the ratio is a lower bound.

Run: ``.venv/bin/python bench/server_rollouts.py [--rollouts 16] [--horizon 4] [--repeats 2]``
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from gaitforge.engine.stabiliser import DEFAULT_GAINS
from gaitforge.optimize.backends import make_backend
from gaitforge.optimize.server_objectives import ServerObjective, ServerSettings
from gaitforge.optimize.sim_space import DEFAULT_SEARCH, vector_of
from gaitforge.plan.params import resolve_params
from gaitforge.robot import load_robot


def batch(backend, objective: ServerObjective, x: np.ndarray, n: int, first_seed: int) -> tuple[float, np.ndarray]:
    """Wall seconds for ``n`` roll-outs (one per candidate, seeds from ``first_seed``), and their scores."""
    X = np.tile(x, (n, 1))
    start = time.perf_counter()
    scores = backend.map(objective, X, list(range(first_seed, first_seed + n)))
    return time.perf_counter() - start, scores


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rollouts", type=int, default=16, help="roll-outs per timed batch (default 16)")
    parser.add_argument("--horizon", type=float, default=4.0, help="walking seconds per roll-out (default 4)")
    parser.add_argument("--repeats", type=int, default=2, help="timed batches per worker count (default 2)")
    args = parser.parse_args()
    robot = load_robot("nao-simspark")
    params = resolve_params(robot, None, dt=0.02).with_default_feedback(DEFAULT_GAINS)
    objective = ServerObjective(robot, params, DEFAULT_SEARCH, ServerSettings(horizon=args.horizon, rollouts=1))
    x = vector_of(params, DEFAULT_SEARCH)
    cycles = int(round((args.horizon + 1.5) / 0.02))
    backends = {n: make_backend("process", n) for n in (1, 2)}
    best: dict[int, float] = {}
    try:
        for n, backend in backends.items():  # warm-up: spawn the workers, import, launch their servers
            batch(backend, objective, x, 2 * n, 10_000)
        seed = 0
        for _ in range(args.repeats):
            for n, backend in backends.items():
                load = os.getloadavg()[0]
                wall, scores = batch(backend, objective, x, args.rollouts, seed)
                seed += args.rollouts
                rate = args.rollouts / wall
                best[n] = max(best.get(n, 0.0), rate)
                falls = int(np.sum(scores < -0.5))
                print(f"{n} worker(s): {args.rollouts} roll-outs of {cycles} cycles in {wall:6.2f} s = "
                      f"{rate:5.2f} roll-outs/s ({rate * cycles:5.0f} cycles/s), {falls} fell, "
                      f"load average {load:.2f}")
    finally:
        for backend in backends.values():
            backend.close()
    print(f"best: 1 worker {best[1]:.2f} roll-outs/s, 2 workers {best[2]:.2f} roll-outs/s, "
          f"speed-up {best[2] / best[1]:.2f}x (goal >= 1.6x) on {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
