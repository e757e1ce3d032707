"""The ZMP reference (gaitforge.plan.zmp_reference): LP waypoints, minimum-jerk moves, the start from rest."""

from types import SimpleNamespace

import numpy as np
import pytest
from scipy.optimize import linprog

import gaitforge as gf
from gaitforge.errors import GaitforgeError, GaitParamsError
from gaitforge.plan.support_region import plan_regions
from gaitforge.plan.walk import GaitPlan
from gaitforge.plan.zmp_reference import (
    DeepestPoints,
    ZmpReference,
    convex_hull,
    deepest_inside,
    deepest_point,
    lead_bump,
    min_jerk,
    monotone_pair,
    rest_consistent,
    zmp_reference,
)
from gaitforge.stability.margin import signed_margin


def test_min_jerk_ends_at_rest():
    s = min_jerk(np.array([0.0, 0.5, 1.0, 2.0]))
    np.testing.assert_allclose(s, [0.0, 0.5, 1.0, 1.0])


def test_deepest_point_of_two_overlapping_squares():
    a = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]])
    b = a + [1.0, 1.0]
    point, depth = deepest_point(a, b)  # the overlap is the unit square [1, 2]²
    np.testing.assert_allclose(point, [1.5, 1.5], atol=1e-9)
    assert depth == pytest.approx(0.5)
    with pytest.raises(GaitforgeError, match="do not overlap"):
        deepest_point(a, a + [5.0, 0.0])


def _polygon(rng) -> np.ndarray:
    """A random convex polygon: a turned rectangle (a sole) or the hull of 3-8 points."""
    if rng.random() < 0.5:
        yaw = rng.choice([0.0, rng.normal(0.0, 0.4)])
        half = rng.uniform(0.01, 0.1, 2)
        corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * half
        c, s = np.cos(yaw), np.sin(yaw)
        return corners @ np.array([[c, s], [-s, c]]) + rng.normal(0.0, 0.03, 2)
    return convex_hull([tuple(p) for p in rng.normal(0.0, 0.06, (rng.integers(3, 9), 2))])


def _inward(poly: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    edge = np.roll(poly, -1, axis=0) - poly
    unit = np.column_stack([-edge[:, 1], edge[:, 0]]) / np.hypot(edge[:, 0], edge[:, 1])[:, None]
    return unit, np.einsum("ij,ij->i", unit, poly)


def test_the_closed_form_deepest_point_is_the_chebyshev_depth_and_the_nearest_such_point():
    """deepest_inside (duality, lines' feet and vertices) on random pairs of convex polygons (sharing an edge
    in a fifth of them): its depth is the Chebyshev LP's r* (scipy's HiGHS), its point is 0.99·r* deep and no
    point of a fine grid of such points is nearer to the polygons' mean vertex."""
    rng = np.random.default_rng(7)
    checked = 0
    for _ in range(300):
        first = _polygon(rng)
        second = first + rng.normal(0.0, 0.01, 2) if rng.random() < 0.2 else _polygon(rng)
        normals, offsets = (np.concatenate(part) for part in zip(_inward(first), _inward(second)))
        lp = linprog([0.0, 0.0, -1.0], A_ub=np.column_stack([-normals, np.ones(len(offsets))]), b_ub=-offsets,
                     bounds=[(None, None)] * 3, method="highs")  # fmt: skip
        if lp.x[2] <= 1e-4:
            continue  # no common interior
        point, depth = deepest_inside(first, second)
        assert np.min(normals @ point - offsets) == pytest.approx(depth, abs=1e-12)
        assert depth >= 0.99 * lp.x[2] - 1e-12
        target = np.concatenate([first, second]).mean(axis=0)
        span = 0.05 * lp.x[2]  # the 0.99·r* deep set is that small or smaller
        grid = point + np.stack(np.meshgrid(*[np.linspace(-span, span, 81)] * 2), -1).reshape(-1, 2)
        deep = (grid @ normals.T - offsets >= 0.99 * lp.x[2] + 1e-12).all(axis=1)
        if deep.any():
            assert np.hypot(*(point - target)) <= np.hypot(*(grid[deep] - target).T).min() + 1e-12
            checked += 1
    assert checked > 50


def test_a_turned_rectangles_deepest_point_is_its_centre_and_no_overlap_is_a_clear_error():
    c, s = np.cos(0.3), np.sin(0.3)
    sole = np.array([[-0.08, -0.03], [0.08, -0.03], [0.08, 0.03], [-0.08, 0.03]]) @ np.array([[c, s], [-s, c]]) + 1.0
    point, depth = deepest_inside(sole, sole)
    np.testing.assert_allclose(point, [1.0, 1.0], atol=1e-12)
    assert depth == pytest.approx(0.03, abs=1e-12)
    with pytest.raises(GaitforgeError, match="do not overlap"):
        deepest_inside(np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]))  # no area: fewer than three lines


def test_deepest_points_by_key_are_the_same_points():
    """A caller's key (the feet's contacts) gives back the very point the shape gives, turned into the frame."""
    rng = np.random.default_rng(3)
    keyed, plain = DeepestPoints(), DeepestPoints()
    for k in range(40):
        frame = SimpleNamespace(x=rng.normal(), y=rng.normal(), yaw=rng.normal())  # any (x, y, yaw)
        polys = (_polygon(rng) + [frame.x, frame.y], _polygon(rng) + [frame.x, frame.y])
        for _ in range(2):  # the second time from the key alone
            np.testing.assert_array_equal(keyed(frame, *polys, key=("contacts", k)), plain(frame, *polys))


def test_monotone_pair_moves_forward_and_toward_the_new_foot():
    rear = np.array([[0.0, -0.1], [0.1, -0.1], [0.1, 0.0], [0.0, 0.0]])
    both = np.array([[0.0, -0.1], [0.1, -0.1], [0.1, 0.1], [0.0, 0.1]])
    front = np.array([[0.0, 0.0], [0.1, 0.0], [0.1, 0.1], [0.0, 0.1]])
    p1, p2, depth = monotone_pair((rear, both), (both, front), toward=1.0)
    assert p2[0] >= p1[0] - 1e-12 and p2[1] >= p1[1] - 1e-12
    assert depth == pytest.approx(0.05)
    with pytest.raises(GaitforgeError, match="monotone"):
        monotone_pair((rear, both), (both, front + [1.0, 0.0]), toward=1.0)


def test_reference_holds_outside_and_moves_by_minimum_jerk_between_waypoints():
    ref = ZmpReference(np.array([0.0, 1.0, 3.0]), np.array([[0.0, 0.0], [1.0, 0.5], [1.0, -0.5]]), np.zeros(3))
    got = ref(np.array([-1.0, 0.0, 0.5, 1.0, 2.0, 3.0, 9.0]))
    np.testing.assert_allclose(got, [[0, 0], [0, 0], [0.5, 0.25], [1, 0.5], [1, 0], [1, -0.5], [1, -0.5]], atol=1e-15)
    bumped = ZmpReference(ref.times, ref.points, ref.depths, lead=0.5, lead_amplitude=(0.1, -0.2))
    np.testing.assert_allclose(bumped(np.array([0.25])) - ref(np.array([0.25])), [[0.1, -0.2]])


def test_lead_bump_and_the_start_from_rest():
    t = np.arange(0, 6.0, 0.01)
    bump = lead_bump(t, 0.6)
    assert bump.max() == pytest.approx(1.0) and bump[t >= 0.6].max() == 0.0 and bump[0] == 0.0
    omega = 6.0
    values = np.column_stack([0.05 * np.minimum(t, 1.0), -0.02 * np.ones_like(t)])  # walks off to one side
    start = np.array([0.0, 0.0])
    amplitude = rest_consistent(t, values, start, omega, 0.6)
    fixed = values + bump[:, None] * amplitude

    def capture(p):  # ξ(0) = ω ∫ e^{−ωs} p(s) ds, the held tail included
        return omega * np.trapezoid(np.exp(-omega * t)[:, None] * p, t, axis=0) + np.exp(-omega * t[-1]) * p[-1]

    assert np.abs(capture(values) - start).max() > 1e-3  # not consistent as it is
    np.testing.assert_allclose(capture(fixed), start, atol=1e-12)


@pytest.mark.parametrize("handover", ["deepest", "monotone"])
def test_a_plans_reference_stays_inside_the_judged_regions(handover):
    robot = gf.load_robot("nao-thesis")
    plan = GaitPlan(robot, gf.default_params(robot, steps=6))
    start = plan.hip_track.evaluate(np.array([0.0]))[0, :2]
    ref = zmp_reference(plan, start, handover=handover)
    assert np.all(np.diff(ref.times) > 0) and np.isnan(ref.depths[0]) and (ref.depths[1:] > 0.005).all()
    np.testing.assert_allclose(ref(ref.times), ref.points)
    t = plan.times()
    regions = plan_regions(plan, t)
    margin = signed_margin(regions, ref(t))
    assert margin.min() > 0.005
    # the thesis' rule (4.5) within each double-support hand-over: forward, toward the new foot
    sign = regions.new_foot_sign
    pair = (sign[:-1] != 0) & (sign[:-1] == sign[1:])
    step = np.diff(ref(t), axis=0)
    wrong = np.maximum(0.0, -step[:, 0]) + np.maximum(0.0, -sign[:-1] * step[:, 1])
    assert pair.sum() > 20
    if handover == "monotone":
        assert wrong[pair].max() < 1e-9
    else:
        assert wrong[pair].max() > 1e-4  # the deepest points step back in the thesis' thin double support


def test_bad_reference_options_are_one_line_errors():
    robot = gf.load_robot("nao-thesis")
    plan = GaitPlan(robot, gf.default_params(robot, steps=4))
    with pytest.raises(GaitParamsError, match="ss_shift must be in"):
        zmp_reference(plan, np.zeros(2), ss_shift=0.7)
    with pytest.raises(GaitParamsError, match="handover must be one of deepest, monotone, got 'sideways'"):
        zmp_reference(plan, np.zeros(2), handover="sideways")
