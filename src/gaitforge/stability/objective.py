"""How stable a gait is: the thesis' objective J (4.2–4.6), margins and violations of ZMP samples.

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

from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from gaitforge.plan.support_region import SupportRegions
from gaitforge.stability.margin import rect_distances, signed_margin

ALPHA = 0.67
BETA = 0.33
#: λ: score units (m²) per metre of ZMP-outside and wrong-way hand-over distance.
PENALTY_PER_M = 10.0
#: μ: score units (m²) per sample in flight or without ground contact.
FLIGHT_PENALTY = 1.0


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
