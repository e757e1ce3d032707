"""The ground truth of rcssserver3d's training-mode See, as gaitforge.rcss.perception reads it."""

from __future__ import annotations

import math

import pytest

from gaitforge.rcss.perception import parse_perception

# A See of the shape rcssserver3d 0.7.3 sends with setSenseMyPos/MyOrien/BallPos true (values from a real run).
SEE = (
    "(time (now 12.34))(See (G1L (pol 10.1 -4.2 -1.5)) (B (pol 5.02 0.5 -5.1))"
    " (L (pol 3 10 -5) (pol 4 -20 -6)) (mypos -5.00 2.00 0.55) (myorien 90.00) (ballpos 0.00 0.00 0.04))"
)


def test_mypos_myorien_and_ballpos_become_fields() -> None:
    see = parse_perception(SEE).see
    assert see is not None
    assert see.my_pos == (-5.0, 2.0, 0.55)
    assert see.my_orien_rad == pytest.approx(math.pi / 2)
    assert see.ball_pos == (0.0, 0.0, 0.04)
    assert set(see.landmarks) == {"G1L", "B"} and len(see.lines) == 1  # the rest is read as before


def test_without_ground_truth_the_fields_are_none() -> None:
    see = parse_perception("(See (B (pol 5 0 -5)))").see
    assert see is not None and see.my_pos is None and see.my_orien_rad is None and see.ball_pos is None


@pytest.mark.parametrize(
    ("part", "reason"),
    [
        ("(mypos 1 2)", "See object mypos: expected (mypos x y z)"),
        ("(mypos 1 2 nan)", "See object mypos: not a finite number: 'nan'"),
        ("(myorien 1 2)", "See object myorien: expected (myorien θ), got 2 values"),
        ("(myorien north)", "See object myorien: not a number: 'north'"),
    ],
)
def test_malformed_ground_truth_is_skipped_alone(part: str, reason: str) -> None:
    p = parse_perception(f"(See (B (pol 5 0 -5)) {part})")
    assert p.malformed == (reason,)
    assert p.see is not None and "B" in p.see.landmarks and p.see.my_pos is None and p.see.my_orien_rad is None
