"""The fall rule: torso tilt and height from ground truth, else the filtered accelerometer; a grace after beams."""

from __future__ import annotations

import math

from gaitforge.rcss.config import AgentConfig
from gaitforge.rcss.falls import FallDetector
from gaitforge.rcss.perception import Perception


def tilted(angle: float, z: float = 0.5) -> Perception:
    """Ground truth of a torso pitched by ``angle`` about y, at height ``z``."""
    return Perception(torso_quat=(math.cos(angle / 2), 0.0, math.sin(angle / 2), 0.0), torso_pos=(0.0, 0.0, z))


def detector(**changes) -> FallDetector:
    return FallDetector(AgentConfig(**{"beam_grace": 2, **changes}))


def test_never_in_the_grace_after_a_beam() -> None:
    falls = detector()
    assert [falls.fallen(tilted(math.radians(80))) for _ in range(3)] == [False, False, True]
    falls.beamed()
    assert falls.since_beam == 0 and not falls.fallen(tilted(math.radians(80)))


def test_the_tilt_threshold_is_up_z_below_up_min() -> None:
    """up_z = 1 − 2 (q_x² + q_y²) = cos(tilt): 0.6 is 53.13°."""
    edge = math.degrees(math.acos(0.6))
    for angle, down in ((edge - 0.5, False), (edge + 0.5, True), (120.0, True)):
        falls = detector(beam_grace=0)
        assert falls.fallen(tilted(math.radians(angle))) is down, angle


def test_a_sinking_torso_is_down_once_its_standing_height_is_known() -> None:
    falls = detector(beam_grace=0)
    assert not falls.fallen(tilted(0.0, z=0.1))  # no standing height yet
    falls.standing_height(0.5)
    assert not falls.fallen(tilted(0.0, z=0.31)) and falls.fallen(tilted(0.0, z=0.29))  # 0.6 · 0.5 = 0.3


def test_the_accelerometer_needs_fall_confirm_cycles_in_a_row() -> None:
    falls = detector(beam_grace=0, fall_confirm=3, acc_alpha=1.0)  # alpha 1: no filtering
    side = Perception(accel=(9.6, 0.0, 1.5))
    upright = Perception(accel=(0.0, 0.0, 9.81))
    assert [falls.fallen(p) for p in (side, side, upright, side, side, side)] == [False] * 5 + [True]
    assert not falls.fallen(Perception())  # no sensor at all: never down


def test_the_filter_absorbs_a_single_jolt() -> None:
    """a ← a + α (a_measured − a): one sideways jolt of 30 m/s² moves a_z/|a| only a little."""
    falls = detector(beam_grace=0, fall_confirm=1)
    for _ in range(5):
        assert not falls.fallen(Perception(accel=(0.0, 0.0, 9.81)))
    assert not falls.fallen(Perception(accel=(30.0, 0.0, -5.0)))  # a = (6, 0, 6.85): up 0.75 > 0.6
    falls.beamed()  # the filter forgets: the same jolt as the first reading after a beam is down at once
    assert falls.fallen(Perception(accel=(30.0, 0.0, -5.0)))
