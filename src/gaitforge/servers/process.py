"""Child processes that cannot outlive their parent, and free loopback ports.

:func:`spawn` starts a server so that it dies with the Python process that
started it, however that process ends:

- normally: :meth:`ChildProcess.kill` (SIGKILL of the child's own pid, then of
  its process group, which :func:`spawn` made its own with ``setsid`` so the
  group holds only the server and anything it started);
- killed (SIGKILL, a crash, the OOM killer): the kernel sends the child
  SIGKILL itself, because the child asked for it with
  ``prctl(PR_SET_PDEATHSIG, SIGKILL)`` between fork and exec. The request
  survives ``exec`` and is checked against a race: if the parent was already
  gone when the child made it, the child kills itself at once.

Caveat (Linux semantics): the death signal fires when the *thread* that
forked the child exits, not only the process. Start servers from a thread
that lives as long as you need them (the main thread, or a worker's own).
On systems without ``prctl`` (not Linux) only the explicit kill applies.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import os
import signal
import socket
import subprocess
import sys
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

PR_SET_PDEATHSIG = 1


def _libc_prctl() -> Callable[..., int] | None:
    """libc's prctl, loaded once in the parent (loading it after fork is not async-signal-safe)."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
    except OSError:
        return None
    return libc.prctl  # type: ignore[no-any-return]


_PRCTL = _libc_prctl()


def _die_with(parent_pid: int) -> Callable[[], None]:
    """The ``preexec_fn``: a new session, the death signal, and the race check."""

    def preexec() -> None:
        os.setsid()
        if _PRCTL is not None:
            _PRCTL(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        # The parent may have died before prctl took effect: then no signal will ever come.
        if os.getppid() != parent_pid:
            os.kill(os.getpid(), signal.SIGKILL)

    return preexec


class ChildProcess:
    """A spawned server process: its pid, liveness, and a kill that always works."""

    def __init__(self, popen: subprocess.Popen[bytes], log_path: Path) -> None:
        self.popen = popen
        self.pid = popen.pid
        self.log_path = log_path

    def alive(self) -> bool:
        """Whether the process is still running (a zombie counts as gone)."""
        return self.popen.poll() is None

    @property
    def returncode(self) -> int | None:
        return self.popen.poll()

    def kill(self, timeout: float = 10.0) -> None:
        """SIGKILL the server's own pid, then its process group; reap it. Idempotent.

        rcssserver3d ignores SIGTERM, so there is no polite first step. The
        group kill catches anything the server started itself; the group is
        the server's own (``setsid`` in :func:`spawn`), never the caller's.
        """
        if self.popen.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.kill(self.pid, signal.SIGKILL)
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(self.pid, signal.SIGKILL)
        with contextlib.suppress(subprocess.TimeoutExpired):
            self.popen.wait(timeout)

    def log_tail(self, lines: int = 20) -> str:
        """The last ``lines`` lines of the server's output (stdout and stderr together)."""
        try:
            text = self.log_path.read_text(errors="replace")
        except OSError:
            return ""
        return "\n".join(text.splitlines()[-lines:])


def spawn(argv: Sequence[str], *, cwd: Path, env: Mapping[str, str], log_path: Path) -> ChildProcess:
    """Start ``argv`` in ``cwd`` with exactly ``env``, output to ``log_path``; it dies with this process."""
    with log_path.open("wb") as log:
        popen = subprocess.Popen(
            list(argv), cwd=cwd, env=dict(env), stdin=subprocess.DEVNULL, stdout=log,
            stderr=subprocess.STDOUT, preexec_fn=_die_with(os.getpid()), close_fds=True,  # noqa: PLW1509
            # (PR_SET_PDEATHSIG must be set between fork and exec; the hook is three system calls)
        )  # fmt: skip
    return ChildProcess(popen, log_path)


def free_ports(count: int) -> list[int]:
    """``count`` distinct TCP ports that were free on 127.0.0.1 a moment ago.

    All are held open together while choosing, so they differ; another
    process may still take one before the server binds it, which the
    launcher detects and retries.
    """
    probes: list[socket.socket] = []
    try:
        for _ in range(count):
            probe = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
            probe.bind(("127.0.0.1", 0))
            probes.append(probe)
        return [int(p.getsockname()[1]) for p in probes]
    finally:
        for probe in probes:
            probe.close()


def pid_alive(pid: int) -> bool:
    """Whether a process with this pid exists and is not a zombie (Linux: /proc; else kill 0)."""
    stat = Path(f"/proc/{pid}/stat")
    if stat.parent.parent.is_dir() and Path("/proc/self").exists():
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            return False
        return fields[0] != "Z"
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
