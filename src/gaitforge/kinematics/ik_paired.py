"""Both Nao-structure legs at once, in components: the walk engine's closed-form IK for a whole step.

The same closed form as :mod:`gaitforge.kinematics.ik_closed_form` (its steps 1–4
for the free HipYawPitch, :func:`~gaitforge.kinematics.ik_closed_form.held_leg_ik`
for the held one), written for the case the engine solves at every step boundary —
the trunk upright, each foot pitched θ and yawed Δ relative to the trunk, unrolled —
on arrays of shape (2, n) (left, right) so each NumPy operation serves both legs and
every sample of the step. No (n, 3, 3) stacks are built: the foot's rotation in the
root frame is

    R = Rz(Δ) Ry(θ) = | cΔ cθ   −sΔ   cΔ sθ |
                      | sΔ cθ    cΔ   sΔ sθ |
                      |  −sθ      0     cθ  |

and its third column is the sole's normal. The targets are the ankle points in the
root frame (x forward, y left, z up). The answers equal the general solvers' to
rounding (≈ 1e-15 rad; ``tests/kinematics/test_ik_paired.py``).

Reach: with p the vector from the hip point to the foot frame's origin (the ankle
roll point) in the root frame, a target with |p| beyond ``reach`` × the leg's longest
hip-to-ankle distance is pulled along p to it (and counted); a target the legs still
cannot reach raises :class:`~gaitforge.errors.GaitParamsError` naming the time and leg,
as the general solvers do.
"""

from __future__ import annotations

import numpy as np

from gaitforge.errors import GaitforgeError
from gaitforge.kinematics.ik_closed_form import check_reach
from gaitforge.kinematics.leg_model import leg_model
from gaitforge.robot.schema import SIDES, Robot

PI, TAU = float(np.pi), float(2 * np.pi)
LATERAL_TOL = (1.0 + 1e-9) ** 2  # d/ρ beyond 1 + 1e-9: out of reach sideways, as the one-leg solvers check


def _pair(values) -> float | np.ndarray:
    """A per-leg constant: one float where both legs share it, else a (2, 1) column (broadcast against
    (2, n) arrays)."""
    left, right = (float(v) for v in values)
    return left if left == right else np.array([[left], [right]])


def _nonzero(c: float | np.ndarray) -> bool:
    """False for a constant that is 0 on both legs (its terms are left out)."""
    return not isinstance(c, float) or c != 0.0


def _terms(*pairs) -> np.ndarray | None:
    """Σ c·x over (c, x) pairs, leaving out the terms whose constant c is 0 on both legs (x is then not
    even made: pass it as a function); None when every constant is 0."""
    out = None
    for c, made in pairs:
        if not _nonzero(c):
            continue
        x = made() if callable(made) else made
        term = x if isinstance(c, float) and c == 1.0 else (-x if isinstance(c, float) and c == -1.0 else c * x)
        out = term if out is None else out + term
    return out


def _plus(x: np.ndarray | None, c: float | np.ndarray, like: np.ndarray | None = None) -> np.ndarray:
    """x + c, leaving out a c that is 0 on both legs; x None (no terms) is 0 (shaped ``like``)."""
    if x is None:
        x = np.zeros_like(like)
    return x + c if _nonzero(c) else x


_OR, _MAX = np.logical_or.reduce, np.maximum.reduce  # the ufuncs' reduce: ndarray.any and .max add a Python layer


def _any(x: np.ndarray) -> bool:
    return bool(_OR(x, axis=None))


def _max(x: np.ndarray) -> float:
    return _MAX(x, axis=None)


def _clip1(x: np.ndarray) -> np.ndarray:
    return np.minimum(np.maximum(x, -1.0), 1.0)


def _wrap(angle: np.ndarray) -> np.ndarray:
    return (angle + PI) % TAU - PI


def _nearest_zero(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    return np.where(np.abs(first) <= np.abs(second), first, second)


class PairedNaoIK:
    """The closed-form IK of a robot's two Nao-structure legs, both at once (see the module docstring).

    The targets are arrays (2, n), left leg then right: the ankle points x, y, z in the root frame,
    each foot's pitch θ and its yaw Δ relative to the trunk. :meth:`rotation` turns (θ, Δ) into the
    trigonometric terms the rest reads, :meth:`hip_to_foot` the ankle points into p and the ankle points
    from the hip points (pulled within reach); then :meth:`free_hip_yaw_pitch` gives each leg's
    HipYawPitch of its exact six-joint solution and :meth:`held` the twelve angles with HipYawPitch held
    at one angle per sample. A robot without the Nao structure (or with an ankle roll offset sideways,
    which the held form does not allow) raises :class:`GaitforgeError` naming the reason.
    """

    def __init__(self, robot: Robot, reach: float = 0.998) -> None:
        models = [leg_model(robot, side) for side in SIDES]
        for m in models:
            if not m.closed_form or abs(m.roll[1]) > 1e-12:
                why = m.why_not or f"its ankle roll joint is offset sideways ({m.roll[1]} m)"
                raise GaitforgeError(f"robot {robot.name!r}: the {m.side} leg cannot use the paired closed form: {why}")
        self.robot, self.models = robot, models
        self.hip = [_pair(m.hip[i] for m in models) for i in range(3)]
        self.ankle_point = [_pair(m.ankle_point[i] for m in models) for i in range(3)]
        self.roll = [_pair(m.roll[i] for m in models) for i in range(3)]
        self.axis = [_pair(m.yaw_axis[i] for m in models) for i in range(3)]
        self.lateral_free = _pair(m.knee[1] + m.ankle[1] + m.roll[1] for m in models)
        self.lateral_held = _pair(m.knee[1] + m.ankle[1] for m in models)
        kc = [complex(m.knee[2], m.knee[0]) for m in models]
        nc = [complex(m.ankle[2], m.ankle[0]) for m in models]
        self.kc = (_pair(k.real for k in kc), _pair(k.imag for k in kc))
        self.nc = (_pair(k.real for k in nc), _pair(k.imag for k in nc))
        k_abs, n_abs = [abs(k) for k in kc], [abs(k) for k in nc]
        self.knee_sq = _pair(k * k + n * n for k, n in zip(k_abs, n_abs))
        self.knee_den = _pair(2 * k * n for k, n in zip(k_abs, n_abs))
        self.delta = _pair(float(np.angle(k * np.conj(n))) for k, n in zip(kc, nc))
        signs = np.stack([m.signs for m in models], axis=1)[:, :, None]  # (5, 2, 1)
        self.signs = None if (signs == 1.0).all() else signs
        self.longest = _pair(reach * m.reach[1] for m in models)
        self._minus_hip = [-h if _nonzero(h) else None for h in self.hip]
        self._minus_axis = [-a for a in self.axis]
        self._flat_ankle = not any(_nonzero(a) for a in self.ankle_point)
        self._wide: dict[tuple, np.ndarray] = {}  # see _at

    def _at(self, c: float | np.ndarray, shape: tuple) -> float | np.ndarray:
        """A per-leg constant of this solver (an attribute, not a temporary) as an operand of arrays of ``shape``:
        a float as it is, a (2, 1) column broadcast into a full array, kept per shape. A NumPy call that
        broadcasts costs ≈ 0.7 µs more than one on operands of one shape; the values are the same."""
        if isinstance(c, float):
            return c
        key = (id(c), shape)
        wide = self._wide.get(key)
        if wide is None:
            if len(self._wide) > 64:
                self._wide.clear()
            wide = self._wide[key] = np.ascontiguousarray(np.broadcast_to(c, shape))
        return wide

    # -- targets --------------------------------------------------------------------------------
    @staticmethod
    def rotation(pitch: np.ndarray, yaw: np.ndarray) -> tuple[np.ndarray, ...]:
        """(cΔ, sΔ, cθ, sθ, cΔ sθ, sΔ sθ) of each foot's rotation in the root frame (the last two and cθ:
        the sole's normal)."""
        cd, sd, ct, st = np.cos(yaw), np.sin(yaw), np.cos(pitch), np.sin(pitch)
        return cd, sd, ct, st, cd * st, sd * st

    def hip_to_foot(self, ankle, trig) -> tuple[list[np.ndarray], list[np.ndarray], int]:
        """(p, the ankle points from the hip point, how many were pulled in), all in the root frame:
        p is the hip point → the foot frame's origin (ankle − R·ankle_point), pulled within reach."""
        shape = ankle[0].shape
        rel = [ankle[i] if h is None else ankle[i] + self._at(h, shape) for i, h in enumerate(self._minus_hip)]
        if self._flat_ankle:  # the ankle point is the foot frame's origin: p = rel
            p = rel
        else:
            cd, sd, ct, st, cs, ss = trig
            a0, a1, a2 = self.ankle_point
            rap = (a0 * cd * ct - a1 * sd + a2 * cs, a0 * sd * ct + a1 * cd + a2 * ss, a2 * ct - a0 * st)
            p = [rel[i] - rap[i] for i in range(3)]
        length = np.sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2])
        far = length > self.longest
        if not _any(far):
            return p, rel, 0
        scale = np.where(far, self.longest / np.maximum(length, 1e-300), 1.0)
        p = [v * scale for v in p]
        rel = [np.where(far, p[i] if self._flat_ankle else p[i] + rap[i], rel[i]) for i in range(3)]
        return p, rel, int(far.sum())

    # -- the free HipYawPitch --------------------------------------------------------------------
    def free_hip_yaw_pitch(self, p, trig, times=None) -> np.ndarray:
        """q1 (2, n) of each leg's exact six-joint solution: steps 1 and 4 of the closed form (q1 needs
        only the ankle roll q6 and R: Q e_y = R Rx(q6)ᵀ e_y); the knee's reach is checked as there."""
        cd, sd, ct, st, cs, ss = trig
        px, py, pz = p
        hx = ct * (cd * px + sd * py) - st * pz  # h = Rᵀ p
        hy = cd * py - sd * px
        hz = cs * px + ss * py + ct * pz
        # 1. Ankle roll: hy cos q6 − hz sin q6 = d, the root nearest 0 (c6, s6 from its half-angle tangent).
        t6, lateral = self._root_near_zero(hy, -hz, self.lateral_free)
        tt = t6 * t6
        c6, s6 = (1.0 - tt) / (1.0 + tt), 2.0 * t6 / (1.0 + tt)
        rx, _, rz = self.roll
        ux, uz = _plus(hx, -rx), _plus(s6 * hy + c6 * hz, -rz)
        self._cos_knee(ux, uz, lateral, times)  # only its reach check: q1 does not depend on the knee
        w = (-sd * c6 - cs * s6, cd * c6 - ss * s6, -ct * s6)  # Q e_y
        a = self.axis
        big_b = _plus(_terms((self._at(a[2], w[0].shape), w[1]), (-a[1], w[2])), 0.0, like=w[0])  # −(a × w)_x
        if not _nonzero(a[0]):  # C = 0 (the Nao's axes): tan q1 = −A/B, the root in [−π/2, π/2]
            return np.arctan2(np.where(big_b <= 0.0, w[0], -w[0]), np.abs(big_b))
        cc = a[0] * _terms(*zip(a, w))  # A cos q1 + B sin q1 = −C
        big_a = w[0] - cc
        spread = np.arccos(_clip1(-cc / np.maximum(np.hypot(big_a, big_b), 1e-300)))
        beta = np.arctan2(big_b, big_a)
        return _nearest_zero(_wrap(beta + spread), _wrap(beta - spread))

    # -- HipYawPitch held -----------------------------------------------------------------------
    def held(self, rel, trig, q1: np.ndarray, times=None) -> np.ndarray:
        """Angles (n, 12), left leg then right, each in ``robot.legs[side]`` order, with HipYawPitch held
        at ``q1`` (n,), for the ankle points ``rel`` from the hip points (:meth:`hip_to_foot`):
        :func:`~gaitforge.kinematics.ik_closed_form.held_leg_ik`'s steps."""
        _, _, ct, _, cs, ss = trig
        both = self._first_joint([np.array([rel[0], cs]), np.array([rel[1], ss]), np.array([rel[2], ct])], q1)
        (px, nx), (py, ny), (pz, nz) = both  # the ankle point and the sole's normal after the first joint
        rz = self.roll[2]
        ay, az = (py + rz * ny, pz + rz * nz) if _nonzero(rz) else (py, pz)
        # c2 ay + s2 az = d: the hip roll, the root nearest 0
        t2, lateral = self._root_near_zero(ay, az, self.lateral_held)
        tt = t2 * t2
        q2, c2, s2 = 2.0 * np.arctan(t2), (1.0 - tt) / (1.0 + tt), 2.0 * t2 / (1.0 + tt)
        s6 = _clip1(-(c2 * ny + s2 * nz))
        c6 = np.sqrt(1.0 - s6 * s6)
        q6 = np.arctan2(s6, c6)
        theta = np.arctan2(nx, c2 * nz - s2 * ny)
        gz, gx = c2 * pz - s2 * py, px
        if _nonzero(rz):
            wz = rz * (1.0 - c6)
            gz, gx = gz - np.cos(theta) * wz, gx - np.sin(theta) * wz
        q4 = _plus(np.arccos(_clip1(self._cos_knee(gx, gz, lateral, times))), self.delta)
        c4, s4 = np.cos(q4), np.sin(q4)
        (kz, kx), (nz_, nx_) = self.kc, self.nc
        bz = _plus(_terms((nz_, c4), (-nx_, s4)), kz)  # K + e^{i q4} N
        bx = _plus(_terms((nz_, s4), (nx_, c4)), kx)
        q3 = np.arctan2(gx * bz - gz * bx, gz * bz + gx * bx)
        q5 = _wrap(theta - q3 - q4)
        out = np.empty((6,) + q2.shape)
        out[0] = q1
        out[1], out[2], out[3], out[4], out[5] = q2, q3, q4, q5, q6
        if self.signs is not None:
            out[1:] *= self.signs
        return out.transpose(2, 1, 0).reshape(q2.shape[1], 12)

    def _first_joint(self, v: list[np.ndarray], q1: np.ndarray) -> list[np.ndarray]:
        """Rot(a, q1)ᵀ v = cos q1 · v − sin q1 · (a × v) + (1 − cos q1)(a · v) a (Rodrigues, a the unit
        axis), for any stack of vectors v (components first); v itself where q1 is 0 throughout."""
        if not _any(q1):
            return v
        shape = v[0].shape
        # every operand of the shape of v (a broadcasting one costs more than the copy): cos q1 and sin q1 of
        # each sample once, then over every vector and leg; the axis' per-leg components widened
        c1, s1 = np.empty(shape), np.empty(shape)
        c1[...], s1[...] = np.cos(q1), np.sin(q1)
        a = [self._at(c, shape) for c in self.axis]
        minus = [self._at(c, shape) for c in self._minus_axis]
        cross = (_terms((a[1], v[2]), (minus[2], v[1])), _terms((a[2], v[0]), (minus[0], v[2])),
                 _terms((a[0], v[1]), (minus[1], v[0])))  # fmt: skip
        along = (1.0 - c1) * _terms(*zip(a, v))
        out = []
        for i in range(3):
            u = c1 * v[i]
            if cross[i] is not None:
                u = u - s1 * cross[i]
            if _nonzero(a[i]):
                u = u + a[i] * along
            out.append(u)
        return out

    @staticmethod
    def _root_near_zero(a: np.ndarray, b: np.ndarray, d: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """tan(q/2) of the root q nearest 0 of a cos q + b sin q = d, and d² − (1 + 1e-9)² (a² + b²) (> 0:
        the target out of reach sideways, d/ρ > 1 + 1e-9, as the one-leg solvers check).

        With t = tan(q/2): (d + a) t² − 2 b t + (d − a) = 0, whose root of least |t| (q = 2 atan t: least |q|)
        is t = (d − a) / (b + sgn(b) √(a² + b² − d²)) — the two roots γ ± acos(d/ρ) (γ = atan2(b, a),
        ρ = |(a, b)|) of the one-leg solvers, without their wrapping. At the edge of the reach (d ≥ ρ) the
        root is taken with the square root 0."""
        rho2 = a * a + b * b
        d2 = d * d
        root = np.sqrt(np.maximum(rho2 - d2, 0.0))
        den = b + np.copysign(root, b)
        return (d - a) / (den + np.copysign(1e-300, den)), d2 - LATERAL_TOL * rho2

    def _cos_knee(self, dx, dz, lateral, times) -> np.ndarray:
        """cos(q4 − δ) for the knee-to-ankle chord (dz, dx), by the law of cosines
        (:func:`~gaitforge.kinematics.ik_closed_form._knee_angle`); a chord or a sideways target out of
        reach (``lateral`` > 0, :meth:`_root_near_zero`) raises, as there."""
        chord2 = dz * dz + dx * dx
        cos_knee = (chord2 - self.knee_sq) / self.knee_den
        if _max(np.abs(cos_knee)) <= 1.0 + 1e-9 and _max(lateral) <= 0.0:  # (False with a NaN)
            return cos_knee
        bad = (np.abs(cos_knee) > 1.0 + 1e-9) | ~(lateral <= 0.0) | ~np.isfinite(cos_knee)
        if bad.any():
            k = int(np.flatnonzero(bad.any(axis=1))[0])
            ratio = np.where(lateral[k] > 0.0, 2.0, 0.0)  # only whether each sample is out of reach sideways
            check_reach(self.models[k], self.robot, np.sqrt(chord2[k]), cos_knee[k], ratio, times)
        return cos_knee
