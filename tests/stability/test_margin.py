"""Signed margins (gaitforge.stability.margin) on known polygons, against closed forms and shapely."""

import math

import numpy as np
import shapely

from gaitforge.plan.support_region import SupportRegions, convex_hull_rings
from gaitforge.stability.margin import polygon_margin, rect_distances, rectangle_margin, signed_margin


def regions_of(points: np.ndarray) -> SupportRegions:
    """Regions whose contact points are ``points`` (n, P, 2), built the way support_regions builds them."""
    vertices, degenerate, empty = convex_hull_rings(points)
    n = points.shape[0]
    return SupportRegions(vertices, degenerate, empty, np.full(n, "D"), np.full((n, 4), np.nan), np.zeros(n))


def test_margin_in_a_unit_square():
    square = np.array([[[0, 0], [1, 0], [1, 1], [0, 1]]], dtype=float)
    pts = np.array([[0.5, 0.5], [0.9, 0.5], [0.5, 0.05], [1.5, 0.5], [2.0, 2.0], [1.0, 0.3], [-0.3, -0.4]])
    regions = regions_of(np.repeat(square, len(pts), axis=0))
    got = signed_margin(regions, pts)
    np.testing.assert_allclose(got, [0.5, 0.1, 0.05, -0.5, -math.sqrt(2), 0.0, -0.5], atol=1e-15)


def test_margin_to_a_segment_is_minus_the_distance():
    segment = np.array([[[0, 0], [0, 1], [0, 0], [0, 1]]], dtype=float)
    pts = np.array([[0.0, 0.5], [0.3, 0.5], [0.0, 1.5], [-0.3, -0.4]])
    regions = regions_of(np.repeat(segment, len(pts), axis=0))
    assert regions.degenerate.all()
    np.testing.assert_allclose(signed_margin(regions, pts), [0.0, -0.3, -0.5, -0.5], atol=1e-15)


def test_margin_on_the_convex_hull_of_two_rectangles_matches_shapely():
    rng = np.random.default_rng(2)
    a = np.array([[0.0, 0.01], [0.16, 0.01], [0.16, 0.09], [0.0, 0.09]])
    b = np.array([[0.1, -0.09], [0.26, -0.09], [0.26, -0.01], [0.1, -0.01]])
    pts = rng.uniform([-0.1, -0.15], [0.35, 0.15], (400, 2))
    regions = regions_of(np.repeat(np.concatenate([a, b])[None], len(pts), axis=0))
    hull = shapely.convex_hull(shapely.MultiPoint(np.concatenate([a, b])))
    inside = shapely.contains_xy(hull, pts[:, 0], pts[:, 1])
    distance = shapely.distance(hull.exterior, shapely.points(pts))
    np.testing.assert_allclose(signed_margin(regions, pts), np.where(inside, distance, -distance), atol=1e-14)
    assert inside.any() and (~inside).any()


def test_rectangle_closed_form_equals_the_polygon_formula():
    rng = np.random.default_rng(4)
    rect = np.array([[0.0, 0.16, 0.01, 0.09]] * 300)
    pts = rng.uniform([-0.1, -0.05], [0.3, 0.15], (300, 2))
    ring = np.array([[0, 0.01], [0.16, 0.01], [0.16, 0.09], [0, 0.09], [0, 0.01]])
    poly = polygon_margin(np.repeat(ring[None], 300, axis=0), np.zeros(300, bool), np.zeros(300, bool), pts)
    np.testing.assert_allclose(rectangle_margin(rect, pts), poly, atol=1e-15)


def test_margins_broadcast_over_a_batch_and_no_contact_is_minus_infinity():
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    none = np.full((4, 2), np.nan)
    regions = regions_of(np.stack([square, none]))
    pts = np.array([[[0.5, 0.5], [0.5, 0.5]], [[0.5, 0.2], [0.0, 0.0]], [[np.nan, 0.0], [1.0, 1.0]]])
    got = signed_margin(regions, pts)
    assert got.shape == (3, 2)
    np.testing.assert_allclose(got[:2, 0], [0.5, 0.2])
    assert np.isneginf(got[:2, 1]).all() and np.isnan(got[2, 0])


def test_rect_distances_are_the_thesis_rx_ry():
    n = 3

    def regions(rect):
        return SupportRegions(np.zeros((n, 3, 2)), np.zeros(n, bool), np.zeros(n, bool), np.full(n, "L"), rect,
                              np.zeros(n))

    flat = regions(np.tile([0.0, 0.16, -0.04, 0.04], (n, 1)))
    rx, ry = rect_distances(flat, np.array([[0.08, 0.0], [0.02, 0.03], [0.20, -0.05]]))
    np.testing.assert_allclose(rx, [0.08, 0.02, -0.04])  # to the nearer x edge (heel or toe), minus outside
    np.testing.assert_allclose(ry, [0.04, 0.01, -0.01])
    rx, ry = rect_distances(regions(np.full((n, 4), np.nan)), np.zeros((n, 2)))  # no flat single-support sole
    assert np.isnan(rx).all() and np.isnan(ry).all()
