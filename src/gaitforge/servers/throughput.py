"""``python -m gaitforge.servers.throughput``: sync cycles per wall second of one private server.

One trivial agent (it only answers ``(syn)``; the Nao stands still after a
beam, K1 is dropped at its spawn point) on a freshly launched server, in sync
mode without real-time pacing, so the server steps as fast as the two
processes can exchange messages. Reported: the start-up time (launch until
the ports listen), cycles per wall second over ``--cycles`` cycles after
``--warmup`` cycles, and the real-time factor (20 ms of simulated time per
cycle). The agent's parse of each message is included, as a real agent
would pay it.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from gaitforge.rcss.framing import Connection
from gaitforge.rcss.perception import parse_perception
from gaitforge.servers.launch import KINDS, launch

CYCLE_S = 0.02


def measure(kind: str, cycles: int, warmup: int, ground_truth: bool) -> dict[str, float | int | str | bool]:
    """Launch ``kind``, join with a trivial agent, time ``cycles`` sync cycles after ``warmup``."""
    t0 = time.monotonic()
    with launch(kind, ground_truth=ground_truth) as server:
        started = time.monotonic() - t0
        with Connection.connect(port=server.agent_port, timeout=20.0) as agent:
            if kind == "rcssserver3d":
                agent.send("(scene rsg/agent/nao/nao.rsg)")
                parse_perception(agent.recv(20.0))
                agent.send("(init (unum 1)(teamname T))(syn)")
                parse_perception(agent.recv(20.0))
                agent.send("(beam -5 0 0)(syn)")
            else:
                agent.send("(init K1 T 1)")
            for _ in range(warmup):
                parse_perception(agent.recv(20.0))
                agent.send("(syn)")
            begin = time.perf_counter()
            for _ in range(cycles):
                parse_perception(agent.recv(20.0))
                agent.send("(syn)")
            wall = time.perf_counter() - begin
    rate = cycles / wall
    return {
        "server": kind,
        "ground_truth": ground_truth,
        "cycles": cycles,
        "wall_s": round(wall, 3),
        "cycles_per_s": round(rate, 1),
        "real_time_factor": round(rate * CYCLE_S, 2),
        "start_s": round(started, 2),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m gaitforge.servers.throughput", description=__doc__.splitlines()[0])
    parser.add_argument("--server", choices=KINDS, default="rcssserver3d")
    parser.add_argument("--cycles", type=int, default=3000, help="timed cycles (default 3000 = 60 simulated s)")
    parser.add_argument("--warmup", type=int, default=100)
    parser.add_argument("--repeats", type=int, default=1, help="fresh servers, one after another")
    parser.add_argument("--ground-truth", action="store_true")
    args = parser.parse_args(argv)
    if args.cycles < 1 or args.warmup < 0 or args.repeats < 1:
        parser.error(f"--cycles must be >= 1, --warmup >= 0, --repeats >= 1; "
                     f"got {args.cycles}, {args.warmup}, {args.repeats}")  # fmt: skip
    for _ in range(args.repeats):
        print(json.dumps(measure(args.server, args.cycles, args.warmup, args.ground_truth)), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
