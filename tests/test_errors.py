"""User-facing errors: one family, ValueError underneath, the CLI's one line and exit status 2."""

from __future__ import annotations

import pytest

from gaitforge.cli import main
from gaitforge.errors import GaitforgeError, GaitParamsError, RobotDescriptionError, UnknownChoiceError, check_choice


def test_every_user_error_is_a_gaitforge_error_and_a_value_error():
    for kind in (RobotDescriptionError, GaitParamsError):
        assert issubclass(kind, GaitforgeError)
    assert issubclass(GaitforgeError, ValueError)
    with pytest.raises(ValueError, match="period"):
        raise GaitParamsError("period must be positive, got -1")


def test_the_cli_prints_one_line_naming_the_command_and_exits_2(tmp_path, capsys):
    assert main(["plan", "--period", "-1", "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("gaitforge plan: error: ") and "-1" in err


def test_an_unknown_choice_lists_the_valid_ones_and_keeps_them():
    with pytest.raises(UnknownChoiceError, match=r"^robot.json: unknown server 'x' \(choose from a, b\)$") as info:
        check_choice("server", "x", ("a", "b"), "robot.json")
    assert info.value.choices == ("a", "b") and info.value.value == "x" and isinstance(info.value, ValueError)
    assert check_choice("server", "a", ("a", "b")) == "a"
