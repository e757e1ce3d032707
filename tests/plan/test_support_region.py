"""Support regions (gaitforge.plan.support_region): contact points, hull rings, hand-overs, a planned walk."""

import math

import numpy as np
import pytest

from gaitforge.plan import default_params, plan_walk
from gaitforge.plan.support_region import (
    CONTACT_EPS,
    convex_hull_rings,
    foot_contact_points,
    plan_regions,
    support_regions,
    trajectory_support,
)
from gaitforge.robot import load_robot
from gaitforge.robot.schema import Foot
from gaitforge.stability.margin import signed_margin

FOOT = Foot(length=0.16, width=0.08, heel=0.04, toe=0.12, ankle_height=0.02)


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


def test_hull_rings_are_closed_counter_clockwise_and_padded():
    square = np.array([[1, 1], [0, 0], [1, 0], [0, 1], [0.5, 0.5]], dtype=float)  # an inner point, any order
    edge = np.array([[0, 0], [0, 1], [0, 0], [0, 1], [np.nan, np.nan]])
    none = np.full((5, 2), np.nan)
    vertices, degenerate, empty = convex_hull_rings(np.stack([square, edge, none]))
    assert list(degenerate) == [False, True, True] and list(empty) == [False, False, True]
    ring = vertices[0]
    np.testing.assert_array_equal(ring[0], ring[4])  # closed after its four corners
    area = 0.5 * np.sum(ring[:-1, 0] * ring[1:, 1] - ring[1:, 0] * ring[:-1, 1])
    assert area == pytest.approx(1.0)  # positive: counter-clockwise, the inner point dropped
    np.testing.assert_array_equal(vertices[1, 0], vertices[1, 2])  # a segment runs a → b → a
    assert np.isnan(vertices[2]).all()


def test_plan_regions_take_each_key_time_in_the_phase_it_starts():
    robot = load_robot("nao-thesis")
    plan = plan_walk(robot, default_params(robot, steps=6))
    heel_off = plan.footsteps[0].heel_off  # the first swing's foot leaves its flat sole here
    regions = plan_regions(plan, np.array([heel_off]))
    after = trajectory_support(robot.foot, plan.sample(np.array([heel_off + CONTACT_EPS])))
    np.testing.assert_array_equal(regions.vertices, after.vertices)
    assert regions.support[0] == after.support[0]


def test_an_empty_set_between_others_keeps_every_hull_in_its_row():
    nan = np.nan
    points = np.array([[[0, 0], [1, 0], [0, 1]], [[nan, nan]] * 3, [[0, 0], [2, 0], [0, 2]]], dtype=float)
    vertices, degenerate, empty = convex_hull_rings(points)
    assert empty.tolist() == [False, True, False] and degenerate.tolist() == [False, True, False]
    assert np.nanmax(vertices[0]) == 1.0 and np.nanmax(vertices[2]) == 2.0 and np.isnan(vertices[1]).all()
