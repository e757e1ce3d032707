"""Framing: the decoder on its own, and Connection against the scripted fake server."""

from __future__ import annotations

import logging
import re
import socket
import time

import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.rcss.errors import ProtocolError, ServerClosed, ServerTimeout, ServerUnavailable
from gaitforge.rcss.fakeserver import (
    Close,
    Expect,
    FakeServer,
    Send,
    SendRaw,
    Sleep,
    bad_length_header,
    raw_frame,
    truncated_frame,
)
from gaitforge.rcss.framing import MAX_FRAME_BYTES, Connection, FrameDecoder, connect, encode

TIMEOUT = 2.0  # generous for the happy paths; the failure tests use their own short ones


# --- encode and FrameDecoder -------------------------------------------------------------------


def test_encode_prefixes_the_utf8_length_big_endian() -> None:
    assert encode("(syn)") == b"\x00\x00\x00\x05(syn)"
    assert encode("é") == b"\x00\x00\x00\x02\xc3\xa9"
    assert encode("") == b"\x00\x00\x00\x00"


def test_encode_refuses_oversized_and_non_text_messages() -> None:
    with pytest.raises(ProtocolError, match="frame limit"):
        encode("x" * (MAX_FRAME_BYTES + 1))
    with pytest.raises(ProtocolError):
        encode(b"(syn)")  # type: ignore[arg-type]


def test_decoder_handles_every_split_point() -> None:
    stream = encode("(a)") + encode("") + encode("(bcd é)")
    for cut in range(len(stream) + 1):
        decoder = FrameDecoder()
        out = list(decoder.feed(stream[:cut])) + list(decoder.feed(stream[cut:]))
        assert out == ["(a)", "", "(bcd é)"]


def test_decoder_handles_one_byte_at_a_time_and_merged_chunks() -> None:
    stream = b"".join(encode(f"(m {i})") for i in range(50))
    decoder = FrameDecoder()
    out = [m for byte in stream for m in decoder.feed(bytes([byte]))]
    assert out == [f"(m {i})" for i in range(50)]
    assert list(FrameDecoder().feed(stream)) == out


def test_decoder_keeps_what_a_caller_did_not_iterate() -> None:
    decoder = FrameDecoder()
    first = decoder.feed(encode("(a)") + encode("(b)"))
    assert next(first) == "(a)"
    assert list(decoder.feed(encode("(c)"))) == ["(b)", "(c)"]


def test_absurd_length_fails_for_good_until_reset() -> None:
    decoder = FrameDecoder()
    with pytest.raises(ProtocolError, match="lost its framing"):
        list(decoder.feed(bad_length_header() + encode("(a)")))
    assert decoder.failure is not None
    with pytest.raises(ProtocolError):
        list(decoder.feed(encode("(b)")))
    decoder.reset()
    assert list(decoder.feed(encode("(c)"))) == ["(c)"]


def test_messages_before_an_absurd_length_are_delivered_first() -> None:
    decoder = FrameDecoder()
    frames = decoder.feed(encode("(a)") + bad_length_header())
    assert next(frames) == "(a)"
    with pytest.raises(ProtocolError):
        next(frames)


def test_resync_skips_to_the_next_plausible_frame(caplog: pytest.LogCaptureFixture) -> None:
    decoder = FrameDecoder(resync=True)
    garbage = bad_length_header() + b"junk"
    with caplog.at_level(logging.WARNING, logger="gaitforge.rcss"):
        out = list(decoder.feed(encode("(a)") + garbage + encode("(b c)")))
    assert out == ["(a)", "(b c)"]
    assert decoder.dropped_bytes == len(garbage)
    assert "resynchronise" in caplog.text


def test_non_utf8_payload_raises_but_keeps_the_stream_in_sync() -> None:
    decoder = FrameDecoder()
    frames = decoder.feed(raw_frame(b"\xff\xfe") + encode("(ok)"))
    with pytest.raises(ProtocolError, match="not UTF-8"):
        next(frames)
    assert list(decoder.feed(b"")) == ["(ok)"]


# --- Connection against the fake server --------------------------------------------------------


def _free_port() -> int:
    """A port nothing listens on (bound, then released)."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def test_refused_port_is_server_unavailable() -> None:
    port = _free_port()
    with pytest.raises(ServerUnavailable) as caught:
        connect("127.0.0.1", port, timeout=1.0)
    assert str(caught.value) == f"no server at 127.0.0.1:{port}: connection refused"
    assert isinstance(caught.value, GaitforgeError)


def test_unknown_host_is_server_unavailable() -> None:
    with pytest.raises(ServerUnavailable, match=r"no server at no-such-host\.invalid:3100"):
        Connection.connect("no-such-host.invalid", 3100, timeout=1.0)


def test_lockstep_replay_delivers_perceptions_and_records_the_agent() -> None:
    perceptions = ["(time (now 1.00))", "(time (now 1.02))", "(time (now 1.04))"]
    with FakeServer.replay(perceptions) as server, connect(server.host, server.port, TIMEOUT) as conn:
        conn.send("(init K1 test 1)")
        got = []
        for _ in perceptions:
            got.append(conn.recv(TIMEOUT))
            conn.send("(lle4 -30 0 20 1 0)(syn)")
        assert got == perceptions
        assert server.wait_received(4, TIMEOUT) == ["(init K1 test 1)"] + ["(lle4 -30 0 20 1 0)(syn)"] * 3
        with pytest.raises(ServerClosed, match=r"closed the connection$"):
            conn.recv(TIMEOUT)
        assert server.failures == []


def test_frames_split_across_tcp_segments_are_reassembled() -> None:
    frame = encode("(time (now 5.5))")
    script = [SendRaw(frame[:2]), Sleep(0.05), SendRaw(frame[2:9]), Sleep(0.05), SendRaw(frame[9:] + encode("(x)"))]
    with FakeServer([*script, Sleep(5)]) as server, connect(server.host, server.port, TIMEOUT) as conn:
        assert conn.recv(TIMEOUT) == "(time (now 5.5))"
        assert conn.recv(TIMEOUT) == "(x)"


def test_silent_server_times_out_within_the_timeout() -> None:
    with FakeServer([Sleep(30)]) as server, connect(server.host, server.port, TIMEOUT) as conn:
        start = time.monotonic()
        with pytest.raises(ServerTimeout) as caught:
            conn.recv(timeout=0.3)
        elapsed = time.monotonic() - start
        assert 0.25 <= elapsed < 1.0
        assert str(caught.value) == f"server at 127.0.0.1:{server.port} sent nothing for 0.3 s"


def test_timeout_is_a_deadline_for_the_whole_message() -> None:
    # A trickle of partial bytes must not extend the wait past the timeout.
    frame = encode("(a b c d e f)")
    script: list = [item for b in frame[:8] for item in (SendRaw(bytes([b])), Sleep(0.1))]
    with FakeServer([*script, Sleep(30)]) as server, connect(server.host, server.port, TIMEOUT) as conn:
        start = time.monotonic()
        with pytest.raises(ServerTimeout, match="incomplete message"):
            conn.recv(timeout=0.4)
        assert time.monotonic() - start < 0.9


def test_poll_with_zero_timeout() -> None:
    with FakeServer([Expect(), Send("(a)"), Sleep(30)]) as server, connect(server.host, server.port, TIMEOUT) as conn:
        with pytest.raises(ServerTimeout, match="no complete message waiting"):
            conn.recv(timeout=0)
        conn.send("(init K1 t 1)")
        deadline = time.monotonic() + TIMEOUT
        while True:
            try:
                assert conn.recv(timeout=0) == "(a)"
                break
            except ServerTimeout:
                assert time.monotonic() < deadline
                time.sleep(0.01)


@pytest.mark.parametrize("reset", [False, True])
def test_server_dying_mid_run_is_server_closed(reset: bool) -> None:
    script = [Send("(time (now 1))"), Expect(), Close(reset=reset)]
    with FakeServer(script) as server, connect(server.host, server.port, TIMEOUT) as conn:
        assert conn.recv(TIMEOUT) == "(time (now 1))"
        conn.send("(syn)")
        with pytest.raises(ServerClosed, match=re.escape(f"127.0.0.1:{server.port}")):
            conn.recv(TIMEOUT)
        assert conn.closed
        with pytest.raises(ServerClosed, match="is closed"):
            conn.send("(syn)")
        with pytest.raises(ServerClosed, match="is closed"):
            conn.recv(TIMEOUT)


def test_server_dying_inside_a_frame_says_so() -> None:
    script = [SendRaw(truncated_frame("(time (now 1))", keep=5)), Close()]
    with (
        FakeServer(script) as server,
        connect(server.host, server.port, TIMEOUT) as conn,
        pytest.raises(ServerClosed, match=r"in the middle of a message \(9 bytes of it received\)"),
    ):
        conn.recv(TIMEOUT)


def test_absurd_frame_length_is_a_protocol_error_that_sticks() -> None:
    script = [Send("(good)"), SendRaw(bad_length_header() + b"(more)"), Sleep(30)]
    with FakeServer(script) as server, connect(server.host, server.port, TIMEOUT) as conn:
        assert conn.recv(TIMEOUT) == "(good)"
        with pytest.raises(ProtocolError, match="4294967295"):
            conn.recv(TIMEOUT)
        start = time.monotonic()
        with pytest.raises(ProtocolError):
            conn.recv(TIMEOUT)  # raised at once, without waiting on the socket
        assert time.monotonic() - start < 0.5


def test_resyncing_connection_recovers_from_garbage() -> None:
    script = [SendRaw(bad_length_header() + b"xx" + encode("(after)")), Sleep(30)]
    with FakeServer(script) as server, Connection.connect(server.host, server.port, TIMEOUT, resync=True) as conn:
        assert conn.recv(TIMEOUT) == "(after)"


def test_non_utf8_frame_raises_once_in_stream_order() -> None:
    script = [SendRaw(encode("(one)") + raw_frame(b"\xc3(") + encode("(two)")), Sleep(30)]
    with FakeServer(script) as server, connect(server.host, server.port, TIMEOUT) as conn:
        assert conn.recv(TIMEOUT) == "(one)"
        with pytest.raises(ProtocolError, match="not UTF-8"):
            conn.recv(TIMEOUT)
        assert conn.recv(TIMEOUT) == "(two)"
