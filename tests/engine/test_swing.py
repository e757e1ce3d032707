"""The swing foot: a swing ends where its footstep does, turned as it says; a foot at rest stays put."""

from __future__ import annotations

import math

import numpy as np
import pytest

import gaitforge as gf
from gaitforge.engine.footsteps import Footstep, Pose2
from gaitforge.engine.swing import FastSwingProfile, FootSwing, FootTrack, angle_diff
from gaitforge.plan.swing import FLAT, SwingTiming


def _swing(end: Pose2, bulge: float = 0.0) -> tuple[FootSwing, SwingTiming]:
    foot = gf.load_robot("nao").leg_geometry().foot
    timing = SwingTiming.from_fractions(1.0, (0.1, 0.3, 0.5, 0.6))
    start, support = Pose2(-0.05, 0.1, 0.0), Pose2(0.0, 0.0, 0.0)
    travel = support.relative(end).x - support.relative(start).x
    profile = FastSwingProfile(foot, timing, travel, 0.02, 0.0, 0.0)
    return FootSwing(Footstep("L", start, end, support, (0.05, 0.0, end.yaw)), 1.0, profile, bulge), timing


def test_a_swing_lands_on_its_footstep_turned_by_its_turn():
    end = Pose2(0.05, 0.12, 0.2)
    swing, timing = _swing(end)
    ankle, yaw, _, contact = swing.evaluate(np.array([1.0, 1.0 + timing.apex, swing.t_flat + 0.01]))
    assert ankle[-1, :2] == pytest.approx([end.x, end.y], abs=1e-9) and yaw[-1] == pytest.approx(0.2)
    assert ankle[1, 2] > ankle[0, 2] + 0.015  # lifted in the air
    assert contact[-1] == FLAT


def test_a_bulge_moves_the_foot_out_in_mid_air_only():
    plain, timing = _swing(Pose2(0.05, 0.1, 0.0))
    bulged, _ = _swing(Pose2(0.05, 0.1, 0.0), bulge=0.02)
    t = np.array([1.0, 1.0 + (timing.toe_off + timing.heel_strike) / 2, plain.t_flat + 0.01])
    dy = bulged.evaluate(t)[0][:, 1] - plain.evaluate(t)[0][:, 1]
    assert dy == pytest.approx([0.0, 0.02, 0.0], abs=1e-12)


def test_a_foot_at_rest_stays_where_it_is():
    track = FootTrack(Pose2(0.1, -0.05, 0.3), 0.045)
    ankle, yaw, pitch, contact = track.evaluate(np.array([0.0, 1.0]))
    assert ankle.tolist() == [[0.1, -0.05, 0.045]] * 2 and yaw.tolist() == [0.3, 0.3]
    assert pitch.tolist() == [0.0, 0.0] and contact.tolist() == [FLAT, FLAT]


def test_angle_difference_wraps():
    assert angle_diff(math.pi - 0.1, -math.pi + 0.1) == pytest.approx(-0.2)
    assert angle_diff(0.3, 0.1) == pytest.approx(0.2)


def test_sorted_and_shuffled_times_give_the_same_swing_to_the_bit():
    """The run-by-phase evaluation of sorted times (slices) and the masks of any order agree exactly, and a
    table past τ4 repeats its first flat row: the same values as evaluated one by one."""
    swing, timing = _swing(Pose2(0.05, 0.13, 0.25), bulge=0.01)
    t = 1.0 + np.r_[np.linspace(-0.05, 0.8, 86), timing.toe_off, timing.heel_strike, timing.flat]
    t.sort()
    order = np.random.default_rng(1).permutation(t.size)
    sorted_out, shuffled = swing.evaluate(t), swing.evaluate(t[order])
    for a, b in zip(sorted_out, shuffled):
        np.testing.assert_array_equal(a[order], b)
    one_by_one = [swing.evaluate(t[k : k + 1]) for k in range(t.size)]
    for part, whole in enumerate(sorted_out):
        np.testing.assert_array_equal(np.concatenate([o[part] for o in one_by_one]), whole)
    ankle, yaw = swing.plan_view(t)
    np.testing.assert_array_equal(ankle, sorted_out[0])
    np.testing.assert_array_equal(yaw, sorted_out[1])
    profile = swing.profile
    x, z, q = profile.evaluate(t - 1.0)
    for a, b in zip((x, z, q), profile._evaluate_masked(t - 1.0)):
        np.testing.assert_array_equal(a, b)


def test_a_few_rows_in_plain_floats_are_numpy_s_rows_to_the_bit(monkeypatch):
    """A swing with at most FEW_ROWS rows to compute (a landing in a step's table, a clearance check's samples)
    is evaluated in plain floats: the same bits as the NumPy path, in every phase and past τ4, codes included."""
    from gaitforge.engine import swing as swing_module  # noqa: PLC0415

    foot = gf.load_robot("nao").leg_geometry().foot
    timing = SwingTiming.from_fractions(1.0, (0.1, 0.3, 0.5, 0.6))
    support = Pose2(3.71, -2.13, 0.4)  # metres from the origin, turned: every operation's rounding shows
    start, end = support.compose(Pose2(-0.05, 0.1, -0.1)), support.compose(Pose2(0.05, 0.13, 0.25))
    profile = FastSwingProfile(foot, timing, 0.1, 0.02, 0.1, 0.08)
    swing = FootSwing(Footstep("L", start, end, support, (0.05, 0.015, 0.17)), 1.0, profile)
    grid = 1.0 + np.r_[np.linspace(-0.05, 0.8, 86), timing.toe_off, timing.heel_strike, timing.flat]
    grid.sort()
    windows = [grid[k : k + size] for size in (1, 2, 5, 13, 16) for k in range(0, grid.size - size, 3)]
    windows.append(1.0 + timing.heel_strike - 0.004 + 0.01 * np.arange(40))  # past τ4: rows repeated up to n
    few = [swing.evaluate(t) for t in windows]
    monkeypatch.setattr(swing_module, "FEW_ROWS", 0)
    for t, got in zip(windows, few):
        want = swing.evaluate(t)
        for a, b in zip(got, want):
            assert a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes(), t
    assert {c for _, _, _, codes in few for c in codes} == {"F", "T", "S", "H"}  # every phase was there
