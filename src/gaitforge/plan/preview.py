"""ZMP preview control: the centre of mass from a ZMP reference inside the feet (Kajita et al. 2003).

The thesis' hip splines are judged by the ZMP but not planned from it. This
module plans the other way round, beside the splines: from the footsteps, a
ZMP reference that stays inside the support region; from that reference, the
centre of mass by preview control of the cart-table model; from the CoM, the
hip centre; the legs then follow from the hip and the (unchanged) feet.

The cart-table model
--------------------
The robot is a cart of mass M on a massless table, the cart at constant
height z_c (the CoM height). Per horizontal axis, with state
x = (x, ẋ, ẍ) and the jerk u = d³x/dt³ as input, the ZMP is (Kajita et al.
2003, the cart-table model)::

    p = x − (z_c / g) ẍ

and with u held constant over each interval dt the exact discrete system is
(ibid.)::

    x_{k+1} = A x_k + b u_k,   p_k = c x_k
    A = [[1, dt, dt²/2], [0, 1, dt], [0, 0, 1]],   b = (dt³/6, dt²/2, dt)ᵀ,
    c = (1, 0, −z_c/g)

Preview control (Kajita et al. 2003, after Katayama et al. 1985) minimises
J = Σ_k Q_e e_k² + R Δu_k² with e_k = p_k − p^ref_k, and gives::

    u_k = −G_i Σ_{i≤k} e_i − G_x x_k − Σ_{j=1..N} G_d(j) p^ref_{k+j}

The gains come from the augmented (incremental) system
x̃ = (e_k, Δx_k) with Ã = [[1, cA], [0, A]], B̃ = [cb; b], Q̃ = diag(Q_e, 0):
P is the solution of the discrete algebraic Riccati equation
P = ÃᵀPÃ − ÃᵀPB̃ (R + B̃ᵀPB̃)⁻¹ B̃ᵀPÃ + Q̃ (``scipy.linalg.solve_discrete_are``);
[G_i, G_x] = (R + B̃ᵀPB̃)⁻¹ B̃ᵀPÃ; with A_c = Ã − B̃[G_i, G_x], X_1 = −A_cᵀ P Ĩ
(Ĩ = (1, 0, 0, 0)ᵀ), G_d(1) = −G_i, and for j ≥ 2
G_d(j) = (R + B̃ᵀPB̃)⁻¹ B̃ᵀ X_{j−1}, X_j = A_cᵀ X_{j−1}.
:func:`preview_gains` computes them once per (z_c, dt, horizon, Q_e, R, g),
cached by value.

With u constant over each interval the CoM is exactly a C² piecewise cubic
(x_k, ẋ_k, ẍ_k/2, u_k/6 its Taylor coefficients at t_k), so the hip track is a
:class:`scipy.interpolate.PPoly` with exact derivatives.

The ZMP reference
-----------------
The judged support region (``gaitforge.stability.support``, edge contacts)
changes at every key time of every swing: heel-off (the foot stands on its
toe edge), toe-off (it swings), heel strike (on its heel edge), flat. In the
planner's timing the rear heel lifts at the instant the front heel strikes,
so a double support is only the hull of the rear toe edge and the front heel
edge, and the ZMP cannot be at the sole's centre when it starts or ends. The
reference therefore runs through waypoints:

* at each key time, the point deepest inside both the region before and the
  region after (the Chebyshev centre of their intersection, a small linear
  programme), so the ZMP crosses every change of region with margin;
* in single support on a flat sole, the sole's centre for the middle of the
  phase (it moves there and away over ``ss_shift`` of the phase);
* at t = 0 the standing robot's own ZMP (its CoM, between the feet); after
  the last step the centre of the region of both soles.

Between waypoints it moves along the straight segment with a minimum-jerk
time law s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ (C², no jumps). Each phase's region is
convex and holds both of its end waypoints, so the whole reference stays
inside, with at least the smaller of the two waypoints' margins.

From the cart-table CoM to the multibody ZMP
---------------------------------------------
The judged ZMP is the multibody one (legs, arms, feet), not the cart's. As in
Kajita et al. 2003 (its second stage of preview control), the error of the multibody ZMP from
the reference is fed back through the same preview controller: with the hip
h = CoM − (the standing robot's CoM offset from the hip centre), repeat
``iterations`` times: p_mb = ZMP of the plan (exact accelerations,
:func:`gaitforge.stability.plan_zmp`), Δx = the preview controller's CoM for
the reference p^ref − p_mb from rest, h ← h + Δx.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg
from scipy.interpolate import PPoly
from scipy.optimize import linprog

from gaitforge.errors import GaitforgeError, GaitParamsError
from gaitforge.plan.footsteps import Footstep
from gaitforge.plan.hip import HipPhases
from gaitforge.plan.params import GaitParams
from gaitforge.plan.walk import GaitPlan
from gaitforge.robot.schema import Robot

G = 9.81
#: Default preview horizon (s), Kajita 2003's 1.6 s.
HORIZON = 1.6
#: Default weights: Q_e on the ZMP error, R on the jerk's increment.
Q_ERROR = 1.0
R_JERK = 1e-6
#: Time after the last foot is flat in which the CoM comes to rest (s).
SETTLE = 1.2
#: The instant either side of a key time at which the regions before and after are taken (s).
EDGE_EPS = 1e-7


# ---------------------------------------------------------------------------------------
# Gains
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class PreviewGains:
    """The cart-table model and its preview gains for one (z_c, dt, horizon, Q_e, R, g).

    ``A`` (3, 3), ``b`` (3,), ``c`` (3,): the discrete cart-table model;
    ``gi`` (float), ``gx`` (3,), ``gd`` (N,): the control law
    u_k = −gi·Σe − gx·x_k − Σ_{j=1..N} gd[j−1]·p^ref_{k+j}. Arrays are read-only (the object is shared
    by the cache).
    """

    z_c: float
    dt: float
    horizon: float
    q_error: float
    r_jerk: float
    g: float
    A: np.ndarray
    b: np.ndarray
    c: np.ndarray
    gi: float
    gx: np.ndarray
    gd: np.ndarray

    @property
    def n_preview(self) -> int:
        """N, the number of future reference samples the law uses."""
        return int(self.gd.size)

    @property
    def omega(self) -> float:
        """ω = √(g / z_c) (1/s), the linear inverted pendulum's rate."""
        return math.sqrt(self.g / self.z_c)


def _check_positive(name: str, value: float) -> float:
    value = float(value)
    if not (math.isfinite(value) and value > 0):
        raise GaitParamsError(f"preview control: {name} must be a positive number, got {value}")
    return value


@functools.lru_cache(maxsize=64)
def preview_gains(
    z_c: float, dt: float, horizon: float = HORIZON, q_error: float = Q_ERROR, r_jerk: float = R_JERK, g: float = G
) -> PreviewGains:
    """The preview gains G_i, G_x, G_d of the cart-table model (module docstring; Kajita et al. 2003).

    Cached by the values of the arguments (``preview_gains.cache_info()``): computed once per robot's
    CoM height, time step and weights, whatever object asks.
    """
    z_c, dt = _check_positive("the CoM height z_c", z_c), _check_positive("dt", dt)
    horizon, g = _check_positive("the horizon", horizon), _check_positive("g", g)
    q_error, r_jerk = _check_positive("Q_e", q_error), _check_positive("R", r_jerk)
    n = int(round(horizon / dt))
    if n < 1:
        raise GaitParamsError(f"preview control: the horizon {horizon} s is shorter than dt {dt} s")
    A = np.array([[1.0, dt, dt * dt / 2], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
    b = np.array([dt**3 / 6, dt * dt / 2, dt])
    c = np.array([1.0, 0.0, -z_c / g])
    # the augmented system (e_k, Δx_k): e_{k+1} = e_k + cA Δx_k + cb Δu_k
    At = np.zeros((4, 4))
    At[0, 0] = 1.0
    At[0, 1:] = c @ A
    At[1:, 1:] = A
    Bt = np.concatenate([[c @ b], b])[:, None]
    Qt = np.zeros((4, 4))
    Qt[0, 0] = q_error
    P = scipy.linalg.solve_discrete_are(At, Bt, Qt, np.array([[r_jerk]]))
    inv = 1.0 / (r_jerk + float((Bt.T @ P @ Bt)[0, 0]))
    K = inv * (Bt.T @ P @ At)  # (1, 4) = [G_i, G_x]
    gi, gx = float(K[0, 0]), K[0, 1:].copy()
    Ac = At - Bt @ K
    X = -Ac.T @ P @ np.array([1.0, 0.0, 0.0, 0.0])
    gd = np.empty(n)
    gd[0] = -gi
    for j in range(1, n):
        gd[j] = inv * float(Bt[:, 0] @ X)
        X = Ac.T @ X
    for arr in (A, b, c, gx, gd):
        arr.setflags(write=False)
    return PreviewGains(z_c, dt, horizon, q_error, r_jerk, g, A, b, c, gi, gx, gd)


# ---------------------------------------------------------------------------------------
# Running the controller
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PreviewRun:
    """A preview-control run of n samples over d axes.

    ``state`` (n + 1, 3, d): x_k = (x, ẋ, ẍ) at t_k = k·dt, k = 0 … n; ``jerk`` (n, d): u_k over
    [t_k, t_{k+1}); ``zmp`` (n + 1, d): the cart-table ZMP c·x_k.
    """

    dt: float
    state: np.ndarray
    jerk: np.ndarray
    zmp: np.ndarray

    def ppoly(self, t0: float = 0.0) -> PPoly:
        """The CoM as an exact C² piecewise cubic over [t0, t0 + n·dt] (values (d,) per time)."""
        x = self.state[:-1]
        coeffs = np.stack([self.jerk / 6.0, x[:, 2] / 2.0, x[:, 1], x[:, 0]])  # (4, n, d)
        breaks = t0 + self.dt * np.arange(self.jerk.shape[0] + 1)
        return PPoly(coeffs, breaks, extrapolate=True)


def preview_track(gains: PreviewGains, reference: np.ndarray, initial: np.ndarray | None = None) -> PreviewRun:
    """Run the preview control law over a whole reference (offline).

    ``reference`` (n,) or (n, d): p^ref at t_k = k·dt, k = 0 … n−1; beyond its end it holds its last
    value (the preview needs N samples ahead). ``initial`` (3,) or (3, d): x_0 (default rest at
    ``reference[0]``). Returns n steps (states at k = 0 … n), always with an axis d (1 for an (n,)
    reference). The feed-forward term
    Σ_j G_d(j) p^ref_{k+j} is one correlation over the whole reference.
    """
    ref = np.asarray(reference, dtype=float)
    ref = ref[:, None] if ref.ndim == 1 else ref
    if ref.ndim != 2 or ref.shape[0] < 1 or not np.isfinite(ref).all():
        raise GaitforgeError(f"preview control: the reference must be finite, (n,) or (n, d), got shape {ref.shape}")
    n, d = ref.shape
    N = gains.n_preview
    padded = np.concatenate([ref, np.repeat(ref[-1:], N, axis=0)])
    # feed[k] = Σ_{j=1..N} gd[j−1] · ref[k + j]
    windows = np.lib.stride_tricks.sliding_window_view(padded[1:], N, axis=0)  # (n, d, N)
    feed = windows[:n] @ gains.gd
    if initial is None:
        x = np.zeros((3, d))
        x[0] = ref[0]
    else:
        x = np.array(initial, dtype=float).reshape(3, -1) * np.ones((1, d))
    A, b, c, gi, gx = gains.A, gains.b, gains.c, gains.gi, gains.gx
    states = np.empty((n + 1, 3, d))
    jerk = np.empty((n, d))
    err = np.zeros(d)
    states[0] = x
    for k in range(n):
        err += c @ x - ref[k]
        u = -gi * err - gx @ x - feed[k]
        x = A @ x + np.outer(b, u)
        jerk[k] = u
        states[k + 1] = x
    zmp = np.einsum("j,kjd->kd", c, states)
    return PreviewRun(gains.dt, states, jerk, zmp)


class PreviewController:
    """The preview control law one step at a time (online), for a walk engine's control loop.

    ``state`` (3, d): (x, ẋ, ẍ) of the CoM per axis; ``error_sum`` (d,): Σ e. Each :meth:`step`
    takes the reference from now on and advances the CoM by one dt. Plain numbers in and out;
    re-planning is giving :meth:`step` a different reference window.
    """

    def __init__(self, gains: PreviewGains, state: np.ndarray | None = None, dims: int = 2) -> None:
        self.gains = gains
        self.state = np.zeros((3, dims)) if state is None else np.array(state, dtype=float).reshape(3, dims)
        self.error_sum = np.zeros(self.state.shape[1])

    def step(self, reference: np.ndarray) -> np.ndarray:
        """Advance one dt. ``reference`` (m, d) with m ≥ 1: p^ref at t_k (row 0), t_{k+1}, …; fewer
        than N + 1 rows are padded with the last one. Returns the new state (3, d) at t_{k+1}."""
        g = self.gains
        ref = np.asarray(reference, dtype=float).reshape(-1, self.state.shape[1])
        N = g.n_preview
        future = ref[1 : N + 1]
        if future.shape[0] < N:
            future = np.concatenate([future, np.repeat(ref[-1:], N - future.shape[0], axis=0)])
        x = self.state
        self.error_sum += g.c @ x - ref[0]
        u = -g.gi * self.error_sum - g.gx @ x - g.gd @ future
        self.state = g.A @ x + np.outer(g.b, u)
        return self.state

    @property
    def zmp(self) -> np.ndarray:
        """The cart-table ZMP c·x (d,) of the current state."""
        return self.gains.c @ self.state


# ---------------------------------------------------------------------------------------
# The ZMP reference from the footsteps
# ---------------------------------------------------------------------------------------


def _inward_constraints(poly: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(normals (k, 2), offsets (k,)) of a counter-clockwise convex polygon: n·p ≥ n·v inside."""
    a = np.asarray(poly, dtype=float)
    e = np.roll(a, -1, axis=0) - a
    length = np.hypot(e[:, 0], e[:, 1])
    keep = length > 1e-12
    normal = np.column_stack([-e[keep, 1], e[keep, 0]]) / length[keep, None]
    return normal, np.einsum("ij,ij->i", normal, a[keep])


def deepest_point(*polygons: np.ndarray) -> tuple[np.ndarray, float]:
    """The point deepest inside every convex polygon (CCW vertex arrays) and its depth (m).

    Two linear programmes: the largest depth r* (the Chebyshev centre of the intersection,
    max r s.t. nᵢ·p − r ≥ nᵢ·vᵢ), then, among the points within 1 % of r*, the one nearest
    (L1) to the polygons' mean vertex, so the answer is unique (a rectangle's centre, not
    any point of its middle segment).
    """
    normals, offsets = zip(*(_inward_constraints(p) for p in polygons))
    nrm, off = np.concatenate(normals), np.concatenate(offsets)
    k = nrm.shape[0]
    # variables (px, py, r): minimise −r;  −n·p + r ≤ −n·v
    a_ub = np.column_stack([-nrm, np.ones(k)])
    first = linprog([0.0, 0.0, -1.0], A_ub=a_ub, b_ub=-off, bounds=[(None, None)] * 3, method="highs")
    if not first.success or first.x[2] <= 0:
        raise GaitforgeError("preview control: consecutive support regions do not overlap; no ZMP can cross")
    depth = float(first.x[2])
    target = np.mean(np.concatenate([np.asarray(p, dtype=float) for p in polygons]), axis=0)
    # variables (px, py, sx, sy): min sx + sy; |p − target| ≤ s; n·p ≥ n·v + 0.99 r*
    rows = [np.column_stack([-nrm, np.zeros((k, 2))])]
    rhs = [-(off + 0.99 * depth)]
    for axis in range(2):
        for sign in (1.0, -1.0):
            row = np.zeros(4)
            row[axis] = sign
            row[2 + axis] = -1.0
            rows.append(row[None, :])
            rhs.append([sign * target[axis]])
    second = linprog([0.0, 0.0, 1.0, 1.0], A_ub=np.vstack(rows), b_ub=np.concatenate(rhs),
                     bounds=[(None, None)] * 2 + [(0, None)] * 2, method="highs")
    point = second.x[:2] if second.success else first.x[:2]
    return np.asarray(point, dtype=float), float(np.min(nrm @ point - off))


def monotone_pair(first: tuple[np.ndarray, np.ndarray], second: tuple[np.ndarray, np.ndarray],
                  toward: float) -> tuple[np.ndarray, np.ndarray, float]:
    """Two points, p1 deepest in both polygons of ``first`` and p2 in both of ``second``, with the move
    p1 → p2 obeying the thesis' hand-over rule (4.5): x₂ ≥ x₁ and toward·(y₂ − y₁) ≥ 0
    (``toward`` = +1: the new support foot is the left). Maximises their common depth r (one LP);
    returns (p1, p2, r)."""
    rows, rhs = [], []
    for polys, col in ((first, 0), (second, 2)):
        for poly in polys:
            nrm, off = _inward_constraints(poly)
            block = np.zeros((nrm.shape[0], 5))
            block[:, col : col + 2] = -nrm
            block[:, 4] = 1.0
            rows.append(block)
            rhs.append(-off)
    rows.append(np.array([[1.0, 0.0, -1.0, 0.0, 0.0], [0.0, toward, 0.0, -toward, 0.0]]))
    rhs.append(np.zeros(2))
    res = linprog([0.0, 0.0, 0.0, 0.0, -1.0], A_ub=np.vstack(rows), b_ub=np.concatenate(rhs),
                  bounds=[(None, None)] * 5, method="highs")
    if not res.success or res.x[4] <= 0:
        raise GaitforgeError("preview control: no monotone hand-over fits inside this double support")
    return np.asarray(res.x[:2]), np.asarray(res.x[2:4]), float(res.x[4])


def min_jerk(tau: np.ndarray) -> np.ndarray:
    """s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ on [0, 1] (clipped): 0 → 1 with zero velocity and acceleration at both ends."""
    tau = np.clip(tau, 0.0, 1.0)
    return tau**3 * (10.0 + tau * (-15.0 + 6.0 * tau))


def lead_bump(t: np.ndarray, lead: float) -> np.ndarray:
    """φ(t) = sin²(π t / lead) on [0, lead], 0 elsewhere: the shape of the start's counter-swing."""
    t = np.asarray(t, dtype=float)
    inside = (t > 0) & (t < lead)
    return np.where(inside, np.sin(np.pi * np.clip(t, 0.0, lead) / lead) ** 2, 0.0)


def rest_consistent(t: np.ndarray, values: np.ndarray, start: np.ndarray, omega: float, lead: float) -> np.ndarray:
    """The amplitude a (2,) of the counter-swing a·φ(t) that lets a CoM at rest at ``start`` follow ``values``.

    A linear inverted pendulum ẍ = ω²(x − p) that stays bounded under the ZMP p(t) has, at t = 0,
    the divergent component (capture point) ξ(0) = x(0) + ẋ(0)/ω = ω ∫₀^∞ e^{−ωs} p(s) ds. A CoM
    at rest at x(0) = ``start`` needs ξ(0) = ``start``; a reference that walks off to one side
    does not satisfy that, and the preview controller would then fling the ZMP out of the feet in
    its first samples. Adding a·φ with a = (start − ξ_ref(0)) / (ω ∫ e^{−ωs} φ ds) makes it
    consistent: the ZMP first swings briefly the other way (inside the standing robot's wide
    region), as a walker's does. The integrals are trapezoidal on ``t`` (the samples, from 0,
    uniform), with the last value held for ever after.
    """
    t = np.asarray(t, dtype=float)
    values = np.asarray(values, dtype=float)
    w = np.exp(-omega * t)
    tail = np.exp(-omega * t[-1])  # ω ∫_{t_end}^∞ e^{−ωs} ds
    xi = omega * np.trapezoid(w[:, None] * values, t, axis=0) + tail * values[-1]
    weight = omega * np.trapezoid(w * lead_bump(t, lead), t)
    return (np.asarray(start, dtype=float) - xi) / weight


@dataclass(frozen=True)
class ZmpReference:
    """A piecewise minimum-jerk ZMP reference through ``points`` (m, 2) at ``times`` (m,), held outside,
    plus the start's counter-swing ``lead_amplitude``·φ(t) over [0, ``lead``] (:func:`rest_consistent`).

    ``depths`` (m,): each waypoint's depth inside the region(s) it must lie in (m).
    """

    times: np.ndarray
    points: np.ndarray
    depths: np.ndarray
    lead: float = 0.0
    lead_amplitude: tuple[float, float] = (0.0, 0.0)

    def __call__(self, t: np.ndarray) -> np.ndarray:
        """The reference (n, 2) at times ``t``."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        times, pts = self.times, self.points
        i = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
        span = times[i + 1] - times[i]
        s = min_jerk((t - times[i]) / span)
        out = pts[i] + (pts[i + 1] - pts[i]) * s[:, None]
        out[t <= times[0]] = pts[0]
        out[t >= times[-1]] = pts[-1]
        if self.lead > 0:
            out += lead_bump(t, self.lead)[:, None] * np.asarray(self.lead_amplitude)
        return out


HANDOVERS = ("deepest", "monotone")


def zmp_reference(
    plan: GaitPlan,
    start: np.ndarray,
    *,
    ss_shift: float = 0.3,
    edge_contact: bool = True,
    settle: float = SETTLE,
    handover: str = "deepest",
) -> ZmpReference:
    """The ZMP reference of a plan's footsteps (module docstring), starting at ``start`` (2,).

    ``handover`` "deepest" (default): each key time's waypoint is the deepest point of the regions
    before and after it, the largest margin; in the thesis' thin double support the ZMP then moves
    back by the overlap of the rear toe and the front heel edge. "monotone": in each double-support
    hand-over the two waypoints are chosen together so that the ZMP moves forward and toward the
    new foot (the thesis' 4.5; :func:`monotone_pair`), at about half the depth.

    Uses only the plan's feet (``GaitPlan._foot``), not its hip: the regions come from
    :func:`gaitforge.stability.support.support_regions`, the same code that judges the plan.
    """
    from gaitforge.stability.support import support_regions  # noqa: PLC0415

    if not 0.0 < ss_shift <= 0.5:
        raise GaitParamsError(f"preview control: ss_shift must be in (0, 0.5], got {ss_shift}")
    if handover not in HANDOVERS:
        raise GaitParamsError(f"preview control: handover must be one of {', '.join(HANDOVERS)}, got {handover!r}")
    fractions = (0.0, *plan.params.key_times)
    keys = sorted({round(s.heel_off + f * plan.params.period, 9) for s in plan.footsteps for f in fractions})
    keys = [k for k in keys if k > 0.0]
    last_flat = keys[-1]
    # regions: one sample inside each phase (its middle), phase i = [key_{i-1}, key_i)
    bounds = [0.0, *keys, last_flat + settle]
    mids = np.array([(a + b) / 2 for a, b in zip(bounds[:-1], bounds[1:])])
    lankle, lpitch, lcontact = plan._foot("L", mids, 0)
    rankle, rpitch, rcontact = plan._foot("R", mids, 0)
    regions = support_regions(plan.robot.foot, lankle, rankle, lpitch, rpitch, lcontact, rcontact,
                              edge_contact=edge_contact)
    if regions.degenerate.any() or regions.empty.any():
        bad = float(mids[int(np.flatnonzero(regions.degenerate | regions.empty)[0])])
        raise GaitforgeError(f"preview control: the support region at t = {bad:.3f} s has no area")
    polys = [regions.polygon(i) for i in range(len(mids))]
    fixed: dict[int, tuple[np.ndarray, float]] = {}  # boundary index → (waypoint, depth)
    if handover == "monotone":
        sup = regions.support
        for j in range(1, len(polys) - 1):
            # a hand-over: single support on one foot, both feet, single support on the other
            if sup[j] == "D" and sup[j - 1] in ("L", "R") and sup[j + 1] in ("L", "R") and sup[j - 1] != sup[j + 1]:
                toward = 1.0 if sup[j + 1] == "L" else -1.0
                p1, p2, depth = monotone_pair((polys[j - 1], polys[j]), (polys[j], polys[j + 1]), toward)
                fixed[j], fixed[j + 1] = (p1, depth), (p2, depth)
    times = [0.0]
    points = [np.asarray(start, dtype=float)]
    depths = [float("nan")]
    for i in range(1, len(bounds) - 1):
        before, after = polys[i - 1], polys[i]
        # a long single support on a flat sole: the sole's centre for its middle part
        j = i - 1
        if regions.support[j] in ("L", "R") and np.isfinite(regions.rect[j]).all():
            rect = regions.rect[j]
            span = bounds[i] - bounds[i - 1]
            centre = np.array([(rect[0] + rect[1]) / 2, (rect[2] + rect[3]) / 2])
            depth = min(rect[1] - rect[0], rect[3] - rect[2]) / 2
            times += [bounds[i - 1] + ss_shift * span, bounds[i] - ss_shift * span]
            points += [centre, centre]
            depths += [depth, depth]
        point, depth = fixed[i] if i in fixed else deepest_point(before, after)
        times.append(bounds[i])
        points.append(point)
        depths.append(depth)
    final, depth = deepest_point(polys[-1])
    times.append(bounds[-1] - settle / 2)  # feet together: move between them, then hold
    points.append(final)
    depths.append(depth)
    return ZmpReference(np.array(times), np.array(points), np.array(depths))


# ---------------------------------------------------------------------------------------
# The plan
# ---------------------------------------------------------------------------------------


class PreviewHipTrack:
    """The hip centre of a preview-control plan: a C² piecewise cubic (x, y), constant z.

    Same interface as :class:`gaitforge.plan.hip.HipTrack`: ``evaluate(t, nu)`` → (n, 3) and
    ``phases`` (``end``: when the hip is at rest). Before 0 and after ``end`` it rests.
    """

    def __init__(self, xy: PPoly, hip_height: float, phases: HipPhases) -> None:
        self.xy = xy
        self.hip_height = float(hip_height)
        self.phases = phases
        self._ends = (float(xy.x[0]), float(xy.x[-1]))

    def evaluate(self, t: np.ndarray, nu: int = 0) -> np.ndarray:
        """Hip centre (n, 3), or its ``nu``-th time derivative, at times ``t``."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        lo, hi = self._ends
        out = np.zeros((t.size, 3))
        inside = (t >= lo) & (t <= hi)
        if nu == 0:
            out[:, :2] = self.xy(np.clip(t, lo, hi))
            out[:, 2] = self.hip_height
        elif inside.any():
            out[inside, :2] = self.xy(t[inside], nu)
        return out


class PreviewGaitPlan(GaitPlan):
    """A :class:`GaitPlan` whose hip track comes from ZMP preview control (the module docstring).

    The feet, footsteps, ``sample()``, ``evaluate(t, nu)`` and ``times()`` are the spline planner's;
    only the hip differs. Extra attributes: ``reference`` (the :class:`ZmpReference`), ``gains``,
    ``com_offset`` (standing CoM − hip centre, m), ``iterations_run`` and ``zmp_error`` (largest
    |multibody ZMP − reference| over the walk after each iteration, m).
    """

    pattern = "preview"

    def __init__(
        self,
        robot: Robot,
        params: GaitParams,
        footsteps: tuple[Footstep, ...] | None = None,
        *,
        horizon: float = HORIZON,
        q_error: float = Q_ERROR,
        r_jerk: float = R_JERK,
        iterations: int = 4,
        tolerance: float = 2e-4,
        ss_shift: float = 0.3,
        settle: float = SETTLE,
        edge_contact: bool = True,
        handover: str = "deepest",
    ) -> None:
        from gaitforge.stability.zmp import link_model, plan_zmp  # noqa: PLC0415

        super().__init__(robot, params, footsteps)
        if iterations < 0:
            raise GaitParamsError(f"preview control: iterations must be >= 0, got {iterations}")
        self.spline_hip_track = self.hip_track
        model = link_model(robot)
        standing = plan_zmp(self, np.array([0.0]), model=model)  # the spline plan stands at t = 0 as this one
        hip0 = self.spline_hip_track.evaluate(np.array([0.0]))[0]
        com0 = standing.com[0]
        self.com_offset = com0 - hip0
        self.reference = zmp_reference(self, standing.zmp[0], ss_shift=ss_shift, edge_contact=edge_contact,
                                       settle=settle, handover=handover)
        self.handover = handover
        self.gains = preview_gains(float(com0[2]), params.dt, horizon, q_error, r_jerk)
        dt = params.dt
        n = int(math.ceil(self.reference.times[-1] / dt + settle / (2 * dt) - 1e-9))
        grid = dt * np.arange(n + 1)
        omega = self.gains.omega
        lead = self.footsteps[0].heel_off  # the standing phase: both soles flat, a wide region
        start = standing.zmp[0]
        raw = self.reference(grid)
        amplitude = rest_consistent(grid, raw, start, omega, lead)
        self.reference = dataclasses.replace(self.reference, lead=lead,
                                             lead_amplitude=(float(amplitude[0]), float(amplitude[1])))
        goal = self.reference(grid)
        first = self.footsteps[0].heel_off
        last = self.footsteps[-1].heel_off + params.key_times[3] * params.period
        phases = HipPhases(join=first, leave=last, end=float(grid[-1]))
        initial = np.vstack([com0[:2], np.zeros((2, 2))])
        target = goal.copy()
        zmp = goal  # (replaced by the plan's multibody ZMP after the first pass)
        self.zmp_error: list[float] = []
        self.iterations_run = 0
        for it in range(iterations + 1):
            if it:
                # Kajita 2003's second stage: feed the multibody ZMP's error back into the cart's reference
                target = target + (goal - zmp)
                target += lead_bump(grid, lead)[:, None] * rest_consistent(grid, target, start, omega, lead)
            run = preview_track(self.gains, target, initial)
            hip = run.ppoly()
            hip.c[-1] -= self.com_offset[:2]
            self.hip_track = PreviewHipTrack(hip, params.hip_height, phases)
            self._trajectory = None
            zmp = plan_zmp(self, grid, model=model).zmp
            self.zmp_error.append(float(np.abs(goal - zmp).max()))
            self.iterations_run = it
            if self.zmp_error[-1] <= tolerance:
                break
        self.cart_zmp = run.zmp  # the cart-table ZMP of the last run, at the grid's samples

    def zmp_reference(self, t: np.ndarray) -> np.ndarray:
        """The ZMP reference (n, 2) at times ``t``."""
        return self.reference(t)

    def summary(self) -> dict[str, Any]:
        """The pattern generator's figures for ``summary.json``."""
        g = self.gains
        return {
            "pattern": "preview",
            "handover": self.handover,
            "z_c_m": g.z_c,
            "dt_s": g.dt,
            "horizon_s": g.horizon,
            "n_preview": g.n_preview,
            "q_error": g.q_error,
            "r_jerk": g.r_jerk,
            "com_offset_m": [float(v) for v in self.com_offset],
            "iterations": self.iterations_run,
            "zmp_tracking_error_m": self.zmp_error,
            "reference_min_depth_m": float(np.nanmin(self.reference.depths)),
        }


def plan_walk_preview(robot: Robot, params: GaitParams, **options: Any) -> PreviewGaitPlan:
    """Plan a straight walk with the preview-control hip (options: :class:`PreviewGaitPlan`'s).

    The same checks as :func:`gaitforge.plan.plan_walk`: a hip height the straight legs reach,
    and every sample within the legs' reach (raises :class:`~gaitforge.errors.GaitParamsError`).
    """
    from gaitforge.plan.walk import plan_walk  # noqa: PLC0415

    plan_walk(robot, params)  # the hip-height check, on the spline plan
    plan = PreviewGaitPlan(robot, params, **options)
    plan.sample()  # raises if any sample is out of the legs' reach
    return plan


PATTERNS = ("spline", "preview")


def plan_pattern(robot: Robot, params: GaitParams, pattern: str = "spline", **options: Any) -> GaitPlan:
    """``pattern`` "spline" (the thesis' hip splines, :func:`~gaitforge.plan.plan_walk`) or "preview"."""
    from gaitforge.plan.walk import plan_walk  # noqa: PLC0415

    if pattern == "spline":
        return plan_walk(robot, params)
    if pattern == "preview":
        return plan_walk_preview(robot, params, **options)
    raise GaitParamsError(f"unknown pattern {pattern!r} (choose from {', '.join(PATTERNS)})")
