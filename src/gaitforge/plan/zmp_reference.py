"""The ZMP reference of a walk: waypoints deepest inside its support regions, joined by minimum-jerk moves.

The judged support region (:mod:`gaitforge.plan.support_region`, edge contacts)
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

The regions are the judged ones (:func:`gaitforge.plan.support_region.support_regions`,
edge contacts), from the plan's feet only (:meth:`GaitPlan.foot_track`), not its hip.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog

from gaitforge.errors import GaitforgeError, GaitParamsError
from gaitforge.plan.support_region import support_regions
from gaitforge.plan.walk import GaitPlan

#: Time after the last foot is flat in which the CoM comes to rest (s).
SETTLE = 1.2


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

    Uses only the plan's feet (:meth:`GaitPlan.foot_track`), not its hip: the regions come from
    :func:`~gaitforge.plan.support_region.support_regions`, the same code that judges the plan.
    """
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
    lankle, lpitch, lcontact = plan.foot_track("L", mids, 0)
    rankle, rpitch, rcontact = plan.foot_track("R", mids, 0)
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
            if regions.rect_yaw is not None:  # the rectangle is in the sole's turned frame
                c, s = np.cos(regions.rect_yaw[j]), np.sin(regions.rect_yaw[j])
                centre = np.array([c * centre[0] - s * centre[1], s * centre[0] + c * centre[1]])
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
