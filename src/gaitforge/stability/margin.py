"""The signed stability margin: how far inside its support region the ZMP is (thesis 2.9, 2.13).

Margin (2.9): the signed distance from the ZMP to the region's boundary,
positive inside, negative outside. Inside a convex polygon that is the
smallest distance to an edge line; outside, minus the distance to the
polygon. For a degenerate region it is minus the distance to the segment;
for no contact at all (flight) it is −inf. :func:`signed_margin` evaluates it
for whole arrays of points at once (no Python loop over samples), so the
optimiser can score a swarm in one call.

The regions are :class:`~gaitforge.plan.support_region.SupportRegions`
(closed counter-clockwise vertex rings, one per sample).
"""

from __future__ import annotations

import numpy as np

from gaitforge.plan.support_region import SupportRegions


def signed_margin(regions: SupportRegions, points: np.ndarray) -> np.ndarray:
    """Signed distance (..., n) from ``points`` (..., n, 2) to each sample's support boundary.

    Positive inside, negative outside; a degenerate region gives minus the
    distance to its segment; no contact gives −inf; a NaN point gives NaN.
    Leading axes of ``points`` broadcast (a batch of walks over the same feet).
    Samples whose region is one flat sole (a rectangle, axis-aligned in the sole's
    frame: :meth:`~gaitforge.plan.support_region.SupportRegions.in_rect_frame`) take a
    closed form; the others the polygon formula (:func:`polygon_margin`).
    """
    p = np.asarray(points, dtype=float)
    margin = np.empty(p.shape[:-1])
    rect = ~np.isnan(regions.rect[:, 0])
    if rect.any():
        margin[..., rect] = rectangle_margin(regions.rect[rect], regions.in_rect_frame(p)[..., rect, :])
    other = ~rect
    if other.any():
        margin[..., other] = polygon_margin(
            regions.vertices[other], regions.degenerate[other], regions.empty[other], p[..., other, :]
        )
    return np.where(np.isnan(p).any(axis=-1), np.nan, margin)


def rectangle_margin(rect: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Signed distance (..., n) from points (..., n, 2) to axis-aligned rectangles (n, 4): x0, x1, y0, y1."""
    x, y = points[..., 0], points[..., 1]
    gx = np.maximum(rect[:, 0] - x, x - rect[:, 1])  # < 0 inside the x range
    gy = np.maximum(rect[:, 2] - y, y - rect[:, 3])
    inside = (gx <= 0) & (gy <= 0)
    outside = np.hypot(np.maximum(gx, 0.0), np.maximum(gy, 0.0))
    return np.where(inside, -np.maximum(gx, gy), -outside)


def polygon_margin(vertices: np.ndarray, degenerate: np.ndarray, empty: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Signed distance (..., n) from points (..., n, 2) to convex rings ``vertices`` (n, K, 2).

    Rings run counter-clockwise and closed, padded with zero-length edges
    (:class:`SupportRegions`). Inside: the smallest distance to an edge line;
    outside or on a degenerate ring: minus the distance to the nearest edge
    segment; an empty region: −inf.
    """
    a = vertices[:, :-1]
    e = vertices[:, 1:] - a  # (n, E, 2)
    p = points[..., None, :]  # (..., n, 1, 2)
    rel = p - a
    length2 = e[..., 0] ** 2 + e[..., 1] ** 2
    real = length2 > 0
    safe = np.where(real, length2, 1.0)
    cross = e[..., 0] * rel[..., 1] - e[..., 1] * rel[..., 0]
    line = np.where(real, cross / np.sqrt(safe), np.inf)  # signed distance to the edge line, + left (inside)
    u = np.clip((rel[..., 0] * e[..., 0] + rel[..., 1] * e[..., 1]) / safe, 0.0, 1.0)
    dx, dy = rel[..., 0] - u * e[..., 0], rel[..., 1] - u * e[..., 1]
    segment = np.sqrt(dx * dx + dy * dy)
    with np.errstate(invalid="ignore"):
        inside_d = np.min(line, axis=-1)
        outside_d = np.min(np.where(np.isnan(segment), np.inf, segment), axis=-1)
    inside = (inside_d >= 0) & ~degenerate
    margin = np.where(inside, inside_d, -outside_d)
    return np.where(empty, -np.inf, margin)


def rect_distances(regions: SupportRegions, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The thesis' r_x, r_y (4.2): signed distances (..., n) to the flat support sole's x and y edges.

    NaN where the sample is not single support on a flat foot.
    """
    p = regions.in_rect_frame(points)
    r = regions.rect
    rx = np.minimum(p[..., 0] - r[:, 0], r[:, 1] - p[..., 0])
    ry = np.minimum(p[..., 1] - r[:, 2], r[:, 3] - p[..., 1])
    return rx, ry
