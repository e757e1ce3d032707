"""A swing re-timed within the joints' speed limit: the same path of joint angles, played so no joint
outruns its servo.

A fast gait's swing asks the leg's joints for peaks of 2–2.6 times their mean speed over the swing (the
thesis' splines start and end each phase at rest), and a server caps them (rcssserver3d: 6.14 rad/s);
the joint then lags its plan exactly where the plan is fastest. The swing leg's joint path q(s) over the
samples s = a…b of one step is kept and re-timed: with the planned pace ν(s) = max_j |dq_j/ds| / v_max
(the time each sample needs at the limit, in samples), each sample takes

    w(s) = max(c, ν(s)),    Σ_s w(s) = b − a     (c by bisection; the swing keeps its duration)

so the joints run at the limit where the plan was faster and at the plan's pace elsewhere (scaled by c
so the whole still ends on time); where even Σ ν > b − a (the mean speed itself is over the limit) the
pace is ν scaled down to fit: a constant speed, as close to the limit as the duration allows. The
angles are read off the path at the new times by linear interpolation; the first and last samples stay.
At a constant pace a turn of the path (the knee's most folded sample) may fall between two samples and be
cut short by up to the distance one sample covers.
"""

from __future__ import annotations

import numpy as np


def retime_span(angles: np.ndarray, columns: list[int], start: int, stop: int, max_speed: float,
                dt: float) -> np.ndarray:  # fmt: skip
    """``angles`` (n, m) with the ``columns`` re-timed over samples ``start``…``stop`` (inclusive) so their
    speed stays within ``max_speed`` (rad/s) where the span's duration allows (see the module docstring).
    Returns a new array; the other columns and samples are unchanged."""
    out = np.array(angles, dtype=float, copy=True)
    if stop - start < 2 or not columns:
        return out
    path = out[start:stop + 1][:, columns]
    steps = np.abs(np.diff(path, axis=0)).max(axis=1)  # rad per sample, for each of the span's intervals
    need = steps / (max_speed * dt)  # samples each interval needs at the limit
    total = float(stop - start)
    weights = _paced(need, total)
    if weights is None:
        return out
    elapsed = np.concatenate([[0.0], np.cumsum(weights)])  # new time (samples) at each old sample
    elapsed *= total / elapsed[-1]
    grid = np.arange(stop - start + 1, dtype=float)
    old = np.interp(grid, elapsed, grid)  # the path position shown at each new sample
    for k, col in enumerate(columns):
        out[start + 1:stop, col] = np.interp(old[1:-1], grid, path[:, k])
    return out


def retime_swing(angles: np.ndarray, codes: np.ndarray, columns: list[int], max_speed: float,
                 dt: float) -> np.ndarray:  # fmt: skip
    """:func:`retime_span` over a step's table for the swing leg's ``columns``: from the sample before its
    foot leaves the flat (``codes`` ≠ "F", the first row being the one before now) to its last sample."""
    moving = np.flatnonzero(codes[1:] != "F") + 1
    if moving.size < 3:
        return angles
    return retime_span(angles, columns, int(moving[0]) - 1, int(moving[-1]), max_speed, dt)


def _paced(need: np.ndarray, total: float) -> np.ndarray | None:
    """Each interval's duration (samples): max(c, need) summing to ``total``; None when nothing is too fast."""
    if need.max() <= 1.0:
        return None
    if need.sum() >= total:  # the mean speed itself is over the limit: a constant pace (rescaled by the caller)
        return need
    low, high = 0.0, 1.0
    for _ in range(60):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if np.maximum(mid, need).sum() < total else (low, mid)
    return np.maximum(high, need)
