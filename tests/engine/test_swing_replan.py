"""engine.swing_replan: the swing's shift re-planned in flight (C², held after the heel strike, or at rest
until a later start), the quick step's time warp and the hip's segment re-planned to end with it, the foot's
levelling dead band, the crouch (the stepper using them: test_step_adjust.py; the engine: test_capture_stepping.py)."""

from __future__ import annotations

import numpy as np
import pytest

from gaitforge.engine import WalkCommand, WalkEngine
from gaitforge.engine.swing_replan import Crouch, SwingShift, SwingWarp, level_correction, quick_segment
from gaitforge.errors import GaitforgeError
from gaitforge.plan import default_params
from gaitforge.robot import load_robot

ROBOT = load_robot("nao")
PARAMS = default_params(ROBOT)
GO = WalkCommand(2 * PARAMS.step_length / PARAMS.period, 0.0, 0.0)


def test_swing_shift_is_c2_at_a_replan_and_holds_its_target():
    first = SwingShift(1.0, 1.4, (np.zeros(2), np.zeros(2), np.zeros(2)), np.array([0.05, -0.02]))
    assert first(np.array([1.0]))[0] == pytest.approx([0.0, 0.0])
    assert first(np.array([1.4, 2.0])) == pytest.approx(np.array([[0.05, -0.02], [0.05, -0.02]]))
    p, v, a = first.state(1.4)
    assert v == pytest.approx([0, 0], abs=1e-12) and a == pytest.approx([0, 0], abs=1e-9)
    # re-planned in the middle toward a new target: position, rate and acceleration continue
    start = first.state(1.2)
    second = SwingShift(1.2, 1.4, start, np.array([0.08, 0.0]))
    for old, new in zip(start, second.state(1.2)):
        assert new == pytest.approx(old, abs=1e-12)
    assert second(np.array([1.4]))[0] == pytest.approx([0.08, 0.0])
    with pytest.raises(GaitforgeError, match="t1 > t0"):
        SwingShift(1.0, 1.0, start, np.zeros(2))


def test_swing_warp_lands_earlier_and_is_smooth():
    warp = SwingWarp(1.0, 1.2, 0.15)
    t = np.linspace(0.9, 1.4, 501)
    phi = warp(t)
    assert phi[0] == pytest.approx(0.9) and warp(np.array([1.0]))[0] == pytest.approx(1.0)
    assert warp(np.array([1.2]))[0] == pytest.approx(1.35)  # the heel strike planned at 1.35 comes at 1.2
    assert warp(np.array([1.3]))[0] == pytest.approx(1.45)
    rate = np.gradient(phi, t)
    assert rate.min() > 0.99 and rate.max() < 1 + 1.875 * 0.15 / 0.2 + 0.01  # monotone, bounded speed-up
    assert rate[t < 1.0] == pytest.approx(1.0) and rate[t > 1.2 + 1e-3] == pytest.approx(1.0)
    with pytest.raises(GaitforgeError, match="warp"):
        SwingWarp(1.0, 0.9, 0.1)


def test_level_correction_has_a_continuous_dead_band():
    assert level_correction(0.04) == 0.0 and level_correction(-0.05) == 0.0
    assert level_correction(0.2) == pytest.approx(0.15) and level_correction(-0.2) == pytest.approx(-0.15)
    assert level_correction(0.0501) == pytest.approx(0.0001)


def test_crouch_lowers_and_raises_the_hip_smoothly():
    crouch = Crouch(0.03, 0.15, 0.6)
    assert crouch(np.array([0.0, 1.0])) == pytest.approx([0.0, 0.0])  # nothing before a push
    assert crouch.update(1.0, True) and not crouch.update(1.05, True)  # a re-plan only when the push comes or goes
    assert crouch(np.array([1.0, 1.15, 2.0])) == pytest.approx([0.0, 0.03, 0.03])
    t = np.linspace(1.0, 1.8, 801)
    before = crouch(t)
    assert crouch.update(1.1, False)  # over before the hip was down: raised from where it is, at its rate
    drop = np.where(t < 1.1, before, crouch(t))  # each plan from its start on
    assert drop[-1] == pytest.approx(0.0, abs=1e-12) and drop.max() < 0.035  # a few mm on while it turns
    rate = np.diff(drop) / np.diff(t)
    assert np.abs(np.diff(rate)).max() < 0.01  # no jump in the rate at the re-plan (C²: SwingShift's quintic)
    with pytest.raises(GaitforgeError, match="crouch"):
        Crouch(-0.01, 0.1, 0.1)


def test_quick_segment_starts_where_the_hip_is_and_ends_as_planned():
    engine = WalkEngine(ROBOT, PARAMS, step_adjust=True)
    for _ in range(150):
        engine.step(0.01, GO)
    seg = engine.pattern.segment
    now = engine.time
    quick = quick_segment(seg, now, now + 0.1)
    for nu in range(3):
        a = np.array(seg.evaluate(np.array([now]), nu))[:2, 0]
        b = np.array(quick.evaluate(np.array([now]), nu))[:2, 0]
        assert b == pytest.approx(a, abs=1e-9)
        assert np.array(quick.evaluate(np.array([now + 0.1]), nu))[:2, 0] == pytest.approx(
            np.array(seg.evaluate(np.array([seg.t1]), nu))[:2, 0], abs=1e-9)  # fmt: skip
    assert quick.t1 == pytest.approx(now + 0.1)


def test_a_swing_shift_that_starts_later_is_zero_until_then():
    shift = SwingShift(1.0, 1.2, (np.zeros(2), np.zeros(2), np.zeros(2)), np.array([0.03, 0.0]), rest_before=True)
    t = np.array([0.9, 0.99, 1.0, 1.1, 1.3])
    assert shift(t)[:3] == pytest.approx(np.zeros((3, 2)))
    assert shift(t)[-1] == pytest.approx([0.03, 0.0])
    assert all(np.allclose(v, 0.0) for v in shift.state(0.95))
    plain = SwingShift(1.0, 1.2, (np.zeros(2), np.zeros(2), np.zeros(2)), np.array([0.03, 0.0]))
    assert abs(plain(np.array([0.9]))[0, 0]) > 1e-4  # without it the quintic runs on before t0
