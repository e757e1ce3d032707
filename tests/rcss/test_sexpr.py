"""The S-expression parser and writer: shapes, errors, limits and formatting."""

from __future__ import annotations

import re

import numpy as np
import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.rcss import sexpr
from gaitforge.rcss.errors import ProtocolError
from gaitforge.rcss.sexpr import MAX_DEPTH, dumps, is_atom, number, number_atoms, parse


def test_parses_nested_lists_of_string_atoms() -> None:
    assert parse("(time (now 12.30))(GYR (n torso) (rt 0.1 -0.00 3))") == [
        ["time", ["now", "12.30"]],
        ["GYR", ["n", "torso"], ["rt", "0.1", "-0.00", "3"]],
    ]


def test_any_whitespace_separates_and_parentheses_need_none() -> None:
    assert parse(" (a\tb\n(c)(d e))\r\n") == [["a", "b", ["c"], ["d", "e"]]]
    assert parse("(a(b)c)") == [["a", ["b"], "c"]]


def test_keeps_empty_lists_and_top_level_atoms() -> None:
    assert parse("() x (y)") == [[], "x", ["y"]]


def test_regex_tokenizer_agrees_with_the_split_tokenizer() -> None:
    # The parser tokenizes with str.split for speed; this is the regex it stands for.
    text = "(a\u00a0b (c\u2003d)\x1c e)(f)"
    tokens = re.findall(r"[()]|[^()\s]+", text)
    assert tokens == text.replace("(", " ( ").replace(")", " ) ").split()
    assert parse(text) == [["a", "b", ["c", "d"], "e"], ["f"]]


@pytest.mark.parametrize(
    ("text", "reason"),
    [
        ("", "empty message"),
        (" \n\t ", "empty message"),
        ("(a (b)", "unbalanced '('"),
        ("(a))", "unbalanced ')'"),
        (")(", "unbalanced ')' at offset 0"),
    ],
)
def test_malformed_text_raises_protocol_error(text: str, reason: str) -> None:
    with pytest.raises(ProtocolError, match=re.escape(reason)):
        parse(text)


@pytest.mark.parametrize("value", [b"(a)", None, 3, ["(a)"]])
def test_non_text_raises_protocol_error(value: object) -> None:
    with pytest.raises(ProtocolError, match="expected a str message"):
        parse(value)  # type: ignore[arg-type]


def test_protocol_error_is_a_gaitforge_error_with_a_one_line_message() -> None:
    with pytest.raises(GaitforgeError) as caught:
        parse("(a\n(b\n" + "x" * 500)
    message = str(caught.value)
    assert "\n" not in message and len(message) < 200


def test_nesting_limit_is_exact() -> None:
    assert parse("(" * MAX_DEPTH + ")" * MAX_DEPTH)
    with pytest.raises(ProtocolError, match=f"deeper than {MAX_DEPTH}.*offset {MAX_DEPTH}"):
        parse("(" * (MAX_DEPTH + 1) + ")" * (MAX_DEPTH + 1))


def test_very_deep_input_is_rejected_without_recursion() -> None:
    with pytest.raises(ProtocolError):
        parse("(" * 200_000)


def test_format_writes_commands_in_the_manuals_style() -> None:
    assert sexpr.format([["init", ["unum", "1"], ["teamname", "T"]], ["syn"]]) == "(init (unum 1)(teamname T))(syn)"
    assert dumps(["beam", "-3", "0", "90"]) == "(beam -3 0 90)"
    assert dumps("atom") == "atom"
    assert sexpr.format(["a", "b", ["c"], "d"]) == "a b (c)d"


@pytest.mark.parametrize("bad", ["", "a b", "a(", ")", "tab\there", 3, None, ["ok", ""]])
def test_format_rejects_what_parse_would_not_give_back(bad: object) -> None:
    with pytest.raises(ProtocolError):
        sexpr.format([["x", bad]])  # type: ignore[list-item]


def test_format_rejects_an_empty_message_a_bare_string_and_deep_trees() -> None:
    with pytest.raises(ProtocolError):
        sexpr.format([])
    with pytest.raises(ProtocolError):
        sexpr.format("(a)")  # type: ignore[arg-type]
    deep: list[object] = ["x"]
    for _ in range(MAX_DEPTH):
        deep = [deep]
    with pytest.raises(ProtocolError, match="deeper"):
        dumps(deep)  # type: ignore[arg-type]


def test_is_atom() -> None:
    assert is_atom("q_llj1") and is_atom("-0.00") and is_atom("é")
    assert not any(is_atom(v) for v in ["", " a", "a\u2003b", "(", "a)", 1, None])


@pytest.mark.parametrize(
    ("value", "text"),
    [(1.0, "1"), (-30.25, "-30.25"), (0.123456, "0.1235"), (-1e-7, "0"), (0, "0"), (12, "12"), (1e6, "1000000")],
)
def test_numbers_are_compact_and_deterministic(value: float, text: str) -> None:
    assert number(value) == text


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf"), "1", True, None, 10**400])
def test_number_rejects_non_finite_and_non_numbers(bad: object) -> None:
    with pytest.raises(ProtocolError):
        number(bad)  # type: ignore[arg-type]


def test_number_atoms_are_number_s_atoms_and_refuse_what_it_refuses():
    rng = np.random.default_rng(2)
    values = np.concatenate([rng.normal(scale=60.0, size=500), [0.0, -0.0, 1e-7, -1e-7, -0.00004, -0.00005, 1e6]])
    assert number_atoms(values) == [number(v) for v in values]
    assert number_atoms([1, 2.5]) == ["1", "2.5"] and number_atoms([]) == []
    for bad in (float("nan"), float("-inf")):
        with pytest.raises(ProtocolError, match="not a finite number"):
            number_atoms(np.array([1.0, bad]))
