"""The typed reader of a gait file's ``extra`` (engine/extra_keys.py): numbers, ranges, switches, choices, the
dataclass built from a table of specs, a directly built one checked the same way, and unknown keys; every error
names the stage, the key and the value."""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest

from gaitforge.engine import hip_strategy, recovery, step_adjust
from gaitforge.engine.extra_keys import (
    Choice,
    Number,
    check_settings,
    is_number,
    number,
    read_settings,
    reject_unknown,
)
from gaitforge.errors import GaitforgeError, UnknownChoiceError

SPECS = (
    Choice("toy_on", "on"),
    Choice("toy_mode", "mode", (0, 1, 2), int),
    Number("toy_gain", "gain", 0.0),
    Number("toy_time", "time", 0.0, closed=False, high=2.0),
    Number("toy_within", "within", 0.0, closed=False, infinite=True),
    Number("toy_size_x", "size", 0.0, closed=False, index=0),
    Number("toy_size_y", "size", 0.0, closed=False, index=1),
    Number("toy_back", "back", 0.0),
)


@dataclasses.dataclass(frozen=True)
class Toy:
    on: bool = False
    mode: int = 1
    gain: float = 0.5
    time: float = 1.0
    within: float = math.inf
    size: tuple[float, float] = (0.04, 0.025)
    back: float | None = None

    def __post_init__(self) -> None:
        check_settings(self, SPECS, "toy")


def _read(extra: dict) -> Toy:
    return read_settings(Toy, extra, SPECS, "toy")


@pytest.mark.parametrize("value", [0, 1, -2.5, 1e300, math.inf, np.float64(0.3), np.int64(3)])
def test_real_numbers_are_numbers(value):
    assert is_number(value)


@pytest.mark.parametrize("value", [True, False, None, "1", [1.0], {}])
def test_bools_strings_and_containers_are_not(value):
    assert not is_number(value)


def test_a_number_is_read_as_a_float_and_absent_or_none_is_the_default():
    assert number({"k": 2}, "k", None, "toy") == 2.0 and type(number({"k": 2}, "k", None, "toy")) is float
    assert number({}, "k", 7.0, "toy") == 7.0
    assert number({"k": None}, "k", 7.0, "toy") == 7.0


@pytest.mark.parametrize("value", ["2", True, [2.0]])
def test_a_number_of_the_wrong_type_is_named_with_its_value(value):
    with pytest.raises(GaitforgeError, match=re.escape(f"toy: k must be a number, got {value!r}")):
        number({"k": value}, "k", 0.0, "toy")


def test_the_settings_read_every_key_and_keep_the_defaults_of_the_others():
    assert _read({}) == Toy()
    toy = _read({"toy_on": 1, "toy_mode": 2.0, "toy_gain": 0, "toy_time": 2, "toy_size_y": 0.03, "toy_back": 1})
    assert toy == Toy(on=True, mode=2, gain=0.0, time=2.0, size=(0.04, 0.03), back=1.0)
    assert type(toy.on) is bool and type(toy.mode) is int and type(toy.gain) is float
    assert _read({"toy_size_x": 0.05, "toy_size_y": 0.06}).size == (0.05, 0.06)  # both entries of the tuple
    assert _read({"toy_gain": None, "toy_on": None}) == Toy()  # None: absent
    assert _read({"other_key": 3.0}) == Toy()  # keys of other stages are theirs


@pytest.mark.parametrize(("key", "value", "message"), [
    ("toy_gain", -0.1, "toy: toy_gain must be a finite number >= 0, got -0.1"),
    ("toy_gain", math.nan, "toy: toy_gain must be a finite number >= 0, got nan"),
    ("toy_gain", math.inf, "toy: toy_gain must be a finite number >= 0, got inf"),
    ("toy_time", 0, "toy: toy_time must be a finite number > 0 and <= 2, got 0.0"),
    ("toy_time", 2.5, "toy: toy_time must be a finite number > 0 and <= 2, got 2.5"),
    ("toy_within", 0.0, "toy: toy_within must be a finite number > 0 (or inf), got 0.0"),
    ("toy_within", -math.inf, "toy: toy_within must be a finite number > 0 (or inf), got -inf"),
    ("toy_size_y", 0.0, "toy: toy_size_y must be a finite number > 0, got 0.0"),
    ("toy_gain", "0.5", "toy: toy_gain must be a number, got '0.5'"),
    ("toy_gain", True, "toy: toy_gain must be a number, got True"),
    ("toy_on", 2, "toy: toy_on must be one of 0, 1, got 2"),
    ("toy_on", 0.5, "toy: toy_on must be one of 0, 1, got 0.5"),
    ("toy_on", True, "toy: toy_on must be one of 0, 1, got True"),
    ("toy_on", "1", "toy: toy_on must be one of 0, 1, got '1'"),
    ("toy_mode", 3, "toy: toy_mode must be one of 0, 1, 2, got 3"),
])  # fmt: skip
def test_a_bad_value_is_an_error_naming_the_key_and_the_value(key, value, message):
    with pytest.raises(GaitforgeError, match=f"^{re.escape(message)}$"):
        _read({key: value})


def test_the_bounds_themselves_are_in_or_out_as_declared():
    assert _read({"toy_gain": 0.0}).gain == 0.0  # closed at 0
    assert _read({"toy_time": 2.0}).time == 2.0  # at most 2
    assert _read({"toy_within": math.inf}).within == math.inf  # inf allowed where declared
    assert _read({"toy_within": 1e-9}).within == 1e-9


def test_a_directly_built_settings_is_held_to_the_same_ranges():
    with pytest.raises(GaitforgeError, match=re.escape("toy_time must be a finite number > 0 and <= 2, got 3")):
        Toy(time=3)
    with pytest.raises(GaitforgeError, match=re.escape("toy_size_x must be a finite number > 0, got -1.0")):
        Toy(size=(-1.0, 0.02))
    assert Toy(back=None).back is None  # an optional field unset


def test_an_unknown_key_under_the_prefix_is_named_and_the_known_ones_listed():
    known = ("toy_on", "toy_gain")
    reject_unknown({"toy_on": 1, "toy_gain": 0.2, "tour": 1, "other": 2}, "toy_", known, "toy")
    with pytest.raises(UnknownChoiceError, match=re.escape("toy: unknown toy_* key 'toy_gian' (choose from toy_gain, "
                                                           "toy_on)")):  # fmt: skip
        reject_unknown({"toy_on": 1, "toy_gian": 0.2}, "toy_", known, "toy")


@pytest.mark.parametrize("module", [step_adjust, recovery, hip_strategy])
def test_each_stage_table_names_its_fields_once_and_its_defaults_pass(module):
    settings = {step_adjust: step_adjust.StepAdjustSettings, recovery: recovery.RecoverySettings,
                hip_strategy: hip_strategy.HipSettings}[module]  # fmt: skip
    fields = {f.name for f in dataclasses.fields(settings)}
    keys = [spec.key for spec in module.KEYS]
    assert len(keys) == len(set(keys))
    assert all(spec.field in fields for spec in module.KEYS)
    targets = [(spec.field, getattr(spec, "index", None)) for spec in module.KEYS]
    assert len(targets) == len(set(targets))  # no two keys set the same field
    assert settings.from_extra({}) == settings()  # the defaults are the dataclass's, and in range
