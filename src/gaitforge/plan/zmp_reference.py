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

The walk engine's preview pattern (:mod:`gaitforge.engine.preview_pattern`) re-plans at every
step, so it takes the same deepest point in closed form (:func:`deepest_inside`, by LP duality
over the lines' triples, ~0.1 ms against the two LPs' ~3 ms) and caches it by the regions' shape
(:class:`DeepestPoints`).
"""

from __future__ import annotations

import functools
import itertools
import math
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


# ---------------------------------------------------------------------------------------
# The deepest point in closed form (the walk engine's preview pattern re-plans at every step)
# ---------------------------------------------------------------------------------------


def convex_hull(points: list[tuple[float, float]]) -> np.ndarray:
    """The convex hull (k, 2) of ``points``, counter-clockwise (Andrew's monotone chain)."""
    pts = sorted(set(points))

    def cross(o, a, b) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    chain: list[tuple[float, float]] = []
    for sweep in (pts, pts[::-1]):
        half: list[tuple[float, float]] = []
        for p in sweep:
            while len(half) >= 2 and cross(half[-2], half[-1], p) <= 1e-15:
                half.pop()
            half.append(p)
        chain += half[:-1]
    return np.array(chain, dtype=float)


def half_planes(polygons) -> tuple[np.ndarray, np.ndarray]:
    """(normals (k, 2), offsets (k,)) of counter-clockwise convex polygons: a point p is inside all when N·p ≥ o.

    Edge e_i = v_{i+1} − v_i (within each polygon), inward unit normal n_i = (−e_iy, e_ix)/|e_i|, offset n_i·v_i;
    edges shorter than 1e-12 m are left out, and each line once (the regions before and after a key time
    share edges; a repeated line adds no vertex)."""
    table = np.array(_line_rows([np.asarray(p, dtype=float).tolist() for p in polygons]), dtype=float).reshape(-1, 3)
    return table[:, :2], table[:, 2]


def _line_rows(rings: list[list[list[float]]]) -> list[tuple[float, float, float]]:
    """:func:`half_planes` as (n_x, n_y, o) rows from vertex lists: plain floats, since a few edges are where
    NumPy's overhead is most of the work."""
    rows: dict[tuple[float, float, float], None] = {}
    for pts in rings:
        for (ax, ay), (bx, by) in zip(pts, pts[1:] + pts[:1]):
            ex, ey = bx - ax, by - ay
            length = math.hypot(ex, ey)
            if length > 1e-12:
                nx, ny = -ey / length, ex / length
                rows.setdefault((nx, ny, nx * ax + ny * ay), None)
    return list(rows)


@functools.lru_cache(maxsize=64)
def _triples(k: int) -> tuple[np.ndarray, np.ndarray]:
    """Every 3-subset (a, b, c) of range(k) as flat (k, k) indices of its pairs (b, c), (c, a), (a, b), (m, 3),
    and its members (m, 3) (the vertex enumeration's index sets, once per size)."""
    idx = np.array(list(itertools.combinations(range(k), 3)), dtype=int).reshape(-1, 3)
    a, b, c = idx.T
    return np.column_stack([b * k + c, c * k + a, a * k + b]), idx


def _deepest_depth(normals: np.ndarray, offsets: np.ndarray) -> tuple[np.ndarray, float]:
    """max r s.t. N·p − r ≥ o (the Chebyshev centre's LP in (p, r)) and a point p where it is reached, by duality.

    Each triple (a, b, c) of rows (x_i, y_i, −1)·(p_x, p_y, r) = o_i is solved by Cramer's rule, with the pair
    terms C_ij = x_i y_j − y_i x_j, X_ij = x_i − x_j, Y_ij = y_i − y_j over the cyclic pairs (b, c), (c, a),
    (a, b) (each against the third index's offset o_a, o_b, o_c): det = −ΣC, r = ΣC·o/det, p_x = −ΣY·o/det,
    p_y = ΣX·o/det. The dual's basic solutions are the triples with λ ≥ 0, Σλ_i n_i = 0, Σλ_i = 1, i.e.
    λ ∝ (C_bc, C_ca, C_ab) of one sign (the normals span the plane positively, or two of them are opposite):
    each such triple's lines bound a triangle (or a strip) holding the set, so its r (the inradius) bounds r*
    from above, and by strong duality r* is the least of them (no check of every vertex against every line)."""
    pairs, idx = _triples(len(offsets))
    x, y = normals[:, 0], normals[:, 1]
    lam = (np.multiply.outer(x, y) - np.multiply.outer(y, x)).ravel()[pairs]  # (C_bc, C_ca, C_ab) per triple
    det = -lam.sum(axis=1)
    dual = ((lam.min(axis=1) >= -1e-12) | (lam.max(axis=1) <= 1e-12)) & (np.abs(det) > 1e-12)
    r = np.where(dual, np.einsum("mj,mj->m", lam, offsets[idx]) / np.where(dual, det, 1.0), np.inf)
    best = int(np.argmin(r)) if len(r) else 0
    if not len(r) or not dual[best]:  # fewer than three lines, or none bounding: no interior
        raise GaitforgeError("preview pattern: consecutive support regions do not overlap; no ZMP can cross")
    rows = idx[best]
    (xa, xb, xc), (ya, yb, yc), (oa, ob, oc) = x[rows].tolist(), y[rows].tolist(), offsets[rows].tolist()
    d = float(det[best])
    px = -((yb - yc) * oa + (yc - ya) * ob + (ya - yb) * oc) / d
    py = ((xb - xc) * oa + (xc - xa) * ob + (xa - xb) * oc) / d
    return np.array([px, py]), float(r[best])


def _nearest_inside(rows: list[tuple[float, float, float]], target: tuple[float, float],
                    fallback: tuple[float, float]) -> tuple[float, float]:  # fmt: skip
    """The point of the bounded convex set {p : n_i·p ≥ o_i} (``rows`` (n_x, n_y, o_i), unit normals) nearest
    (Euclidean) to ``target``: the target itself when inside, else the nearest of the candidates the projection
    can be, each where inside: the target's foot on a line it is outside of, q_i = t − (n_i·t − o_i) n_i (an
    edge's interior), and the vertices on such a line (two lines' intersection by Cramer's rule:
    (o_i y_j − o_j y_i, o_j x_i − o_i x_j) / (x_i y_j − y_i x_j)); the target is outside at least one of the
    lines through its projection. ``fallback`` when there is none. Plain floats: a few lines, a few outside."""
    tx, ty = target
    slack = [nx * tx + ny * ty - o for nx, ny, o in rows]
    outside = [i for i, v in enumerate(slack) if v < -1e-12]
    if not outside:
        return target
    candidates = [(tx - slack[i] * rows[i][0], ty - slack[i] * rows[i][1], 1e-12) for i in outside]
    for i in outside:
        xi, yi, oi = rows[i]
        for j, (xj, yj, oj) in enumerate(rows):
            det = xi * yj - yi * xj
            if j != i and abs(det) > 1e-12:
                candidates.append(((oi * yj - oj * yi) / det, (oj * xi - oi * xj) / det, 1e-9))
    best, gap = None, math.inf
    for px, py, tol in candidates:
        d = (px - tx) ** 2 + (py - ty) ** 2
        if d < gap and all(nx * px + ny * py >= o - tol for nx, ny, o in rows):
            best, gap = (px, py), d
    return fallback if best is None else best


def deepest_inside(*polygons: np.ndarray) -> tuple[np.ndarray, float]:
    """The point deepest inside every convex polygon (CCW) and its depth (m): the Chebyshev centre r* of their
    intersection (:func:`_deepest_depth`), then, among the points at least 0.99·r* deep, the one nearest to
    the polygons' mean vertex, so it is unique (a rectangle's centre). The same choice as :func:`deepest_point`
    (two linear programmes, there) but with the Euclidean distance for the tie, in closed form: ~0.1 ms
    instead of 3 ms, since the engine re-plans at every step."""
    rings = [np.asarray(p, dtype=float).tolist() for p in polygons]
    point = np.array(_deepest(rings))
    normals, offsets = half_planes(polygons)
    return point, float(np.min(normals @ point - offsets))


def _deepest(rings: list[list[list[float]]]) -> tuple[float, float]:
    """:func:`deepest_inside`'s point from vertex lists (the target, the mean vertex, summed in order as NumPy's
    mean over the vertices does)."""
    rows = _line_rows(rings)
    table = np.array(rows, dtype=float).reshape(-1, 3)
    centre, depth = _deepest_depth(table[:, :2], table[:, 2])
    vertices = [v for ring in rings for v in ring]
    target = (sum(v[0] for v in vertices) / len(vertices), sum(v[1] for v in vertices) / len(vertices))
    shift = 0.99 * depth
    return _nearest_inside([(nx, ny, o + shift) for nx, ny, o in rows], target, (float(centre[0]), float(centre[1])))


class DeepestPoints:
    """:func:`deepest_inside` cached by the polygons' shape in a frame (x, y, yaw: the left foot's; a steady walk
    repeats a few); a region without area (both feet up, in a pushed quick step) is left out; with none, the
    frame's origin. The shape is the polygons' vertices v turned into the frame, R(−ψ)(v − o), rounded to µm.
    A caller whose polygons and frame follow from a hashable ``key`` (the feet's contacts) also gets the world
    point kept by that key: the same point, without turning the polygons again."""

    def __init__(self) -> None:
        self._cache: dict[tuple, np.ndarray] = {}
        self._world: dict = {}  # key -> the world point; only while _cache keeps the shape it came from

    def __call__(self, frame, *polygons: np.ndarray, key=None) -> np.ndarray:
        point = self._world.get(key) if key is not None else None
        if point is None:
            point = self._world_point(frame, polygons)
            if key is not None:
                if len(self._world) > 4096:
                    self._world.clear()
                self._world[key] = point
        return point

    def _world_point(self, frame, polygons) -> np.ndarray:
        """The point in the world: the shape's (deepest inside its polygons in the frame) turned back, R(ψ)q + o."""
        c, s, fx, fy = math.cos(frame.yaw), math.sin(frame.yaw), frame.x, frame.y
        rings = [np.asarray(p, dtype=float).tolist() for p in polygons if len(p) >= 3] or [[[fx, fy]] * 3]
        local = [[(c * (x - fx) + s * (y - fy), c * (y - fy) - s * (x - fx)) for x, y in ring] for ring in rings]
        shape = tuple(tuple(round(v * 1e6) / 1e6 for xy in ring for v in xy) for ring in local)  # NumPy's round(·, 6)
        point = self._cache.get(shape)
        if point is None:
            if len(self._cache) > 512:
                self._cache.clear()
                self._world.clear()  # its points came from shapes no longer kept
            try:
                point = _deepest(local)
            except GaitforgeError:  # never mid-walk: no common interior, so the later region's own centre
                last = np.mean(np.array(local[-1]), axis=0)
                point = (float(last[0]), float(last[1]))
            self._cache[shape] = point
        qx, qy = point
        world = np.array([c * qx - s * qy + fx, s * qx + c * qy + fy])
        world.setflags(write=False)
        return world
