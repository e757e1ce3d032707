"""A trainer on a server's monitor port: place robots and the ball, set the play mode.

Both servers take trainer commands on the monitor port, framed like agent
messages (4-byte big-endian length, then the text; :mod:`gaitforge.rcss.framing`):

- ``(agent (unum 1) (team Left) (move x y z θ))``: put player 1 of the left
  team at (x, y, z) m, turned θ degrees about z (rcssserver3d names the team
  by side, ``Left``/``Right``; rcssservermj by the team's name). On
  rcssserver3d the trainer's θ is the model's rotation, not the heading that
  ``(beam x y θ)`` and ``myorien`` use: a Nao moved with θ faces θ + 90°
  (measured: move 0 → myorien 90, move 90 → 180), exactly, without the
  beam's noise. :meth:`Trainer.move_agent` keeps the wire's θ;
  :meth:`Trainer.place_nao` takes the heading;
- ``(ball (pos x y z))``, ``(playMode PlayOn)``, ``(kickOff Left)``, ``(dropBall)``.

Without the referee (``launch(referee=False)``) rcssserver3d's trainer parser
has no ``SoccerRuleAspect``, and ``(dropBall)``, ``(repos ...)`` and a
``(select)`` without a player dereference it: the server dies (seen: exit 1
on ``(dropBall)``). A trainer made with ``referee=False`` (as
:meth:`Trainer.for_server` does for such a server) refuses those commands
instead.

>>> with launch("rcssserver3d", ground_truth=True) as server:  # doctest: +SKIP
...     with Trainer.for_server(server) as trainer:
...         trainer.place_nao("Left", 1, -14.0, 0.0, heading_deg=0.0)

The servers also stream to every monitor (rcssserver3d: the scene graph and
game state; rcssservermj: its state) and a monitor that never reads would
fill the socket and eventually stall the server, so a daemon thread reads the
stream all the time and keeps only the newest message (:meth:`Trainer.latest`)
and a count. The socket's timeout is set once and never changed, so the
sending thread and the reading thread can share it.
"""

from __future__ import annotations

import contextlib
import math
import socket
import threading
from types import TracebackType
from typing import TYPE_CHECKING, Self

from gaitforge.rcss.errors import ProtocolError, ServerClosed, ServerUnavailable
from gaitforge.rcss.framing import FrameDecoder, encode

if TYPE_CHECKING:
    from gaitforge.servers.launcher import Server

_POLL_S = 0.2  # the shared socket timeout: how quickly the reader notices close()


def _number(value: float, what: str) -> str:
    """A finite number as the server's parser reads it."""
    if not isinstance(value, int | float) or isinstance(value, bool) or not math.isfinite(value):
        raise ProtocolError(f"trainer command: {what} must be a finite number, got {value!r}")
    return f"{float(value):.6g}"


def _name(value: object, what: str) -> str:
    """An atom: no whitespace or parentheses (it would change the command's structure)."""
    text = str(value)
    if not text or any(c.isspace() or c in "()" for c in text):
        raise ProtocolError(f"trainer command: {what} must be one word without parentheses, got {value!r}")
    return text


def move_agent_command(unum: int, team: str, x: float, y: float, z: float, theta_deg: float) -> str:
    """``(agent (unum N) (team T) (move x y z θ))`` with checked values."""
    if not isinstance(unum, int) or isinstance(unum, bool) or not 1 <= unum <= 99:
        raise ProtocolError(f"trainer command: unum must be an integer 1..99, got {unum!r}")
    coords = " ".join(_number(v, n) for v, n in ((x, "x"), (y, "y"), (z, "z"), (theta_deg, "theta")))
    return f"(agent (unum {unum}) (team {_name(team, 'team')}) (move {coords}))"


_NEEDS_REFEREE = ("(dropBall", "(repos", "(select")


class Trainer:
    """A monitor connection that sends trainer commands; ``with`` it, or :meth:`close` it.

    ``referee``: whether the server runs SoccerRuleAspect; without it the
    commands that need it are refused (see the module docstring).
    """

    def __init__(self, host: str, port: int, *, timeout: float = 5.0, referee: bool = True) -> None:
        self.address = f"{host}:{port}"
        self.referee = referee
        try:
            self._sock = socket.create_connection((host, port), timeout=timeout)
        except OSError as exc:
            raise ServerUnavailable(f"no monitor port at {self.address}: {exc.strerror or exc}") from None
        self._sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._sock.settimeout(_POLL_S)
        self._lock = threading.Lock()
        self._latest: str | None = None
        self._received = 0
        self._error: str | None = None
        self._closed = threading.Event()
        self._reader = threading.Thread(target=self._read, name=f"trainer-{port}", daemon=True)
        self._reader.start()

    @classmethod
    def for_server(cls, server: Server, timeout: float = 5.0) -> Trainer:
        """A trainer on a launched ``server``'s monitor port (close it, or ``with`` it).

        Without the referee it refuses the commands that would crash rcssserver3d
        (see the module docstring); rcssservermj takes them either way.
        """
        referee = server.referee or server.kind != "rcssserver3d"
        return cls(server.host, server.monitor_port, timeout=timeout, referee=referee)

    # --- commands ----------------------------------------------------------------------------

    def send(self, command: str) -> None:
        """Send one raw trainer command (or several in one message), framed."""
        if not self.referee:
            squeezed = "".join(command.split())
            for head in _NEEDS_REFEREE:
                if head in squeezed:
                    raise ProtocolError(
                        f"trainer command {head[1:]} needs the referee (SoccerRuleAspect); this server runs without it"
                        " and would crash: launch(..., referee=True)"
                    )
        frame = encode(command)
        if self._closed.is_set():
            raise ServerClosed(f"trainer connection to {self.address} is closed{self._why()}")
        try:
            with self._lock:
                self._sock.sendall(frame)
        except OSError as exc:
            raise ServerClosed(f"monitor at {self.address} went away while sending: {exc.strerror or exc}") from None

    def move_agent(self, unum: int, team: str, x: float, y: float, z: float, theta_deg: float = 0.0) -> None:
        """Put player ``unum`` of ``team`` at (x, y, z) m, facing ``theta_deg`` degrees."""
        self.send(move_agent_command(unum, team, x, y, z, theta_deg))

    def place_nao(self, team: str, unum: int, x: float, y: float, heading_deg: float, z: float = 0.4) -> None:
        """rcssserver3d: put a Nao at (x, y, z), facing ``heading_deg`` as beam/``myorien`` count it (0 = +x)."""
        _number(heading_deg, "heading")  # checked before the arithmetic
        self.move_agent(unum, team, x, y, z, float(heading_deg) - 90.0)

    def play_mode(self, mode: str) -> None:
        """``(playMode <mode>)``, e.g. ``PlayOn``, ``BeforeKickOff``."""
        self.send(f"(playMode {_name(mode, 'play mode')})")

    def ball(self, x: float, y: float, z: float) -> None:
        """``(ball (pos x y z))``."""
        self.send(f"(ball (pos {_number(x, 'x')} {_number(y, 'y')} {_number(z, 'z')}))")

    # --- the stream --------------------------------------------------------------------------

    def latest(self) -> str | None:
        """The newest message the server streamed to this monitor, if any yet."""
        return self._latest

    @property
    def received(self) -> int:
        """How many messages arrived so far."""
        return self._received

    def _read(self) -> None:
        decoder = FrameDecoder(resync=True)
        while not self._closed.is_set():
            try:
                chunk = self._sock.recv(1 << 16)
            except TimeoutError:
                continue
            except OSError as exc:
                self._error = f"connection lost: {exc.strerror or exc}"
                break
            if not chunk:
                self._error = "the server closed the connection"
                break
            self._keep(decoder, chunk)
        self._closed.set()

    def _keep(self, decoder: FrameDecoder, chunk: bytes) -> None:
        """Count the messages ``chunk`` completes and keep the newest; a non-UTF-8 frame is dropped alone."""
        data = chunk
        while True:
            try:
                for message in decoder.feed(data):
                    self._latest = message
                    self._received += 1
                return
            except ProtocolError:
                data = b""  # the bad frame is gone from the buffer (resync decoder): the frames after it still count

    def _why(self) -> str:
        return f" ({self._error})" if self._error else ""

    def close(self) -> None:
        """Stop reading and close the socket (idempotent)."""
        self._closed.set()
        self._reader.join(timeout=2 * _POLL_S + 1.0)
        with contextlib.suppress(OSError):
            self._sock.close()

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()
