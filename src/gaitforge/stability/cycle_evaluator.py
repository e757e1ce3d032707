"""The batch evaluator: the stability figures of one periodic cycle for a whole swarm in one vectorised call.

How it works is in :class:`CycleEvaluator`'s docstring; the figures are
:func:`~gaitforge.stability.objective.score_stability`'s over the cycle of
:mod:`gaitforge.stability.cycle`.
"""

from __future__ import annotations

import json
from dataclasses import fields

import numpy as np

from gaitforge.errors import GaitforgeError, GaitParamsError, UnknownChoiceError
from gaitforge.plan.params import GaitParams
from gaitforge.plan.state import PlanState
from gaitforge.plan.walk import GaitPlan
from gaitforge.robot.schema import Robot
from gaitforge.stability.accelerations import (
    JET_OFFSETS,
    JET_STEP,
    check_accel_mode,
    jet_derivatives,
    sample_derivatives,
    stencil_derivatives,
)
from gaitforge.stability.cycle import cycle_params, cycle_times, plan_cycle_regions
from gaitforge.stability.link_models import SevenLinkModel, link_model
from gaitforge.stability.objective import StabilityScore, score_stability
from gaitforge.stability.zmp import G, zmp_of_frames

OBJECTIVES = ("score", "J", "min_margin", "mean_margin")


class CycleEvaluator:
    """Scores of one periodic cycle for many hip parameter vectors at once.

    ``evaluator(X)`` with X of shape (n, 5) — rows (d_xs, d_xe, d_ys, d_ym,
    d_ye) in m — returns the (n,) scores to maximise (``objective``: the
    penalised J ``"score"`` by default, or ``"J"``, ``"min_margin"``,
    ``"mean_margin"``), so it is a :class:`gaitforge.optimize.BatchObjective`.
    :meth:`evaluate` returns every figure (:class:`StabilityScore` of arrays).

    How: in the cycle the feet do not depend on the hip parameters, and the
    hip's periodic x and y splines are linear in them (a spline is linear in
    its data). So the hip track, its velocity and its acceleration at the
    cycle's samples are an affine map of the parameters, whose basis is
    computed once from the planner's own :class:`~gaitforge.plan.hip.HipTrack`
    (unit responses). A batch is then one matrix product for the hips, one
    vectorised knee (seven-link) or IK + FK (multibody) evaluation for all
    rows and samples, and the ZMP, margins and J over (n, samples) arrays. The
    support regions, the feet's share of the ZMP sums and the feet's tracks
    are computed once.

    Rows the legs cannot reach anywhere in the cycle, or with non-finite
    values, score NaN (an optimiser treats NaN as worst). Values outside the
    thesis' bounds (4.11), even negative ones, are evaluated as they are.
    """

    def __init__(
        self,
        robot: Robot,
        base_params: GaitParams,
        *,
        accel: str = "spline",
        rotational: bool = False,
        objective: str = "score",
        edge_contact: bool = True,
        g: float = G,
        **weights: float,
    ) -> None:
        check_accel_mode(accel)
        if objective not in OBJECTIVES:
            raise UnknownChoiceError("objective", objective, OBJECTIVES)
        self.robot = robot
        self.params = cycle_params(base_params)
        self.accel = accel
        self.rotational = rotational
        self.objective = objective
        self.g = g
        self.weights = weights
        self.model = link_model(robot)
        self.t = cycle_times(self.params)
        dt = self.params.dt
        # three-point differences need one sample either side of the window
        self._eval_t = self.t if accel == "spline" else np.concatenate([[self.t[0] - dt], self.t, [self.t[-1] + dt]])
        base = GaitPlan(robot, self.params)
        self.regions = plan_cycle_regions(base, self.t, edge_contact=edge_contact)
        orders = range(3) if accel == "spline" else range(1)
        self._feet = [base.evaluate(self._eval_t, nu) for nu in orders]
        zero = GaitPlan(robot, self.params.with_hip((0.0,) * 5)).hip_track
        hip0 = [zero.evaluate(self._eval_t, nu) for nu in orders]
        basis = []
        for j in range(5):
            unit = np.zeros(5)
            unit[j] = 1.0
            track = GaitPlan(robot, self.params.with_hip(tuple(unit))).hip_track
            basis.append([track.evaluate(self._eval_t, nu) - h0 for nu, h0 in zip(orders, hip0)])
        self._hip0 = hip0  # per order: (samples, 3)
        self._basis = [np.stack([b[k] for b in basis]) for k in range(len(hip0))]  # per order: (5, samples, 3)
        self._fast = isinstance(self.model, SevenLinkModel) and accel == "spline" and not rotational
        if self._fast:
            self._prepare_seven_link()

    # -- hips ----------------------------------------------------------------------------
    def hip(self, X: np.ndarray, nu: int = 0) -> np.ndarray:
        """Hip-centre tracks (n, samples, 3) (``nu``-th derivative) for parameter rows X (n, 5)."""
        return self._hip0[nu] + np.tensordot(X, self._basis[nu], axes=(1, 0))

    def _states(self, X: np.ndarray) -> list[PlanState]:
        n = X.shape[0]

        def wide(a: np.ndarray) -> np.ndarray:
            return np.broadcast_to(a, (n,) + a.shape)

        return [
            PlanState(self.hip(X, nu), wide(f.lankle), wide(f.rankle), wide(f.lfoot_pitch), wide(f.rfoot_pitch))
            for nu, f in enumerate(self._feet)
        ]

    # -- the seven-link fast path ------------------------------------------------------------
    def _prepare_seven_link(self) -> None:
        """Precompute what does not depend on the hip: the feet's share of the ZMP sums, ankle jets."""
        model: SevenLinkModel = self.model  # type: ignore[assignment]
        frames, _, second = jet_derivatives(model, *self._feet, rotation=False)
        feet = [3, 6]
        m = model.masses[feet]
        p, a = frames.com[:, feet], second.com[:, feet]
        weight = m * (a[..., 2] + self.g)
        self._feet_sums = (
            weight.sum(-1),
            (weight * p[..., 0] - m * a[..., 0] * p[..., 2]).sum(-1),
            (weight * p[..., 1] - m * a[..., 1] * p[..., 2]).sum(-1),
        )
        f0, f1, f2 = self._feet
        taus = np.asarray(JET_OFFSETS) * JET_STEP
        # per side: ankle jet components (3 axes, 5 offsets, 1, samples) and exact accelerations (3, samples)
        self._ankle_jets = {}
        self._ankle_acc = {}
        for side in ("lankle", "rankle"):
            a0, a1, a2 = getattr(f0, side), getattr(f1, side), getattr(f2, side)
            jet = a0[None] + taus[:, None, None] * a1[None] + (0.5 * taus**2)[:, None, None] * a2[None]  # (5, S, 3)
            self._ankle_jets[side] = np.ascontiguousarray(np.moveaxis(jet, -1, 0)[:, :, None, :])
            self._ankle_acc[side] = np.ascontiguousarray(a2.T)
        # hip basis by component: x from (d_xs, d_xe), y from (d_ys, d_ym, d_ye); z is constant
        self._hx = [(self._hip0[nu][:, 0], self._basis[nu][:2, :, 0]) for nu in range(3)]
        self._hy = [(self._hip0[nu][:, 1], self._basis[nu][2:, :, 1]) for nu in range(3)]
        self._hz = float(self._hip0[0][0, 2])
        b = self._basis[0]
        rest = np.abs(b[:, :, 2]).max() + np.abs(b[:2, :, 1]).max() + np.abs(b[2:, :, 0]).max()
        if rest > 1e-12 or np.ptp(self._hip0[0][:, 2]) > 1e-12:  # pragma: no cover - the planner changed
            self._fast = False

    def _seven_link_zmp(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """ZMP sums term by term on component arrays: upper body and legs from the hips, feet precomputed."""
        model: SevenLinkModel = self.model  # type: ignore[assignment]
        g = self.g
        hx = [c + X[:, :2] @ b for c, b in self._hx]  # position, velocity, acceleration: (n, S)
        hy = [c + X[:, 2:] @ b for c, b in self._hy]
        hz = self._hz
        taus = (np.asarray(JET_OFFSETS) * JET_STEP)[:, None, None]
        hx_jet = hx[0] + taus * hx[1] + 0.5 * taus**2 * hx[2]  # (5, n, S)
        hy_jet = hy[0] + taus * hy[1] + 0.5 * taus**2 * hy[2]
        fz0, mx0, my0 = self._feet_sums
        # upper body: z constant, z̈ = 0
        m_u = model.masses[0]
        off = model.upper_offset
        fz = fz0 + m_u * g
        mx = mx0 + m_u * (g * (hx[0] + off[0]) - hx[2] * (hz + off[2]))
        my = my0 + m_u * (g * (hy[0] + off[1]) - hy[2] * (hz + off[2]))
        reach = np.ones(X.shape[0], dtype=bool)
        thigh, shank = model.geometry.thigh, model.geometry.shank
        for sign, side, (ti, si) in ((1.0, "lankle", (1, 2)), (-1.0, "rankle", (4, 5))):
            ax, ay, az = self._ankle_jets[side]  # (5, 1, S)
            half = sign * model.half_width
            dx, dy, dz = hx_jet - ax, hy_jet + half - ay, hz - az
            rho = np.sqrt(dy * dy + dz * dz)
            r2 = dx * dx + rho * rho
            r = np.sqrt(r2)
            ok = (r[2] <= (thigh + shank) * (1 + 1e-9)) & (r[2] >= abs(thigh - shank))
            reach &= ok.all(axis=-1)
            c = np.clip((r2 + thigh * thigh - shank * shank) / (2 * thigh * r), -1.0, 1.0)
            sn = np.sqrt(1.0 - c * c)
            kx_rel = dx + thigh * (sn * rho - c * dx) / r
            kz_rel = (rho - thigh * (c * rho + sn * dx) / r) / rho
            kx, ky, kz = kx_rel + ax, kz_rel * dy + ay, kz_rel * dz + az  # (5, n, S)
            _, kxa = stencil_derivatives(list(kx), JET_STEP)
            _, kya = stencil_derivatives(list(ky), JET_STEP)
            _, kza = stencil_derivatives(list(kz), JET_STEP)
            axa, aya, aza = self._ankle_acc[side]
            # thigh: midpoint of hip joint and knee; shank: of knee and ankle
            for mass, (px, py, pz), (qx, qy, qz) in (
                (model.masses[ti], ((hx[0] + kx[2]) / 2, (hy[0] + half + ky[2]) / 2, (hz + kz[2]) / 2),
                 ((hx[2] + kxa) / 2, (hy[2] + kya) / 2, kza / 2)),
                (model.masses[si], ((kx[2] + ax[2]) / 2, (ky[2] + ay[2]) / 2, (kz[2] + az[2]) / 2),
                 ((kxa + axa) / 2, (kya + aya) / 2, (kza + aza) / 2)),
            ):
                w = mass * (qz + g)
                fz = fz + w
                mx = mx + w * px - mass * qx * pz
                my = my + w * py - mass * qy * pz
        with np.errstate(divide="ignore", invalid="ignore"):
            safe = np.where(fz > 0, fz, np.nan)
            zmp = np.stack([mx / safe, my / safe], axis=-1)
        return zmp, fz, reach

    # -- evaluation ------------------------------------------------------------------------
    def zmp(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """ZMP (n, samples, 2), F_z (n, samples) and a per-row 'judged' flag (n,) for rows X (n, 5)."""
        X = np.asarray(X, dtype=float)
        if X.ndim != 2 or X.shape[1] != 5:
            raise GaitforgeError(f"hip parameter vectors must have shape (n, 5), got {X.shape}")
        good = np.isfinite(X).all(axis=1)
        Xs = np.where(good[:, None], X, np.asarray(self.params.hip_vector))
        if self._fast:
            zmp, fz, reach = self._seven_link_zmp(Xs)
            return zmp, fz, good & reach
        try:
            zmp, fz, reach = self._general_zmp(Xs)
            return zmp, fz, good & reach
        except GaitParamsError:
            # the IK refuses a row out of reach: find it row by row (slow path, only when it happens)
            zmp = np.full((X.shape[0], self.t.size, 2), np.nan)
            fz = np.full((X.shape[0], self.t.size), np.nan)
            ok = good.copy()
            for i in range(X.shape[0]):
                try:
                    z, f, r = self._general_zmp(Xs[i : i + 1])
                    zmp[i], fz[i], ok[i] = z[0], f[0], ok[i] and bool(r[0])
                except GaitParamsError:
                    ok[i] = False
            return zmp, fz, ok

    def _general_zmp(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        states = self._states(X)
        if self.accel == "spline":
            frames, first, second = jet_derivatives(self.model, *states, rotation=self.rotational)
        else:
            frames = self.model.frames(states[0], rotation=self.rotational)
            first, second = sample_derivatives(frames, self._eval_t, axis=1)
        zmp, fz = zmp_of_frames(self.model, frames, first, second, rotational=self.rotational, g=self.g)
        reach = np.ones(X.shape[0], dtype=bool)
        if frames.reachable is not None:
            reach = frames.reachable.all(axis=-1)
        if self.accel != "spline":
            zmp, fz = zmp[:, 1:-1], fz[:, 1:-1]
            if frames.reachable is not None:
                reach = frames.reachable[:, 1:-1].all(axis=-1)
        return zmp, fz, reach

    def evaluate(self, X: np.ndarray) -> StabilityScore:
        """Every figure for each row of X (n, 5): a :class:`StabilityScore` of (n,) arrays."""
        zmp, fz, ok = self.zmp(X)
        score = score_stability(zmp, fz, self.regions, **self.weights)
        if ok.all():
            return score
        return StabilityScore(**{f.name: np.where(ok, getattr(score, f.name), np.nan) for f in fields(score)})

    def __call__(self, X: np.ndarray) -> np.ndarray:
        """(n,) scores to maximise (``objective``), NaN for rows that cannot be judged."""
        return np.asarray(getattr(self.evaluate(X), self.objective), dtype=float)


#: Evaluators by (robot, params, options). The key holds the robot itself: robots hash by identity
#: (``Robot`` is ``eq=False``) and the key keeps it alive, so no other robot can take its place, as a
#: recycled ``id`` could once the robot is gone.
_EVALUATORS: dict[tuple, CycleEvaluator] = {}


def evaluate_batch(
    robot: Robot,
    base_params: GaitParams,
    hip_vectors: np.ndarray,
    *,
    accel: str = "spline",
    rotational: bool = False,
    **weights: float,
) -> StabilityScore:
    """Stability figures of one periodic cycle for each row of ``hip_vectors`` (n, 5).

    Caches one :class:`CycleEvaluator` per (robot, params, options); for an
    optimiser's inner loop build a :class:`CycleEvaluator` once and call it.
    """
    key = (robot, json.dumps(base_params.to_dict(), sort_keys=True), accel, rotational,
           tuple(sorted(weights.items())))
    evaluator = _EVALUATORS.get(key)
    if evaluator is None:
        if len(_EVALUATORS) > 16:
            _EVALUATORS.clear()
        evaluator = CycleEvaluator(robot, base_params, accel=accel, rotational=rotational, **weights)
        _EVALUATORS[key] = evaluator
    return evaluator.evaluate(hip_vectors)
