"""The protocol layer's errors: one family under GaitforgeError, so the CLI prints each as one line (exit 2)."""

from __future__ import annotations

import socket
from pathlib import Path

import pytest

from gaitforge.cli import main
from gaitforge.errors import GaitforgeError
from gaitforge.rcss.errors import ProtocolError, ServerClosed, ServerError, ServerTimeout, ServerUnavailable


@pytest.mark.parametrize("error", [ServerUnavailable, ServerTimeout, ServerClosed])
def test_every_server_problem_is_a_server_error(error: type[ServerError]) -> None:
    assert issubclass(error, ServerError) and issubclass(error, GaitforgeError)
    assert not issubclass(error, ProtocolError)
    with pytest.raises(ServerError, match="at 127.0.0.1:1"):
        raise error("at 127.0.0.1:1")


def test_a_protocol_error_is_not_a_server_error() -> None:
    assert issubclass(ProtocolError, GaitforgeError) and not issubclass(ProtocolError, ServerError)


def test_the_cli_prints_a_server_error_as_one_line_and_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    code = main(["agent", "--server", "rcssserver3d", "--port", str(port), "--steps", "4", "--duration", "1",
                 "--player", "program", "--out", str(tmp_path)])  # fmt: skip
    assert code == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and f"no server at 127.0.0.1:{port}: connection refused" in lines[0]
