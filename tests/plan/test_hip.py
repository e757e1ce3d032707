"""The hip centre track (plan/hip.py): the thesis' key points 3.12 and 3.18, start and stop."""

from __future__ import annotations

import numpy as np
import pytest

from gaitforge.plan import default_params
from gaitforge.plan.footsteps import straight_walk
from gaitforge.plan.hip import HipTrack
from gaitforge.robot import load_robot

STEPS = 8


@pytest.fixture(scope="module", params=["C2", "C1"])
def walk(request):
    robot = load_robot("nao-thesis")
    params = default_params(robot, steps=STEPS, smoothness=request.param)
    g = robot.leg_geometry()
    width = g.hip_width
    steps = straight_walk(params, g.foot.heel, width)
    track = HipTrack(params, steps, g.foot.heel, width, (g.foot.toe - g.foot.heel) / 2)
    return params, steps, track, g.foot.heel, width


def periodic_times(params, steps, track, offsets):
    """Absolute times first heel-off + m·T/2 + offset that fall in the periodic phase."""
    first = steps[0].heel_off
    times = []
    for m in range(2 * STEPS):
        for off in offsets:
            t = first + m * params.period / 2 + off
            if track.phases.join <= t <= track.phases.leave:
                times.append((m, t))
    assert times, "no key point inside the periodic phase"
    return times


def test_sagittal_key_points_of_3_12(walk):
    """Hip d_xs ahead of the rear ankle when a foot lands, d_xe behind the new support ankle at toe-off."""
    params, steps, track, heel, _ = walk
    ds, k1, period = params.step_length, params.key_times[0], params.period
    for m, t in periodic_times(params, steps, track, [0.0]):
        rear_ankle = heel + (m - 1) * ds  # the foot about to swing, one Ds behind the one that just landed
        assert track.evaluate(np.array([t]))[0, 0] == pytest.approx(rear_ankle + params.d_xs, abs=1e-12)
    for m, t in periodic_times(params, steps, track, [k1 * period]):
        support_ankle = heel + m * ds
        assert track.evaluate(np.array([t]))[0, 0] == pytest.approx(support_ankle - params.d_xe, abs=1e-12)


def test_lateral_key_points_of_3_18(walk):
    params, steps, track, _, width = walk
    k1, k2, _, _ = params.key_times
    period, half = params.period, width / 2
    expected = {
        0.0: -half + params.d_ys,
        k1: half - params.d_ym,
        k2: half - params.d_ye,
        0.5: half - params.d_ys,
        0.5 + k1: -half + params.d_ym,
        0.5 + k2: -half + params.d_ye,
    }
    first = steps[0].heel_off
    checked = 0
    for cycle in range(STEPS):
        for fraction, y in expected.items():
            t = first + (cycle + fraction) * period
            if track.phases.join <= t <= track.phases.leave:
                assert track.evaluate(np.array([t]))[0, 1] == pytest.approx(y, abs=1e-12), (cycle, fraction)
                checked += 1
    assert checked >= 6 * 2  # at least two whole cycles of key points


def test_the_height_is_constant_and_the_walk_starts_and_ends_at_rest(walk):
    params, _, track, heel, _ = walk
    t = np.linspace(-0.5, track.phases.end + 1.0, 2001)
    pos = track.evaluate(t)
    assert np.all(pos[:, 2] == params.hip_height)
    assert pos[0, :2] == pytest.approx([heel, 0.0])  # before the start: over the ankles, centred
    assert pos[-1, 1] == 0.0
    for nu in (1, 2) if params.smoothness == "C2" else (1,):  # C1 leaves the acceleration free at rest
        d = track.evaluate(np.array([-0.1, 0.0, track.phases.end, track.phases.end + 0.5]), nu)
        assert np.abs(d[:, :2]).max() == pytest.approx(0.0, abs=1e-9)


def test_the_hip_comes_to_rest_between_the_ankles_and_the_soles_centre(walk):
    _, steps, track, _, _ = walk
    final_ankle = max(s.end[0] for s in steps)
    assert final_ankle <= track.rest_x <= final_ankle + 0.05
    assert track.evaluate(np.array([track.phases.end + 2.0]))[0, 0] == track.rest_x


@pytest.mark.parametrize("edge", ["join", "leave"])
def test_position_and_velocity_are_continuous_where_the_transitions_meet_the_periodic_track(walk, edge):
    params, _, track, _, _ = walk
    t0 = getattr(track.phases, edge)
    eps = 1e-9
    orders = (0, 1, 2) if params.smoothness == "C2" else (0, 1)
    for nu in orders:
        before, after = track.evaluate(np.array([t0 - eps, t0 + eps]), nu)[:, :2]
        assert after == pytest.approx(before, abs=1e-6), (edge, nu)


def test_the_start_transition_passes_the_first_swings_lateral_key_points(walk):
    """While the first foot swings the hip is over the support foot: the periodic y at toe-off and apex."""
    params, steps, track, _, width = walk
    k1, k2, _, _ = params.key_times
    first = steps[0].heel_off
    # the periodic key points of 3.18 at toe-off and apex of the first swing (right foot, left support)
    for k, y in ((k1, width / 2 - params.d_ym), (k2, width / 2 - params.d_ye)):
        t = np.array([first + k * params.period])
        assert t[0] < track.phases.join
        assert track.evaluate(t)[0, 1] == pytest.approx(y, abs=1e-12)
