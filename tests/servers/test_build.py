"""The rcssserver3d build: the recipe (``build_rcssserver3d.sh``) and ``python -m gaitforge.servers.build``.

No real build here (``make rcssserver3d`` does that, 10 minutes): a stamped
build is reused at once, a bad source is a one-line failure, and a failing
configure step names itself and shows its log.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
from pathlib import Path

import pytest

from gaitforge.servers import build
from gaitforge.servers.install import BUILD_SCRIPT


def _stamped_build(tmp_path: Path) -> tuple[Path, str]:
    """A fake source and a finished (stamped) build of it in a cache under ``tmp_path``."""
    source = tmp_path / "src.tar"
    source.write_bytes(b"not really a tarball")
    digest = hashlib.sha256(source.read_bytes()).hexdigest()[:16]
    folder = tmp_path / "cache" / "rcssserver3d" / digest
    (folder / "install" / "bin").mkdir(parents=True)
    binary = folder / "install" / "bin" / "rcssserver3d"
    binary.write_text("#!/bin/sh\n")
    binary.chmod(0o755)
    (folder / ".built-stamp").write_text("recipe=1\n")
    return source, digest


def test_the_recipe_ships_beside_the_module() -> None:
    assert BUILD_SCRIPT.is_file() and BUILD_SCRIPT.name == "build_rcssserver3d.sh"
    assert BUILD_SCRIPT.read_text().startswith("#!")


def test_build_script_reuses_a_finished_build(tmp_path: Path) -> None:
    """A stamped build for the same source hash is reused at once; a bad source is a one-line failure."""
    source, digest = _stamped_build(tmp_path)
    env = {**os.environ, "GAITFORGE_CACHE": str(tmp_path / "cache")}
    done = subprocess.run(["bash", str(BUILD_SCRIPT), str(source)], env=env, capture_output=True, text=True,
                          timeout=60)  # fmt: skip
    assert done.returncode == 0 and "already built" in done.stdout and digest in done.stdout, done.stderr
    bad = subprocess.run(["bash", str(BUILD_SCRIPT), str(tmp_path / "missing.tar.gz")], env=env, capture_output=True,
                         text=True, timeout=60)  # fmt: skip
    assert bad.returncode == 1 and "missing.tar.gz' does not exist" in bad.stderr


def test_a_failed_build_prints_the_reason_and_the_log_tail(tmp_path: Path) -> None:
    """A source whose CMake configure fails: exit 1, the step named, the log's tail shown, no stamp."""
    source = tmp_path / "checkout"
    for rel in ("spark/plugin", "rcssserver3d", "spark/lib/oxygen/simulationserver"):
        (source / rel).mkdir(parents=True)
    broken = "cmake_minimum_required(VERSION 3.5)\nproject(x C)\nthis_is_not_cmake(\n"  # no closing parenthesis
    (source / "spark" / "CMakeLists.txt").write_text(broken)
    (source / "spark" / "plugin" / "CMakeLists.txt").write_text("")
    (source / "rcssserver3d" / "CMakeLists.txt").write_text("")
    (source / "spark/lib/oxygen/simulationserver/netcontrol.cpp").write_text(
        "#include <cerrno>\n    mLocalAddr  = Addr(INADDR_ANY, INADDR_ANY);\n"
    )
    env = {**os.environ, "GAITFORGE_CACHE": str(tmp_path / "cache")}
    done = subprocess.run(["bash", str(BUILD_SCRIPT), str(source)], env=env, capture_output=True, text=True,
                          timeout=120)  # fmt: skip
    if "missing Debian packages" in done.stderr:
        pytest.fail(f"the build's Debian packages are not installed: {done.stderr.strip()}", pytrace=False)
    assert done.returncode == 1
    assert "build failed: spark cmake failed" in done.stderr
    assert "---- last 40 lines of" in done.stderr and "Parse error" in done.stderr  # CMake's own words
    assert not list((tmp_path / "cache" / "rcssserver3d").glob("*/.built-stamp"))


@pytest.mark.parametrize("argv", [["a.tar.gz", "b.tar.gz"], ["--jobs"]])
def test_the_command_takes_at_most_one_source(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert build.main(argv) == 2
    assert capsys.readouterr().err.strip() == "usage: python -m gaitforge.servers.build [SOURCE]"


def test_the_command_runs_the_recipe_and_returns_its_status(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                            capfd: pytest.CaptureFixture[str]) -> None:  # fmt: skip
    source, digest = _stamped_build(tmp_path)
    monkeypatch.setenv("GAITFORGE_CACHE", str(tmp_path / "cache"))
    assert build.main([str(source)]) == 0
    assert digest in capfd.readouterr().out
    assert build.main([str(tmp_path / "missing.tar.gz")]) == 1
    assert "does not exist" in capfd.readouterr().err
