"""The swing foot of the pattern generator (:mod:`gaitforge.engine.pattern`): its profile, its swing, its track.

* :class:`FastSwingProfile`: the thesis' C² swing (:class:`~gaitforge.plan.swing.SwingProfile`: pitch
  spline 3.5–3.6, rotation about the toe 3.7–3.8 and the heel 3.9–3.10, air splines 3.11) built with
  :func:`~gaitforge.engine.fastspline.c2_spline`;
* :class:`FootSwing`: one foot's swing of a :class:`~gaitforge.engine.footsteps.Footstep` in the support
  foot's frame, with the lateral move and the yaw blended in the air by a quintic (and the outward bulge
  that keeps a turning foot clear of the support foot);
* :class:`FootTrack`: a foot at rest or in its swing, evaluable over the current step.
"""

from __future__ import annotations

import math

import numpy as np

from gaitforge.engine.fastspline import Cubic, c2_spline
from gaitforge.engine.footsteps import Footstep, Pose2
from gaitforge.plan.swing import FLAT, HEEL, SWING, TOE, SwingProfile, SwingTiming
from gaitforge.robot.schema import Foot

__all__ = ["FastSwingProfile", "FootSwing", "FootTrack", "angle_diff"]


_PITCHES: dict[tuple, Cubic] = {}  # FastSwingProfile's pitch splines by (timing, toe-off and heel-strike pitch)
_AIR: dict[tuple, tuple] = {}  # FastSwingProfile's air phase but for the travel: by pitch key, lift and foot
_CODES = np.array([FLAT, TOE, SWING, HEEL, FLAT], dtype="<U1")  # the phases' contact codes in their order
# the ufuncs' reductions: ndarray.all and .min add a Python layer to each call
_ALL, _MIN = np.logical_and.reduce, np.minimum.reduce
#: A swing with at most this many rows to compute is evaluated in plain floats (FootSwing._evaluate_few): below
#: ≈ 20 rows that costs less than NumPy's ≈ 60 calls (the previous swing's landing in a step's table: 7–13).
FEW_ROWS = 16


def _sorted(tau: np.ndarray) -> bool:
    """Whether 1-D ``tau`` is sorted (and free of NaN)."""
    return tau.ndim == 1 and bool(_ALL(tau[1:] >= tau[:-1]))


def _filled(n: int, value: float) -> np.ndarray:
    """``np.full(n, value)`` (a float), without its Python layer."""
    out = np.empty(n)
    out.fill(value)
    return out


class FastSwingProfile(SwingProfile):
    """:class:`~gaitforge.plan.swing.SwingProfile` (C²) with its three splines — the pitch (3.5, 3.6) and the
    air phase's x and z (3.11) — solved by :func:`~gaitforge.engine.fastspline.c2_spline` on the same knots,
    data, end velocities and end accelerations: the same functions to rounding (≈ 1e-15), built in a
    tenth of the time, since a walk under changing commands plans a new profile almost every step."""

    def __init__(self, foot: Foot, timing: SwingTiming, travel: float, lift: float, toe_off_pitch: float,
                 heel_strike_pitch: float, c2: bool = True) -> None:  # fmt: skip
        if not c2:
            raise ValueError("FastSwingProfile is the C² profile; use SwingProfile for C¹")
        self._set_geometry(foot, timing, travel, True)
        key = self._pitch_key = (timing, float(toe_off_pitch), float(heel_strike_pitch))
        pitch = _PITCHES.get(key)  # the same for every step of a walk at full step length (its pitches cap there)
        if pitch is None:
            if len(_PITCHES) > 256:
                _PITCHES.clear()
            pitch = _PITCHES[key] = c2_spline([0.0, timing.toe_off, timing.apex, timing.heel_strike, timing.flat],
                                              [0.0, toe_off_pitch, 0.0, -heel_strike_pitch, 0.0], (0.0, 0.0),
                                              (0.0, 0.0))  # fmt: skip
        self.pitch = pitch
        self.x_air, self.z_air = self._air_splines(lift)
        self._bounds = (5e-324, timing.toe_off, timing.heel_strike, timing.flat)  # for runs

    def evaluate(self, tau: np.ndarray, nu: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x, z, pitch) at local times ``tau`` as :meth:`SwingProfile.evaluate` gives them, the pitch evaluated
        once for both rotation phases (there: three times per phase, with its rates); derivatives as there."""
        if nu != 0:
            return super().evaluate(tau, nu)
        return self.evaluate_contact(tau, codes=False)[:3]

    def evaluate_contact(self, tau: np.ndarray, codes: bool = True):
        """(x, z, pitch, contact codes or None) at local times ``tau``: :meth:`evaluate` and
        :meth:`~gaitforge.plan.swing.SwingProfile.contact` at once. Sorted times (a step's table, a swing's
        samples) fall into the phases in runs (:meth:`runs`): slices instead of masks, the same operations on
        the same values."""
        tau = np.asarray(tau, dtype=float)
        if not _sorted(tau):  # unsorted (or NaN): by masks
            return (*self._evaluate_masked(tau), self.contact(tau) if codes else None)
        return self.evaluate_runs(tau, self.runs(tau), codes)

    def runs(self, tau: np.ndarray) -> list[int]:
        """For sorted ``tau``: the indices of the first τ > 0 (≥ the least positive float), ≥ τ1, ≥ τ3, ≥ τ4."""
        return tau.searchsorted(self._bounds).tolist()

    def evaluate_runs(self, tau: np.ndarray, runs: list[int], codes: bool = True):
        """:meth:`evaluate_contact` for sorted ``tau`` whose phase runs (:meth:`runs`) are known."""
        i1, i2, i3, i4 = runs
        foot, n = self.foot, tau.size
        x, z, q = np.zeros(n), _filled(n, foot.ankle_height), np.zeros(n)
        x[i4:] = self.travel
        if i4 > i1:
            q[i1:i4] = self.pitch(tau[i1:i4])
        if i2 > i1:  # about the toe (3.7, 3.8)
            angle = self._theta1 + q[i1:i2]
            x[i1:i2], z[i1:i2] = foot.toe - self._l1 * np.cos(angle), self._l1 * np.sin(angle)
        if i4 > i3:  # about the heel (3.9, 3.10)
            angle = self._theta2 - q[i3:i4]
            x[i3:i4], z[i3:i4] = (self.travel - foot.heel) + self._l2 * np.cos(angle), self._l2 * np.sin(angle)
        if i3 > i2:
            air = tau[i2:i3]
            x[i2:i3], z[i2:i3] = self.x_air(air), self.z_air(air)
        if not codes:
            return x, z, q, None
        return x, z, q, _CODES.repeat((i1, i2 - i1, i3 - i2, i4 - i3, n - i4))

    def rows(self, tau: list[float], runs: list[int]) -> list[tuple[float, float, float]]:
        """(x, z, pitch) at each of sorted local times ``tau`` (plain floats, phase runs :meth:`runs`), as
        :meth:`evaluate_runs` gives them: the same operations in the same order, one sample at a time (for a
        few samples NumPy's cost per call is most of the work)."""
        i1, i2, i3, i4 = runs
        foot, travel, h = self.foot, self.travel, self.foot.ankle_height
        l1, theta1, l2, theta2, back = self._l1, self._theta1, self._l2, self._theta2, self.travel - self.foot.heel
        out = []
        for k, u in enumerate(tau):
            if k < i1 or k >= i4:
                out.append((0.0 if k < i1 else travel, h, 0.0))
                continue
            q = self.pitch.value(u)
            if k < i2:  # about the toe (3.7, 3.8)
                out.append((foot.toe - l1 * math.cos(theta1 + q), l1 * math.sin(theta1 + q), q))
            elif k >= i3:  # about the heel (3.9, 3.10)
                out.append((back + l2 * math.cos(theta2 - q), l2 * math.sin(theta2 - q), q))
            else:
                out.append((self.x_air.value(u), self.z_air.value(u), q))
        return out

    def _evaluate_masked(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`evaluate` for times in any order, by boolean masks."""
        timing, foot = self.timing, self.foot
        x = np.zeros_like(tau)
        z = np.full_like(tau, foot.ankle_height)
        q = np.zeros_like(tau)
        x[tau >= timing.flat] = self.travel
        moving = (tau > 0) & (tau < timing.flat)
        if moving.any():
            q[moving] = self.pitch(tau[moving])
            toe = moving & (tau < timing.toe_off)
            if toe.any():  # about the toe (3.7, 3.8)
                angle = self._theta1 + q[toe]
                x[toe], z[toe] = foot.toe - self._l1 * np.cos(angle), self._l1 * np.sin(angle)
            heel = (tau >= timing.heel_strike) & (tau < timing.flat)
            if heel.any():  # about the heel (3.9, 3.10)
                angle = self._theta2 - q[heel]
                x[heel], z[heel] = (self.travel - foot.heel) + self._l2 * np.cos(angle), self._l2 * np.sin(angle)
        air = (tau >= timing.toe_off) & (tau < timing.heel_strike)
        if air.any():
            x[air], z[air] = self.x_air(tau[air]), self.z_air(tau[air])
        return x, z, q

    def _air_splines(self, lift: float) -> tuple[Cubic, Cubic]:
        """x and z through the toe-off pose, the apex and the heel-strike pose, clamped to the rotation phases'
        velocities and accelerations there (3.7–3.10 and their derivatives, in plain floats). Only x depends on
        the travel (the heel-strike x is travel − heel + l2 cos(θ2 − q)): z and the rest of x's data are kept
        per timing, pitches, lift and foot (:data:`_AIR`)."""
        timing, foot = self.timing, self.foot
        key = (self._pitch_key, lift, foot.toe, foot.heel, foot.ankle_height)
        cached = _AIR.get(key)
        if cached is None:
            if len(_AIR) > 256:
                _AIR.clear()
            cached = _AIR[key] = self._air_parts(lift)
        toe, (heel_x, heel_v, heel_a), z_air = cached
        knots = [timing.toe_off, timing.apex, timing.heel_strike]
        x_air = c2_spline(knots, [toe[0], self.travel / 2, self.travel - foot.heel + heel_x], (toe[1], heel_v),
                          (toe[2], heel_a))  # fmt: skip
        return x_air, z_air

    def _air_parts(self, lift: float) -> tuple[tuple[float, float, float], tuple[float, float, float], Cubic]:
        """(the toe-off x state, the heel-strike x state less travel − heel, the z spline) of :meth:`_air_splines`."""
        timing, foot = self.timing, self.foot
        q, dq, ddq = self.pitch.state(timing.toe_off)
        c, s, l1 = math.cos(self._theta1 + q), math.sin(self._theta1 + q), self._l1
        toe = ((foot.toe - l1 * c, l1 * s), (l1 * s * dq, l1 * c * dq),
               (l1 * (c * dq**2 + s * ddq), l1 * (-s * dq**2 + c * ddq)))  # fmt: skip
        q, dq, ddq = self.pitch.state(timing.heel_strike)
        c, s, l2 = math.cos(self._theta2 - q), math.sin(self._theta2 - q), self._l2
        heel = ((l2 * c, l2 * s), (l2 * s * dq, -l2 * c * dq),
                (l2 * (-c * dq**2 + s * ddq), l2 * (-s * dq**2 - c * ddq)))  # fmt: skip
        knots = [timing.toe_off, timing.apex, timing.heel_strike]
        z_air = c2_spline(knots, [toe[0][1], foot.ankle_height + lift, heel[0][1]], (toe[1][1], heel[1][1]),
                          (toe[2][1], heel[2][1]))  # fmt: skip
        return (toe[0][0], toe[1][0], toe[2][0]), (heel[0][0], heel[1][0], heel[2][0]), z_air


class FootSwing:
    """One foot's swing of a :class:`Footstep`, from heel-off at ``t0`` until flat at ``t0 + τ4``."""

    def __init__(self, step: Footstep, t0: float, profile: SwingProfile, bulge: float = 0.0) -> None:
        self.step, self.t0, self.profile = step, float(t0), profile
        self.bulge = float(bulge)  # outward (m, signed in the frame's y) at mid-air, to clear the support foot
        # A horizontal world offset (callable t -> (n, 2)) for a swing re-planned in flight
        # (engine.step_adjust.SwingShift, C² and held after the heel strike); None: as planned.
        self.offset = None
        self.warp = None  # real time -> the profile's time, for a quick step (engine.step_adjust.SwingWarp)
        self.frame = Pose2(step.start.x, step.start.y, step.support.yaw)
        rel = self.frame.relative(step.end)
        self.lateral = rel.y
        self.yaw0 = step.start.yaw - step.support.yaw
        self.yaw1 = self.yaw0 + angle_diff(step.end.yaw, step.start.yaw)
        timing = profile.timing
        self._air = (timing.toe_off, timing.heel_strike)
        self._cos_sin = (math.cos(self.frame.yaw), math.sin(self.frame.yaw))

    def blend(self, tau: np.ndarray) -> np.ndarray:
        """smoothstep5 of the air phase's fraction, its arithmetic as there (v = u clipped to [0, 1]; np.clip's
        values by two ufuncs, which cost less than its wrapper)."""
        a, b = self._air
        v = np.minimum(np.maximum((tau - a) / (b - a), 0.0), 1.0)
        return v * v * v * (10 - 15 * v + 6 * v * v)

    def evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Ankle (n, 3), yaw (n,), pitch (n,) and contact codes (n,) at times ``t``."""
        return self._evaluate(t, True)

    def plan_view(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Ankle (n, 3) and yaw (n,) at times ``t``, as :meth:`evaluate` gives them (no contact codes)."""
        return self._evaluate(t, False)[:2]

    def _evaluate(self, t: np.ndarray, codes: bool):
        tau = (np.asarray(t, dtype=float) if self.warp is None else self.warp(t)) - self.t0
        profile, n = self.profile, tau.size
        if not (isinstance(profile, FastSwingProfile) and _sorted(tau)):
            (x, z, pitch), contact = profile.evaluate(tau), profile.contact(tau) if codes else None
            return self._place(t, tau, x, z, pitch, self.blend(tau), contact)
        runs = profile.runs(tau)
        # Past τ4 every sample is the same (flat at the landing, the blends at 1): a table that runs past it
        # (the previous swing, in the next step's double support) computes the first such row and repeats it
        # (not with an offset, a function of the clock).
        rows = n if self.offset is not None else min(n, runs[3] + 1)
        if rows <= FEW_ROWS and self.offset is None and not self.bulge:
            return self._evaluate_few(tau, runs, rows, codes)
        head = tau[:rows] if rows < n else tau
        x, z, pitch, contact = profile.evaluate_runs(head, [min(i, rows) for i in runs], codes)
        # The blend is 0 before lift-off and 1 from landing on (smoothstep5 of u clipped to 0 and to 1, exactly):
        # without samples in the air it needs no evaluation.
        i2, i3 = min(runs[1], rows), min(runs[2], rows)
        if i3 > i2:
            blend = self.blend(head)
        else:
            blend = np.zeros(rows)
            blend[i3:] = 1.0
        ankle, yaw, pitch, contact = self._place(t, head, x, z, pitch, blend, contact)
        if rows < n:  # the rows, then the last one again up to n
            index = np.minimum(np.arange(n), rows - 1)
            ankle, yaw, pitch = ankle.take(index, axis=0), yaw.take(index), pitch.take(index)
            contact = None if contact is None else contact.take(index)
        return ankle, yaw, pitch, contact

    def _evaluate_few(self, tau: np.ndarray, runs: list[int], rows: int, codes: bool):
        """:meth:`_evaluate` of a plain swing (no bulge, no offset) with at most :data:`FEW_ROWS` rows to compute,
        in plain floats: the profile's :meth:`~FastSwingProfile.rows`, the blend (0 before the air, 1 from the
        landing on, smoothstep5 in it) and :meth:`_place`'s operations, each in the same order; then the last
        row again up to n."""
        a, b = self._air
        frame, (c, s) = self.frame, self._cos_sin
        lateral, yaw0, turn = self.lateral, frame.yaw + self.yaw0, self.yaw1 - self.yaw0
        head = tau[:rows].tolist()
        i2, i3 = runs[1], runs[2]
        ankle, yaw, pitch = [], [], []
        for k, (x, z, q) in enumerate(self.profile.rows(head, [min(i, rows) for i in runs])):
            if k < i2 or k >= i3:
                blend = 0.0 if k < i2 else 1.0
            else:
                v = min(max((head[k] - a) / (b - a), 0.0), 1.0)
                blend = v * v * v * (10 - 15 * v + 6 * v * v)
            ly = lateral * blend
            ankle.append((frame.x + c * x - s * ly, frame.y + s * x + c * ly, z))
            yaw.append(yaw0 + turn * blend)
            pitch.append(q)
        more = tau.size - rows
        if more:
            ankle, yaw, pitch = ankle + ankle[-1:] * more, yaw + yaw[-1:] * more, pitch + pitch[-1:] * more
        i1, _, _, i4 = runs
        contact = _CODES.repeat((i1, i2 - i1, i3 - i2, i4 - i3, tau.size - i4)) if codes else None
        return np.array(ankle), np.array(yaw), np.array(pitch), contact

    def _place(self, t, tau, x, z, pitch, blend, contact):
        """The profile's (x, z) with the lateral blend (and bulge) in the world; the yaw blended."""
        ly = self.lateral * blend
        if self.bulge:
            a, b = self._air
            u = np.minimum(np.maximum((tau - a) / (b - a), 0.0), 1.0)
            ly = ly + self.bulge * 64.0 * (u * (1.0 - u)) ** 3  # zero rate and acceleration at lift-off and landing
        frame = self.frame
        c, s = self._cos_sin
        ankle = np.empty((tau.size, 3))
        ankle[:, 0], ankle[:, 1], ankle[:, 2] = frame.x + c * x - s * ly, frame.y + s * x + c * ly, z
        if self.offset is not None:
            ankle[:, :2] += self.offset(np.asarray(t, dtype=float))
        yaw = frame.yaw + self.yaw0 + (self.yaw1 - self.yaw0) * blend
        return ankle, yaw, pitch, contact

    @property
    def t_flat(self) -> float:
        return self.t0 + self.profile.timing.flat


def angle_diff(a: float, b: float) -> float:
    """a − b wrapped to (−π, π]."""
    return math.atan2(math.sin(a - b), math.cos(a - b))


class FootTrack:
    """One foot: at rest at ``pose`` or in a swing; evaluable over the current step."""

    def __init__(self, pose: Pose2, ankle_height: float) -> None:
        self.pose = pose
        self.ankle_height = float(ankle_height)
        self.swing: FootSwing | None = None

    def start_swing(self, swing: FootSwing) -> None:
        self.swing = swing
        self.pose = swing.step.end

    def evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        t = np.asarray(t, dtype=float)
        if self.swing is not None and t.size and _MIN(t, axis=None) < self.swing.t_flat:
            return self.swing.evaluate(t)
        n = t.size
        ankle = np.empty((n, 3))
        ankle[:] = (self.pose.x, self.pose.y, self.ankle_height)
        return ankle, _filled(n, self.pose.yaw), np.zeros(n), np.full(n, FLAT, dtype="<U1")
