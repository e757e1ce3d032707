"""Support regions and signed margins on known polygons, against closed forms and shapely."""

import math

import numpy as np
import pytest
import shapely

from gaitforge.plan import default_params, plan_walk
from gaitforge.robot import load_robot
from gaitforge.robot.schema import Foot
from gaitforge.stability.support import (
    SupportRegions,
    _rings,
    foot_contact_points,
    polygon_margin,
    rectangle_margin,
    signed_margin,
    support_regions,
    trajectory_support,
)

FOOT = Foot(length=0.16, width=0.08, heel=0.04, toe=0.12, ankle_height=0.02)


def regions_of(points: np.ndarray) -> SupportRegions:
    """Regions whose contact points are ``points`` (n, P, 2), built the way support_regions builds them."""
    vertices, degenerate, empty = _rings(points)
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


def test_contact_points_of_flat_toe_and_heel_feet():
    q = np.pi / 20
    ankle = np.array([[0.2, 0.05, 0.02], [0.2, 0.05, 0.05], [0.2, 0.05, 0.05], [0.2, 0.05, 0.2]])
    pts = foot_contact_points(FOOT, ankle, np.array([0.0, q, -q, 0.3]), np.array(["F", "T", "H", "S"]), "left")
    np.testing.assert_allclose(pts[0], [[0.16, 0.01], [0.32, 0.01], [0.32, 0.09], [0.16, 0.09]])
    # toe edge: the swing formula (3.7) in reverse, x_toe = x_ankle + L1 cos(θ1 + q)
    l1, th1 = math.hypot(0.02, 0.12), math.atan2(0.02, 0.12)
    np.testing.assert_allclose(pts[1, :, 0], 0.2 + l1 * math.cos(th1 + q))
    l2, th2 = math.hypot(0.02, 0.04), math.atan2(0.02, 0.04)
    np.testing.assert_allclose(pts[2, :, 0], 0.2 - l2 * math.cos(th2 + q))  # heel edge (3.9) at pitch −q
    assert np.isnan(pts[3]).all()
    offset_foot = Foot(0.16, 0.08, 0.04, 0.12, 0.02, lateral_offset=0.01)
    shifted = foot_contact_points(offset_foot, ankle[:1] * [1, -1, 1], np.zeros(1), np.array(["F"]), "right")
    np.testing.assert_allclose(shifted[0, :, 1], [-0.10, -0.10, -0.02, -0.02])  # outward = −y for the right foot


def test_planned_walk_support_regions():
    robot = load_robot("nao-thesis")
    plan = plan_walk(robot, default_params(robot, steps=6))
    traj = plan.sample()
    regions = trajectory_support(robot.foot, traj)
    assert set(regions.support) == {"L", "R", "D"}
    single = regions.support == "L"
    np.testing.assert_allclose(regions.rect[single, 1] - regions.rect[single, 0], 0.16)
    np.testing.assert_allclose(regions.rect[single, 3] - regions.rect[single, 2], 0.08)
    # heel strike of one foot, toe of the other: the hull of two edges, four corners, not degenerate
    i = int(np.flatnonzero((traj.lcontact == "H") & (traj.rcontact == "T"))[0])
    assert len(regions.polygon(i)) == 4 and not regions.degenerate[i]
    # hand-overs: the foot that swung before takes over (+1 left, −1 right)
    assert regions.new_foot_sign[i] == 1.0
    j = int(np.flatnonzero((traj.rcontact == "H") & (traj.lcontact == "T"))[0])
    assert regions.new_foot_sign[j] == -1.0
    assert (regions.new_foot_sign[:5] == 0).all()  # standing before the first step: no hand-over


def test_whole_sole_reading_contains_the_edge_reading():
    robot = load_robot("nao-thesis")
    traj = plan_walk(robot, default_params(robot, steps=6)).sample()
    edge = trajectory_support(robot.foot, traj)
    whole = trajectory_support(robot.foot, traj, edge_contact=False)
    pts = np.column_stack([traj.hip[:, 0], traj.hip[:, 1]])
    assert (signed_margin(whole, pts) >= signed_margin(edge, pts) - 1e-12).all()


def test_unknown_contact_code():
    with pytest.raises(ValueError, match="unknown contact codes"):
        support_regions(FOOT, np.zeros((1, 3)), np.zeros((1, 3)), np.zeros(1), np.zeros(1), np.array(["X"]),
                        np.array(["F"]))
