"""Capture point and step adjustment (gaitforge.stability.capture), on numbers."""

from __future__ import annotations

import math

import pytest

import gaitforge as gf
from gaitforge.errors import GaitforgeError
from gaitforge.stability.capture import (
    StepAdjuster,
    StepLimits,
    capture_point,
    dcm_offset,
    lipm_omega,
    predict_capture_point,
)

Z_C = 0.26
W = math.sqrt(9.81 / Z_C)
LIMITS = StepLimits(forward=0.15, backward=0.08, min_width=0.10, max_width=0.20, min_time=0.1, max_time=0.5)


def lipm(x: float, v: float, p: float, t: float, n: int = 4000) -> tuple[float, float]:
    """RK4 of ẍ = ω²(x − p) over t: an independent check of the closed forms."""
    h = t / n
    for _ in range(n):
        def f(x_, v_):
            return v_, W * W * (x_ - p)
        k1 = f(x, v)
        k2 = f(x + h / 2 * k1[0], v + h / 2 * k1[1])
        k3 = f(x + h / 2 * k2[0], v + h / 2 * k2[1])
        k4 = f(x + h * k3[0], v + h * k3[1])
        x += h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        v += h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    return x, v


def test_omega_and_capture_point():
    assert lipm_omega(0.25) == pytest.approx(math.sqrt(9.81 / 0.25))
    assert capture_point(0.1, 0.3, 5.0) == pytest.approx(0.16)
    with pytest.raises(GaitforgeError, match="z_c"):
        lipm_omega(-0.1)


def test_predicted_capture_point_matches_the_pendulum():
    x, v, p, t = 0.02, 0.25, 0.0, 0.3
    xt, vt = lipm(x, v, p, t)
    assert predict_capture_point(capture_point(x, v, W), p, W, t) == pytest.approx(capture_point(xt, vt, W), abs=1e-9)


def test_stepping_onto_the_capture_point_brings_the_com_to_rest():
    x, v = 0.0, 0.4  # pushed forwards over the stance foot at 0
    foot = capture_point(x, v, W)
    xt, vt = lipm(x, v, foot, 3.0)
    assert abs(xt - foot) < 1e-4 and abs(vt) < 1e-3
    # a foot 2 cm short of it does not: the CoM runs away
    xs, _ = lipm(x, v, foot - 0.02, 3.0)
    assert xs - foot > 0.5


def test_steady_offset_is_periodic():
    """With b from dcm_offset, a nominal step leaves ξ − foot = b again one step later (x)."""
    length, step_time = 0.08, 0.54
    bx, _ = dcm_offset(length, 0.1, step_time, W, "L")
    foot = 0.0
    xi0 = foot + bx  # at touch-down onto `foot`
    xi1 = predict_capture_point(xi0, foot, W, step_time)
    assert xi1 - (foot + length) == pytest.approx(bx)
    _, by_left = dcm_offset(length, 0.1, step_time, W, "L")
    _, by_right = dcm_offset(length, 0.1, step_time, W, "R")
    assert by_left < 0 < by_right and by_left == -by_right


def nominal():
    """A stance right foot at (0, −0.05), the left foot to land at (0.08, 0.05) in 0.3 s."""
    return dict(stance=(0.0, -0.05), next_step=(0.08, 0.05), time_to_touchdown=0.3, swing="L")


def test_no_adjustment_inside_the_dead_zone():
    adj = StepAdjuster(Z_C, LIMITS, tolerance=0.015)
    res = adj.adjust((0.02, -0.01), (0.2, 0.1), nominal_com=(0.02, -0.01), nominal_velocity=(0.2, 0.1), **nominal())
    assert not res.adjusted and res.place == (0.08, 0.05) and res.time_to_touchdown == 0.3
    res = adj.adjust((0.02, -0.01), (0.2 + 0.01 * W, 0.1), nominal_com=(0.02, -0.01), nominal_velocity=(0.2, 0.1),
                     **nominal())  # ξ 1 cm ahead: still inside
    assert not res.adjusted


def test_a_forward_push_moves_the_foot_by_the_predicted_error():
    adj = StepAdjuster(Z_C, LIMITS, tolerance=0.005)
    dv = 0.05  # m/s more than planned
    res = adj.adjust((0.02, -0.01), (0.2 + dv, 0.1), nominal_com=(0.02, -0.01), nominal_velocity=(0.2, 0.1),
                     **nominal())
    shift = dv / W * math.exp(W * 0.3)
    assert res.adjusted and not res.clamped
    assert res.place[0] == pytest.approx(0.08 + shift) and res.place[1] == pytest.approx(0.05)
    assert res.error[0] == pytest.approx(dv / W) and res.time_to_touchdown == 0.3
    assert res.capture_point[0] == pytest.approx(0.02 + (0.2 + dv) / W)


def test_capture_step_puts_the_foot_on_the_predicted_capture_point():
    """Nominal offset 0 (a stopping step): the adjusted foot is ξ_m at touch-down, which captures."""
    adj = StepAdjuster(Z_C, LIMITS)
    stance, t = (0.0, -0.05), 0.2
    # the plan's CoM has ξ_n(T) exactly on the next foot
    xn, vn = 0.0, (0.05 * math.exp(-W * t)) * W  # ξ_n = x + v/ω = 0.05 e^{−ωT}  → ξ_n(T) = 0.05
    res = adj.adjust((0.0, -0.05), (vn + 0.15, 0.0), stance, (0.05, 0.05), t, "L",
                     nominal_com=(xn, -0.05), nominal_velocity=(vn, 0.0))
    xt, vt = lipm(0.0, vn + 0.15, 0.0, t)  # the pendulum over the stance foot until touch-down
    assert res.place[0] == pytest.approx(capture_point(xt, vt, W), abs=1e-7)
    xe, ve = lipm(xt, vt, res.place[0], 3.0)
    assert abs(xe - res.place[0]) < 1e-3 and abs(ve) < 1e-2


def test_big_push_is_clamped_and_the_step_comes_sooner():
    adj = StepAdjuster(Z_C, LIMITS)
    res = adj.adjust((0.02, -0.01), (0.9, 0.1), nominal_com=(0.02, -0.01), nominal_velocity=(0.2, 0.1), **nominal())
    assert res.clamped and res.place[0] == pytest.approx(0.15)  # the forward limit
    assert res.time_to_touchdown < 0.3  # the timing adaptation
    fixed = StepAdjuster(Z_C, LIMITS, adjust_timing=False).adjust(
        (0.02, -0.01), (0.9, 0.1), nominal_com=(0.02, -0.01), nominal_velocity=(0.2, 0.1), **nominal())
    assert fixed.time_to_touchdown == 0.3 and fixed.residual > res.residual > 0


def test_legs_never_cross():
    """Pushed to the right while the left foot swings: the left foot stops at min_width left of the stance."""
    adj = StepAdjuster(Z_C, LIMITS)
    res = adj.adjust((0.02, -0.01), (0.2, -0.6), nominal_com=(0.02, -0.01), nominal_velocity=(0.2, 0.1), **nominal())
    assert res.clamped and res.place[1] == pytest.approx(-0.05 + 0.10)
    # the right foot, pushed to the left, mirrored
    res = adj.adjust((0.02, 0.01), (0.2, 0.6), (0.0, 0.05), (0.08, -0.05), 0.3, "R",
                     nominal_com=(0.02, 0.01), nominal_velocity=(0.2, -0.1))
    assert res.clamped and res.place[1] == pytest.approx(0.05 - 0.10)
    # outward, the foot goes as far as max_width
    res = adj.adjust((0.02, -0.01), (0.2, 0.9), nominal_com=(0.02, -0.01), nominal_velocity=(0.2, 0.1), **nominal())
    assert res.place[1] == pytest.approx(-0.05 + 0.20)


def test_default_nominal_is_steady_walking():
    adj = StepAdjuster(Z_C, LIMITS)
    stance, nxt, t = (0.0, -0.05), (0.08, 0.05), 0.3
    b = dcm_offset(0.08, 0.10, t, W, "L")
    # a CoM whose ξ arrives at nxt + b: no change
    xi_now = [stance[i] + (nxt[i] + b[i] - stance[i]) * math.exp(-W * t) for i in range(2)]
    res = adj.adjust((xi_now[0], xi_now[1]), (0.0, 0.0), stance, nxt, t, "L")
    assert not res.adjusted and res.error[0] == pytest.approx(0.0, abs=1e-12)


def test_limits_for_a_robot_and_bad_input():
    robot = gf.load_robot("nao")
    params = gf.default_params(robot)
    lim = StepLimits.for_robot(robot, params)
    assert 0.1 < lim.forward < 0.2 and lim.backward == pytest.approx(lim.forward / 2)
    foot = robot.leg_geometry().foot
    # at min_width the soles (each lateral_offset outward of its ankle) are 1 cm apart, not overlapping
    assert lim.min_width - foot.width + 2 * foot.lateral_offset == pytest.approx(0.01)
    assert lim.min_width < robot.leg_geometry().hip_width  # a narrower step than the nominal one is possible
    assert lim.min_time == pytest.approx(0.1 * params.period)
    with pytest.raises(GaitforgeError, match="min_width"):
        StepLimits(0.1, 0.1, 0.2, 0.1, 0.1, 0.2)
    adj = StepAdjuster(Z_C, LIMITS)
    with pytest.raises(GaitforgeError, match="swing"):
        adj.adjust((0, 0), (0, 0), (0, 0), (0.1, 0.1), 0.2, "X")
    with pytest.raises(GaitforgeError, match="finite"):
        adj.adjust((math.nan, 0), (0, 0), (0, 0), (0.1, 0.1), 0.2, "L")

