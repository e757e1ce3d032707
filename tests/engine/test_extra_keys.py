"""The typed reader of a gait file's ``extra`` (engine/extra_keys.py): numbers, ranges, switches, choices, the
dataclass built from a table of specs, a directly built one checked the same way, and unknown keys; every error
names the stage, the key and the value. The registry of every key (plan/params.py's ``EXTRA_KEYS``) against
the readers' own declarations, the shipped gait files, and a misspelt key rejected where the file loads."""

from __future__ import annotations

import dataclasses
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from gaitforge.cli import main
from gaitforge.engine import (
    arm_catch,
    arm_swing,
    cadence,
    capture_stepping,
    hip_strategy,
    modes,
    navigate,
    pattern,
    preview_pattern,
    recovery,
    step_adjust,
    stopping,
    trunk,
    walk,
)
from gaitforge.engine.command import WalkLimits
from gaitforge.engine.extra_keys import (
    Choice,
    Number,
    check_settings,
    is_number,
    number,
    read_settings,
    reject_unknown,
)
from gaitforge.errors import GaitforgeError, GaitParamsError, UnknownChoiceError
from gaitforge.plan.params import EXTRA_CHOICES, EXTRA_KEYS, known_extra_key, load_gait, params_from_dict
from gaitforge.rcss import servo

SRC = Path(__file__).resolve().parents[2] / "src" / "gaitforge"
GAITS = SRC / "gaits"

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


@pytest.mark.parametrize("module", [step_adjust, recovery, hip_strategy, arm_swing])
def test_each_stage_table_names_its_fields_once_and_its_defaults_pass(module):
    settings = {step_adjust: step_adjust.StepAdjustSettings, recovery: recovery.RecoverySettings,
                hip_strategy: hip_strategy.HipSettings, arm_swing: arm_swing.ArmSwingSettings}[module]  # fmt: skip
    fields = {f.name for f in dataclasses.fields(settings)}
    keys = [spec.key for spec in module.KEYS]
    assert len(keys) == len(set(keys))
    assert all(spec.field in fields for spec in module.KEYS)
    targets = [(spec.field, getattr(spec, "index", None)) for spec in module.KEYS]
    assert len(targets) == len(set(targets))  # no two keys set the same field
    assert settings.from_extra({}) == settings()  # the defaults are the dataclass's, and in range


def test_value_is_the_checked_key_or_the_default_where_it_is_absent():
    spec = Number("toy_cap", "cap", 0.0, high=1.0, what="a share")
    assert spec.value({"toy_cap": 1}, "toy") == 1.0 and spec.value({}, "toy", 0.25) == 0.25
    with pytest.raises(GaitforgeError, match=re.escape("toy: toy_cap must be a share, a finite number >= 0 and <= 1, "
                                                       "got 2.0")):  # fmt: skip
        spec.value({"toy_cap": 2.0}, "toy")
    switch = Choice("toy_on", "on")
    assert switch.value({"toy_on": 1.0}, "toy") is True and switch.value({}, "toy", False) is False


# -- the registry of every key (plan/params.py's EXTRA_KEYS) against the readers' own declarations -------------


def _keys(specs) -> set[str]:
    return {spec.key for spec in specs}


def _declared() -> dict[str, set[str]]:
    """Each reader's keys as it declares them itself."""
    return {
        "engine.walk": _keys(walk.KEYS) | set(EXTRA_CHOICES),  # the pattern by name: walk.pattern_choice
        "engine.cadence": _keys(cadence.KEYS),
        "engine.stopping": _keys(stopping.KEYS),
        "engine.pattern": _keys(pattern.KEYS),
        "engine.preview_pattern": _keys(preview_pattern.KEYS),
        "engine.navigate": _keys(navigate.KEYS),
        "engine.command": {f"limit_{f.name}" for f in dataclasses.fields(WalkLimits)},  # limits.py, with_overrides
        "engine.modes": {f"{mode}.{name}" for mode in modes.MODES for name in modes.MODE_PARAMETERS},
        "engine.step_adjust": _keys(step_adjust.KEYS),
        "engine.recovery": _keys(recovery.KEYS),
        "engine.hip_strategy": _keys(hip_strategy.KEYS),
        "engine.arm_swing": _keys(arm_swing.KEYS),
        "engine.arm_catch": _keys(arm_catch.KEYS),
        "engine.trunk": _keys(trunk.KEYS),
        "rcss.servo": _keys(servo.KEYS),
    }


def test_the_registry_is_every_reader_s_own_declaration_and_no_more():
    assert {module: set(keys) for module, keys in EXTRA_KEYS.items()} == _declared()
    every = [key for keys in EXTRA_KEYS.values() for key in keys]
    assert len(every) == len(set(every))  # no key read by two stages under one name
    assert set(capture_stepping.OTHER_STEP_KEYS) <= set(EXTRA_KEYS["engine.walk"])


def test_every_key_the_source_reads_from_a_gait_s_extra_is_registered():
    """A read ``params.extra.get("x")``, ``p.extra["x"]``, ``"x" in extra`` (or a docstring's ``extra["x"]``)
    of a key missing from the registry would be rejected by the loader: every one in the package is known."""
    patterns = (r'\.extra(?:\.get\(|\[)\s*"([\w.]+)"', r'``extra\["([\w.]+)"\]',
                r'"([\w.]+)"\s+(?:not\s+)?in\s+extra\b')
    found = {}
    for path in SRC.rglob("*.py"):
        for pattern_ in patterns:
            for match in re.finditer(pattern_, path.read_text()):
                found.setdefault(match.group(1), path.relative_to(SRC).as_posix())
    assert len(found) >= 10  # the scan sees the reads (slow_period, stop_ramp, lift_slow, the docstrings…)
    assert {key: where for key, where in found.items() if not known_extra_key(key)} == {}


@pytest.mark.parametrize("name", sorted(p.name for p in GAITS.glob("*.json")))
def test_every_shipped_gait_file_names_only_known_keys_and_loads(name):
    _, params = load_gait(GAITS / name)
    assert all(known_extra_key(key) for key in params.get("extra", {}))
    assert params_from_dict(params, name).extra.keys() == params.get("extra", {}).keys()


def test_a_misspelt_key_in_a_gait_file_is_an_error_naming_it_the_file_and_the_closest_keys(tmp_path):
    path = tmp_path / "typo.json"
    _, params = load_gait(GAITS / "K1-omni.json")
    path.write_text(json.dumps({"format": "gaitforge.gait", "version": 1, "robot": "K1",
                                "params": {**params, "extra": {**params["extra"], "heading_kpp": 2.0}}}))  # fmt: skip
    with pytest.raises(GaitParamsError) as caught:
        load_gait(path)
    message = str(caught.value)
    assert "\n" not in message and "'heading_kpp'" in message and str(path) in message
    assert "did you mean 'heading_kp'" in message


def test_the_cli_prints_a_misspelt_key_as_one_line_not_a_traceback(tmp_path, capsys):
    path = tmp_path / "typo.json"
    path.write_text(json.dumps({"format": "gaitforge.gait", "version": 1, "params": {"extra": {"slow_periodd": 1.5}}}))
    assert main(["plan", "--robot", "nao", "--params", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith("gaitforge plan: error: gait file ") and "'slow_periodd'" in err and "'slow_period'" in err
    assert not (tmp_path / "out").exists()
