"""Link accelerations for the ZMP: exact ones along the plan's Taylor path, or the thesis' differences.

``accel="spline"`` (default) is exact: the planner's tracks are analytic
(splines and the foot-rotation formulas), so :meth:`GaitPlan.evaluate` gives
exact first and second derivatives of hip, ankles and foot pitches. Link CoMs
are nonlinear functions c(s) of that state s (the knee by the law of
cosines, the multibody CoMs through IK and FK), so c̈ = J s̈ + ṡᵀ H ṡ. This is
computed without forming J and H: along the second-order Taylor path
s(τ) = s + τ ṡ + τ²/2 s̈, which agrees with the true track to second order,
c̈ = d²c(s(τ))/dτ² at τ = 0, exactly. A five-point central difference in τ
with h = :data:`JET_STEP` = 1e-3 s evaluates it to O(h⁴): against an
80-bit reference the knee accelerations of the thesis gait are within
1.2e-8 m/s² (the plain three-point difference at h = 1e-4 is off by up to
8e-7 m/s² where the leg is nearly straight and the knee is a stiff function
of the hip–ankle distance). The path is a polynomial in τ, so spline knots,
where the tracks' third derivative jumps, cost no accuracy — unlike a
central difference in time.

``accel="three-point"`` is the thesis' (3.32): (x₀ − 2x₁ + x₂)/h² on the
samples at dt; the first and last samples take their neighbour's value (as
in 3.32, where the end points use the same three samples).
"""

from __future__ import annotations

import numpy as np

from gaitforge.errors import GaitforgeError, UnknownChoiceError
from gaitforge.plan.state import PlanState
from gaitforge.stability.link_models import LinkFrames

#: Step of the five-point central difference along the Taylor path (s).
JET_STEP = 1e-3
#: Offsets of the five-point stencil, in units of JET_STEP.
JET_OFFSETS = (-2.0, -1.0, 0.0, 1.0, 2.0)
ACCEL_MODES = ("spline", "three-point")


def three_point_derivatives(values: np.ndarray, t: np.ndarray, axis: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """First and second time derivatives along ``axis`` by three-point differences (3.32).

    Uniform steps give (x₂ − x₀)/2h and (x₀ − 2x₁ + x₂)/h²; uneven ones the
    standard non-uniform three-point formulas. The end samples take their
    neighbour's value (3.32 uses the same three samples at the ends).
    """
    values = np.moveaxis(np.asarray(values, dtype=float), axis, 0)
    t = np.asarray(t, dtype=float)
    if values.shape[0] < 3:
        raise GaitforgeError(f"three-point differences need at least 3 samples, got {values.shape[0]}")
    shape = (-1,) + (1,) * (values.ndim - 1)
    hm = (t[1:-1] - t[:-2]).reshape(shape)
    hp = (t[2:] - t[1:-1]).reshape(shape)
    back = (values[1:-1] - values[:-2]) / hm
    ahead = (values[2:] - values[1:-1]) / hp
    first = (back * hp + ahead * hm) / (hp + hm)
    second = 2 * (ahead - back) / (hp + hm)

    def ends(inner: np.ndarray) -> np.ndarray:
        return np.moveaxis(np.concatenate([inner[:1], inner, inner[-1:]], axis=0), 0, axis)

    return ends(first), ends(second)


def three_point_second_difference(values: np.ndarray, t: np.ndarray, axis: int = 0) -> np.ndarray:
    """The second derivative of :func:`three_point_derivatives` (the thesis' 3.32)."""
    return three_point_derivatives(values, t, axis)[1]


def stencil_derivatives(values: list[np.ndarray], h: float) -> tuple[np.ndarray, np.ndarray]:
    """First and second derivatives at 0 from values at τ = −2h, −h, 0, h, 2h (five-point, O(h⁴))."""
    fm2, fm1, f0, fp1, fp2 = values
    first = (fm2 - 8 * fm1 + 8 * fp1 - fp2) / (12 * h)
    second = (-fm2 + 16 * fm1 - 30 * f0 + 16 * fp1 - fp2) / (12 * h * h)
    return first, second


def taylor_state(s0: PlanState, s1: PlanState, s2: PlanState, tau: float | np.ndarray) -> PlanState:
    """The second-order Taylor path s0 + τ s1 + τ²/2 s2 (τ scalar or broadcastable)."""
    fields = ("hip", "lankle", "rankle", "lfoot_pitch", "rfoot_pitch")
    out = {}
    for f in fields:
        a0, a1, a2 = getattr(s0, f), getattr(s1, f), getattr(s2, f)
        tt = tau if np.ndim(tau) == 0 or a0.ndim == np.ndim(tau) else np.expand_dims(tau, -1)
        out[f] = a0 + tt * a1 + 0.5 * tt * tt * a2
    return PlanState(**out)


def _frame_fields(frames: LinkFrames) -> tuple[str, ...]:
    return tuple(f for f in ("com", "rotation", "angles") if getattr(frames, f) is not None)


def jet_derivatives(
    model, s0: PlanState, s1: PlanState, s2: PlanState, *, h: float = JET_STEP, rotation: bool = True
) -> tuple[LinkFrames, LinkFrames, LinkFrames]:
    """Link frames at the state s0 and their exact first and second time derivatives.

    Five-point differences along the Taylor path s0 + τ s1 + τ²/2 s2 (see
    the module notes); ``reachable`` of the result is that of s0.
    """
    frames = [model.frames(taylor_state(s0, s1, s2, k * h), rotation=rotation) for k in JET_OFFSETS]
    first, second = {}, {}
    for name in _frame_fields(frames[2]):
        first[name], second[name] = stencil_derivatives([getattr(f, name) for f in frames], h)
    return frames[2], LinkFrames(**first), LinkFrames(**second)


def sample_derivatives(frames: LinkFrames, t: np.ndarray, axis: int = 0) -> tuple[LinkFrames, LinkFrames]:
    """First and second derivatives of sampled frames along the time ``axis`` (three-point, 3.32)."""
    first, second = {}, {}
    for name in _frame_fields(frames):
        first[name], second[name] = three_point_derivatives(getattr(frames, name), t, axis)
    return LinkFrames(**first), LinkFrames(**second)


def check_accel_mode(accel: str) -> None:
    """Raise a one-line :class:`GaitforgeError` unless ``accel`` is one of :data:`ACCEL_MODES`."""
    if accel not in ACCEL_MODES:
        raise UnknownChoiceError("acceleration mode", accel, ACCEL_MODES)
