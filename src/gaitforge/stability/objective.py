"""How stable a gait is: the thesis' objective J (4.2–4.6), margins, violations, and a batch evaluator.

Unit convention of J
--------------------
Distances in **metres**, **summed over the samples of one gait cycle** at
the plan's dt (the thesis: "将一个步行周期内 n 个采样时刻的目标函数值求和",
the sum over the n sample times of one walking cycle)::

    single support (a flat foot):  f = α r_x² + β r_y²,   J_s = Σ f       (4.2, 4.3)
    double support:                J_d = Σ r_s²                          (4.5)
    J = J_s + J_d                                                        (4.6)

α = 0.67, β = 0.33 (foot length : width, α + β = 1). r_x, r_y are the
distances from the ZMP to the support sole's nearer x and y edges, r_s the
distance to the double-support polygon's boundary. A sample with the ZMP
outside the support region contributes nothing: (4.4) is violated there,
which the penalty below charges, and squaring a negative distance would
reward a ZMP far outside. Single support on a toe or heel edge (never
planned) has no r_x, r_y and counts the margin for both. J is in m²
(sample-sum); at T = 1.2 s, dt = 0.01 s a cycle has 120 samples.

The cycle (:func:`cycle_times`) is one period T of the periodic gait: from
the heel-off of step 2 (a right swing; the left foot has just struck with
its heel) to that of step 4, ``[(start_time + 1)·T, (start_time + 2)·T)``
sampled every dt. There every foot motion and the hip are periodic (the
first and last steps, which travel Ds instead of 2·Ds, lie outside), so the
window needs a walk of at least 5 steps; it is treated as periodic (the
sample before the first is the last).

Violations and the penalty
--------------------------
Reported separately (:class:`StabilityScore`):

* ``outside_m`` — Σ over samples of max(0, −margin) (m): how far the ZMP is
  outside the support region, summed over the samples where it is (4.4, 2.13);
  ``outside_samples`` counts them;
* ``handover_m`` — in a double-support hand-over (a foot swung before it and
  the other swings after it) the ZMP must move monotonically from the old to
  the new foot: ẋ ≥ 0 and ẏ toward the new foot (4.5's constraint). Σ over
  consecutive sample pairs of max(0, −Δx) + max(0, −s·Δy) (m), s = +1 when
  the left foot takes over, −1 for the right;
* ``flight_samples`` — samples with Σ m (z̈ + g) ≤ 0 (2.12) or no foot on the ground.

``score = J − λ·(outside_m + handover_m) − μ·flight_samples`` with
λ = :data:`PENALTY_PER_M` = 10 m (J units per metre of violation: 1 mm outside
at one sample costs 0.01 m², about four samples' worth of f at the sole's
centre) and μ = :data:`FLIGHT_PENALTY` = 1 m² per sample. ``score`` is what an
optimiser maximises; J alone is the thesis' figure.

Also reported: ``min_margin`` and ``mean_margin`` (m) over the samples,
the two plainer measures of how far the ZMP stays from the support boundary.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from gaitforge.errors import GaitforgeError, GaitParamsError
from gaitforge.plan.params import GaitParams
from gaitforge.plan.walk import GaitPlan, PlanState
from gaitforge.robot.schema import Robot
from gaitforge.stability.support import SupportRegions, rect_distances, signed_margin, support_regions
from gaitforge.stability.zmp import (
    JET_OFFSETS,
    JET_STEP,
    G,
    SevenLinkModel,
    _check_accel,
    jet_derivatives,
    link_model,
    plan_zmp,
    sample_derivatives,
    stencil_derivatives,
    zmp_of_frames,
)

ALPHA = 0.67
BETA = 0.33
#: λ: score units (m²) per metre of ZMP-outside and wrong-way hand-over distance.
PENALTY_PER_M = 10.0
#: μ: score units (m²) per sample in flight or without ground contact.
FLIGHT_PENALTY = 1.0
#: Support regions of a plan are taken this long after each sample time (s): see :func:`plan_regions`.
CONTACT_EPS = 1e-9
#: Steps a walk needs for :func:`cycle_times`' periodic window.
CYCLE_MIN_STEPS = 5
OBJECTIVES = ("score", "J", "min_margin", "mean_margin")


@dataclass(frozen=True)
class StabilityScore:
    """The stability figures of one walk, or of a batch (every field then has the batch's shape)."""

    J: Any
    J_s: Any
    J_d: Any
    min_margin: Any
    mean_margin: Any
    outside_samples: Any
    outside_m: Any
    handover_m: Any
    flight_samples: Any
    penalty: Any
    score: Any

    def row(self, i: int) -> StabilityScore:
        """The figures of batch row ``i`` as plain floats."""
        return StabilityScore(**{f.name: float(np.asarray(getattr(self, f.name))[i]) for f in fields(self)})

    def as_dict(self) -> dict[str, Any]:
        """Plain-number form (a single walk) for ``summary.json``."""
        out: dict[str, Any] = {}
        for f in fields(self):
            value = np.asarray(getattr(self, f.name))
            out[f.name] = value.tolist() if value.ndim else (int(value) if f.name.endswith("samples") else float(value))
        return out


def score_stability(
    zmp: np.ndarray,
    fz: np.ndarray,
    regions: SupportRegions,
    *,
    margin: np.ndarray | None = None,
    alpha: float = ALPHA,
    beta: float = BETA,
    penalty_per_m: float = PENALTY_PER_M,
    flight_penalty: float = FLIGHT_PENALTY,
) -> StabilityScore:
    """J, margins and violations of ZMP samples (..., n, 2) over ``regions`` (n samples).

    Leading axes are a batch of walks over the same feet. See the module notes.
    """
    zmp = np.asarray(zmp, dtype=float)
    fz = np.asarray(fz, dtype=float)
    if margin is None:
        margin = signed_margin(regions, zmp)
    flight = ~(fz > 0) | regions.empty
    finite = np.isfinite(margin) & ~flight
    m_eff = np.where(finite, margin, -np.inf)
    min_margin = m_eff.min(axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean_margin = np.where(finite, margin, 0.0).sum(axis=-1) / finite.sum(axis=-1)
    inside = np.where(finite, np.maximum(margin, 0.0), 0.0)
    single = (regions.support == "L") | (regions.support == "R")
    double = regions.support == "D"
    rx, ry = rect_distances(regions, zmp)
    flat = ~np.isnan(regions.rect[:, 0])
    rx = np.where(flat, rx, margin)
    ry = np.where(flat, ry, margin)
    rx = np.where(np.isfinite(rx), np.maximum(rx, 0.0), 0.0)
    ry = np.where(np.isfinite(ry), np.maximum(ry, 0.0), 0.0)
    j_s = np.where(single & finite & (margin >= 0), alpha * rx**2 + beta * ry**2, 0.0).sum(axis=-1)
    j_d = np.where(double, inside**2, 0.0).sum(axis=-1)  # inside is 0 outside the region
    outside = finite & (margin < 0)
    outside_m = np.where(outside, -margin, 0.0).sum(axis=-1)
    sign = regions.new_foot_sign
    pair = (sign[:-1] != 0) & (sign[:-1] == sign[1:])
    step = np.diff(zmp, axis=-2)
    wrong = np.maximum(0.0, -step[..., 0]) + np.maximum(0.0, -sign[:-1] * step[..., 1])
    handover_m = np.where(pair & np.isfinite(wrong), wrong, 0.0).sum(axis=-1)
    flight_samples = flight.sum(axis=-1)
    penalty = penalty_per_m * (outside_m + handover_m) + flight_penalty * flight_samples
    j = j_s + j_d
    return StabilityScore(
        J=j,
        J_s=j_s,
        J_d=j_d,
        min_margin=min_margin,
        mean_margin=mean_margin,
        outside_samples=outside.sum(axis=-1),
        outside_m=outside_m,
        handover_m=handover_m,
        flight_samples=flight_samples,
        penalty=penalty,
        score=j - penalty,
    )


def outside_intervals(t: np.ndarray, margin: np.ndarray) -> list[tuple[float, float]]:
    """(first, last) sample times of each run of samples with the ZMP outside (margin < 0 or not finite)."""
    bad = ~(np.asarray(margin) >= 0)
    if not bad.any():
        return []
    edges = np.diff(np.concatenate([[0], bad.astype(int), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    return [(float(t[a]), float(t[b])) for a, b in zip(starts, ends)]


# ---------------------------------------------------------------------------------------
# One gait cycle
# ---------------------------------------------------------------------------------------


def cycle_times(params: GaitParams) -> np.ndarray:
    """Sample times of the periodic gait cycle: ``(start_time + 1)·T + k·dt`` for k·dt < T."""
    period, dt = params.period, params.dt
    start = (params.start_time + 1.0) * period
    count = int(np.floor(period / dt + 1e-9))
    if count < 3:
        raise GaitParamsError(f"--dt {dt} leaves fewer than 3 samples in the period {period}")
    return start + dt * np.arange(count)


def cycle_params(params: GaitParams) -> GaitParams:
    """``params`` with at least :data:`CYCLE_MIN_STEPS` steps, so the periodic cycle exists."""
    if params.steps >= CYCLE_MIN_STEPS:
        return params
    return params.replace(steps=CYCLE_MIN_STEPS)


def plan_regions(plan: GaitPlan, t: np.ndarray, *, periodic: bool = False, edge_contact: bool = True) -> SupportRegions:
    """Support regions of a plan at times ``t``, from its feet just after each time (:data:`CONTACT_EPS`).

    Samples fall on the key times (heel strike, toe-off …) where a foot's
    contact changes; taking the contact an instant later makes each key time
    belong to the phase it starts, whatever the rounding of ``t``.
    """
    traj = plan.sample(np.asarray(t, dtype=float) + CONTACT_EPS)
    return support_regions(
        plan.robot.foot, traj.lankle, traj.rankle, traj.lfoot_pitch, traj.rfoot_pitch, traj.lcontact, traj.rcontact,
        periodic=periodic, edge_contact=edge_contact,
    )


def plan_cycle_regions(plan: GaitPlan, t: np.ndarray, *, edge_contact: bool = True) -> SupportRegions:
    """Support regions of a plan at the cycle's times, wrapping around (periodic)."""
    return plan_regions(plan, t, periodic=True, edge_contact=edge_contact)


def cycle_score(
    robot: Robot,
    params: GaitParams,
    *,
    accel: str = "spline",
    rotational: bool = False,
    edge_contact: bool = True,
    **weights: float,
) -> StabilityScore:
    """The stability figures of one periodic cycle, through the full planner (one parameter set).

    This is the reference the batch evaluator is tested against.
    """
    params = cycle_params(params)
    plan = GaitPlan(robot, params)  # only the cycle must be in reach (as in the batch), not start and stop
    t = cycle_times(params)
    _check_accel(accel)
    if accel == "three-point":
        # the thesis' differences need the neighbours of the first and last sample
        ext = np.concatenate([[t[0] - params.dt], t, [t[-1] + params.dt]])
        res = plan_zmp(plan, ext, accel="three-point", rotational=rotational)
        xy, fz = res.zmp[1:-1], res.fz[1:-1]
    else:
        res = plan_zmp(plan, t, accel=accel, rotational=rotational)
        xy, fz = res.zmp, res.fz
    return score_stability(xy, fz, plan_cycle_regions(plan, t, edge_contact=edge_contact), **weights)


# ---------------------------------------------------------------------------------------
# The batch evaluator: a whole swarm in one vectorised call
# ---------------------------------------------------------------------------------------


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
        _check_accel(accel)
        if objective not in OBJECTIVES:
            raise GaitforgeError(f"objective must be one of {', '.join(OBJECTIVES)}, got {objective!r}")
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
    key = (id(robot), json.dumps(base_params.to_dict(), sort_keys=True), accel, rotational,
           tuple(sorted(weights.items())))
    evaluator = _EVALUATORS.get(key)
    if evaluator is None or evaluator.robot is not robot:
        if len(_EVALUATORS) > 16:
            _EVALUATORS.clear()
        evaluator = CycleEvaluator(robot, base_params, accel=accel, rotational=rotational, **weights)
        _EVALUATORS[key] = evaluator
    return evaluator.evaluate(hip_vectors)


# ---------------------------------------------------------------------------------------
# A whole walk
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class WalkJudgement:
    """Everything ``gaitforge zmp`` reports about one walk.

    ``walk`` scores every sample of the walk (start and stop included, no
    wrap-around); ``cycle`` the periodic cycle (:func:`cycle_times`, the
    thesis' J) when the walk has one (a plan of at least 5 steps), else None.
    """

    robot: Robot
    traj: Any
    zmp: Any  # ZmpResult
    regions: SupportRegions
    margin: np.ndarray
    walk: StabilityScore
    cycle: StabilityScore | None
    cycle_window: tuple[float, float] | None

    @property
    def outside(self) -> list[tuple[float, float]]:
        """Time intervals (first, last sample) where the ZMP leaves the support region."""
        return outside_intervals(self.traj.t, self.margin)

    @property
    def objective(self) -> StabilityScore:
        """The figures J is reported from: the cycle's if there is one, else the walk's."""
        return self.cycle if self.cycle is not None else self.walk

    def summary(self) -> dict[str, Any]:
        """The figures for ``summary.json``."""
        obj = self.objective
        walk = self.walk
        zres = self.zmp
        out: dict[str, Any] = {
            "model": "seven-link" if self.robot.model == "seven-link" else "multibody",
            "accel": zres.accel,
            "rotational": zres.rotational,
            "samples": int(len(self.traj)),
            "min_margin": float(walk.min_margin),
            "mean_margin": float(walk.mean_margin),
            "J": float(obj.J),
            "J_s": float(obj.J_s),
            "J_d": float(obj.J_d),
            "score": float(obj.score),
            "J_window": "cycle" if self.cycle is not None else "walk",
            "J_units": "m^2, summed over the window's samples (alpha=0.67, beta=0.33)",
            "no_flight": bool(zres.no_flight),
            "min_fz_N": float(np.min(zres.fz)),
            "outside_intervals": [list(i) for i in self.outside],
            "violations": {
                "outside_samples": int(walk.outside_samples),
                "outside_m": float(walk.outside_m),
                "handover_m": float(walk.handover_m),
                "flight_samples": int(walk.flight_samples),
                "penalty": float(walk.penalty),
            },
            "walk": walk.as_dict(),
        }
        if self.cycle is not None and self.cycle_window is not None:
            out["cycle"] = {"t_start": self.cycle_window[0], "t_end": self.cycle_window[1], **self.cycle.as_dict()}
        return out


def judge_plan(
    plan: GaitPlan, *, accel: str = "spline", rotational: bool = False, edge_contact: bool = True, **weights: float
) -> WalkJudgement:
    """ZMP, support, margins and objectives of a planned walk (every sample at dt, and its periodic cycle)."""
    traj = plan.sample()
    zres = plan_zmp(plan, traj.t, accel=accel, rotational=rotational)
    regions = plan_regions(plan, traj.t, edge_contact=edge_contact)
    margin = signed_margin(regions, zres.zmp)
    walk = score_stability(zres.zmp, zres.fz, regions, margin=margin, **weights)
    cycle = window = None
    if plan.params.steps >= CYCLE_MIN_STEPS:
        cycle = cycle_score(plan.robot, plan.params, accel=accel, rotational=rotational, edge_contact=edge_contact,
                            **weights)
        times = cycle_times(plan.params)
        window = (float(times[0]), float(times[-1] + plan.params.dt))
    return WalkJudgement(plan.robot, traj, zres, regions, margin, walk, cycle, window)


def judge_trajectory(
    robot: Robot, traj, *, rotational: bool = False, edge_contact: bool = True, **weights: float
) -> WalkJudgement:
    """The same for a sampled trajectory (a ``cartesian.csv``): three-point accelerations, J over all samples."""
    from gaitforge.stability.zmp import trajectory_zmp  # noqa: PLC0415

    zres = trajectory_zmp(robot, traj, rotational=rotational)
    regions = support_regions(
        robot.foot, traj.lankle, traj.rankle, traj.lfoot_pitch, traj.rfoot_pitch, traj.lcontact, traj.rcontact,
        edge_contact=edge_contact,
    )
    margin = signed_margin(regions, zres.zmp)
    walk = score_stability(zres.zmp, zres.fz, regions, margin=margin, **weights)
    return WalkJudgement(robot, traj, zres, regions, margin, walk, None, None)
