"""The Cartesian pattern's frame (engine/frame.py): rows and concatenation."""

from __future__ import annotations

import numpy as np

from gaitforge.engine.frame import PatternFrame


def _frame(t0: float, n: int) -> PatternFrame:
    t = t0 + 0.01 * np.arange(n)
    xyz = np.column_stack([t, 2 * t, 3 * t])
    codes = np.array(["F"] * n)
    return PatternFrame(t, xyz, t, xyz + 1, xyz - 1, t, -t, 0 * t, 0 * t, codes, codes)


def test_a_row_is_a_one_sample_frame_and_frames_concatenate():
    frame = _frame(0.0, 5)
    assert len(frame) == 5
    row = frame.row(3)
    assert len(row) == 1 and row.t[0] == frame.t[3] and np.array_equal(row.hip[0], frame.hip[3])
    joined = PatternFrame.concat([frame, _frame(1.0, 2)])
    assert len(joined) == 7 and joined.t[5] == 1.0 and joined.lankle.shape == (7, 3)
