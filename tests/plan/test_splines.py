"""scipy's CubicSpline against the thesis' three-moment equations, and the C² clamped join."""

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from gaitforge.plan.splines import clamped_spline, periodic_spline, smoothstep5


def three_moment_clamped(t, y, m0, mn):
    """Solve (3.2)/(3.3) for the moments M_i, written out independently of scipy."""
    n = len(t) - 1
    h = np.diff(t)
    A = np.zeros((n + 1, n + 1))
    d = np.zeros(n + 1)
    A[0, 0], A[0, 1] = 2, 1
    d[0] = 6 / h[0] * ((y[1] - y[0]) / h[0] - m0)
    A[n, n - 1], A[n, n] = 1, 2
    d[n] = 6 / h[-1] * (mn - (y[n] - y[n - 1]) / h[-1])
    for i in range(1, n):
        mu = h[i - 1] / (h[i - 1] + h[i])
        lam = h[i] / (h[i - 1] + h[i])
        A[i, i - 1], A[i, i], A[i, i + 1] = mu, 2, lam
        d[i] = 6 / (h[i - 1] + h[i]) * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1])
    return np.linalg.solve(A, d)


def three_moment_periodic(t, y):
    """The periodic system (3.4): M_0 = M_n and the wrap-around row."""
    n = len(t) - 1
    h = np.diff(t)
    A = np.zeros((n, n))
    d = np.zeros(n)
    for i in range(n):  # unknowns M_0..M_{n-1}; M_n = M_0, indices wrap
        hp, hn = h[i - 1], h[i]
        A[i, (i - 1) % n] += hp / (hp + hn)
        A[i, i] += 2
        A[i, (i + 1) % n] += hn / (hp + hn)
        y_prev = y[i - 1] if i > 0 else y[n - 1]
        d[i] = 6 / (hp + hn) * ((y[i + 1] - y[i]) / hn - (y[i] - y_prev) / hp)
    return np.linalg.solve(A, d)


def moments_spline(t, y, M, x):
    """Evaluate (3.1) from the moments."""
    i = np.clip(np.searchsorted(t, x, side="right") - 1, 0, len(t) - 2)
    h = t[i + 1] - t[i]
    a, b = t[i + 1] - x, x - t[i]
    return (
        (M[i] * a**3 + M[i + 1] * b**3) / (6 * h)
        + (y[i] - M[i] * h * h / 6) * a / h
        + (y[i + 1] - M[i + 1] * h * h / 6) * b / h
    )


def test_clamped_matches_three_moment_equations():
    t = np.array([0.0, 0.12, 0.36, 0.6, 0.72])  # the thesis' foot-pitch knots
    y = np.array([0.0, np.pi / 20, 0.0, -np.pi / 20, 0.0])
    M = three_moment_clamped(t, y, 0.0, 0.0)
    x = np.linspace(0, 0.72, 301)
    scipy_clamped = CubicSpline(t, y, bc_type=((1, 0.0), (1, 0.0)))
    np.testing.assert_allclose(scipy_clamped(x), moments_spline(t, y, M, x), atol=1e-12)
    np.testing.assert_allclose(clamped_spline(t, y)(x), moments_spline(t, y, M, x), atol=1e-12)


def test_periodic_matches_three_moment_equations():
    t = 1.2 * np.array([0, 0.1, 0.3, 0.5, 0.6, 0.8, 1.0])
    y = np.array([-0.011, 0.019, 0.041, 0.011, -0.019, -0.041, -0.011])
    M = three_moment_periodic(t, y)
    M = np.append(M, M[0])
    x = np.linspace(0, 1.2, 301)
    np.testing.assert_allclose(periodic_spline(t, y)(x), moments_spline(t, y, M, x), atol=1e-12)


@pytest.mark.parametrize("knots", [[0.0, 1.0], [0.0, 0.4, 1.0], [0.0, 0.1, 0.3, 0.5, 0.6]])
def test_clamped_c2_matches_end_velocity_and_acceleration(knots):
    y = np.cos(np.arange(len(knots)))
    spline = clamped_spline(knots, y, (0.7, -0.3), (2.0, -5.0))
    np.testing.assert_allclose(spline(knots), y, atol=1e-12)
    np.testing.assert_allclose([spline(knots[0], 1), spline(knots[-1], 1)], [0.7, -0.3], atol=1e-10)
    np.testing.assert_allclose([spline(knots[0], 2), spline(knots[-1], 2)], [2.0, -5.0], atol=1e-8)


def test_periodic_rejects_open_data():
    with pytest.raises(ValueError, match="periodic"):
        periodic_spline([0, 1, 2], [0.0, 1.0, 0.5])


def test_smoothstep_rests_at_both_ends():
    u = np.array([0.0, 1.0])
    np.testing.assert_allclose(smoothstep5(u), [0, 1])
    np.testing.assert_allclose(smoothstep5(u, 1), [0, 0])
    np.testing.assert_allclose(smoothstep5(u, 2), [0, 0])
    mid = np.linspace(0.01, 0.99, 50)
    h = 1e-6
    np.testing.assert_allclose(smoothstep5(mid, 1), (smoothstep5(mid + h) - smoothstep5(mid - h)) / (2 * h), atol=1e-6)
