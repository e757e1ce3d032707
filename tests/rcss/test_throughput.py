"""``python -m gaitforge.rcss.throughput``: its arguments, the marching legs, the CPU clock, one real measurement."""

from __future__ import annotations

import os
import time

import pytest

from gaitforge.rcss.cycle import CYCLE_S
from gaitforge.rcss.throughput import cpu_seconds, main, marching_speeds, measure


def test_the_legs_march_as_the_derivative_of_the_sine() -> None:
    """Cycle k commands dq/dt = 0.2 · 2π · cos(2π · 1 Hz · k · 20 ms) to hip pitch and knee, sides in anti-phase."""
    assert marching_speeds(0) == "(lle3 1.2566)(rle3 -1.2566)(lle4 -1.2566)(rle4 1.2566)"  # 0.4π rad/s at t = 0
    assert marching_speeds(25) == "(lle3 -1.2566)(rle3 1.2566)(lle4 1.2566)(rle4 -1.2566)"  # 0.5 s later
    assert marching_speeds(50) == marching_speeds(0)  # 1 Hz: 50 cycles of 20 ms
    assert marching_speeds(10).startswith("(lle3 0.3883)")  # 0.4π · cos(2π · 0.2 s)


def test_cpu_seconds_of_this_process_grow_and_of_no_process_are_negative() -> None:
    before = cpu_seconds(os.getpid())
    end = time.process_time() + 0.05
    while time.process_time() < end:
        pass
    assert 0 <= before < cpu_seconds(os.getpid())
    assert cpu_seconds(2**22 + 12345) < 0  # above the kernel's pid limit: unreadable


@pytest.mark.parametrize("argv", [["--cycles", "0"], ["--warmup", "-1"], ["--repeats", "0"], ["--server", "x"],
                                  ["--server", "rcssservermj", "--wiggle"]])
def test_bad_arguments_exit_2(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2 and "error:" in capsys.readouterr().err


def test_wiggle_is_for_the_nao_only() -> None:
    with pytest.raises(ValueError, match=r"rcssserver3d only, not rcssservermj"):
        measure("rcssservermj", cycles=10, warmup=0, ground_truth=False, wiggle=True)


@pytest.mark.slow
def test_a_short_measurement_on_rcssserver3d() -> None:
    row = measure("rcssserver3d", cycles=200, warmup=20, ground_truth=True, wiggle=True)
    assert row["server"] == "rcssserver3d" and row["cycles"] == 200 and row["wiggle"] and row["ground_truth"]
    assert row["cycles_per_s"] > 10
    assert row["real_time_factor"] == pytest.approx(row["cycles_per_s"] * CYCLE_S, abs=0.01)
    assert 0 < row["start_s"] < 60 and row["agent_cpu_ms_per_cycle"] > 0
    assert row["server_cpu_ms_per_cycle"] is not None and row["server_cpu_ms_per_cycle"] > 0
