"""Link accelerations (gaitforge.stability.accelerations): the thesis' differences and the exact Taylor-path jets."""

import numpy as np
import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.plan import default_params, plan_walk
from gaitforge.plan.state import PlanState
from gaitforge.plan.walk import GaitPlan
from gaitforge.robot import load_robot
from gaitforge.stability.accelerations import (
    ACCEL_MODES,
    JET_STEP,
    check_accel_mode,
    jet_derivatives,
    sample_derivatives,
    stencil_derivatives,
    taylor_state,
    three_point_derivatives,
    three_point_second_difference,
)
from gaitforge.stability.link_models import SevenLinkModel
from gaitforge.stability.zmp import plan_zmp


def test_three_point_differences_are_exact_on_a_parabola():
    t = np.cumsum(np.r_[0.0, np.random.default_rng(0).uniform(0.01, 0.02, 30)])
    first, second = three_point_derivatives(3 * t**2 - t + 1, t)
    np.testing.assert_allclose(second, 6.0, rtol=1e-9)
    np.testing.assert_allclose(first[1:-1], 6 * t[1:-1] - 1, rtol=1e-9)


def test_spline_and_three_point_accelerations_agree_closely():
    robot = load_robot("nao-thesis")
    plan = plan_walk(robot, default_params(robot, steps=6))
    exact = plan_zmp(plan)
    thesis = plan_zmp(plan, accel="three-point")
    assert np.abs(exact.zmp - thesis.zmp).max() < 3e-3  # O(dt²) differences on the dt = 0.01 s samples
    upper = np.abs(exact.links[:, 0] - thesis.links[:, 0]).max()
    assert upper == 0.0  # same positions; only the accelerations differ


def test_jet_accelerations_are_exact():
    robot = load_robot("nao-thesis")
    plan = GaitPlan(robot, default_params(robot, steps=6))
    model = SevenLinkModel(robot)
    t = plan.times()[::7]
    states = [plan.evaluate(t, nu) for nu in range(3)]
    long = [PlanState(*(np.asarray(getattr(s, f), dtype=np.longdouble) for f in
                        ("hip", "lankle", "rankle", "lfoot_pitch", "rfoot_pitch"))) for s in states]
    h = np.longdouble(1e-4)

    def com(tau):
        return model.frames(taylor_state(*long, tau)).com

    reference = (-com(2 * h) + 16 * com(h) - 30 * com(0.0) + 16 * com(-h) - com(-2 * h)) / (12 * h * h)
    _, _, second = jet_derivatives(model, *states)
    assert float(np.abs(second.com - reference).max()) < 5e-8  # m/s², against an 80-bit reference
    # the upper body moves with the hip: its acceleration is the spline's, to rounding
    np.testing.assert_allclose(second.com[:, 0], states[2].hip, atol=2e-9)
    assert JET_STEP == 1e-3


def test_five_point_stencil_is_exact_on_a_quartic():
    h = 0.1
    f = [np.array(1.0 + 2 * x - x**2 + 0.5 * x**3 + 0.25 * x**4) for x in (-2 * h, -h, 0.0, h, 2 * h)]
    first, second = stencil_derivatives(f, h)
    assert first == pytest.approx(2.0, abs=1e-12)  # O(h⁴): exact up to the quartic
    assert second == pytest.approx(-2.0, abs=1e-10)


def test_end_samples_take_their_neighbours_value_and_the_axis_is_kept():
    t = np.arange(6) * 0.5
    values = np.stack([t**3, 2 * t], axis=1)  # (6, 2), time along axis 0
    first, second = three_point_derivatives(values.T, t, axis=1)  # the same, time along axis 1
    assert first.shape == (2, 6)
    assert second[0, 0] == second[0, 1] and second[0, -1] == second[0, -2]
    np.testing.assert_allclose(second[0, 1:-1], 6 * t[1:-1])  # uniform steps: exact on a cubic's middle
    np.testing.assert_array_equal(three_point_second_difference(values, t), three_point_derivatives(values, t)[1])
    with pytest.raises(GaitforgeError, match="at least 3 samples"):
        three_point_derivatives(values[:2], t[:2])


def test_taylor_path_is_second_order_and_sampled_frames_differentiate_each_field():
    robot = load_robot("nao-thesis")
    plan = GaitPlan(robot, default_params(robot, steps=4))
    t = plan.times()[10:40]
    s0, s1, s2 = (plan.evaluate(t, nu) for nu in range(3))
    at = taylor_state(s0, s1, s2, 0.01)
    np.testing.assert_allclose(at.hip, s0.hip + 0.01 * s1.hip + 0.5e-4 * s2.hip)
    np.testing.assert_allclose(at.lfoot_pitch, s0.lfoot_pitch + 0.01 * s1.lfoot_pitch + 0.5e-4 * s2.lfoot_pitch)
    frames = SevenLinkModel(robot).frames(s0, rotation=True)
    first, second = sample_derivatives(frames, t)
    assert first.com.shape == frames.com.shape and second.angles.shape == frames.angles.shape
    assert first.rotation is None  # the seven-link model has planar angles, not rotations


def test_accel_modes_are_checked_by_name():
    for mode in ACCEL_MODES:
        check_accel_mode(mode)
    with pytest.raises(GaitforgeError, match=r"mode 'five-point' \(choose from spline, three-point\)"):
        check_accel_mode("five-point")
