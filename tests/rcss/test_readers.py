"""Reading values out of parsed perceptors: each reader's value, and its one-line reason when it cannot."""

from __future__ import annotations

import math

import pytest

from gaitforge.rcss.readers import DEG, Malformed, atom, fields_of, key_of, num, required, vec3
from gaitforge.rcss.sexpr import parse


def test_deg_is_bit_identical_to_math_radians() -> None:
    for degrees in (0.0, 1.0, -37.5, 90.0, 179.999, 351.77, 1e6):
        assert degrees * DEG == math.radians(degrees)


def test_numbers_are_finite_floats_from_atoms() -> None:
    assert num("-12.5") == -12.5 and num("3") == 3.0 and num("1e-3") == 0.001
    with pytest.raises(Malformed, match=r"not a number: 'ten'"):
        num("ten")
    with pytest.raises(Malformed, match=r"not a finite number: 'nan'"):
        num("nan")
    with pytest.raises(Malformed, match=r"not a finite number: 'inf'"):
        num("inf")
    with pytest.raises(Malformed, match="expected a number, got a list"):
        num(["1"])


def test_names_and_vectors() -> None:
    assert atom("torso") == "torso"
    with pytest.raises(Malformed, match="expected a name, got a list"):
        atom(["n", "torso"])
    assert vec3(["rt", "1", "2", "3"], 2.0) == (2.0, 4.0, 6.0)
    with pytest.raises(Malformed, match=r"expected \(rt x y z\)"):
        vec3(["rt", "1", "2"])
    with pytest.raises(Malformed, match=r"expected \(\? x y z\)"):
        vec3("loose")


def test_keyed_fields_the_last_one_wins() -> None:
    (node,) = parse("(FRP (n lf) (c 1 2 3) (f 4 5 6) loose (f 7 8 9) ())")
    fields = fields_of(node)
    assert set(fields) == {"n", "c", "f"} and fields["f"] == ["f", "7", "8", "9"]
    assert key_of(fields["c"]) == "c" and key_of("atom") == "?" and key_of([]) == "?" and key_of([["x"]]) == "?"
    assert required(fields, "n") == ["n", "lf"]
    assert required(fields, "c", 4) == ["c", "1", "2", "3"]
    with pytest.raises(Malformed, match=r"no \(q \.\.\.\)"):
        required(fields, "q")
    with pytest.raises(Malformed, match=r"\(c \.\.\.\) has 3 values, expected 1"):
        required(fields, "c")
