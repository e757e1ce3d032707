"""One swing (plan/swing.py): the pitch keys of 3.5–3.6, toe and heel pivots (3.7–3.10), the apex (3.11)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitforge.plan.swing import FLAT, HEEL, SWING, TOE, SwingProfile, SwingTiming
from gaitforge.robot import load_robot

PERIOD, TRAVEL, LIFT = 1.2, 0.2, 0.03
Q_B, Q_F = math.pi / 20, math.pi / 24  # toe-off and heel-strike pitch, different to tell them apart


@pytest.fixture(scope="module")
def foot():
    return load_robot("nao-thesis").leg_geometry().foot


@pytest.fixture(scope="module", params=[True, False], ids=["C2", "C1"])
def swing(request, foot):
    timing = SwingTiming.from_fractions(PERIOD, (0.1, 0.3, 0.5, 0.6))
    return SwingProfile(foot, timing, TRAVEL, LIFT, Q_B, Q_F, c2=request.param)


def test_timing_from_fractions_of_the_period():
    timing = SwingTiming.from_fractions(PERIOD, (0.1, 0.3, 0.5, 0.6))
    assert (timing.toe_off, timing.apex, timing.heel_strike, timing.flat) == pytest.approx((0.12, 0.36, 0.6, 0.72))


def test_the_pitch_passes_its_key_values(swing):
    tm = swing.timing
    tau = np.array([0.0, tm.toe_off, tm.apex, tm.heel_strike, tm.flat])
    _, _, q = swing.evaluate(tau)
    # flat before heel-off and at foot flat; +q_b (toe down) at toe-off, 0 at the apex, −q_f at heel strike
    assert q == pytest.approx([0.0, Q_B, 0.0, -Q_F, 0.0], abs=1e-12)
    _, _, dq = swing.evaluate(np.array([1e-9, tm.flat - 1e-9]), 1)
    assert dq == pytest.approx([0.0, 0.0], abs=1e-6)  # the foot leaves and reaches rest smoothly


def test_the_ankle_is_at_rest_before_and_after_and_at_the_apex_half_way_up(swing, foot):
    tm = swing.timing
    x, z, _ = swing.evaluate(np.array([-0.1, 0.0, tm.apex, tm.flat, tm.flat + 0.1]))
    assert x == pytest.approx([0.0, 0.0, TRAVEL / 2, TRAVEL, TRAVEL], abs=1e-12)
    assert z == pytest.approx([foot.ankle_height, foot.ankle_height, foot.ankle_height + LIFT,
                               foot.ankle_height, foot.ankle_height], abs=1e-12)


def test_the_toe_stays_put_while_the_foot_rolls_over_it(swing, foot):
    tau = np.linspace(0.0, swing.timing.toe_off, 50, endpoint=False)[1:]
    x, z, q = swing.evaluate(tau)
    assert np.all(q > 0)  # toe down
    # the toe point (L_af, −L_an) of the foot, rotated by q about +y, from the ankle
    toe_x = x + foot.toe * np.cos(q) - foot.ankle_height * np.sin(q)
    toe_z = z - foot.toe * np.sin(q) - foot.ankle_height * np.cos(q)
    assert toe_x == pytest.approx(np.full_like(tau, foot.toe), abs=1e-12)
    assert toe_z == pytest.approx(np.zeros_like(tau), abs=1e-12)


def test_the_heel_stays_put_while_the_foot_lands_on_it(swing, foot):
    tau = np.linspace(swing.timing.heel_strike, swing.timing.flat, 50, endpoint=False)[1:]
    x, z, q = swing.evaluate(tau)
    assert np.all(q < 0)  # toe up
    heel_x = x - foot.heel * np.cos(q) - foot.ankle_height * np.sin(q)
    heel_z = z + foot.heel * np.sin(q) - foot.ankle_height * np.cos(q)
    assert heel_x == pytest.approx(np.full_like(tau, TRAVEL - foot.heel), abs=1e-12)
    assert heel_z == pytest.approx(np.zeros_like(tau), abs=1e-12)


def test_the_derivatives_are_those_of_the_positions(swing):
    tau = np.linspace(0.005, swing.timing.flat - 0.005, 97)
    h = 1e-6
    for nu in (1, 2):
        low = np.array(swing.evaluate(tau - h, nu - 1))
        high = np.array(swing.evaluate(tau + h, nu - 1))
        assert np.array(swing.evaluate(tau, nu)) == pytest.approx((high - low) / (2 * h), abs=2e-4 * 10 ** nu)


def test_the_phases_join_continuously(swing):
    """Position and velocity are continuous at toe-off and heel strike; in C² mode the acceleration too."""
    eps = 1e-10
    orders = (0, 1, 2) if swing.c2 else (0, 1)
    for t0 in (swing.timing.toe_off, swing.timing.heel_strike):
        for nu in orders:
            before = np.array(swing.evaluate(np.array([t0 - eps]), nu)).ravel()
            after = np.array(swing.evaluate(np.array([t0 + eps]), nu)).ravel()
            assert after == pytest.approx(before, abs=1e-6), (t0, nu)


def test_contact_codes_follow_the_key_times(swing):
    tm = swing.timing
    tau = np.array([-0.1, 0.0, tm.toe_off / 2, tm.toe_off, tm.apex, tm.heel_strike, (tm.heel_strike + tm.flat) / 2,
                    tm.flat, tm.flat + 0.1])
    assert list(swing.contact(tau)) == [FLAT, FLAT, TOE, SWING, SWING, HEEL, HEEL, FLAT, FLAT]
