"""The preview-control plan (gaitforge.plan.preview_plan) with a ZMP it is handed: a point mass on the hip."""

import numpy as np
import pytest

import gaitforge as gf
from gaitforge.errors import GaitParamsError
from gaitforge.plan.preview_plan import PreviewGaitPlan, PreviewHipTrack

OFFSET = np.array([0.01, 0.0, 0.05])  # the point mass sits 5 cm above and 1 cm ahead of the hip centre


class PointMass:
    """The cart-table ZMP of one mass at hip + OFFSET: the model the controller itself assumes; calls are kept."""

    def __init__(self) -> None:
        self.calls: list[int] = []

    def __call__(self, plan, t):
        self.calls.append(len(t))
        com = plan.evaluate(t, 0).hip + OFFSET
        acc = plan.evaluate(t, 2).hip
        return com[:, :2] - com[:, 2:3] / 9.81 * acc[:, :2], com


@pytest.fixture(scope="module")
def setup():
    robot = gf.load_robot("nao-thesis")
    params = gf.default_params(robot, steps=6)
    judge = PointMass()
    return robot, params, judge, PreviewGaitPlan(robot, params, plan_zmp=judge)


def test_the_hip_is_the_controller_s_com_less_the_standing_offset(setup):
    robot, params, judge, plan = setup
    np.testing.assert_allclose(plan.com_offset, OFFSET, atol=1e-15)
    assert plan.gains.z_c == pytest.approx(params.hip_height + OFFSET[2])
    assert judge.calls[0] == 1  # the standing robot at t = 0, then the whole grid per pass
    assert len(judge.calls) == 1 + len(plan.zmp_error)
    assert isinstance(plan.hip_track, PreviewHipTrack)
    np.testing.assert_allclose(plan.hip_track.evaluate(np.array([0.0]))[0],
                               plan.spline_hip_track.evaluate(np.array([0.0]))[0], atol=1e-12)


def test_the_handed_zmp_follows_the_reference_and_the_feedback_helps(setup):
    _, _, _, plan = setup
    assert plan.zmp_error[-1] < 5e-3
    assert plan.zmp_error[-1] <= plan.zmp_error[0]
    t = plan.times()
    zmp = PointMass()(plan, t)[0]
    assert np.abs(zmp - plan.zmp_reference(t)).max() < 2 * plan.zmp_error[-1] + 1e-9


def test_no_iteration_is_the_plain_preview_run_and_bad_options_are_refused(setup):
    robot, params, _, _ = setup
    judge = PointMass()
    plain = PreviewGaitPlan(robot, params, plan_zmp=judge, iterations=0)
    assert plain.iterations_run == 0 and len(plain.zmp_error) == 1 and len(judge.calls) == 2
    grid = params.dt * np.arange(len(plain.cart_zmp))  # the cart-table ZMP tracks the reference on its grid
    assert np.abs(plain.cart_zmp - plain.reference(grid)).max() < 0.01
    with pytest.raises(GaitParamsError, match="iterations must be >= 0"):
        PreviewGaitPlan(robot, params, plan_zmp=judge, iterations=-1)
    with pytest.raises(TypeError):
        PreviewGaitPlan(robot, params)  # the plan must be told which ZMP to follow
    summary = plain.summary()
    assert summary["pattern"] == "preview" and summary["iterations"] == 0
    assert summary["reference_min_depth_m"] > 0
