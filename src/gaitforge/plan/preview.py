"""ZMP preview control of the cart-table model (Kajita et al. 2003): gains, an offline run, an online step.

The thesis' hip splines are judged by the ZMP but not planned from it. The
preview-control pattern generator plans the other way round: from the
footsteps a ZMP reference inside the support region
(:mod:`gaitforge.plan.zmp_reference`), from that reference the centre of mass
by the control law here, from the CoM the hip centre
(:mod:`gaitforge.plan.preview_plan`); the legs then follow from the hip and
the (unchanged) feet.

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
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
from scipy.interpolate import PPoly

from gaitforge.errors import GaitforgeError, GaitParamsError

G = 9.81
#: Default preview horizon (s), Kajita 2003's 1.6 s.
HORIZON = 1.6
#: Default weights: Q_e on the ZMP error, R on the jerk's increment.
Q_ERROR = 1.0
R_JERK = 1e-6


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

    def axes(self, t0: float = 0.0) -> list[PPoly]:
        """:meth:`ppoly` split per axis, [PPoly (values per time)] * d, the same pieces without its checks."""
        x = self.state[:-1]
        coeffs = np.stack([self.jerk / 6.0, x[:, 2] / 2.0, x[:, 1], x[:, 0]])  # (4, n, d)
        breaks = t0 + self.dt * np.arange(self.jerk.shape[0] + 1)
        return [PPoly.construct_fast(np.ascontiguousarray(coeffs[:, :, axis]), breaks, True)
                for axis in range(coeffs.shape[2])]  # fmt: skip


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


def preview_continue(
    gains: PreviewGains, reference: np.ndarray, steps: int, state: np.ndarray, error_sum: np.ndarray
) -> tuple[PreviewRun, np.ndarray]:
    """``steps`` samples of the control law from a running controller's ``state`` (3, d) and ``error_sum``
    (d,) (online re-planning: the CoM goes on from where it is, so every join is C²; only the jerk jumps).

    ``reference`` (m, d): p^ref at t_k = k·dt from the state's time on, held at its last row beyond its end.
    The law is the one of :func:`preview_track` (Kajita et al. 2003): e_k = c·x_k − p^ref_k, Σe += e_k,
    u_k = −G_i·Σe − G_x·x_k − Σ_{j=1..N} G_d(j)·p^ref_{k+j}, x_{k+1} = A·x_k + b·u_k. The gains are
    fixed, so the run is linear in (x_0, Σe, p^ref): one product with the loop's responses
    (:func:`loop_response`) instead of a loop over the samples. It is taken about s = the CoM's position
    now (x_0 − s·e₁ and p^ref − s, then s times the run of a unit shift added back), so the rounding is
    that of the step's own motion, not of the walk's distance from the origin.
    Returns the run (states k = 0 … steps) and the error sums (steps, d) after each sample.
    """
    ref = np.asarray(reference, dtype=float)
    d = ref.shape[1]
    need = steps + gains.n_preview + 1
    if ref.shape[0] < need:
        ref = np.concatenate([ref, np.repeat(ref[-1:], need - ref.shape[0], axis=0)])
    z0 = np.empty((5, d))
    z0[:3] = np.asarray(state, dtype=float).reshape(3, d)
    z0[3] = np.asarray(error_sum, dtype=float).reshape(d)
    z0[4] = 0.0
    shift = z0[0].copy()
    z0[0] = 0.0
    initial, to_ref, unit = loop_response(gains, steps)
    z = (initial @ z0[:4] + to_ref @ (ref[:need] - shift)).reshape(steps + 1, 5, d) + unit[:, :, None] * shift
    states = z[:, :3]
    return PreviewRun(gains.dt, states, z[:-1, 4], np.einsum("j,kjd->kd", gains.c, states)), z[1:, 3]


def closed_loop(gains: PreviewGains) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(M (4, 4), m_r (4,), m_f (4,), K (4,), k_r) of the closed loop in z_k = (x_k, Σe_{k−1}):
    z_{k+1} = M z_k + m_r p^ref_k + m_f f_k, u_k = K·z_k + k_r p^ref_k − f_k, f_k = Σ_j G_d(j) p^ref_{k+j}.

    From Σe_k = Σe_{k−1} + c·x_k − p^ref_k and u_k = −G_i Σe_k − G_x·x_k − f_k:
    K = (−(G_i c + G_x), −G_i), k_r = G_i, M = [[A + b K_x, b K_e], [c, 1]], m_r = (k_r b, −1), m_f = (−b, 0).
    """
    K = np.append(-(gains.gi * gains.c + gains.gx), -gains.gi)
    M = np.zeros((4, 4))
    M[:3] = np.column_stack([gains.A, np.zeros(3)]) + np.outer(gains.b, K)
    M[3, :3] = gains.c
    M[3, 3] = 1.0
    return M, np.append(gains.gi * gains.b, -1.0), np.append(-gains.b, 0.0), K, gains.gi


@functools.lru_cache(maxsize=8)
def _responses(gains: PreviewGains, size: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`loop_response` for ``size`` samples (kept per gains object and size, read-only): the loop run once
    on every unit input (each component of z_0 and each reference sample) at the same time."""
    M, m_r, m_f, K, k_r = closed_loop(gains)
    N = gains.n_preview
    cols = size + N + 1
    feed = np.zeros((size, cols))  # f_k = Σ_j G_d(j) p^ref_{k+j}, a band
    for j in range(N):
        feed[np.arange(size), np.arange(size) + j + 1] = gains.gd[j]
    z = np.zeros((4, 4 + cols))  # columns: z_0's four, then the reference samples
    z[:, :4] = np.eye(4)
    out = np.zeros((size + 1, 5, 4 + cols))
    for k in range(size + 1):
        out[k, :4] = z
        if k < size:
            drive = np.zeros(4 + cols)
            drive[4 + k] = 1.0
            f = np.concatenate([np.zeros(4), feed[k]])
            out[k, 4] = K @ z + k_r * drive - f
            z = M @ z + np.outer(m_r, drive) + np.outer(m_f, f)
    flat = out.reshape(5 * (size + 1), 4 + cols)
    shifted = preview_track(gains, np.ones(size), np.array([1.0, 0.0, 0.0]))  # the run of a unit shift
    unit = np.zeros((size + 1, 5))
    unit[:, :3] = shifted.state[:, :, 0]
    unit[1:, 3] = np.cumsum(shifted.zmp[:-1, 0] - 1.0)
    unit[:-1, 4] = shifted.jerk[:, 0]
    res = (np.ascontiguousarray(flat[:, :4]), np.ascontiguousarray(flat[:, 4:]), unit)
    for arr in res:
        arr.setflags(write=False)
    return res


def loop_response(gains: PreviewGains, steps: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The run's linear map for ``steps`` samples: rows (k, ·) for k = 0 … steps of (x_k, ẋ_k, ẍ_k, Σe_{k−1}, u_k)
    (u_steps unused), as (from z_0 = (x_0, Σe) (5·(steps + 1), 4), from p^ref_0 … p^ref_{steps+N}
    (5·(steps + 1), steps + N + 1), the run of a unit shift x_0 = e₁, p^ref ≡ 1 (steps + 1, 5)); views of the
    ones for the next power of two ≥ 64 (the loop is causal: the first samples' responses are the same)."""
    if steps < 1:
        raise GaitforgeError(f"preview control: a run needs at least one sample, got {steps}")
    size = max(64, 1 << (int(steps) - 1).bit_length())
    initial, to_ref, unit = _responses(gains, size)
    rows = 5 * (steps + 1)
    return initial[:rows], to_ref[:rows, : steps + gains.n_preview + 1], unit[: steps + 1]
