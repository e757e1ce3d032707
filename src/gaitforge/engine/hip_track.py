"""The hip's track over one step (:class:`HipSegment`) and the thesis' periodic state it ends in.

The pattern generator (:mod:`gaitforge.engine.pattern`) plans one segment a step: x, y and yaw splines in
the support ankle's frame, from the hip's current state to :func:`periodic_end_state`, the state the thesis'
periodic splines (3.12, 3.18) have at the end of a step of that advance.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.interpolate import CubicSpline, PPoly

from gaitforge.engine.fastspline import Cubic, c2_spline
from gaitforge.engine.footsteps import Pose2
from gaitforge.plan.params import GaitParams
from gaitforge.plan.splines import clamped_spline, periodic_spline

#: A track's state at one instant: (position, velocity, acceleration).
State = tuple[float, float, float]


def periodic_end_state(params: GaitParams, advance_x: float, width: float, support_sign: float) -> tuple[State, State]:
    """The thesis' periodic hip state (x, y) at the end of a step with forward advance ``advance_x``.

    x: the de-trended periodic spline of 3.12 through ``d_xs·r − a``, ``−d_xe·r − 2·k1·a``
    (r = a / Ds), plus the mean rate 2a/T; y: the periodic spline of 3.18 for the
    ankle distance ``width``, at T/2, signed by the support foot (+1 left).
    Both are returned in the support ankle's frame at the step's end.
    """
    period = params.period
    k1 = params.key_times[0]
    ds = params.step_length
    r = advance_x / ds if ds > 0 else 0.0
    xs, xe = params.d_xs * r, params.d_xe * r
    hx = periodic_spline([0.0, k1 * period, period / 2], [xs - advance_x, -xe - 2 * k1 * advance_x, xs - advance_x])
    half = period / 2
    x_state = (xs, float(hx(half, 1)) + 2 * advance_x / period, float(hx(half, 2)))
    hy = _lateral_spline(params, width)
    y_state = (-support_sign * params.d_ys, support_sign * float(hy(half, 1)), support_sign * float(hy(half, 2)))
    return x_state, y_state


def _lateral_spline(params: GaitParams, width: float) -> CubicSpline:
    """The thesis' periodic lateral hip spline (3.18), left support first, about the midline."""
    k1, k2 = params.key_times[0], params.key_times[1]
    half = width / 2
    values = [-half + params.d_ys, half - params.d_ym, half - params.d_ye, half - params.d_ys,
              -half + params.d_ym, -half + params.d_ye, -half + params.d_ys]  # fmt: skip
    return periodic_spline(params.period * np.array([0.0, k1, k2, 0.5, 0.5 + k1, 0.5 + k2, 1.0]), values)


_END_BASES: dict[tuple, tuple] = {}  # end_basis by what it depends on (six floats a gait: never cleared)


def end_basis(params: GaitParams, width: float) -> tuple:
    """:meth:`PatternGenerator._periodic_end_linear`'s rates and curvatures at T/2 (built once per gait timing, sway
    keys and width: an engine per walk would otherwise build three scipy splines at its first step)."""
    k1, half = params.key_times[0], params.period / 2
    key = (params.period, tuple(params.key_times), params.d_ys, params.d_ym, params.d_ye, width)
    if key not in _END_BASES:
        knots = [0.0, k1 * params.period, half]
        b0, b1 = periodic_spline(knots, [1.0, 0.0, 1.0]), periodic_spline(knots, [0.0, 1.0, 0.0])
        hy = _lateral_spline(params, width)
        _END_BASES[key] = ([float(b0(half, nu)) for nu in (1, 2)], [float(b1(half, nu)) for nu in (1, 2)],
                           float(hy(half, 1)), float(hy(half, 2)))  # fmt: skip
    return _END_BASES[key]


def c1_spline(t, y, velocity: tuple[float, float], acceleration: tuple[float, float]) -> CubicSpline:
    """C¹ (the thesis' plain joins): the clamped spline with end velocities only."""
    return clamped_spline(t, y, velocity, None)


#: The hip's yaw track of a segment: unused (the trunk's heading bisects the feet's), kept at 0.
#: The zero track (0 at every time, with its rates): a hip axis or yaw that does not move.
ZERO_TRACK = c2_spline([0.0, 1.0], [0.0, 0.0], (0.0, 0.0), (0.0, 0.0))


class HipSegment:
    """The hip over one step: x, y, yaw splines in the support ankle's frame (``frame``), local time from ``t0``."""

    def __init__(self, t0: float, duration: float, frame: Pose2, x: PPoly, y: PPoly, yaw: PPoly) -> None:
        self.t0, self.duration, self.frame = float(t0), float(duration), frame
        self.t1 = self.t0 + self.duration  # the end (an attribute: the engine reads it every cycle)
        self.x, self.y, self.yaw = x, y, yaw
        self._c, self._s = math.cos(frame.yaw), math.sin(frame.yaw)

    def evaluate(self, t: np.ndarray, nu: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """World (x, y, yaw) of the hip at times ``t`` (clamped to the segment), or their ``nu``-th derivative."""
        tau = np.minimum(np.maximum(np.asarray(t, dtype=float) - self.t0, 0.0), self.duration)  # np.clip's
        lx, ly, lyaw = self.x(tau, nu), self.y(tau, nu), self.yaw(tau, nu)
        c, s = self._c, self._s
        wx, wy = c * lx - s * ly, s * lx + c * ly
        if nu == 0:
            return wx + self.frame.x, wy + self.frame.y, lyaw + self.frame.yaw
        return wx, wy, lyaw

    def evaluate_xy(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World (x, y) of the hip at times ``t``: :meth:`evaluate`'s first two, without the yaw track."""
        tau = np.minimum(np.maximum(np.asarray(t, dtype=float) - self.t0, 0.0), self.duration)  # np.clip's
        lx, ly = self.x(tau), self.y(tau)
        c, s = self._c, self._s
        return (c * lx - s * ly) + self.frame.x, (s * lx + c * ly) + self.frame.y

    def end_state(self) -> tuple[State, State, State]:
        """World (x, y, yaw) states (position, velocity, acceleration) at the segment's end."""
        return self.state(self.t1)

    def state(self, t: float) -> tuple[State, State, State]:
        """World (x, y, yaw) states (position, velocity, acceleration) at one time ``t``: what
        :meth:`evaluate` gives for ``nu`` = 0, 1, 2, in plain floats (one step's start needs nine numbers)."""
        tau = min(max(float(t) - self.t0, 0.0), self.duration)
        local = [sp.state(tau) if isinstance(sp, Cubic) else tuple(float(sp(tau, nu)) for nu in range(3))
                 for sp in (self.x, self.y, self.yaw)]  # fmt: skip
        c, s = self._c, self._s
        x = [c * a - s * b for a, b in zip(local[0], local[1])]
        y = [s * a + c * b for a, b in zip(local[0], local[1])]
        yaw = local[2]
        frame = self.frame
        return ((x[0] + frame.x, x[1], x[2]), (y[0] + frame.y, y[1], y[2]), (yaw[0] + frame.yaw, yaw[1], yaw[2]))


def to_frame(states: tuple[State, State, State], frame: Pose2) -> tuple[State, State, State]:
    """World (x, y, yaw) states in ``frame`` (positions shifted and rotated, rates rotated)."""
    (x, y, yaw) = states
    c, s = math.cos(frame.yaw), math.sin(frame.yaw)
    local = []
    for nu in range(3):
        dx, dy = (x[nu] - frame.x, y[nu] - frame.y) if nu == 0 else (x[nu], y[nu])
        local.append((c * dx + s * dy, -s * dx + c * dy))
    yaw_local = (yaw[0] - frame.yaw, yaw[1], yaw[2])
    return (tuple(v[0] for v in local), tuple(v[1] for v in local), yaw_local)  # type: ignore[return-value]
