"""Which options were given: the None-default convention and the fallbacks' order."""

from __future__ import annotations

import argparse

import pytest

from gaitforge.jobs.explicit import MISSING, given, given_any, resolve


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser()
    parser.add_argument("--budget", type=int, default=None)
    parser.add_argument("--seed", type=int, default=None)
    parser.add_argument("--horizon", type=float, default=None)
    return parser


def test_an_option_left_out_is_not_given_and_one_set_to_zero_is():
    args = _parser().parse_args(["--seed", "0"])
    assert given(args, "seed")  # 0 is falsy, but it was given
    assert not given(args, "budget")
    assert not given(args, "no_such_option")
    assert given_any(args, ["horizon", "seed", "budget"]) == ["seed"]


@pytest.mark.parametrize("argv, saved, settings, expected", [
    (["--budget", "7"], {"budget": 3}, {"budget": 5}, 7),  # the command line wins
    ([], {"budget": 3}, {"budget": 5}, 3),                 # then the first fallback
    ([], {}, {"budget": 5}, 5),                            # then the next
    ([], None, None, 100),                                  # then the default
    ([], {"budget": None}, {"budget": 5}, None),           # a saved None is a value
])
def test_resolve_takes_the_command_line_then_the_fallbacks_in_order(argv, saved, settings, expected):
    args = _parser().parse_args(argv)
    assert resolve(args, "budget", saved, settings, default=100) == expected


def test_resolve_without_any_value_is_missing():
    args = _parser().parse_args([])
    assert resolve(args, "horizon", {"seed": 1}) is MISSING
    assert repr(MISSING) == "MISSING"
