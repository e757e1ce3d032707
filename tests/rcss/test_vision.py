"""The ``See`` perceptor (:mod:`gaitforge.rcss.vision`): landmarks, lines, robots, and training-mode ground truth."""

from __future__ import annotations

import math

import pytest

from gaitforge.rcss.perception import parse_perception
from gaitforge.rcss.vision import PolarPoint, read_see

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


def test_landmarks_lines_and_players_in_radians() -> None:
    node = ["See", ["F1L", ["pol", "10", "90", "-45"]], ["L", ["pol", "3", "0", "0"], ["pol", "4", "180", "0"]],
            ["P", ["team", "T"], ["id", "3"], ["head", ["pol", "2", "-90", "0"]],
             ["rfoot", ["pol", "2.5", "0", "-10"]]]]
    skipped: list[tuple[str, object]] = []
    see = read_see(node, lambda what, reason: skipped.append((what, reason)))
    assert skipped == [] and see.raw is node
    assert see.landmarks == {"F1L": PolarPoint(10.0, math.pi / 2, -math.pi / 4)}
    assert see.lines == ((PolarPoint(3.0, 0.0, 0.0), PolarPoint(4.0, math.pi, 0.0)),)
    (player,) = see.players
    assert player.team == "T" and player.player_id == 3
    assert player.parts["head"].azimuth_rad == pytest.approx(-math.pi / 2) and set(player.parts) == {"head", "rfoot"}


def test_a_bad_object_is_skipped_alone_with_its_reason() -> None:
    node = ["See", ["L", ["pol", "3", "0", "0"]], ["P", ["id", "2.5"]], "loose", ["B", ["pol", "1", "2"]],
            ["G1R", ["pol", "7", "0", "1"]]]
    skipped: list[str] = []
    see = read_see(node, lambda what, reason: skipped.append(f"{what}: {reason}"))
    assert skipped == [
        "See object L: a line needs 2 end points, got 1",
        "See object P: player id '2.5' is not an integer",
        "See object ?: object without a name",
        "See object B: expected (pol d a e)",
    ]
    assert set(see.landmarks) == {"G1R"} and see.lines == () and see.players == ()
