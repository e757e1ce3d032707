"""Property tests: no input makes the protocol layer raise anything but ProtocolError."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gaitforge.rcss import sexpr
from gaitforge.rcss.errors import ProtocolError
from gaitforge.rcss.fakeserver import read_capture
from gaitforge.rcss.framing import FrameDecoder, encode
from gaitforge.rcss.perception import Perception, parse_perception
from gaitforge.rcss.sexpr import SExpr, parse

FUZZ = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _samples() -> list[str]:
    """Both captures, or two built-in messages when the shared samples are not around."""
    root = Path(__file__).resolve().parents[2]
    env = os.environ.get("GAITFORGE_SAMPLES")
    folders = [root / "tests" / "data" / "samples", root / "shared" / "samples", root.parent / "shared" / "samples"]
    for folder in [Path(env)] if env else folders:
        if folder.is_dir():
            return [m for f in sorted(folder.glob("rcss*-perceptions.txt")) for m in read_capture(f)]
    return [
        "(time (now 1.0))(GS (t 0.0)(pm BeforeKickOff))(HJ (n q_hj1)(ax 0.0)(vx 0.0))(See (B (pol 1 2 3)))",
        "(time (now 2))(GYR (n torso) (rt 0 0 0))(FRP (n lf) (c 0 0 0) (f 1 2 3))(TCH (n bumper) (val 0))",
    ]


SAMPLES = _samples()
PARENS_AND_SPACE = st.sampled_from(list("()() \t\n"))


def _outcome(text: str) -> Perception | None:
    """parse_perception's result, or None for a ProtocolError; any other exception fails the test."""
    try:
        return parse_perception(text)
    except ProtocolError:
        return None


@st.composite
def mutated_samples(draw: st.DrawFn) -> str:
    """A real message with a few random edits: truncation, character flips, paren insertion/deletion."""
    text = draw(st.sampled_from(SAMPLES))
    for _ in range(draw(st.integers(1, 6))):
        kind = draw(st.sampled_from(["truncate", "flip", "insert", "delete", "delete_paren"]))
        at = draw(st.integers(0, max(len(text) - 1, 0)))
        if kind == "truncate":
            text = text[:at]
        elif kind == "flip":
            text = text[:at] + draw(st.characters()) + text[at + 1 :]
        elif kind == "insert":
            text = text[:at] + draw(PARENS_AND_SPACE) + text[at:]
        elif kind == "delete":
            text = text[:at] + text[at + 1 :]
        else:
            spots = [i for i, c in enumerate(text) if c in "()"]
            if spots:
                spot = spots[at % len(spots)]
                text = text[:spot] + text[spot + 1 :]
    return text


ATOMS = st.text(st.characters(blacklist_characters="()", blacklist_categories=("Cs",)), min_size=1, max_size=8).filter(
    sexpr.is_atom
)
TREES = st.recursive(ATOMS, lambda children: st.lists(children, max_size=5), max_leaves=40)


@FUZZ
@given(st.text(max_size=300))
def test_parse_on_arbitrary_text_raises_only_protocol_error(text: str) -> None:
    try:
        tree = parse(text)
    except ProtocolError:
        return
    assert isinstance(tree, list) and tree


@FUZZ
@given(st.text(alphabet=st.sampled_from(list("()ab1 .-\n")), max_size=300))
def test_perception_on_paren_soup_raises_only_protocol_error(text: str) -> None:
    _outcome(text)


@FUZZ
@given(st.text(max_size=300))
def test_perception_on_arbitrary_text_raises_only_protocol_error(text: str) -> None:
    _outcome(text)


@FUZZ
@given(mutated_samples())
def test_perception_on_mutated_samples_raises_only_protocol_error(text: str) -> None:
    result = _outcome(text)
    if result is not None:
        assert isinstance(result.malformed, tuple)


@pytest.mark.slow
@FUZZ
@given(st.lists(TREES, min_size=1, max_size=5))
def test_format_then_parse_round_trips(tree: list[SExpr]) -> None:
    assert parse(sexpr.format(tree)) == tree


@FUZZ
@given(st.sampled_from(SAMPLES))
def test_samples_round_trip_through_format(text: str) -> None:
    tree = parse(text)
    assert parse(sexpr.format(tree)) == tree


@FUZZ
@given(st.binary(max_size=200), st.booleans())
def test_decoder_on_arbitrary_bytes_raises_only_protocol_error(data: bytes, resync: bool) -> None:
    decoder = FrameDecoder(resync=resync, max_frame=64)
    try:
        for message in decoder.feed(data):
            assert isinstance(message, str)
    except ProtocolError:
        pass


@pytest.mark.slow
@FUZZ
@given(st.lists(st.text(max_size=50), max_size=6), st.data())
def test_decoder_gives_back_frames_however_the_stream_is_cut(messages: list[str], data: st.DataObject) -> None:
    stream = b"".join(encode(m) for m in messages)
    cuts = sorted(data.draw(st.lists(st.integers(0, len(stream)), max_size=8)))
    decoder = FrameDecoder()
    out: list[str] = []
    for start, end in zip([0, *cuts], [*cuts, len(stream)], strict=True):
        out.extend(decoder.feed(stream[start:end]))
    assert out == messages and decoder.buffered == 0
