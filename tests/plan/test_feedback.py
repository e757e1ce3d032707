"""The feedback gains a gait carries: validated, typed in GaitParams, round-tripped by the gait file."""

from __future__ import annotations

import json
import math

import pytest

from gaitforge.engine.stabiliser import DEFAULT_GAINS
from gaitforge.errors import GaitforgeError
from gaitforge.plan import default_params, load_gait, save_gait
from gaitforge.plan.feedback import GAIN_NAMES, BalanceGains, split_legacy_extra
from gaitforge.plan.params import params_from_dict
from gaitforge.robot import load_robot


@pytest.fixture(scope="module")
def nao():
    return load_robot("nao")


def test_a_bad_gain_is_a_one_line_error_naming_it():
    with pytest.raises(GaitforgeError, match="ankle_pitch_kp must be a finite number >= 0, got -1"):
        BalanceGains(ankle_pitch_kp=-1.0)
    with pytest.raises(GaitforgeError, match="nan"):
        BalanceGains(hip_roll_kd=math.nan)
    with pytest.raises(GaitforgeError, match="got True"):
        BalanceGains(hip_roll_kd=True)
    with pytest.raises(GaitforgeError, match=r"unknown feedback gain 'fb_knee_kp' \(choose from ankle_pitch_kd"):
        BalanceGains.from_mapping({"fb_knee_kp": 1.0})


def test_flat_names_and_field_names_both_read():
    assert set(DEFAULT_GAINS.named()) == set(GAIN_NAMES)
    assert BalanceGains.from_mapping(DEFAULT_GAINS.named()) == DEFAULT_GAINS
    assert BalanceGains.from_mapping({"hip_roll_kp": 0.3}).hip_roll_kp == 0.3
    assert not BalanceGains().active and DEFAULT_GAINS.active


def test_a_gaits_own_gains_win_over_the_defaults(nao):
    partial = default_params(nao, feedback=BalanceGains(hip_roll_kp=0.7))
    closed = partial.with_default_feedback(DEFAULT_GAINS)
    assert closed.feedback.hip_roll_kp == 0.7 and closed.feedback.ankle_pitch_kp == DEFAULT_GAINS.ankle_pitch_kp
    assert not closed.open_loop().feedback.active
    assert not default_params(nao).feedback.active  # a default gait walks open loop


def test_the_gait_file_keeps_the_gains(tmp_path, nao):
    params = default_params(nao).with_default_feedback(DEFAULT_GAINS)
    path = save_gait(tmp_path / "gait.json", nao, params)
    data = json.loads(path.read_text())
    assert data["params"]["feedback"]["ankle_pitch_kp"] == DEFAULT_GAINS.ankle_pitch_kp
    assert not any(str(k).startswith("fb_") for k in data["params"]["extra"])
    _, raw = load_gait(path)
    assert params_from_dict(raw).feedback == DEFAULT_GAINS


def test_an_old_gait_file_with_gains_in_extra_still_reads():
    params = params_from_dict({"extra": {"fb_hip_roll_kp": 0.4, "limit_max_vy": 0.05}})
    assert params.feedback.hip_roll_kp == 0.4 and dict(params.extra) == {"limit_max_vy": 0.05}
    assert split_legacy_extra({"fb_a": 1.0, "b": 2.0}) == ({"fb_a": 1.0}, {"b": 2.0})
    with pytest.raises(GaitforgeError, match="params.extra: unknown feedback gain 'fb_knee_kp'"):
        params_from_dict({"extra": {"fb_knee_kp": 1.0}})
    with pytest.raises(GaitforgeError, match="params.feedback: expected gains by name"):
        params_from_dict({"feedback": [1, 2]})
