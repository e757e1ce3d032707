"""A fixed walk program: its checks, its length, and resampling onto the 20 ms cycle."""

from __future__ import annotations

import numpy as np
import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.rcss.cycle import CYCLE_S
from gaitforge.rcss.program import CycleProgram, resample


def test_a_program_is_float_rows_one_cycle_apart() -> None:
    angles = [[0, 1], [2, 3], [4, 5]]  # integers and lists are accepted and stored as float arrays
    program = CycleProgram(names=("a", "b"), angles=angles, velocities=np.zeros((3, 2)))
    assert isinstance(program.angles, np.ndarray) and program.angles.dtype == float
    assert len(program) == 3 and program.duration == pytest.approx(3 * CYCLE_S)


@pytest.mark.parametrize(
    ("angles", "velocities", "dt", "message"),
    [
        (np.zeros((3, 2)), np.zeros((3, 2)), CYCLE_S, r"angles must be \(n, 1\), got \(3, 2\)"),
        (np.zeros((0, 1)), np.zeros((0, 1)), CYCLE_S, r"angles must be \(n, 1\), got \(0, 1\)"),
        (np.zeros((3, 1)), np.zeros((2, 1)), CYCLE_S, r"velocities \(2, 1\) differ from angles \(3, 1\)"),
        (np.full((3, 1), np.nan), np.zeros((3, 1)), CYCLE_S, "must be finite"),
        (np.zeros((3, 1)), np.full((3, 1), np.inf), CYCLE_S, "must be finite"),
        (np.zeros((3, 1)), np.zeros((3, 1)), 0.01, r"samples must be 0.02 s apart \(one cycle\), got dt = 0.01"),
    ],
)
def test_bad_programs_are_one_line_errors(angles, velocities, dt: float, message: str) -> None:
    with pytest.raises(GaitforgeError, match=message):
        CycleProgram(names=("a",), angles=angles, velocities=velocities, dt=dt)


def test_resample_to_the_cycle() -> None:
    t = np.arange(0, 1.0001, 0.01)
    out = resample(t, np.column_stack([t, 2 * t]))
    assert out.shape == (51, 2) and out[-1, 1] == pytest.approx(2.0)
    assert out[:, 0] == pytest.approx(np.arange(51) * CYCLE_S)  # linear values stay exact on the new grid


def test_resample_interpolates_between_samples_from_the_first_time() -> None:
    t = np.array([1.0, 1.05, 1.1])
    values = np.array([[0.0], [1.0], [0.0]])
    out = resample(t, values)  # grid 1.00, 1.02, ..., 1.10
    assert out[:, 0] == pytest.approx([0.0, 0.4, 0.8, 0.8, 0.4, 0.0])
