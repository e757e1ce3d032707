"""Private, throw-away instances of rcssserver3d and rcssservermj.

>>> with launch("rcssserver3d", ground_truth=True, referee=False) as server:  # doctest: +SKIP
...     agent = Connection.connect(port=server.agent_port)
...     ...

:func:`launch` starts one server on free loopback ports in its own temporary
folder, waits until it accepts connections, and returns a :class:`Server`;
leaving the ``with`` block (or :meth:`Server.stop`, or the end of the Python
process, even by SIGKILL) ends it. What each instance gets:

rcssserver3d (the build of ``make rcssserver3d``, see :mod:`gaitforge.servers.install`)
    A private ``HOME`` whose ``.simspark/`` holds edited copies of the
    installed ``spark.rb``, ``rcssserver3d.rb`` and ``naosoccersim.rb`` (the
    server prefers those copies over the installed ones): sync mode
    (``$agentSyncMode = true``: one cycle per ``(syn)`` from every agent), no
    real-time pacing (``$enableRealTimeMode = false``), the single-threaded
    loop (``$threadedAgentControl = false``, ``$serverMultiThreadedMode =
    false``; the threaded one crashes with Ruby 3.1), and the chosen ports.
    ``referee=False`` leaves ``SoccerRuleAspect`` (and its monitor item) out:
    the play mode stays BeforeKickOff, no one is repositioned, beams work.
    ``beam_noise=False`` sets ``BeamNoiseXY`` and ``BeamNoiseAngle`` to 0
    (the server adds up to ±0.05 m and ±10° to every ``(beam x y θ)``
    otherwise), so a roll-out starts exactly where its seed says.
    ``ground_truth=True`` adds ``.simspark/rsg/agent/nao/naoneckhead.rsg``, a
    copy with ``(setSenseMyPos true)``, ``(setSenseMyOrien true)`` and
    ``(setSenseBallPos true)``: every ``See`` (every third cycle) then carries
    ``(mypos x y z)`` (the head's position, field frame, m), ``(myorien θ)``
    (its heading, degrees) and ``(ballpos x y z)``, read by
    :mod:`gaitforge.rcss.perception` into ``Vision.my_pos``, ``my_orien_rad``
    and ``ball_pos``.
    The sockets bind to 127.0.0.1 (the build's ``SPARK_BIND_ADDRESS`` default).

rcssservermj (PyPI rcsssmj)
    ``--host 127.0.0.1 --sync --no-realtime --no-render`` on the chosen ports,
    in its folder (it writes ``console.log`` there). Ground truth is always
    on (``torso_pos`` / ``torso_quat``); ``referee=False`` swaps in a referee
    that only keeps the clock (:mod:`gaitforge.servers.rcssservermj_entry`).

Readiness: both ports are listening (checked in ``/proc/net/tcp`` where it
exists, so no probe connection reaches the server; else by connecting), and
for rcssservermj its log says the update loop runs (it crashes on an
``init`` that arrives earlier). A port taken by someone else between choosing
and binding makes the start fail; :func:`launch` then retries on new ports.
"""

from __future__ import annotations

import atexit
import contextlib
import os
import re
import shutil
import socket
import sys
import tempfile
import threading
import time
import weakref
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType
from typing import Literal, Self

from gaitforge.servers.install import (
    ServerLaunchError,
    ServerNotBuilt,
    find_rcssserver3d,
    find_rcssservermj,
)
from gaitforge.servers.process import ChildProcess, free_ports, spawn

ServerKind = Literal["rcssserver3d", "rcssservermj"]
KINDS: tuple[str, ...] = ("rcssserver3d", "rcssservermj")
HOST = "127.0.0.1"

_LIVE: weakref.WeakSet[Server] = weakref.WeakSet()
_LIVE_LOCK = threading.Lock()


@dataclass(eq=False)
class Server:
    """A running private server. ``with`` it, or call :meth:`stop` (idempotent)."""

    kind: str
    agent_port: int
    monitor_port: int
    folder: Path
    process: ChildProcess
    ground_truth: bool
    referee: bool
    start_seconds: float
    beam_noise: bool = True
    host: str = HOST
    keep_folder: bool = False
    _stopped: bool = field(default=False, repr=False)

    @property
    def pid(self) -> int:
        """The server's own process id."""
        return self.process.pid

    def alive(self) -> bool:
        """Whether the server process is still running."""
        return self.process.alive()

    def log_tail(self, lines: int = 20) -> str:
        """The last lines of the server's own output."""
        return self.process.log_tail(lines)

    def stop(self) -> None:
        """SIGKILL the server (its own pid, then its own process group), reap it, remove its folder."""
        if self._stopped:
            return
        self._stopped = True
        self.process.kill()
        with _LIVE_LOCK:
            _LIVE.discard(self)
        if not self.keep_folder:
            shutil.rmtree(self.folder, ignore_errors=True)

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.stop()

    def __del__(self) -> None:  # a Server dropped without stop(): still never leave the process behind
        with contextlib.suppress(Exception):
            if not self._stopped:
                self.process.kill(timeout=1.0)


def live_servers() -> list[Server]:
    """The servers this process launched and has not stopped yet (dead or alive)."""
    with _LIVE_LOCK:
        return list(_LIVE)


@atexit.register
def _stop_all() -> None:
    """At interpreter exit, stop every server still running (a crash or SIGKILL: PDEATHSIG does it)."""
    with _LIVE_LOCK:
        live = list(_LIVE)
    for server in live:
        server.stop()


def launch(
    kind: str,
    *,
    ground_truth: bool = False,
    referee: bool = False,
    beam_noise: bool = True,
    timeout: float = 60.0,
    folder: Path | str | None = None,
    attempts: int = 3,
) -> Server:
    """Start a private ``kind`` server ("rcssserver3d" or "rcssservermj") and return it once it listens.

    ``ground_truth``, ``referee``, ``beam_noise``: see the module docstring
    (``beam_noise`` and ``ground_truth`` matter to rcssserver3d only:
    rcssservermj always sends ``torso_pos``/``torso_quat`` and beams exactly).
    ``folder``: where its HOME, scripts and log go (default: a new temporary
    folder, removed on stop; a given folder is kept). ``timeout``: seconds to
    wait for the ports per attempt. Raises :class:`ServerNotBuilt` when the
    server is not installed (naming ``make rcssserver3d``) and
    :class:`ServerLaunchError` with the log's tail when it does not start.
    """
    if kind not in KINDS:
        raise ServerLaunchError(f"unknown server {kind!r}: expected one of {', '.join(KINDS)}")
    if timeout <= 0:
        raise ServerLaunchError(f"launch timeout must be positive, got {timeout!r}")
    if attempts < 1:
        raise ServerLaunchError(f"launch attempts must be at least 1, got {attempts!r}")
    keep = folder is not None
    base = Path(folder) if folder is not None else Path(tempfile.mkdtemp(prefix=f"gaitforge-{kind}-"))
    base.mkdir(parents=True, exist_ok=True)
    failure = ""
    try:
        for attempt in range(attempts):
            here = base / f"try{attempt}" if attempt else base
            here.mkdir(parents=True, exist_ok=True)
            agent_port, monitor_port = free_ports(2)
            started = time.monotonic()
            if kind == "rcssserver3d":
                process = _start_rcssserver3d(here, agent_port, monitor_port, ground_truth, referee, beam_noise)
            else:
                process = _start_rcssservermj(here, agent_port, monitor_port, referee)
            server = Server(kind, agent_port, monitor_port, base, process, ground_truth, referee, 0.0,
                            beam_noise=beam_noise, keep_folder=keep)  # fmt: skip
            with _LIVE_LOCK:
                _LIVE.add(server)
            failure = _wait_ready(server, here, timeout)
            if not failure:
                server.start_seconds = time.monotonic() - started
                return server
            server.keep_folder = True  # the caller's folder, or the base removed below
            server.stop()
            if _PORT_RACE not in failure and "in use" not in failure:
                break  # not a port race: another try would fail the same way
    except BaseException:
        if not keep:
            shutil.rmtree(base, ignore_errors=True)
        raise
    if not keep:
        shutil.rmtree(base, ignore_errors=True)
    raise ServerLaunchError(failure)


# --- rcssserver3d ------------------------------------------------------------------------------

#: (file, pattern, replacement) edits of the installed init scripts, each of which must apply once.
def _spark_edits(agent_port: int, monitor_port: int) -> list[tuple[str, str, str]]:
    return [
        ("spark.rb", r"^\$agentPort\s*=.*$", f"$agentPort = {agent_port}"),
        ("spark.rb", r"^\$serverPort\s*=.*$", f"$serverPort = {monitor_port}"),
        ("spark.rb", r"^\$agentSyncMode\s*=.*$", "$agentSyncMode = true"),
        ("spark.rb", r"^\$threadedAgentControl\s*=.*$", "$threadedAgentControl = false"),
        ("spark.rb", r"^\$serverMultiThreadedMode\s*=.*$", "$serverMultiThreadedMode = false"),
        ("rcssserver3d.rb", r"^\$enableRealTimeMode\s*=.*$", "$enableRealTimeMode = false"),
        ("rcssserver3d.rb", r"^\$enableInternalMonitor\s*=.*$", "$enableInternalMonitor = false"),
    ]


_REFEREE_LINES = (
    r"^(\s*)(gameControlServer\.initControlAspect\('SoccerRuleAspect'\))",
    r"^(\s*)(monitorServer\.registerMonitorItem\('SoccerRuleItem'\))",
)
_SENSE_LINES = (r"\(setSenseMyPos false\)", r"\(setSenseMyOrien false\)", r"\(setSenseBallPos false\)")


def _edit(text: str, pattern: str, replacement: str, what: str) -> str:
    new, count = re.subn(pattern, replacement, text, flags=re.MULTILINE)
    if count != 1:
        raise ServerLaunchError(f"cannot configure rcssserver3d: {what} matched {count} times, expected once")
    return new


def prepare_rcssserver3d_home(
    home: Path, agent_port: int, monitor_port: int, *, ground_truth: bool, referee: bool, beam_noise: bool = True
) -> Path:
    """Write the private ``home/.simspark/`` (edited init scripts, ground-truth rsg); return ``home``."""
    install = find_rcssserver3d()
    dot = home / ".simspark"
    dot.mkdir(parents=True, exist_ok=True)
    sources = {
        "spark.rb": install.spark_share / "spark.rb",
        "rcssserver3d.rb": install.rcss_share / "rcssserver3d.rb",
        "naosoccersim.rb": install.rcss_share / "naosoccersim.rb",
    }
    texts: dict[str, str] = {}
    for name, path in sources.items():
        if not path.is_file():
            raise ServerNotBuilt(
                f"the rcssserver3d build at {install.prefix} lacks {path.name}: rerun `make rcssserver3d`"
            )
        texts[name] = path.read_text()
    for name, pattern, replacement in _spark_edits(agent_port, monitor_port):
        texts[name] = _edit(texts[name], pattern, replacement, f"{name}: {pattern}")
    if not referee:
        for pattern in _REFEREE_LINES:
            texts["naosoccersim.rb"] = _edit(texts["naosoccersim.rb"], pattern, r"\1# (gaitforge: referee off) \2",
                                             f"naosoccersim.rb: {pattern}")  # fmt: skip
    if not beam_noise:
        for var in ("BeamNoiseXY", "BeamNoiseAngle"):
            texts["naosoccersim.rb"] = _edit(texts["naosoccersim.rb"], rf"^addSoccerVar\('{var}',\s*[-0-9.eE+]+\)",
                                             f"addSoccerVar('{var}', 0.0)", f"naosoccersim.rb: {var}")  # fmt: skip
    for name, text in texts.items():
        (dot / name).write_text(text)
    if ground_truth:
        rsg = install.rcss_share / "rsg" / "agent" / "nao" / "naoneckhead.rsg"
        if not rsg.is_file():
            raise ServerNotBuilt(f"the rcssserver3d build at {install.prefix} lacks {rsg}: rerun `make rcssserver3d`")
        text = rsg.read_text()
        for pattern in _SENSE_LINES:
            on = pattern.replace("false", "true").replace("\\", "")
            text = _edit(text, pattern, on, f"naoneckhead.rsg: {pattern}")
        target = dot / "rsg" / "agent" / "nao"
        target.mkdir(parents=True, exist_ok=True)
        (target / "naoneckhead.rsg").write_text(text)
    return home


def _start_rcssserver3d(
    here: Path, agent_port: int, monitor_port: int, ground_truth: bool, referee: bool, beam_noise: bool
) -> ChildProcess:
    install = find_rcssserver3d()
    home = prepare_rcssserver3d_home(here / "home", agent_port, monitor_port, ground_truth=ground_truth,
                                     referee=referee, beam_noise=beam_noise)  # fmt: skip
    env = {
        "HOME": str(home),
        "PATH": os.environ.get("PATH", "/usr/bin:/bin"),
        "LANG": "C.UTF-8",
        "SPARK_BIND_ADDRESS": HOST,
    }
    argv = [str(install.binary), "--agent-port", str(agent_port), "--server-port", str(monitor_port)]
    # cwd = HOME: the server resolves relative resource names against the working folder first.
    return spawn(argv, cwd=home, env=env, log_path=here / "server.log")


# --- rcssservermj ------------------------------------------------------------------------------


def _start_rcssservermj(here: Path, agent_port: int, monitor_port: int, referee: bool) -> ChildProcess:
    find_rcssservermj()  # a clear error when rcsssmj is not installed
    argv = [sys.executable, "-m", "gaitforge.servers.rcssservermj_entry", "--host", HOST, "--aport", str(agent_port),
            "--mport", str(monitor_port), "--sync", "--no-realtime", "--no-render"]  # fmt: skip
    if not referee:
        argv.append("--gaitforge-no-referee")
    env = dict(os.environ)
    env["HOME"] = str(here)
    return spawn(argv, cwd=here, env=env, log_path=here / "server.log")


# --- readiness ---------------------------------------------------------------------------------


def _wait_ready(server: Server, here: Path, timeout: float) -> str:
    """'' once the server is ready, else why not (with its log's tail)."""
    deadline = time.monotonic() + timeout
    ports = (server.agent_port, server.monitor_port)
    console = here / "console.log"
    while time.monotonic() < deadline:
        if not server.alive():
            return (f"{server.kind} exited with status {server.process.returncode} before listening on "
                    f"{HOST}:{server.agent_port}; its output ends:\n{_tail(server, console)}")  # fmt: skip
        states = [port_state(port, server.pid) for port in ports]
        # Another process listens on a chosen port: the server cannot have it (rcssserver3d does not
        # even say so; it runs on without that socket).
        if "other" in states or "failed to bind" in server.log_tail(200):
            taken = [port for port, state in zip(ports, states) if state == "other"] or list(ports)
            return (f"{server.kind} {_PORT_RACE} {taken}: another process took them meanwhile; its output ends:\n"
                    f"{_tail(server, console)}")  # fmt: skip
        if all(state == "ours" for state in states):
            if server.kind != "rcssservermj":
                return ""
            if console.exists() and "update loop" in console.read_text(errors="replace"):
                time.sleep(0.5)  # rcsssmj 0.2.1 crashes on an init before its first step
                return ""
        time.sleep(0.05)
    return (f"{server.kind} did not listen on {HOST}:{server.agent_port} within {timeout:.0f} s; its output ends:\n"
            f"{_tail(server, console)}")  # fmt: skip


def _tail(server: Server, console: Path) -> str:
    text = server.log_tail(20)
    if console.exists():
        text += "\n" + "\n".join(console.read_text(errors="replace").splitlines()[-10:])
    return text.strip() or "(nothing)"


_PORT_RACE = "could not bind its ports"


def port_state(port: int, pid: int) -> str:
    """Who listens on 127.0.0.1:``port``: ``"ours"`` (process ``pid``), ``"other"``, or ``"none"``.

    On Linux: the LISTEN rows for the port in ``/proc/net/tcp``, matched by
    socket inode against ``pid``'s open files, so another process that won the
    race for the port is told apart (and no probe connection reaches the
    server). Elsewhere: ``"ours"`` if a connection succeeds, else ``"none"``.
    """
    table = Path("/proc/net/tcp")
    if table.exists():
        want = f":{port:04X}"
        try:
            inodes = set()
            for line in table.read_text().splitlines()[1:]:
                fields = line.split()
                # local address (hex ip:port), state 0A = LISTEN; 0100007F = 127.0.0.1, 00000000 = any
                if fields[3] == "0A" and fields[1].endswith(want) and fields[1][:8] in ("0100007F", "00000000"):
                    inodes.add(f"socket:[{fields[9]}]")
            if not inodes:
                return "none"
            for fd in Path(f"/proc/{pid}/fd").iterdir():
                with contextlib.suppress(OSError):
                    if os.readlink(fd) in inodes:
                        return "ours"
            return "other"
        except (OSError, IndexError):
            pass
    with contextlib.suppress(OSError), socket.create_connection((HOST, port), timeout=0.5):
        return "ours"
    return "none"
