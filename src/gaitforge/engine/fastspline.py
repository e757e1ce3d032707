"""The engine's splines, solved directly: the same functions as :func:`~gaitforge.plan.splines.clamped_spline`.

The planner builds each spline once; the engine re-plans three every step, in
the control loop, where scipy's ``CubicSpline`` construction (≈ 0.25 ms each
with its input checks) would be most of a step's budget. A cubic spline with
end velocities and accelerations is one small linear system: on the knots of
``clamped_spline`` (the data knots plus one free knot in the first and the
last interval), unknowns four coefficients per piece, equations the values
at the data knots, C⁰, C¹, C² at every inner knot, and the two end
velocities and accelerations — 4m equations for m pieces. The matrix depends
on the knots only, so it is built once per knot vector (a walk re-plans on a
handful: the gait's key times), inverted once, and each spline is one product of
the inverse's relevant columns with its data. The result is a :class:`Cubic`, a
:class:`scipy.interpolate.PPoly` (evaluation with derivatives, ``__call__(t, nu)``)
that evaluates as ``PPoly`` does, term by term, without its per-call overhead,
equal to ``clamped_spline``'s to rounding (tests/engine/test_fastspline.py).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import PPoly


class Cubic(PPoly):
    """A piecewise cubic in ``PPoly``'s layout (``c`` (4, m), highest power first; breakpoints ``x``),
    extrapolated from its end pieces. :meth:`__call__` evaluates as ``PPoly`` does (on piece i, s = t − x_i,
    y = c₃ + c₂s + c₁s² + c₀s³ summed in that order, and the derivatives likewise), in NumPy without
    ``PPoly``'s checks; :meth:`state` gives (y, y', y'') at one time in plain floats."""

    @classmethod
    def of(cls, c: np.ndarray, x: np.ndarray, breaks: tuple[list[float], np.ndarray] | None = None) -> Cubic:
        """``PPoly.construct_fast(c, x, True)``, its attributes set directly (the array namespace it looks up
        per call is NumPy's, looked up once); ``breaks``: ``x``'s (list, inner breakpoints) when known (a knot
        vector's splines share them)."""
        self = _new(cls)
        self._c, self._x = np.ascontiguousarray(c), np.ascontiguousarray(x, dtype=float)
        self.axis, self.extrapolate, self._asarray = 0, True, _NUMPY_ASARRAY
        self._rows = self._c.T.tolist()  # per piece (c0, c1, c2, c3), for :meth:`state`
        self._breaks, self._inner = breaks if breaks is not None else _breaks(self._x)
        return self

    def _piece(self, t):
        # the inner breakpoints at or before t: the piece, the end pieces extended (PPoly's intervals)
        return self._inner.searchsorted(t, side="right")

    def __call__(self, t, nu: int = 0, extrapolate=None):
        if extrapolate is not None and extrapolate is not True:
            return PPoly.__call__(self, t, nu, extrapolate)
        t = np.asarray(t, dtype=float)
        i = self._piece(t)
        s = t - self._x[i]
        c = self._c.take(i, axis=1)  # the pieces' coefficients (ndarray.take: the same gather as [:, i], quicker)
        if nu == 0:
            s2 = s * s
            return ((c[3] + c[2] * s) + c[1] * s2) + c[0] * (s2 * s)
        if nu == 1:
            return (c[2] + (c[1] * s) * 2.0) + (c[0] * (s * s)) * 3.0
        if nu == 2:
            return c[1] * 2.0 + (c[0] * s) * 6.0
        if nu == 3:
            return c[0] * 6.0 + 0.0 * s
        if nu > 3:
            return np.zeros_like(s)
        return PPoly.__call__(self, t, nu)

    def _local(self, t: float) -> tuple[list[float], float]:
        """The piece's coefficients (c0, c1, c2, c3) and s = t − x_i at one time ``t`` (``__call__``'s piece)."""
        breaks = self._breaks
        i = len(breaks) - 2
        if t < breaks[i]:
            i = 0
            while i < len(breaks) - 2 and breaks[i + 1] <= t:
                i += 1
        return self._rows[i], t - breaks[i]

    def value(self, t: float) -> float:
        """y at one time ``t``, as ``__call__`` gives it, in plain floats."""
        (c0, c1, c2, c3), s = self._local(t)
        s2 = s * s
        return ((c3 + c2 * s) + c1 * s2) + c0 * (s2 * s)

    def state(self, t: float) -> tuple[float, float, float]:
        """(y, y', y'') at one time ``t``, as ``__call__`` gives them, in plain floats."""
        (c0, c1, c2, c3), s = self._local(t)
        s2 = s * s
        return (((c3 + c2 * s) + c1 * s2) + c0 * (s2 * s), (c2 + (c1 * s) * 2.0) + (c0 * s2) * 3.0,
                c1 * 2.0 + (c0 * s) * 6.0)  # fmt: skip


_new = object.__new__
_NUMPY_ASARRAY = PPoly.construct_fast(np.zeros((4, 1)), np.zeros(2))._asarray


def _breaks(x: np.ndarray) -> tuple[list[float], np.ndarray]:
    """The breakpoints as floats and the inner ones (:meth:`Cubic._piece`'s)."""
    return x.tolist(), np.ascontiguousarray(x[1:-1])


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


def _system(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The refined knots, the system matrix (4m, 4m), and which rows take which data value."""
    knots, data = _knots(t)
    m = knots.size - 1
    h = np.diff(knots)
    a = np.zeros((4 * m, 4 * m))
    rows, values = [], []
    row = 0
    # piece i: c0 + c1 s + c2 s² + c3 s³, s = t − knot_i, columns 4i … 4i+3
    for i in range(m):
        for end, k in ((0, i), (1, i + 1)):
            if data[k] >= 0 and (end == 0 or k == m):  # each data value once: at a piece's start, or the last end
                a[row, 4 * i : 4 * i + 4] = [1.0, h[i], h[i] ** 2, h[i] ** 3] if end else [1.0, 0.0, 0.0, 0.0]
                rows.append(row)
                values.append(data[k])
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
    a[row, 1] = 1.0  # the last four rows: the end velocities, then the end accelerations
    a[row + 1, 4 * (m - 1) + 1 : 4 * m] = [1.0, 2 * hl, 3 * hl * hl]
    a[row + 2, 2] = 2.0
    a[row + 3, 4 * (m - 1) + 2 : 4 * m] = [2.0, 6 * hl]
    return knots, a, np.array(rows), np.array(values)


_SYSTEMS: dict[tuple[float, ...], tuple[np.ndarray, np.ndarray, int, tuple]] = {}


def _basis(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, int, tuple]:
    """The refined knots, and the solution's linear map: the coefficients are ``B @ w`` with w the data
    values, then the end velocities and accelerations (B: A⁻¹'s columns of the rows that take them); the
    pieces; the knots' :func:`_breaks`."""
    knots, a, rows, values = _system(t)
    inverse = np.linalg.inv(a)
    basis = np.empty((a.shape[0], t.size + 4))
    basis[:, values] = inverse[:, rows]  # data value j's column: the row that takes it
    basis[:, t.size :] = inverse[:, -4:]
    return knots, basis, knots.size - 1, _breaks(knots)


def c2_spline(t: ArrayLike, y: ArrayLike, velocity: tuple[float, float], acceleration: tuple[float, float]) -> Cubic:
    """The C² cubic spline through (t, y) with the given end velocities and accelerations.

    The system A c = b is linear with b zero but for the data values and the four end conditions, so
    c = A⁻¹ b is a fixed linear map of those (built once per knot vector): one small product instead of a
    solve per spline (equal to ``np.linalg.solve`` to ≈ 1e-15 on the engine's knots; cond(A) ≈ 1e5)."""
    key = tuple(map(float, t))
    system = _SYSTEMS.get(key)
    if system is None:
        if len(_SYSTEMS) > 256:
            _SYSTEMS.clear()
        system = _SYSTEMS[key] = _basis(np.array(key))
    knots, basis, m, breaks = system
    w = [*map(float, y), float(velocity[0]), float(velocity[1]), float(acceleration[0]), float(acceleration[1])]
    coefficients = (basis @ w).reshape(m, 4)[:, ::-1].T  # PPoly: highest power first
    return Cubic.of(coefficients, knots, breaks)
