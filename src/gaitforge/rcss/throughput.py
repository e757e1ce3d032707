"""``python -m gaitforge.rcss.throughput``: sync cycles per wall second of one private server.

One trivial agent (it only answers ``(syn)``; the Nao stands still after a
beam, K1 is dropped at its spawn point) on a freshly launched server, in sync
mode without real-time pacing, so the server steps as fast as the two
processes can exchange messages. Reported: the start-up time (launch until
the ports listen), cycles per wall second over ``--cycles`` cycles after
``--warmup`` cycles, and the real-time factor (20 ms of simulated time per
cycle). The agent's parse of each message is included, as a real agent
would pay it.

A still robot is the cheap case: SimSpark lets ODE disable bodies at rest
(``setAutoDisableFlag(true)`` in spark.rb). ``--wiggle`` (rcssserver3d) makes
the legs march in place, every hip pitch and knee following
q(t) = 0.2 rad · sin(2π · 1 Hz · t) (commanded as its speed, dq/dt), so every
body keeps moving, as in a walk.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

from gaitforge.rcss.cycle import CYCLE_S
from gaitforge.rcss.framing import Connection
from gaitforge.rcss.perception import parse_perception
from gaitforge.servers.launcher import KINDS, launch


def marching_speeds(cycle: int) -> str:
    """Leg speeds (rad/s) for q = 0.2 sin(2π t), t = 20 ms · cycle: hip pitch and knee, the sides in anti-phase."""
    speed = 0.2 * 2 * math.pi * math.cos(2 * math.pi * CYCLE_S * cycle)
    return f"(lle3 {speed:.4f})(rle3 {-speed:.4f})(lle4 {-speed:.4f})(rle4 {speed:.4f})"


def measure(
    kind: str, cycles: int, warmup: int, ground_truth: bool, wiggle: bool = False
) -> dict[str, float | int | str | bool | None]:
    """Launch ``kind``, join with a trivial agent, time ``cycles`` sync cycles after ``warmup``."""
    if wiggle and kind != "rcssserver3d":
        raise ValueError(f"--wiggle drives the Nao's effectors: rcssserver3d only, not {kind}")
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
            for i in range(warmup):
                parse_perception(agent.recv(20.0))
                agent.send((marching_speeds(i) if wiggle else "") + "(syn)")
            server_cpu0 = cpu_seconds(server.pid)
            agent_cpu0 = time.process_time()
            begin = time.perf_counter()
            for i in range(warmup, warmup + cycles):
                parse_perception(agent.recv(20.0))
                agent.send((marching_speeds(i) if wiggle else "") + "(syn)")
            wall = time.perf_counter() - begin
            agent_cpu = time.process_time() - agent_cpu0
            server_cpu = cpu_seconds(server.pid) - server_cpu0
    rate = cycles / wall
    return {
        "server": kind,
        "ground_truth": ground_truth,
        "wiggle": wiggle,
        "cycles": cycles,
        "wall_s": round(wall, 3),
        "cycles_per_s": round(rate, 1),
        "real_time_factor": round(rate * CYCLE_S, 2),
        "start_s": round(started, 2),
        # CPU per cycle: the server process (utime + stime from /proc) and this agent process.
        "server_cpu_ms_per_cycle": round(1e3 * server_cpu / cycles, 3) if server_cpu >= 0 else None,
        "agent_cpu_ms_per_cycle": round(1e3 * agent_cpu / cycles, 3),
    }


def cpu_seconds(pid: int) -> float:
    """User + system CPU seconds of ``pid`` (Linux /proc); -1e9 where unreadable, so the difference is negative."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return -1e9
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m gaitforge.rcss.throughput", description=__doc__.splitlines()[0])
    parser.add_argument("--server", choices=KINDS, default="rcssserver3d")
    parser.add_argument("--cycles", type=int, default=3000, help="timed cycles (default 3000 = 60 simulated s)")
    parser.add_argument("--warmup", type=int, default=100)
    parser.add_argument("--repeats", type=int, default=1, help="fresh servers, one after another")
    parser.add_argument("--ground-truth", action="store_true")
    parser.add_argument("--wiggle", action="store_true", help="rcssserver3d: march the legs in place (see above)")
    args = parser.parse_args(argv)
    if args.cycles < 1 or args.warmup < 0 or args.repeats < 1:
        parser.error(f"--cycles must be >= 1, --warmup >= 0, --repeats >= 1; "
                     f"got {args.cycles}, {args.warmup}, {args.repeats}")  # fmt: skip
    if args.wiggle and args.server != "rcssserver3d":
        parser.error(f"--wiggle drives the Nao's effectors: rcssserver3d only, not {args.server}")
    for _ in range(args.repeats):
        print(json.dumps(measure(args.server, args.cycles, args.warmup, args.ground_truth, args.wiggle)), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
