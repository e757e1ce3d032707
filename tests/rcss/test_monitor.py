"""The trainer on a monitor port: checked commands, the streamed state, the referee guard, a server that goes.

Against :class:`~gaitforge.rcss.fakeserver.FakeServer` (the monitor port is
framed like the agent port); the real rcssserver3d's answers to the trainer
are checked in ``tests/servers/test_launcher.py`` (slow).
"""

from __future__ import annotations

import math
import socket
import time
from pathlib import Path

import pytest

from gaitforge.rcss.errors import ProtocolError, ServerClosed, ServerUnavailable
from gaitforge.rcss.fakeserver import Close, Expect, FakeServer, Send, SendRaw, Sleep, raw_frame
from gaitforge.rcss.monitor import Trainer, move_agent_command
from gaitforge.servers.launcher import Server

TIMEOUT = 2.0


def _until(condition, seconds: float = TIMEOUT) -> bool:
    deadline = time.monotonic() + seconds
    while not condition() and time.monotonic() < deadline:
        time.sleep(0.01)
    return condition()


def test_trainer_commands_are_checked() -> None:
    assert move_agent_command(1, "Left", -3, 0.5, 0.4, 90) == "(agent (unum 1) (team Left) (move -3 0.5 0.4 90))"
    with pytest.raises(ProtocolError, match=r"unum must be an integer 1..99, got 0"):
        move_agent_command(0, "Left", 0, 0, 0, 0)
    with pytest.raises(ProtocolError, match=r"unum must be an integer 1..99, got True"):
        move_agent_command(True, "Left", 0, 0, 0, 0)
    with pytest.raises(ProtocolError, match=r"x must be a finite number, got nan"):
        move_agent_command(1, "Left", math.nan, 0, 0, 0)
    with pytest.raises(ProtocolError, match=r"team must be one word"):
        move_agent_command(1, "Left) (x", 0, 0, 0, 0)


def test_commands_arrive_framed_and_the_stream_is_drained() -> None:
    script = [Send("(state 1)"), Send("(state 2)"), SendRaw(raw_frame(b"\xff")), Send("(state 3)"), Expect(5),
              Sleep(3600.0)]  # fmt: skip
    with FakeServer(script) as server, Trainer(server.host, server.port, timeout=TIMEOUT) as trainer:
        trainer.move_agent(2, "Right", 1.0, -2.0, 0.4, 45.0)
        trainer.place_nao("Left", 1, -2.0, -1.0, heading_deg=-60.0)  # the wire's θ is the heading − 90°
        trainer.play_mode("PlayOn")
        trainer.ball(0.0, 0.5, 0.04)
        trainer.send("(kickOff Left)")
        received = server.wait_received(5, TIMEOUT)
        assert _until(lambda: trainer.received == 3)  # the non-UTF-8 frame is dropped, the stream goes on
        assert trainer.latest() == "(state 3)"
    assert received == [
        "(agent (unum 2) (team Right) (move 1 -2 0.4 45))",
        "(agent (unum 1) (team Left) (move -2 -1 0.4 -150))",
        "(playMode PlayOn)",
        "(ball (pos 0 0.5 0.04))",
        "(kickOff Left)",
    ]
    assert not server.protocol_errors


def test_bad_values_are_refused_before_sending() -> None:
    with FakeServer([Sleep(3600.0)]) as server, Trainer(server.host, server.port, timeout=TIMEOUT) as trainer:
        with pytest.raises(ProtocolError, match=r"play mode must be one word"):
            trainer.play_mode("Play On")
        with pytest.raises(ProtocolError, match=r"heading must be a finite number, got inf"):
            trainer.place_nao("Left", 1, 0.0, 0.0, heading_deg=math.inf)
        with pytest.raises(ProtocolError, match=r"z must be a finite number"):
            trainer.ball(0.0, 0.0, "high")  # type: ignore[arg-type]
        time.sleep(0.1)
        assert server.received == []


@pytest.mark.parametrize("command", ["(dropBall)", "( dropBall )", "(repos (unum 1))", "(select)"])
def test_without_the_referee_the_commands_that_crash_rcssserver3d_are_refused(command: str) -> None:
    with FakeServer([Expect(1), Sleep(3600.0)]) as server:
        with Trainer(server.host, server.port, referee=False) as trainer:
            with pytest.raises(ProtocolError, match=r"needs the referee .*launch\(\.\.\., referee=True\)"):
                trainer.send(command)
            trainer.send("(playMode PlayOn)")  # everything else goes through
            assert server.wait_received(1, TIMEOUT) == ["(playMode PlayOn)"]
    with FakeServer([Expect(1), Sleep(3600.0)]) as server:
        with Trainer(server.host, server.port, referee=True) as trainer:
            trainer.send(command)  # with the referee: sent as it is
            assert server.wait_received(1, TIMEOUT) == [command]


def test_for_server_guards_only_a_referee_less_rcssserver3d(tmp_path: Path) -> None:
    """Server objects without a process behind them (for_server reads only kind, referee, host, monitor_port)."""
    with socket.create_server(("127.0.0.1", 0), backlog=8) as monitor:  # connections wait in the backlog
        port = monitor.getsockname()[1]
        guards = {}
        for kind, referee in (("rcssserver3d", False), ("rcssserver3d", True), ("rcssservermj", False)):
            server = Server(kind, 0, port, tmp_path, None, False, referee, 0.0)  # type: ignore[arg-type]
            with Trainer.for_server(server, timeout=TIMEOUT) as trainer:
                guards[kind, referee] = trainer.referee
                assert trainer.address == f"127.0.0.1:{port}"
    assert guards == {("rcssserver3d", False): False, ("rcssserver3d", True): True, ("rcssservermj", False): True}


def test_no_monitor_port_is_server_unavailable() -> None:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    with pytest.raises(ServerUnavailable, match=f"no monitor port at 127.0.0.1:{port}"):
        Trainer("127.0.0.1", port, timeout=1.0)


def test_a_server_that_hangs_up_is_server_closed() -> None:
    with FakeServer([Send("(bye)"), Close()]) as server:
        trainer = Trainer(server.host, server.port, timeout=TIMEOUT)
        try:
            assert _until(lambda: trainer.latest() == "(bye)")
            with pytest.raises(ServerClosed, match=r"is closed \(the server closed the connection\)"):
                _until(lambda: False, 0.3)
                trainer.send("(playMode PlayOn)")
        finally:
            trainer.close()
            trainer.close()  # idempotent
