"""Default foot pitches fitted to the joint ranges: only where a description asks, as the reader did."""

from __future__ import annotations

import dataclasses
import importlib.util
import math

import pytest

from gaitforge.kinematics import JointLimitError, joint_trajectory
from gaitforge.kinematics.foot_pitch import PITCH_STEP, fit_foot_pitch, fitted_foot_pitch
from gaitforge.plan import default_params, plan_walk
from gaitforge.robot import load_robot

needs_rcsssmj = pytest.mark.skipif(
    not importlib.util.find_spec("rcsssmj"), reason="rcsssmj (Booster K1) is not installed"
)


def test_a_robot_that_states_its_gait_is_left_alone():
    nao = load_robot("nao-simspark")  # π/20 would be fitted down to 0.037 here: the preset states no fit
    assert not nao.fit_foot_pitch and fit_foot_pitch(nao) is nao


def test_where_pi_over_20_fits_the_fit_changes_nothing_but_marks_it_done():
    nao = load_robot("nao")
    asking = dataclasses.replace(nao, fit_foot_pitch=True)
    fitted = fit_foot_pitch(asking)
    assert fitted_foot_pitch(asking) == {} and dict(fitted.gait_defaults) == dict(nao.gait_defaults)
    assert not fitted.fit_foot_pitch and fit_foot_pitch(asking) is fitted  # one object per robot


def test_the_fit_shrinks_the_pitch_in_steps_until_the_default_walk_keeps_within_range():
    nao = load_robot("nao-simspark")
    pitches = fitted_foot_pitch(nao)
    pitch = pitches["heel_strike_pitch"]
    assert pitches == {"heel_strike_pitch": pitch, "toe_off_pitch": pitch}
    assert pitch == pytest.approx(math.pi / 20 - 6 * PITCH_STEP, abs=1e-6)
    joint_trajectory(plan_walk(nao, default_params(nao, heel_strike_pitch=pitch, toe_off_pitch=pitch)))
    wider = round(pitch + PITCH_STEP, 6)
    with pytest.raises(JointLimitError):
        joint_trajectory(plan_walk(nao, default_params(nao, heel_strike_pitch=wider, toe_off_pitch=wider)))


@needs_rcsssmj
def test_booster_k1_walks_by_default_with_a_smaller_foot_pitch():
    k1 = load_robot("K1")
    assert k1.fit_foot_pitch
    fitted = fit_foot_pitch(k1)
    assert fitted.gait_defaults["heel_strike_pitch"] == fitted.gait_defaults["toe_off_pitch"] == 0.13708
    assert fitted.gait_defaults["d_ym"] == k1.gait_defaults["d_ym"]  # the reader's own default kept
    assert "gaitforge.kinematics.foot_pitch" in fitted.sources["gait_defaults.foot_pitch"]
    joint_trajectory(plan_walk(fitted, default_params(fitted, steps=6)))


def test_the_notebook_api_loads_k1_ready_to_walk_as_the_commands_do():
    import gaitforge as gf  # noqa: PLC0415 - the top-level API under test
    from gaitforge.plan import default_params  # noqa: PLC0415

    assert default_params(gf.load_robot("K1")).toe_off_pitch == pytest.approx(0.13708)
    assert gf.load_robot("nao").name == "nao"
