"""Shared pieces of the server tests: the built rcssserver3d, a minimal sync-mode Nao client."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

import pytest

from gaitforge.rcss.framing import Connection
from gaitforge.rcss.perception import Perception, parse_perception
from gaitforge.servers import Rcssserver3dInstall, ServerNotBuilt, find_rcssserver3d
from gaitforge.servers.launcher import live_servers


@pytest.fixture(scope="session")
def rcssserver3d_install() -> Rcssserver3dInstall:
    """The build of ``make rcssserver3d``; a missing build fails (never skips) and says how to build it."""
    try:
        return find_rcssserver3d()
    except ServerNotBuilt as exc:
        pytest.fail(f"{exc}", pytrace=False)


@dataclass
class SparkClient:
    """A trivial rcssserver3d agent: scene, init, then one ``(syn)`` (plus ``extra``) per perception."""

    connection: Connection
    perceptions: list[Perception] = field(default_factory=list)

    @classmethod
    def join(cls, port: int, unum: int = 1, team: str = "T", timeout: float = 20.0) -> SparkClient:
        connection = Connection.connect(port=port, timeout=timeout)
        connection.send("(scene rsg/agent/nao/nao.rsg)")
        client = cls(connection)
        client.perceptions.append(parse_perception(connection.recv(timeout)))
        connection.send(f"(init (unum {unum})(teamname {team}))(syn)")
        return client

    def cycle(self, extra: str = "", timeout: float = 10.0) -> Perception:
        """Receive one perception, answer ``extra`` + ``(syn)``."""
        perception = parse_perception(self.connection.recv(timeout))
        self.perceptions.append(perception)
        self.connection.send(extra + "(syn)")
        return perception

    def run(self, cycles: int, extra: str = "") -> Iterator[Perception]:
        for _ in range(cycles):
            yield self.cycle(extra)

    def close(self) -> None:
        self.connection.close()


@pytest.fixture(scope="session")
def spark_client() -> type[SparkClient]:
    """The :class:`SparkClient` class (test modules cannot import conftest under importlib mode)."""
    return SparkClient


@pytest.fixture(scope="session", autouse=True)
def _no_server_outlives_the_session() -> Iterator[None]:
    """Every server this test process launched is stopped by the end of the session."""
    yield
    left = [f"{s.kind} pid {s.pid}" for s in live_servers() if s.alive()]
    assert not left, f"servers still running after the tests: {', '.join(left)}"
