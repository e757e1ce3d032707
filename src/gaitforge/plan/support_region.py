"""The support region of every sample: the convex hull of the feet's ground contacts (thesis Fig. 2-5).

From each foot's contact code (F flat, T on the toe, H on the heel, S swinging):

* F: the sole rectangle around the ankle's ground projection — from
  ``heel`` behind to ``toe`` ahead of the ankle, ``width`` wide, its centre
  ``lateral_offset`` outward (away from the midline) from the ankle;
* T / H: the foot rotates about its toe / heel edge and touches the ground
  only along that edge, a segment ``width`` long at the edge's position
  (the edge point ankle + R_y(q)·(toe, 0, −L_an), or (−heel, 0, −L_an));
* S: nothing.

The region is the convex hull of all contact points (shapely's vectorised
``convex_hull``): one rectangle in single support, the hull of both feet's
contacts in double support. A hull of one edge (single support on a toe or
heel) is *degenerate*: a segment with no interior.

Feet face +x (no yaw), as the thesis planner plans them, unless their headings
are given (``lyaw``/``ryaw``, the walk engine's turning walks): then each
foot's points turn about its ankle by its heading ψ, p = a + R_z(ψ)·(p₀ − a),
and a flat single-support sole keeps its rectangle in the sole's own frame
(:attr:`SupportRegions.rect_yaw`). The signed stability margin of a point in these regions is
:mod:`gaitforge.stability.margin`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from gaitforge.errors import GaitforgeError
from gaitforge.plan.walk import GaitPlan
from gaitforge.robot.schema import Foot

CODES = ("F", "T", "H", "S")
#: Support regions of a plan are taken this long after each sample time (s): see :func:`plan_regions`.
CONTACT_EPS = 1e-9


@dataclass(frozen=True)
class SupportRegions:
    """Support regions of n samples, as closed vertex rings padded to a common length.

    ``vertices`` (n, K, 2): counter-clockwise ring, first vertex repeated at
    the end and after it (padding) — so edges ``vertices[:, k] → vertices[:, k+1]``
    of zero length are padding. ``degenerate`` (n,): the region is a segment
    or a point; ``empty`` (n,): no foot touches. ``support`` (n,) 'L', 'R', 'D'
    or 'N'. ``rect`` (n, 4): x_min, x_max, y_min, y_max of the single support
    foot's sole when it is flat (NaN otherwise), for the thesis' r_x, r_y.
    ``new_foot_sign`` (n,): in a double-support hand-over, +1 if the ZMP should
    move left (the left foot takes over), −1 if right, 0 where no hand-over is checked.
    ``rect_yaw`` (n,) or None: the heading ψ of that sole; then ``rect`` bounds the points
    R_z(−ψ)·p (the sole's frame turned about the origin), else it bounds p itself.
    """

    vertices: np.ndarray
    degenerate: np.ndarray
    empty: np.ndarray
    support: np.ndarray
    rect: np.ndarray
    new_foot_sign: np.ndarray
    rect_yaw: np.ndarray | None = None

    def in_rect_frame(self, points: np.ndarray) -> np.ndarray:
        """``points`` (..., n, 2) in the frame :attr:`rect` bounds (turned by −:attr:`rect_yaw`, if any)."""
        p = np.asarray(points, dtype=float)
        if self.rect_yaw is None:
            return p
        c, s = np.cos(self.rect_yaw), np.sin(self.rect_yaw)
        return np.stack([c * p[..., 0] + s * p[..., 1], -s * p[..., 0] + c * p[..., 1]], axis=-1)

    def __len__(self) -> int:
        return int(self.vertices.shape[0])

    def polygon(self, i: int) -> np.ndarray:
        """The vertices (k, 2) of sample ``i``'s region, ring not closed."""
        ring = self.vertices[i]
        keep = np.ones(len(ring), dtype=bool)
        keep[1:] = np.any(np.abs(np.diff(ring, axis=0)) > 0, axis=1)
        pts = ring[keep]
        if len(pts) > 1 and np.allclose(pts[0], pts[-1]):
            pts = pts[:-1]
        return pts

    def edges(self) -> tuple[np.ndarray, np.ndarray]:
        """Edge start points and edge vectors, each (n, K−1, 2)."""
        a = self.vertices[:, :-1]
        return a, self.vertices[:, 1:] - a


def foot_contact_points(
    foot: Foot, ankle: np.ndarray, pitch: np.ndarray, code: np.ndarray, side: str, *, edge_contact: bool = True,
    yaw: np.ndarray | None = None,
) -> np.ndarray:
    """Contact points (n, 4, 2) of one foot; rows of a swinging foot are NaN.

    F: the four sole corners; T / H: the toe / heel edge's two ends (twice).
    ``side`` is 'left' or 'right' (the lateral offset points away from the
    midline). ``edge_contact=False`` counts a foot on its toe or heel as
    flat (its whole sole around the ankle's ground projection), a looser
    reading of Fig. 2-5 kept for comparison. ``yaw`` (n,): the foot's heading;
    the points turn about the ankle's ground projection by it.
    """
    pts = _unturned_contact_points(foot, ankle, pitch, code, side, edge_contact)
    if yaw is None:
        return pts
    a = np.asarray(ankle, dtype=float)[:, None, :2]
    c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
    d = pts - a
    return a + np.stack([c * d[..., 0] - s * d[..., 1], s * d[..., 0] + c * d[..., 1]], axis=-1)


def _unturned_contact_points(foot: Foot, ankle, pitch, code, side: str, edge_contact: bool) -> np.ndarray:
    """The contact points of :func:`foot_contact_points` with the foot facing +x."""
    ankle = np.asarray(ankle, dtype=float)
    pitch = np.asarray(pitch, dtype=float)
    code = np.asarray(code)
    n = ankle.shape[0]
    bad = sorted(set(np.unique(code).tolist()) - set(CODES))
    if bad:
        raise GaitforgeError(f"unknown contact codes {bad} (expected F, T, H or S)")
    outward = 1.0 if side == "left" else -1.0
    y_mid = ankle[:, 1] + outward * foot.lateral_offset
    y_lo, y_hi = y_mid - foot.width / 2, y_mid + foot.width / 2
    c, s = np.cos(pitch), np.sin(pitch)
    toe_x = ankle[:, 0] + foot.toe * c - foot.ankle_height * s
    heel_x = ankle[:, 0] - foot.heel * c - foot.ankle_height * s
    flat_heel, flat_toe = ankle[:, 0] - foot.heel, ankle[:, 0] + foot.toe
    pts = np.full((n, 4, 2), np.nan)
    flat = (code == "F") if edge_contact else (code != "S")
    pts[flat] = np.stack(
        [
            np.column_stack([flat_heel, y_lo]),
            np.column_stack([flat_toe, y_lo]),
            np.column_stack([flat_toe, y_hi]),
            np.column_stack([flat_heel, y_hi]),
        ],
        axis=1,
    )[flat]
    for letter, x in (("T", toe_x), ("H", heel_x)) if edge_contact else ():
        m = code == letter
        ends = [np.column_stack([x, y_lo]), np.column_stack([x, y_hi])]
        edge = np.stack(ends + ends, axis=1)
        pts[m] = edge[m]
    return pts


def convex_hull_rings(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Convex hull rings of point sets (n, P, 2) (NaN rows ignored): vertices, degenerate, empty."""
    n = points.shape[0]
    valid = ~np.isnan(points[..., 0])
    counts = valid.sum(axis=1)
    empty = counts == 0
    flat = points[valid]
    hulls = np.full(n, None, dtype=object)
    used = ~empty
    if used.any():
        # one multipoint per non-empty set: shapely wants the indices 0..m-1 without gaps
        owner = np.repeat(np.arange(int(used.sum())), counts[used])
        multipoints = shapely.multipoints(flat, indices=owner)
        hulls[np.flatnonzero(used)] = shapely.convex_hull(multipoints)
    degenerate = np.ones(n, dtype=bool)
    type_ids = np.full(n, -1)
    type_ids[used] = shapely.get_type_id(hulls[used])
    polygon = type_ids == 3
    degenerate[polygon] = False
    rings = hulls.copy()
    if polygon.any():
        oriented = shapely.orient_polygons(hulls[polygon], exterior_cw=False)
        rings[polygon] = shapely.get_exterior_ring(oriented)
    coords, index = shapely.get_coordinates(rings[used], return_index=True)
    index = np.flatnonzero(used)[index]
    per = np.bincount(index, minlength=n)
    # degenerate hulls (line or point): close the ring back to the start so edges run a→b→a
    k = int(max(per.max(initial=1) + 1, 3))
    vertices = np.full((n, k, 2), np.nan)
    starts = np.concatenate([[0], np.cumsum(per)[:-1]])
    position = np.arange(coords.shape[0]) - starts[index]
    vertices[index, position] = coords
    rows = np.flatnonzero(used & degenerate)
    vertices[rows, per[rows]] = vertices[rows, 0]
    per[rows] += 1
    # pad with the last vertex (zero-length edges)
    last = vertices[np.arange(n), np.maximum(per - 1, 0)]
    pad = np.arange(k)[None, :] >= per[:, None]
    vertices = np.where(pad[..., None], last[:, None, :], vertices)
    vertices[empty] = np.nan
    return vertices, degenerate, empty


def _handover_signs(lcontact: np.ndarray, rcontact: np.ndarray, periodic: bool) -> np.ndarray:
    """+1 / −1 where a double-support run hands over to the left / right foot; 0 elsewhere.

    A run is a hand-over when a foot swung just before it and the other foot
    swings just after it; the foot that swung before is the new support foot.
    Runs at the start or end of the samples are skipped unless ``periodic``
    (then the samples wrap around).
    """
    n = lcontact.size
    lswing, rswing = lcontact == "S", rcontact == "S"
    double = ~lswing & ~rswing
    signs = np.zeros(n)
    k = 0
    while k < n:
        if not double[k]:
            k += 1
            continue
        end = k
        while end < n and double[end]:
            end += 1
        before, after = k - 1, end
        if periodic:
            before, after = before % n, after % n
        if 0 <= before < n and 0 <= after < n and not (periodic and end - k >= n):
            new = "L" if lswing[before] else ("R" if rswing[before] else "")
            nxt = "L" if lswing[after] else ("R" if rswing[after] else "")
            if new and nxt and new != nxt:
                signs[k:end] = 1.0 if new == "L" else -1.0
        k = end
    return signs


def support_regions(
    foot: Foot,
    lankle: np.ndarray,
    rankle: np.ndarray,
    lpitch: np.ndarray,
    rpitch: np.ndarray,
    lcontact: np.ndarray,
    rcontact: np.ndarray,
    *,
    periodic: bool = False,
    edge_contact: bool = True,
    lyaw: np.ndarray | None = None,
    ryaw: np.ndarray | None = None,
) -> SupportRegions:
    """The support region of every sample from the feet's poses and contact codes.

    ``periodic``: the samples are one cycle that wraps around (for the
    hand-over check at the ends). ``edge_contact``: see :func:`foot_contact_points`.
    ``lyaw``/``ryaw`` (n,): the feet's headings (both or neither); without them the feet face +x.
    """
    if (lyaw is None) != (ryaw is None):
        raise GaitforgeError("support_regions needs both feet's headings (lyaw and ryaw) or neither")
    lcontact, rcontact = np.asarray(lcontact), np.asarray(rcontact)
    left = foot_contact_points(foot, lankle, lpitch, lcontact, "left", edge_contact=edge_contact, yaw=lyaw)
    right = foot_contact_points(foot, rankle, rpitch, rcontact, "right", edge_contact=edge_contact, yaw=ryaw)
    vertices, degenerate, empty = convex_hull_rings(np.concatenate([left, right], axis=1))
    ltouch, rtouch = lcontact != "S", rcontact != "S"
    support = np.where(ltouch & rtouch, "D", np.where(ltouch, "L", np.where(rtouch, "R", "N")))
    rect, rect_yaw = _single_support_rects(left, right, lcontact, rcontact, support, edge_contact, lyaw, ryaw)
    return SupportRegions(
        vertices=vertices,
        degenerate=degenerate,
        empty=empty,
        support=support,
        rect=rect,
        new_foot_sign=_handover_signs(lcontact, rcontact, periodic),
        rect_yaw=rect_yaw,
    )


def _single_support_rects(left, right, lcontact, rcontact, support, edge_contact: bool, lyaw, ryaw):
    """``rect`` (n, 4) and ``rect_yaw`` (n,) or None of :class:`SupportRegions`: a flat single-support
    sole's x0, x1, y0, y1 from its corners (heel and toe at its low y, toe and heel at its high y), in the
    frame turned by the sole's heading, where R_z(−ψ)·(a + R_z(ψ)·d) = R_z(−ψ)·a + d keeps it axis-aligned."""
    n = lcontact.size
    rect = np.full((n, 4), np.nan)
    rect_yaw = None if lyaw is None else np.zeros(n)
    for side, pts, code, yaw in (("L", left, lcontact, lyaw), ("R", right, rcontact, ryaw)):
        m = (support == side) & ((code == "F") if edge_contact else (code != "S"))
        if yaw is None:
            corners = pts[m]
        else:
            rect_yaw[m] = yaw[m]
            c, s = np.cos(yaw[m])[:, None], np.sin(yaw[m])[:, None]
            p = pts[m]
            corners = np.stack([c * p[..., 0] + s * p[..., 1], -s * p[..., 0] + c * p[..., 1]], axis=-1)
        rect[m, 0] = corners[:, 0, 0]
        rect[m, 1] = corners[:, 1, 0]
        rect[m, 2] = corners[:, 0, 1]
        rect[m, 3] = corners[:, 2, 1]
    return rect, rect_yaw


def trajectory_support(foot: Foot, traj, *, periodic: bool = False, edge_contact: bool = True) -> SupportRegions:
    """:func:`support_regions` of a :class:`~gaitforge.plan.CartesianTrajectory`."""
    return support_regions(
        foot, traj.lankle, traj.rankle, traj.lfoot_pitch, traj.rfoot_pitch, traj.lcontact, traj.rcontact,
        periodic=periodic, edge_contact=edge_contact,
    )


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

