"""Child processes that cannot outlive their parent (SIGKILL, process group, PR_SET_PDEATHSIG), and free ports."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from gaitforge.servers.process import ChildProcess, free_ports, pid_alive, spawn


def _wait_gone(pid: int, seconds: float = 10.0) -> bool:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if not pid_alive(pid):
            return True
        time.sleep(0.02)
    return False


def _sleeper(tmp_path: Path, code: str = "import time; print('up', flush=True); time.sleep(60)") -> ChildProcess:
    return spawn([sys.executable, "-c", code], cwd=tmp_path, env={"PATH": os.environ.get("PATH", "")},
                 log_path=tmp_path / "child.log")  # fmt: skip


def test_free_ports_are_distinct_and_bindable() -> None:
    ports = free_ports(4)
    assert len(set(ports)) == 4 and all(1024 <= p < 65536 for p in ports)


def test_spawn_runs_in_its_folder_with_exactly_the_environment(tmp_path: Path) -> None:
    code = "import os; print(os.getcwd()); print(sorted(os.environ)); print(os.getpgid(0) == os.getpid())"
    child = _sleeper(tmp_path, code)
    child.popen.wait(10)
    cwd, names, own_group = child.log_tail(3).splitlines()
    assert Path(cwd) == tmp_path and own_group == "True"  # setsid: the child leads its own group
    assert "PATH" in names and "HOME" not in names  # nothing of this process's environment leaks in
    assert not child.alive() and child.returncode == 0


def test_kill_ends_the_child_and_its_group_and_is_idempotent(tmp_path: Path) -> None:
    # The child starts a grandchild in its (the child's own) process group; kill() ends both.
    code = textwrap.dedent("""
        import subprocess, sys, time
        grandchild = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
        print(grandchild.pid, flush=True)
        time.sleep(60)
    """)
    child = _sleeper(tmp_path, code)
    deadline = time.monotonic() + 10
    while not child.log_tail(1).strip().isdigit() and time.monotonic() < deadline:
        time.sleep(0.02)
    grandchild = int(child.log_tail(1))
    assert child.alive() and pid_alive(child.pid) and pid_alive(grandchild)
    child.kill()
    assert not child.alive() and child.returncode == -9
    assert _wait_gone(grandchild, 5.0), "the grandchild in the server's group survived kill()"
    child.kill()  # again: nothing left, no error


def test_the_child_dies_with_its_parent(tmp_path: Path) -> None:
    """A parent that spawns a child and is SIGKILLed: the kernel's death signal ends the child."""
    parent_code = textwrap.dedent(f"""
        import sys, time
        from pathlib import Path
        from gaitforge.servers.process import spawn
        child = spawn([sys.executable, "-c", "import time; time.sleep(60)"], cwd=Path({str(tmp_path)!r}),
                      env={{}}, log_path=Path({str(tmp_path / 'c.log')!r}))
        print(child.pid, flush=True)
        time.sleep(60)
    """)
    parent = subprocess.Popen([sys.executable, "-c", parent_code], stdout=subprocess.PIPE, text=True)
    try:
        line = parent.stdout.readline() if parent.stdout else ""
        assert line.strip().isdigit(), f"the parent printed no child pid (exit status {parent.poll()})"
        child = int(line)
        assert pid_alive(child)
        parent.kill()
        parent.wait(10)
        assert _wait_gone(child, 5.0), f"the child (pid {child}) outlived its killed parent"
    finally:
        if parent.poll() is None:
            parent.kill()
            parent.wait(10)


def test_pid_alive_tells_running_reaped_and_zombie_processes() -> None:
    assert pid_alive(os.getpid())
    done = subprocess.Popen([sys.executable, "-c", "pass"])
    deadline = time.monotonic() + 10
    while pid_alive(done.pid) and time.monotonic() < deadline:  # exited, not yet reaped: a zombie is not alive
        time.sleep(0.02)
    assert not pid_alive(done.pid)
    done.wait()
    assert not pid_alive(done.pid)


def test_log_tail_of_a_missing_log_is_empty(tmp_path: Path) -> None:
    child = _sleeper(tmp_path, "pass")
    child.popen.wait(10)
    (tmp_path / "child.log").unlink()
    assert child.log_tail() == ""


@pytest.mark.parametrize("lines", [1, 3])
def test_log_tail_keeps_the_last_lines(tmp_path: Path, lines: int) -> None:
    child = _sleeper(tmp_path, "import sys\nfor i in range(5): print(i, flush=True)\nprint('err', file=sys.stderr)")
    child.popen.wait(10)
    assert child.log_tail(lines).splitlines() == ["0", "1", "2", "3", "4", "err"][-lines:]
