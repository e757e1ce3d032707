"""The engine's splines, solved directly: the same functions as :func:`~gaitforge.plan.splines.clamped_spline`.

The planner builds each spline once; the engine re-plans three every step, in
the control loop, where scipy's ``CubicSpline`` construction (≈ 0.25 ms each
with its input checks) would be most of a step's budget. A cubic spline with
end velocities and accelerations is one small linear system: on the knots of
``clamped_spline`` (the data knots plus one free knot in the first and the
last interval), unknowns four coefficients per piece, equations the values
at the data knots, C⁰, C¹, C² at every inner knot, and the two end
velocities and accelerations — 4m equations for m pieces. The result is a
:class:`scipy.interpolate.PPoly` (evaluation with derivatives, ``__call__(t, nu)``),
equal to ``clamped_spline``'s to rounding (tests/engine/test_fastspline.py).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import PPoly


def _knots(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The refined knots and, for each, the index of its data value (−1 for a free knot)."""
    if len(t) == 2:
        extra = t[0] + (t[1] - t[0]) * np.array([1 / 3, 2 / 3])
    else:
        extra = np.array([(t[0] + t[1]) / 2, (t[-2] + t[-1]) / 2])
    knots = np.concatenate([t[:1], extra[:1], t[1:-1], extra[1:], t[-1:]])
    if len(t) == 2:
        knots = np.array([t[0], extra[0], extra[1], t[1]])
        data = np.array([0, -1, -1, 1])
    else:
        data = np.concatenate([[0, -1], np.arange(1, len(t) - 1), [-1, len(t) - 1]])
    return knots, data


def c2_spline(t: ArrayLike, y: ArrayLike, velocity: tuple[float, float], acceleration: tuple[float, float]) -> PPoly:
    """The C² cubic spline through (t, y) with the given end velocities and accelerations."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    knots, data = _knots(t)
    m = knots.size - 1
    h = np.diff(knots)
    a = np.zeros((4 * m, 4 * m))
    b = np.zeros(4 * m)
    row = 0
    # piece i: c0 + c1 s + c2 s² + c3 s³, s = t − knot_i, columns 4i … 4i+3
    for i in range(m):
        for end, k in ((0, i), (1, i + 1)):
            if data[k] >= 0 and (end == 0 or k == m):  # each data value once: at a piece's start, or the last end
                a[row, 4 * i : 4 * i + 4] = [1.0, h[i], h[i] ** 2, h[i] ** 3] if end else [1.0, 0.0, 0.0, 0.0]
                b[row] = y[data[k]]
                row += 1
    for i in range(m - 1):  # continuity of value, slope and curvature at knot i + 1
        hi = h[i]
        a[row, 4 * i : 4 * i + 4] = [1.0, hi, hi * hi, hi**3]
        a[row, 4 * i + 4] = -1.0
        a[row + 1, 4 * i + 1 : 4 * i + 4] = [1.0, 2 * hi, 3 * hi * hi]
        a[row + 1, 4 * i + 5] = -1.0
        a[row + 2, 4 * i + 2 : 4 * i + 4] = [2.0, 6 * hi]
        a[row + 2, 4 * i + 6] = -2.0
        row += 3
    hl = h[-1]
    a[row, 1] = 1.0
    b[row] = velocity[0]
    a[row + 1, 4 * (m - 1) + 1 : 4 * m] = [1.0, 2 * hl, 3 * hl * hl]
    b[row + 1] = velocity[1]
    a[row + 2, 2] = 2.0
    b[row + 2] = acceleration[0]
    a[row + 3, 4 * (m - 1) + 2 : 4 * m] = [2.0, 6 * hl]
    b[row + 3] = acceleration[1]
    coefficients = np.linalg.solve(a, b).reshape(m, 4)[:, ::-1].T  # PPoly: highest power first
    return PPoly(np.ascontiguousarray(coefficients), knots, extrapolate=True)
