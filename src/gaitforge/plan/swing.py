"""One swing of one foot in the sagittal plane: foot pitch and ankle x, z (thesis 3.4.1–3.4.2).

Local time τ runs from heel-off (τ0 = 0) through toe-off τ1, apex τ2, heel
strike τ3 to foot flat τ4 (Table 3-1: 0, 0.1T, 0.3T, 0.5T, 0.6T). The ankle x
is measured from the ankle's position before the swing; the foot lands D
further on.

* Foot pitch q(τ) (3.5, 3.6): a clamped spline through 0, +q_b, 0, −q_f, 0 with
  q' = 0 at τ0 and τ4 (positive q = toe down, a rotation about +y). In C²
  mode q'' = 0 at both ends as well, so the foot leaves and reaches rest
  without a jump in angular acceleration.
* τ0–τ1, rotation about the toe (3.7, 3.8)::

      x = x_toe − L1 cos(θ1 + q),  z = L1 sin(θ1 + q),
      L1 = √(L_an² + L_af²),  θ1 = atan(L_an / L_af)

* τ3–τ4, rotation about the heel (3.9, 3.10), with q_3 = −q (toe up)::

      x = x_heel + L2 cos(θ2 − q),  z = L2 sin(θ2 − q),
      L2 = √(L_an² + L_ab²),  θ2 = atan(L_an / L_ab)

* τ1–τ3, in the air (3.11): x and z are splines through the toe-off pose, the
  apex (x = D/2, z = L_an + lift) and the heel-strike pose, clamped to the
  rotation phases' velocities (C¹, the thesis) and, in C² mode, also to their
  accelerations (two extra knots, :func:`~gaitforge.plan.splines.clamped_spline`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from gaitforge.plan.splines import clamped_spline
from gaitforge.robot.schema import Foot

#: Contact codes of one foot.
FLAT, TOE, SWING, HEEL = "F", "T", "S", "H"


@dataclass(frozen=True)
class SwingTiming:
    """τ1..τ4 of a swing in seconds (τ0 = 0)."""

    toe_off: float
    apex: float
    heel_strike: float
    flat: float

    @classmethod
    def from_fractions(cls, period: float, fractions: tuple[float, float, float, float]) -> SwingTiming:
        """Key times from fractions of the period T (Table 3-1)."""
        return cls(*(period * f for f in fractions))


class SwingProfile:
    """Foot pitch and ankle (x, z) of one swing of length ``travel``, evaluable at any τ.

    Outside [0, τ4] the foot rests flat: at x = 0 before, x = travel after.
    """

    def __init__(
        self,
        foot: Foot,
        timing: SwingTiming,
        travel: float,
        lift: float,
        toe_off_pitch: float,
        heel_strike_pitch: float,
        c2: bool = True,
    ) -> None:
        self._set_geometry(foot, timing, travel, c2)
        zero_acc = (0.0, 0.0) if c2 else None
        self.pitch = clamped_spline(
            [0.0, timing.toe_off, timing.apex, timing.heel_strike, timing.flat],
            [0.0, toe_off_pitch, 0.0, -heel_strike_pitch, 0.0],
            (0.0, 0.0),
            zero_acc,
        )
        self.x_air, self.z_air = self._air_splines(lift)

    def _set_geometry(self, foot: Foot, timing: SwingTiming, travel: float, c2: bool) -> None:
        """The foot, timing and travel, and the toe's and heel's lever arms to the ankle (l1, θ1, l2, θ2)."""
        self.foot = foot
        self.timing = timing
        self.travel = float(travel)
        self.c2 = c2
        self._l1 = math.hypot(foot.ankle_height, foot.toe)
        self._theta1 = math.atan2(foot.ankle_height, foot.toe)
        self._l2 = math.hypot(foot.ankle_height, foot.heel)
        self._theta2 = math.atan2(foot.ankle_height, foot.heel)

    # -- the rotation phases -------------------------------------------------------------
    def _pitch_derivs(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self.pitch(tau), self.pitch(tau, 1), self.pitch(tau, 2)

    def _toe_phase(self, tau: np.ndarray, nu: int) -> tuple[np.ndarray, np.ndarray]:
        q, dq, ddq = self._pitch_derivs(tau)
        angle = self._theta1 + q
        c, s = np.cos(angle), np.sin(angle)
        l1 = self._l1
        if nu == 0:
            return self.foot.toe - l1 * c, l1 * s
        if nu == 1:
            return l1 * s * dq, l1 * c * dq
        return l1 * (c * dq**2 + s * ddq), l1 * (-s * dq**2 + c * ddq)

    def _heel_phase(self, tau: np.ndarray, nu: int) -> tuple[np.ndarray, np.ndarray]:
        q, dq, ddq = self._pitch_derivs(tau)
        angle = self._theta2 - q
        c, s = np.cos(angle), np.sin(angle)
        l2 = self._l2
        heel_x = self.travel - self.foot.heel
        if nu == 0:
            return heel_x + l2 * c, l2 * s
        if nu == 1:  # d(angle) = −dq
            return l2 * s * dq, -l2 * c * dq
        return l2 * (-c * dq**2 + s * ddq), l2 * (-s * dq**2 - c * ddq)

    def _air_splines(self, lift: float) -> tuple[CubicSpline, CubicSpline]:
        timing = self.timing
        start = np.array([timing.toe_off])
        end = np.array([timing.heel_strike])
        (x1,), (z1,) = self._toe_phase(start, 0)
        (vx1,), (vz1,) = self._toe_phase(start, 1)
        (ax1,), (az1,) = self._toe_phase(start, 2)
        (x3,), (z3,) = self._heel_phase(end, 0)
        (vx3,), (vz3,) = self._heel_phase(end, 1)
        (ax3,), (az3,) = self._heel_phase(end, 2)
        knots = [timing.toe_off, timing.apex, timing.heel_strike]
        apex_z = self.foot.ankle_height + lift
        x = clamped_spline(knots, [x1, self.travel / 2, x3], (vx1, vx3), (ax1, ax3) if self.c2 else None)
        z = clamped_spline(knots, [z1, apex_z, z3], (vz1, vz3), (az1, az3) if self.c2 else None)
        return x, z

    # -- evaluation -----------------------------------------------------------------------
    def evaluate(self, tau: np.ndarray, nu: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x, z, pitch) or their ``nu``-th time derivatives at local times ``tau``."""
        tau = np.asarray(tau, dtype=float)
        timing = self.timing
        x = np.zeros_like(tau)
        z = np.zeros_like(tau)
        q = np.zeros_like(tau)
        if nu == 0:
            x[tau >= timing.flat] = self.travel
            z[:] = self.foot.ankle_height
        for mask, phase in (
            ((tau > 0) & (tau < timing.toe_off), self._toe_phase),
            ((tau >= timing.heel_strike) & (tau < timing.flat), self._heel_phase),
        ):
            if mask.any():
                x[mask], z[mask] = phase(tau[mask], nu)
        air = (tau >= timing.toe_off) & (tau < timing.heel_strike)
        if air.any():
            x[air] = self.x_air(tau[air], nu)
            z[air] = self.z_air(tau[air], nu)
        moving = (tau > 0) & (tau < timing.flat)
        if moving.any():
            q[moving] = self.pitch(tau[moving], nu)
        return x, z, q

    def contact(self, tau: np.ndarray) -> np.ndarray:
        """Contact code per τ: F flat, T on the toe, S swinging, H on the heel."""
        tau = np.asarray(tau, dtype=float)
        timing = self.timing
        codes = np.full(tau.shape, FLAT, dtype="<U1")
        codes[(tau > 0) & (tau < timing.toe_off)] = TOE
        codes[(tau >= timing.toe_off) & (tau < timing.heel_strike)] = SWING
        codes[(tau >= timing.heel_strike) & (tau < timing.flat)] = HEEL
        return codes
