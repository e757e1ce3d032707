"""The scripted stand-in server itself: its steps, its replay, its endings, and the frame helpers."""

from __future__ import annotations

import socket
import time
from pathlib import Path

import pytest

from gaitforge.rcss.errors import ServerClosed, ServerTimeout
from gaitforge.rcss.fakeserver import (
    Close,
    Expect,
    FakeServer,
    Send,
    SendRaw,
    Sleep,
    bad_length_header,
    raw_frame,
    read_capture,
    truncated_frame,
)
from gaitforge.rcss.framing import HEADER_BYTES, FrameDecoder, connect, encode

TIMEOUT = 2.0


def test_the_frame_helpers_build_what_they_say() -> None:
    assert raw_frame(b"\xff(x)") == b"\x00\x00\x00\x04\xff(x)"
    assert bad_length_header() == b"\xff\xff\xff\xff" and bad_length_header(7) == b"\x00\x00\x00\x07"
    cut = truncated_frame("(time (now 1))", keep=3)
    assert cut[:HEADER_BYTES] == encode("(time (now 1))")[:HEADER_BYTES] and cut[HEADER_BYTES:] == b"(ti"
    assert list(FrameDecoder().feed(cut)) == []  # incomplete: nothing to deliver yet


def test_read_capture_keeps_only_the_raw_lines(tmp_path: Path) -> None:
    capture = tmp_path / "c.txt"
    capture.write_text("# a comment\nRAW[0] (after scene): (time (now 1))\n\nRAW[12]: (syn) (x)\nnot raw: (y)\n")
    assert read_capture(capture) == ["(time (now 1))", "(syn) (x)"]


def test_replay_waits_for_the_handshake_and_each_answer_then_records_them() -> None:
    with FakeServer.replay(["(a)", "(b)"]) as server, connect(server.host, server.port, TIMEOUT) as conn:
        conn.send("(init)")
        assert conn.recv(TIMEOUT) == "(a)"
        with pytest.raises(ServerTimeout):  # nothing more comes before the answer: the lockstep holds
            conn.recv(0.2)
        conn.send("(syn)")
        assert conn.recv(TIMEOUT) == "(b)"
        conn.send("(syn)")
        assert server.wait_received(3, TIMEOUT) == ["(init)", "(syn)", "(syn)"]
        with pytest.raises(ServerClosed):  # then="close"
            conn.recv(TIMEOUT)
    assert server.address == f"127.0.0.1:{server.port}" and server.failures == []


def test_raw_bytes_and_a_reset_reach_the_agent_as_sent() -> None:
    # the client answers once it has both frames, so the reset cannot overtake unread data
    script = [SendRaw(raw_frame(b"(one)") + raw_frame(b"(two)")[:3]), SendRaw(raw_frame(b"(two)")[3:]),
              Expect(), Close(reset=True)]  # fmt: skip
    with FakeServer(script) as server:
        with socket.create_connection((server.host, server.port), timeout=TIMEOUT) as sock:
            decoder, got = FrameDecoder(), []
            while len(got) < 2 and (chunk := sock.recv(1024)):
                got += decoder.feed(chunk)
            sock.sendall(raw_frame(b"(got them)"))
            with pytest.raises(ConnectionResetError):
                while sock.recv(1024):
                    time.sleep(0.01)
    assert got == ["(one)", "(two)"]


def test_sleep_holds_the_connection_open_and_silent_until_stopped() -> None:
    server = FakeServer([Sleep(3600.0)]).start()
    with connect(server.host, server.port, TIMEOUT) as conn:
        assert server.connected.wait(TIMEOUT)
        with pytest.raises(ServerTimeout):
            conn.recv(0.2)
        start = time.monotonic()
        server.stop()
        assert time.monotonic() - start < 2.0 and server.finished.is_set()


def test_an_agent_sending_garbage_is_recorded_as_a_protocol_error() -> None:
    with FakeServer([Expect(1, timeout=1.0)]) as server:
        with socket.create_connection((server.host, server.port), timeout=TIMEOUT) as sock:
            sock.sendall(raw_frame(b"\xff\xfe"))
            assert server.finished.wait(TIMEOUT)
    assert server.protocol_errors and server.received == []
    assert server.failures == ["agent sent 0 messages, expected 1"]


def test_fake_server_reports_an_agent_that_never_answers() -> None:
    with FakeServer([Send("(a)"), Expect(timeout=0.2), Send("(b)")]) as server:
        with connect(server.host, server.port, TIMEOUT) as conn:
            assert conn.recv(TIMEOUT) == "(a)"
            assert server.finished.wait(TIMEOUT)
        assert server.failures == ["agent sent 0 messages, expected 1"]


def test_fake_server_stops_promptly_while_waiting_for_an_agent() -> None:
    server = FakeServer([Send("(a)")]).start()
    start = time.monotonic()
    server.stop()
    assert time.monotonic() - start < 1.0 and server.finished.is_set()


def test_fake_server_hangs_up_when_its_script_ends() -> None:
    with FakeServer([Send("(last)")]) as server, connect(server.host, server.port, TIMEOUT) as conn:
        assert conn.recv(TIMEOUT) == "(last)"
        with pytest.raises(ServerClosed):
            conn.recv(TIMEOUT)
