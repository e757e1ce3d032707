"""The engine's direct C² spline (gaitforge.engine.fastspline) against the planner's clamped_spline."""

import numpy as np
import pytest

from gaitforge.engine.fastspline import c2_spline
from gaitforge.plan.splines import clamped_spline


@pytest.mark.parametrize("knots", [2, 3, 4, 7])
def test_equals_the_planner_s_spline_with_end_accelerations(knots):
    rng = np.random.default_rng(knots)
    t = np.cumsum(np.r_[0.0, rng.uniform(0.1, 0.6, knots - 1)])
    y = rng.normal(scale=0.05, size=knots)
    velocity, acceleration = tuple(rng.normal(size=2)), tuple(rng.normal(scale=3.0, size=2))
    fast = c2_spline(t, y, velocity, acceleration)
    slow = clamped_spline(t, y, velocity, acceleration)
    dense = np.linspace(t[0], t[-1], 301)
    for nu in range(4):
        scale = max(1.0, np.abs(slow(dense, nu)).max())
        np.testing.assert_allclose(fast(dense, nu), slow(dense, nu), atol=1e-9 * scale, err_msg=f"nu={nu}")
    np.testing.assert_array_equal(fast.x, slow.x)  # the same refined knots


def test_meets_its_data_ends_and_is_c2_at_every_knot():
    t = np.array([0.0, 0.3, 0.5, 1.1])
    y = np.array([0.02, -0.01, 0.04, 0.0])
    s = c2_spline(t, y, (0.1, -0.2), (1.5, -0.5))
    np.testing.assert_allclose(s(t), y, atol=1e-14)
    np.testing.assert_allclose([s(0.0, 1), s(1.1, 1)], [0.1, -0.2], atol=1e-12)
    np.testing.assert_allclose([s(0.0, 2), s(1.1, 2)], [1.5, -0.5], atol=1e-11)
    inner = s.x[1:-1]
    for nu in range(3):
        jump = s(inner + 1e-10, nu) - s(inner - 1e-10, nu)
        assert np.abs(jump).max() < 1e-7, nu
    assert np.abs(s(inner + 1e-9, 3) - s(inner - 1e-9, 3)).max() > 1e-3  # cubic pieces: the jerk jumps


def test_a_rest_to_rest_spline_of_equal_ends_is_zero():
    s = c2_spline([0.0, 1.0], [0.0, 0.0], (0.0, 0.0), (0.0, 0.0))
    assert s.c.shape == (4, 3)  # two free knots at the thirds: three pieces
    np.testing.assert_array_equal(s(np.linspace(-0.5, 1.5, 9)), 0.0)


def test_value_and_state_at_one_time_are_the_call_s_to_the_bit():
    """Cubic.value and Cubic.state (plain floats) give what evaluating the spline at that time gives, on and
    between the knots and beyond the ends."""
    spline = c2_spline([0.0, 0.2, 0.54], [0.01, -0.02, 0.03], (0.1, 0.2), (0.3, 0.4))
    times = np.r_[-0.1, spline.x, np.linspace(0.0, 0.54, 23), 0.7]
    for t in times.tolist():
        assert spline.value(t) == float(spline(np.array([t]))[0])
        assert spline.state(t) == tuple(float(spline(np.array([t]), nu)[0]) for nu in range(3))
