"""The agent against a real rcssservermj (MuJoCo) with Booster's K1, for 60 simulated seconds.

The server runs in sync mode without real time or rendering on a free
loopback port, in a temporary folder (it writes ``console.log`` there), and
is killed (its whole process group) whatever happens. About 3,000 cycles:
15-20 s of wall time.
"""

from __future__ import annotations

import contextlib
import importlib.util
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from gaitforge.cli import main

pytestmark = pytest.mark.slow

#: The agent walks K1 with the shipped gait (src/gaitforge/gaits/K1-rcssservermj.json, docs/rcss.md)
#: when no --params is given: flat-footed, 8 cm steps every 0.25 s (T = 0.5 s), ankle-roll gyro damping.
K1_GAIT: list[str] = []


def _server_script() -> str:
    if importlib.util.find_spec("rcsssmj") is None:
        pytest.skip("rcsssmj is not installed (pip install 'gaitforge[rcss]')")
    found = shutil.which("rcssservermj") or str(Path(sys.executable).parent / "rcssservermj")
    assert Path(found).exists(), "rcsssmj is installed but its rcssservermj script is not on PATH or beside python"
    return found


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


@pytest.fixture(scope="module")
def rcssservermj(tmp_path_factory: pytest.TempPathFactory) -> Iterator[int]:
    """A running server; yields its agent port."""
    script = _server_script()
    folder = tmp_path_factory.mktemp("rcssservermj")
    agent_port, monitor_port = _free_port(), _free_port()
    log = (folder / "server.out").open("w")
    proc = subprocess.Popen(
        [script, "--host", "127.0.0.1", "--aport", str(agent_port), "--mport", str(monitor_port),
         "--sync", "--no-realtime", "--no-render"],
        cwd=folder, stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
    )  # fmt: skip
    try:
        _wait_until_ready(proc, agent_port, folder / "console.log")
        yield agent_port
    finally:
        _stop(proc)
        log.close()


def _wait_until_ready(proc: subprocess.Popen, port: int, console: Path, timeout: float = 60.0) -> None:
    """Until the port accepts connections and the simulation loop runs.

    rcsssmj 0.2.1 crashes if an agent's init arrives before the first
    simulation step (its audio engine has no arrays yet), so wait for the
    loop's log line, then a little more.
    """
    deadline = time.monotonic() + timeout
    listening = False
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            pytest.fail(f"rcssservermj exited with status {proc.returncode} before listening")
        if not listening:
            with contextlib.suppress(OSError), socket.create_connection(("127.0.0.1", port), timeout=0.5):
                listening = True
        if listening and console.exists() and "update loop" in console.read_text(errors="replace"):
            time.sleep(0.5)
            return
        time.sleep(0.05)
    pytest.fail(f"rcssservermj did not start within {timeout:.0f} s")


def _stop(proc: subprocess.Popen) -> None:
    """Kill the server's process group: SIGTERM, then SIGKILL."""
    for sig, wait in ((signal.SIGTERM, 5.0), (signal.SIGKILL, 5.0)):
        if proc.poll() is not None:
            return
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, sig)
        with contextlib.suppress(subprocess.TimeoutExpired):
            proc.wait(wait)


@pytest.fixture(scope="module")
def k1_run(rcssservermj: int, tmp_path_factory: pytest.TempPathFactory) -> dict:
    out = tmp_path_factory.mktemp("agent")
    code = main(["agent", "--server", "rcssservermj", "--port", str(rcssservermj), "--robot", "K1",
                 "--duration", "60", "--out", str(out), *K1_GAIT])  # fmt: skip
    summary = json.loads((out / "summary.json").read_text())
    summary["exit_code"] = code
    return summary


def test_k1_runs_60_simulated_seconds(k1_run: dict) -> None:
    assert k1_run["exit_code"] == 0, k1_run["reason"]
    assert k1_run["complete"] is True and k1_run["server"] == "rcssservermj" and k1_run["robot"] == "K1"
    assert k1_run["cycles"] == 3000 and k1_run["time_s"] == pytest.approx(60.0)
    assert k1_run["play_mode"] == "BeforeKickOff"
    assert k1_run["skipped_messages"] == 0 and k1_run["malformed_parts"] == 0
    assert "walk engine" in k1_run["program"] and k1_run["player"] == "engine"


def test_k1_counts_add_up(k1_run: dict) -> None:
    walks = k1_run["walks"]
    assert walks, "the robot never started walking"
    assert k1_run["falls"] == sum(w["ended"] == "fall" for w in walks)
    assert k1_run["rebeams"] == sum(w["ended"] == "field end" for w in walks)
    assert k1_run["steps"] == sum(w["steps"] for w in walks) > 0
    assert k1_run["distance_m"] == pytest.approx(sum(w["distance_m"] for w in walks), abs=1e-5)
    assert k1_run["speed_mps"] == pytest.approx(k1_run["distance_m"] / 60.0, abs=1e-6)
    assert k1_run["walking_s"] <= 60.0


def test_k1_walks_forward_without_falling(k1_run: dict) -> None:
    # Measured here with the shipped gait (2026-12-23): 232 steps, 0 falls, 22.6-22.7 m (0.377 m/s) in 60 s;
    # the T = 0.6 s gait before it walked 16.7-17.6 m (193 steps), the T = 1.5 s one about 6.8 m, so
    # 20 m fails on a regression to either.
    assert k1_run["falls"] == 0
    assert k1_run["distance_m"] > 20.0
    assert k1_run["steps"] >= 220
