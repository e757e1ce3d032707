"""The whole walk: thesis key values, start and stop, smoothness both ways, every preset."""

import numpy as np
import pytest

from gaitforge.errors import GaitParamsError
from gaitforge.plan import default_params, plan_walk
from gaitforge.robot import load_robot, preset_names

PI20 = np.pi / 20


@pytest.fixture(scope="module")
def thesis():
    robot = load_robot("nao-thesis")
    params = default_params(robot, steps=10)
    return robot, params, plan_walk(robot, params)


def at(plan, t):
    return plan.evaluate(np.array([t]))


def test_sagittal_key_values_match_table_3_1(thesis):
    """Step 1 is a periodic swing of the left foot from x = 0.04 to 0.24 (the thesis' table, feet swapped)."""
    _, params, plan = thesis
    step = plan.footsteps[1]
    assert step.foot == "L" and step.start[0] == pytest.approx(0.04) and step.end[0] == pytest.approx(0.24)
    T = params.period
    # t: (pitch, ankle x, ankle z, hip x) — Table 3-1 as read in SPEC.md; ankle x at t3 from (3.9)
    expected = {
        0.0: (0.0, 0.04, 0.02, 0.10),
        0.1: (PI20, 0.0446, 0.0385, 0.122),
        0.3: (0.0, 0.14, 0.05, None),
        0.5: (-PI20, 0.2364, 0.0260, 0.20),
        0.6: (0.0, 0.24, 0.02, None),
    }
    for frac, (pitch, ax, az, hx) in expected.items():
        state = at(plan, step.heel_off + frac * T)
        assert state.lfoot_pitch[0] == pytest.approx(pitch, abs=1e-9)
        assert state.lankle[0, 0] == pytest.approx(ax, abs=1e-4)
        assert state.lankle[0, 2] == pytest.approx(az, abs=1e-4)
        assert state.hip[0, 2] == pytest.approx(0.24)
        if hx is not None:
            assert state.hip[0, 0] == pytest.approx(hx, abs=1e-12)


def test_lateral_key_values_match_3_18(thesis):
    """Hip centre y at the seven key points; with the left foot swinging, y is mirrored."""
    _, params, plan = thesis
    T, W = params.period, 0.10
    ys, ym, ye = params.d_ys, params.d_ym, params.d_ye
    right_swing = plan.footsteps[2]  # the thesis' cycle: right foot swings first
    keys = [0, 0.1, 0.3, 0.5, 0.6, 0.8, 1.0]
    values = [-W / 2 + ys, W / 2 - ym, W / 2 - ye, W / 2 - ys, -W / 2 + ym, -W / 2 + ye, -W / 2 + ys]
    for frac, value in zip(keys, values):
        assert at(plan, right_swing.heel_off + frac * T).hip[0, 1] == pytest.approx(value, abs=1e-12)
    np.testing.assert_allclose(at(plan, right_swing.heel_off).lankle[0, 1], W / 2)
    np.testing.assert_allclose(at(plan, right_swing.heel_off).rankle[0, 1], -W / 2)


def test_walk_starts_and_ends_standing_with_feet_together(thesis):
    robot, params, plan = thesis
    traj = plan.sample()
    for i in (0, -1):
        assert traj.lankle[i, 0] == pytest.approx(traj.rankle[i, 0])
        assert traj.hip[i, 1] == pytest.approx(0.0, abs=1e-12)
        foot = robot.foot
        assert traj.lankle[i, 0] - 1e-12 <= traj.hip[i, 0] <= traj.lankle[i, 0] + (foot.toe - foot.heel) / 2 + 1e-12
        assert traj.support[i] == "D"
    assert traj.lankle[-1, 0] - traj.lankle[0, 0] == pytest.approx((params.steps - 1) * params.step_length)
    for nu in (1, 2):
        state = plan.evaluate(np.array([0.0, plan.duration]), nu)
        np.testing.assert_allclose(state.hip, 0, atol=1e-9)
        np.testing.assert_allclose(state.lankle, 0, atol=1e-9)


def test_one_foot_swings_at_a_time_and_alternates(thesis):
    _, params, plan = thesis
    traj = plan.sample()
    assert not np.any((traj.lcontact == "S") & (traj.rcontact == "S"))
    swings = []
    for label, contact in (("L", traj.lcontact), ("R", traj.rcontact)):
        starts = np.flatnonzero((contact[1:] == "S") & (contact[:-1] != "S")) + 1
        swings += [(traj.t[i], label) for i in starts]
    order = [label for _, label in sorted(swings)]
    assert len(order) == params.steps
    assert order == ["R", "L"] * (params.steps // 2)


def breakpoints(plan):
    T = plan.params.period
    times = [plan.hip_track.phases.join, plan.hip_track.phases.leave, plan.hip_track.phases.end]
    for step in plan.footsteps:
        times += [step.heel_off + f * T for f in (0.0, *plan.params.key_times)]
    return np.array(sorted(times))


def jumps(plan, nu, eps=1e-7):
    t = breakpoints(plan)
    before, after = plan.evaluate(t - eps, nu), plan.evaluate(t + eps, nu)
    fields = ("hip", "lankle", "rankle", "lfoot_pitch", "rfoot_pitch")
    return max(np.max(np.abs(getattr(after, f) - getattr(before, f))) for f in fields)


def test_c2_tracks_have_continuous_accelerations():
    robot = load_robot("nao-thesis")
    plan = plan_walk(robot, default_params(robot, steps=6, smoothness="C2"))
    assert jumps(plan, 0) < 1e-6
    assert jumps(plan, 1) < 1e-4
    assert jumps(plan, 2) < 1e-2  # eps·jerk; a C1 join jumps by metres per second squared


def test_c1_tracks_have_continuous_velocity_but_acceleration_jumps():
    robot = load_robot("nao-thesis")
    plan = plan_walk(robot, default_params(robot, steps=6, smoothness="C1"))
    assert jumps(plan, 0) < 1e-6
    assert jumps(plan, 1) < 1e-4
    assert jumps(plan, 2) > 0.5


def test_exact_derivatives_agree_with_finite_differences(thesis):
    _, _, plan = thesis
    t = np.linspace(0.05, plan.duration - 0.05, 400)
    h = 1e-5
    for nu in (1, 2):
        exact = plan.evaluate(t, nu)
        lo, hi = plan.evaluate(t - h, nu - 1), plan.evaluate(t + h, nu - 1)
        for field in ("hip", "lankle", "rfoot_pitch"):
            fd = (getattr(hi, field) - getattr(lo, field)) / (2 * h)
            np.testing.assert_allclose(getattr(exact, field), fd, atol=2e-3)


def test_knees_keep_link_lengths(thesis):
    robot, _, plan = thesis
    traj = plan.sample()
    g = robot.leg_geometry()
    for side in "lr":
        hip, knee, ankle = (traj.point(f"{side}{p}") for p in ("hip", "knee", "ankle"))
        np.testing.assert_allclose(np.linalg.norm(knee - hip, axis=1), g.thigh, atol=1e-12)
        np.testing.assert_allclose(np.linalg.norm(knee - ankle, axis=1), g.shank, atol=1e-12)


@pytest.mark.parametrize("name", preset_names())
def test_every_preset_plans_out_of_the_box(name):
    robot = load_robot(name)
    plan = plan_walk(robot, default_params(robot, steps=8))
    traj = plan.sample()
    assert np.all(np.isfinite(traj.lknee)) and np.all(np.isfinite(traj.rknee))
    assert traj.hip[-1, 0] > traj.hip[0, 0]


def test_hip_height_out_of_reach_is_a_clear_error():
    robot = load_robot("nao-thesis")
    message = r"--hip-height 0.29 m is out of reach for nao-thesis: straight legs give 0.2700"
    with pytest.raises(GaitParamsError, match=message):
        plan_walk(robot, default_params(robot, hip_height=0.29))


def test_too_long_a_step_is_a_clear_error():
    robot = load_robot("nao-thesis")
    with pytest.raises(GaitParamsError, match="cannot reach at t ="):
        plan_walk(robot, default_params(robot, step_length=0.25))


def test_planning_is_deterministic(thesis):
    robot, params, plan = thesis
    again = plan_walk(robot, params).sample()
    np.testing.assert_array_equal(plan.sample().lknee, again.lknee)
