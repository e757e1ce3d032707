"""ZMP preview control (gaitforge.plan.preview): gains cached and stable, tracking, the online step."""

from __future__ import annotations

import numpy as np
import pytest

from gaitforge.errors import GaitforgeError, GaitParamsError
from gaitforge.plan.preview import PreviewController, loop_response, preview_continue, preview_gains, preview_track

# -- gains ------------------------------------------------------------------------------------


def test_gains_are_cached_by_value_not_identity():
    preview_gains.cache_clear()
    a = preview_gains(0.25, 0.01)
    b = preview_gains(0.5 / 2, 0.02 / 2)  # equal values, other float objects
    assert a is b
    assert preview_gains.cache_info().hits == 1
    assert preview_gains(0.26, 0.01) is not a
    assert a.n_preview == 160  # 1.6 s at 10 ms
    with pytest.raises(ValueError):
        a.gd[0] = 1.0  # shared by the cache: read-only


def test_gains_make_a_stable_loop_and_preview_decays():
    g = preview_gains(0.26, 0.01)
    at = np.zeros((4, 4))
    at[0, 0] = 1.0
    at[0, 1:] = g.c @ g.A
    at[1:, 1:] = g.A
    bt = np.concatenate([[g.c @ g.b], g.b])[:, None]
    closed = at - bt @ np.concatenate([[g.gi], g.gx])[None, :]
    assert np.abs(np.linalg.eigvals(closed)).max() < 1.0
    assert g.gd[0] == -g.gi
    # the far future matters little: the last preview gain is tiny against the largest
    assert abs(g.gd[-1]) < 1e-3 * np.abs(g.gd).max()


def test_bad_gain_inputs_are_one_line_errors():
    with pytest.raises(GaitParamsError, match="CoM height"):
        preview_gains(-0.2, 0.01)
    with pytest.raises(GaitParamsError, match="dt"):
        preview_gains(0.25, float("nan"))
    with pytest.raises(GaitParamsError, match="horizon 0.005 s is shorter than dt 0.01 s"):
        preview_gains(0.25, 0.01, horizon=0.005)
    with pytest.raises(GaitforgeError, match="finite"):
        preview_track(preview_gains(0.25, 0.01), np.array([0.0, np.nan]))


# -- the controller ----------------------------------------------------------------------------


def test_step_reference_is_tracked_with_zero_steady_state_error():
    g = preview_gains(0.25, 0.01)
    ref = np.where(np.arange(600) * 0.01 >= 2.0, 0.05, 0.0)
    run = preview_track(g, ref)
    assert run.zmp.shape == (601, 1)
    np.testing.assert_allclose(run.state[-1, :, 0], [0.05, 0.0, 0.0], atol=1e-6)
    # the CoM is on its way before the ZMP steps: preview
    assert run.state[190, 0, 0] > 0.005
    # and the ZMP follows the step once it has happened (within 2 mm 0.3 s after it)
    assert np.abs(run.zmp[230:, 0] - 0.05).max() < 2e-3


def test_online_controller_equals_the_offline_run():
    g = preview_gains(0.25, 0.02)
    t = np.arange(300) * 0.02
    ref = np.column_stack([0.05 * np.sin(2 * t), 0.03 * np.sign(np.sin(3 * t))])
    offline = preview_track(g, ref, np.zeros((3, 2)))
    ctrl = PreviewController(g, np.zeros((3, 2)))
    for k in range(len(t)):
        state = ctrl.step(ref[k : k + g.n_preview + 1])
        np.testing.assert_allclose(state, offline.state[k + 1], atol=1e-12)


@pytest.mark.parametrize("steps", [1, 37, 64, 65, 130])
def test_the_continued_run_equals_the_controller_stepped_far_from_the_origin(steps):
    """preview_continue (one product with the loop's responses) against the law applied sample by sample, from
    a running state and error sum 30 m out (a long walk's), across the response sizes (64, 128, 256)."""
    g = preview_gains(0.26, 0.02)
    rng = np.random.default_rng(steps)
    ref = 30.0 + np.cumsum(rng.normal(0.0, 0.01, (steps + g.n_preview - 5, 2)), axis=0)  # short: held at the end
    x0 = np.array([[30.01, 29.98], [0.1, -0.05], [0.3, 0.2]])
    e0 = np.array([0.02, -0.01])
    run, sums = preview_continue(g, ref, steps, x0, e0)
    ctrl = PreviewController(g, x0)
    ctrl.error_sum = e0.copy()
    held = np.concatenate([ref, np.repeat(ref[-1:], 10, axis=0)])
    for k in range(steps):
        before = ctrl.state.copy()
        np.testing.assert_allclose(run.state[k], before, rtol=0, atol=1e-9)
        after = ctrl.step(held[k : k + g.n_preview + 1])
        np.testing.assert_allclose(sums[k], ctrl.error_sum, rtol=0, atol=1e-9)
        np.testing.assert_allclose(run.jerk[k], (after[2] - before[2]) / g.dt, rtol=0, atol=1e-6)
    np.testing.assert_allclose(run.state[-1], ctrl.state, rtol=0, atol=1e-9)
    np.testing.assert_allclose(run.zmp, np.einsum("j,kjd->kd", g.c, run.state))


def test_the_loop_response_needs_a_sample():
    with pytest.raises(GaitforgeError, match="at least one sample, got 0"):
        loop_response(preview_gains(0.26, 0.02), 0)


# -- the plan ----------------------------------------------------------------------------------


def test_the_run_is_an_exact_c2_cubic_through_its_states():
    g = preview_gains(0.25, 0.01)
    ref = 0.03 * np.sin(np.arange(200) * 0.05)
    run = preview_track(g, ref)
    com = run.ppoly(t0=1.0)
    t = 1.0 + 0.01 * np.arange(200)
    np.testing.assert_allclose(com(t)[:, 0], run.state[:-1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(com(t, 1)[:, 0], run.state[:-1, 1, 0], atol=1e-12)
    np.testing.assert_allclose(com(t, 2)[:, 0], run.state[:-1, 2, 0], atol=1e-10)
    # the cart-table ZMP p = x − z_c ẍ / g
    np.testing.assert_allclose(run.zmp[:, 0], run.state[:, 0, 0] - 0.25 / 9.81 * run.state[:, 2, 0])
    ctrl = PreviewController(g, dims=1)
    ctrl.step(np.zeros((1, 1)))
    np.testing.assert_array_equal(ctrl.zmp, [0.0])  # at rest on a zero reference
    assert g.omega == pytest.approx((9.81 / 0.25) ** 0.5)
