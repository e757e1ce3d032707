"""The servers' cycle: 20 ms, as the captured perceptions of both servers show on their clocks."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from gaitforge.rcss.cycle import CYCLE_S
from gaitforge.rcss.fakeserver import read_capture

SAMPLES = Path(__file__).resolve().parents[1] / "data" / "samples"


@pytest.mark.parametrize("capture", ["rcssservermj-k1-perceptions.txt", "rcssserver3d-nao-perceptions.txt"])
def test_consecutive_perceptions_are_one_cycle_apart(capture: str) -> None:
    times = [float(m.group(1)) for text in read_capture(SAMPLES / capture)
             if (m := re.search(r"\(time \(now ([-\d.]+)\)\)", text))]  # fmt: skip
    steps = [b - a for a, b in zip(times, times[1:]) if b > a]
    assert steps, f"no consecutive server times in {capture}"
    assert min(steps) == pytest.approx(CYCLE_S, abs=0.005)  # each server's clock ticks by one cycle
    assert CYCLE_S == 0.02
