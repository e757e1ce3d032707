"""Typed perceptions from both servers: the captured samples, the units, and forgiveness."""

from __future__ import annotations

import dataclasses
import logging
import math
import os
from pathlib import Path

import pytest

from gaitforge.rcss.errors import ProtocolError
from gaitforge.rcss.fakeserver import read_capture
from gaitforge.rcss.perception import FRP, JointState, Perception, parse_perception
from gaitforge.rcss.vision import PolarPoint

NAO_JOINTS = ["hj1", "hj2"] + [f"{side}aj{i}" for side in "rl" for i in range(1, 5)]
NAO_JOINTS += [f"{side}lj{i}" for side in "rl" for i in range(1, 7)]
K1_JOINTS = [f"q_{name}" for name in NAO_JOINTS]  # same scheme, with a q_ prefix


def _samples_dir() -> Path:
    """The captured messages: $GAITFORGE_SAMPLES, <repo>/shared/samples or <repo>/../shared/samples."""
    root = Path(__file__).resolve().parents[2]
    env = os.environ.get("GAITFORGE_SAMPLES")
    folders = [root / "tests" / "data" / "samples", root / "shared" / "samples", root.parent / "shared" / "samples"]
    for candidate in [Path(env)] if env else folders:
        if candidate.is_dir():
            return candidate
    pytest.fail("captured server messages not found (tests/data/samples, copied from shared/samples)")


@pytest.fixture(scope="module")
def mj() -> list[str]:
    return read_capture(_samples_dir() / "rcssservermj-k1-perceptions.txt")


@pytest.fixture(scope="module")
def spark() -> list[str]:
    return read_capture(_samples_dir() / "rcssserver3d-nao-perceptions.txt")


def test_captures_hold_the_expected_lines(mj: list[str], spark: list[str]) -> None:
    assert len(mj) == 3 and len(spark) == 4
    assert all(m.startswith("(time (now ") for m in mj + spark)


def test_every_sample_parses_cleanly(mj: list[str], spark: list[str]) -> None:
    for msg, names in [(m, K1_JOINTS) for m in mj] + [(m, NAO_JOINTS) for m in spark]:
        p = parse_perception(msg)
        assert p.malformed == () and p.extra == {}
        assert p.time is not None and p.game_time == 0.0 and p.play_mode == "BeforeKickOff"
        assert sorted(p.joints) == sorted(names)
        assert p.gyro is not None and p.accel is not None


def test_rcssservermj_first_message(mj: list[str]) -> None:
    p = parse_perception(mj[0])
    assert p.time == 884.69
    assert p.torso_pos == (-3.0, 21.0, 1.0)
    assert p.torso_quat == (0.707, 0.0, 0.0, -0.707)
    assert p.game_state == {"tl": "test", "sl": "0", "sr": "0"}
    assert p.gyro == (0.0, 0.0, 0.0)
    assert p.joints["q_llj1"] == JointState(0.0, 0.0)
    assert p.see is None and p.touch == {} and p.force_resistance == {}


def test_rcssservermj_degrees_become_radians(mj: list[str]) -> None:
    p = parse_perception(mj[2])
    assert p.joints["q_laj3"].angle_rad == pytest.approx(math.radians(129.19))
    assert p.joints["q_laj3"].velocity_rad_s == pytest.approx(math.radians(-97.58))
    assert p.joints["q_raj3"].velocity_rad_s == pytest.approx(math.radians(-1469.59))
    assert p.gyro == pytest.approx(tuple(math.radians(v) for v in (-2.94, 154.92, 5.64)))
    assert p.accel == (-6.64, 0.86, 6.97)
    assert p.torso_pos == (-0.965, 0.001, 0.531)


def test_rcssservermj_vision(mj: list[str]) -> None:
    see = parse_perception(mj[1]).see
    assert see is not None and len(see.landmarks) == 22 and see.lines == () and see.players == ()
    assert see.landmarks["B"] == PolarPoint(21.18, math.radians(8.15), math.radians(-3.29))
    assert see.raw[0] == "See" and see.raw[-1] == ["B", ["pol", "21.18", "8.15", "-3.29"]]


def test_simspark_first_message(spark: list[str]) -> None:
    p = parse_perception(spark[0])
    assert p.time == 141.23 and p.game_state == {"sl": "0", "sr": "0"}
    assert p.torso_pos is None and p.torso_quat is None
    assert all(state.velocity_rad_s is None for state in p.joints.values())
    assert p.see is not None
    assert set(p.see.landmarks) == {"F1L", "F1R", "B"}
    assert p.see.landmarks["F1L"].distance_m == 18.67
    assert len(p.see.lines) == 9
    assert p.see.lines[0][1] == PolarPoint(11.14, math.radians(-0.08), math.radians(-8.41))


def test_simspark_game_state_imu_and_force_sensors(spark: list[str]) -> None:
    p2 = parse_perception(spark[2])
    assert p2.game_state == {"unum": "1", "team": "left", "sl": "0", "sr": "0"}
    assert p2.accel == (-0.0, -0.0, 29.42)
    p61 = parse_perception(spark[3])
    assert p61.gyro == pytest.approx(tuple(math.radians(v) for v in (23.77, 7.80, 4.41)))
    assert p61.joints["llj4"].angle_rad == pytest.approx(math.radians(-14.09))
    assert p61.force_resistance == {
        "rf": FRP((-0.04, -0.08, -0.01), (4.76, 3.27, -1.30)),
        "lf": FRP((-0.04, -0.08, -0.01), (5.58, 0.75, 42.60)),
    }


def test_the_longest_perceptions_parse_in_full(mj: list[str], spark: list[str]) -> None:
    # Their parse time is bench/agent_cycle.py's (it replays the captured perceptions): a timed unit test
    # failed under load on this 2-core machine (1.45 ms for a 1 ms budget) while nothing had changed.
    for msg in (max(mj, key=len), max(spark, key=len)):
        p = parse_perception(msg)
        assert len(p.joints) >= 12  # every leg joint's angle came through
        assert p.gyro is not None and all(math.isfinite(v) for v in p.gyro)


def test_touch_in_both_servers_forms() -> None:
    p = parse_perception("(TCH (n bumper) (val 0))(TCH n lfoot val 1)")
    assert p.touch == {"bumper": False, "lfoot": True}


def test_joint_state_block_and_players_in_view() -> None:
    p = parse_perception(
        "(JS (names q_hj1 q_hj2) (axs 90 -45) (vxs 0 180))"
        "(See (P (team them)(id 7)(head (pol 3 10 -5))(lfoot (pol 3.1 9 -20)))(L (pol 1 2 3)(pol 4 5 6)))"
    )
    assert p.joints["q_hj1"] == JointState(math.pi / 2, 0.0)
    assert p.joints["q_hj2"].velocity_rad_s == pytest.approx(math.pi)
    assert p.see is not None
    (player,) = p.see.players
    assert (player.team, player.player_id) == ("them", 7)
    assert player.parts["head"] == PolarPoint(3.0, math.radians(10), math.radians(-5))
    assert len(p.see.lines) == 1


def test_unknown_perceptors_and_extra_sensors_are_kept() -> None:
    p = parse_perception(
        "(hear 0.0 self aGVsbG8=)(GYR (n a) (rt 1 2 3))(GYR (n b) (rt 4 5 6))(syn)(AgentState (temp 40))"
    )
    assert set(p.extra) == {"hear", "GYR", "syn", "AgentState"}
    assert p.extra["GYR"] == [["GYR", ["n", "b"], ["rt", "4", "5", "6"]]]
    assert p.gyro == pytest.approx(tuple(math.radians(v) for v in (1, 2, 3)))


def test_malformed_parts_are_logged_at_debug_level_and_skipped(caplog: pytest.LogCaptureFixture) -> None:
    text = (
        "(time (now 1.5))(HJ (n hj1) (ax abc))(HJ (n hj2) (ax 10))(HJ (ax 3))(HJ (n hj3) (ax nan))"
        "(GYR (n torso) (rt 1 2))(GS (t x) (pm PlayOn))(FRP (n lf) (c 1 2 3))() bare"
        "(See (B (pol 1 2)) (F1L (pol 1 0 0)))"
    )
    with caplog.at_level(logging.DEBUG, logger="gaitforge.rcss"):
        p = parse_perception(text)
    assert p.time == 1.5 and p.play_mode == "PlayOn" and p.game_time is None
    assert list(p.joints) == ["hj2"] and p.gyro is None and p.force_resistance == {}
    assert p.see is not None and list(p.see.landmarks) == ["F1L"]
    assert len(p.malformed) == 9
    assert "HJ: hj1: not a number: 'abc'" in p.malformed
    assert [r.levelno for r in caplog.records if r.name == "gaitforge.rcss"] == [logging.DEBUG] * 9


@pytest.mark.parametrize("text", ["", "hello world", "(HJ (n hj1)", "(a))"])
def test_only_unreadable_messages_raise(text: str) -> None:
    with pytest.raises(ProtocolError):
        parse_perception(text)


def test_perception_is_frozen() -> None:
    p = parse_perception("(time (now 1))")
    assert isinstance(p, Perception)
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.time = 2.0  # type: ignore[misc]


def test_messages_written_by_rcssservermj_itself() -> None:
    # The server's own perception classes: the formats it can send, beyond the captures.
    perceptions = pytest.importorskip("rcsssmj.sim.perceptions")
    soccer = pytest.importorskip("rcsssmj.games.soccer.sim.soccer_perceptions")
    see = perceptions.VisionPerception(
        "See",
        [
            perceptions.ObjectDetection("g_lup", 12.5, -3.25, 4.0),
            perceptions.AgentDetection("P", "them", 3, [perceptions.ObjectDetection("head", 1.0, 2.0, 3.0)]),
        ],
    )
    joints = perceptions.JointStatePerception(["q_hj1", "q_hj2"], [45.0, -90.0], [0.0, 360.0])
    parts = [
        perceptions.TimePerception("now", 3.25),
        soccer.GameStatePerception(1.5, "PlayOn", "us", "them", 1, 0),
        perceptions.TouchPerception("lfoot", 1),
        joints,
        see,
        perceptions.MicrophonePerception("hear", [30], [b"hi"]),
    ]
    p = parse_perception("".join(part.to_sexp() for part in parts))
    assert p.malformed == ()
    assert (p.time, p.game_time, p.play_mode) == (3.25, 1.5, "PlayOn")
    assert p.game_state == {"tl": "us", "tr": "them", "sl": "1", "sr": "0"}
    assert p.touch == {"lfoot": True}
    assert p.joints["q_hj2"] == JointState(-math.pi / 2, 2 * math.pi)
    assert p.see is not None
    assert p.see.landmarks["g_lup"] == PolarPoint(4.0, math.radians(12.5), math.radians(-3.25))
    assert p.see.players[0].team == "them" and p.see.players[0].player_id == 3
    assert set(p.extra) == {"MIC"}
    compact = parse_perception(joints.to_sexp2())
    assert compact.joints == p.joints


@pytest.mark.parametrize("capture", ["rcssserver3d-nao-perceptions.txt", "rcssservermj-k1-perceptions.txt"])
def test_the_hinge_joints_read_at_once_are_the_tree_s_reading(capture, monkeypatch):
    import gaitforge.rcss.perception as perception  # noqa: PLC0415

    messages = read_capture(_samples_dir() / capture)
    fast = [parse_perception(m) for m in messages]
    monkeypatch.setattr(perception, "_hinge_joints_at_once", lambda text, builder: text)
    slow = [parse_perception(m) for m in messages]
    assert fast == slow and all(len(p.joints) == 22 for p in fast)


@pytest.mark.parametrize(
    "odd",
    ["(HJ (n hj2) (ax nan))", "(HJ (n hj2) (ax 1.0) (vx inf))", "(HJ (n hj2) (ax one))", "(HJ (n hj2)  (ax 2.0))",
     "(HJ (ax 2.0) (n hj2))", "(HJ (n hj2))"],
)  # fmt: skip
def test_a_hinge_joint_out_of_the_servers_spelling_is_read_or_reported_as_before(odd):
    text = "(time (now 1.5))(HJ (n hj1) (ax 10.0))" + odd
    got = parse_perception(text)
    assert got.time == 1.5 and got.joints["hj1"] == JointState(math.radians(10.0))
    if "2.0" in odd and "vx" not in odd:
        assert got.joints["hj2"] == JointState(math.radians(2.0)) and not got.malformed
    else:
        assert "hj2" not in got.joints and len(got.malformed) == 1


def test_a_message_of_hinge_joints_alone_is_a_perception_and_a_broken_one_names_its_offset():
    assert parse_perception("(HJ (n hj1) (ax 1.0))").joints == {"hj1": JointState(math.radians(1.0))}
    with pytest.raises(ProtocolError, match="unbalanced '\\)' at offset 21"):
        parse_perception("(HJ (n hj1) (ax 1.0)))(time (now 1))")


@pytest.mark.parametrize("capture", ["rcssserver3d-nao-perceptions.txt", "rcssservermj-k1-perceptions.txt"])
def test_a_perception_read_without_vision_is_the_same_but_its_see_kept_as_text(capture):
    messages = read_capture(_samples_dir() / capture)
    assert any("(See" in m for m in messages)
    for message in messages:
        full, blind = parse_perception(message), parse_perception(message, vision=False)
        assert blind.see is None and (full.see is None) == ("(See" not in message)
        assert dataclasses.replace(blind, see=full.see, extra=full.extra) == full
        seen = blind.extra.pop("See", [])
        assert blind.extra == full.extra
        assert [parse_perception(text).see for text in seen] == ([full.see] if full.see else [])


def test_an_unclosed_see_without_vision_is_the_tree_s_error():
    with pytest.raises(ProtocolError):
        parse_perception("(time (now 1.0))(See (B (pol 1 2 3))", vision=False)
    assert parse_perception("(time (now 1.0))(See (B (pol 1 2 3)))(GYR (n torso) (rt 1 2 3))",
                            vision=False).gyro is not None  # fmt: skip
    deep = "(See (P (a (b (c (d 1))))))"  # deeper than the servers nest it: counted out, not read
    got = parse_perception("(time (now 1.0))" + deep + "(GYR (n torso) (rt 1 2 3))", vision=False)
    assert got.extra == {"See": [deep]} and got.gyro is not None
