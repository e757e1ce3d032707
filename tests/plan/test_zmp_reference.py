"""The ZMP reference (gaitforge.plan.zmp_reference): LP waypoints, minimum-jerk moves, the start from rest."""

import numpy as np
import pytest

import gaitforge as gf
from gaitforge.errors import GaitforgeError, GaitParamsError
from gaitforge.plan.support_region import plan_regions
from gaitforge.plan.walk import GaitPlan
from gaitforge.plan.zmp_reference import (
    ZmpReference,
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
