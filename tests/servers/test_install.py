"""Where the rcssserver3d build is found (env, ``current`` link, newest stamp), and rcssservermj's package."""

from __future__ import annotations

import importlib.util
import os
from pathlib import Path

import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.servers import install
from gaitforge.servers.install import (
    STAMP,
    ServerLaunchError,
    ServerNotBuilt,
    cache_root,
    find_rcssserver3d,
    find_rcssservermj,
)


def _build(base: Path, name: str, stamp: str | None = "recipe=1\nsource = x.tar.gz\n", mtime: float = 0.0) -> Path:
    """A build ``base/name`` with an executable ``install/bin/rcssserver3d``; stamped unless ``stamp`` is None."""
    root = base / name
    binary = root / "install" / "bin" / "rcssserver3d"
    binary.parent.mkdir(parents=True)
    binary.write_text("#!/bin/sh\n")
    binary.chmod(0o755)
    if stamp is not None:
        (root / STAMP).write_text(stamp)
        if mtime:
            os.utime(root / STAMP, (mtime, mtime))
    return root


@pytest.fixture
def cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """An empty cache (``$GAITFORGE_CACHE``) and no ``$GAITFORGE_RCSSSERVER3D``; returns its rcssserver3d folder."""
    monkeypatch.setenv("GAITFORGE_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv("GAITFORGE_RCSSSERVER3D", raising=False)
    base = tmp_path / "cache" / "rcssserver3d"
    base.mkdir(parents=True)
    return base


def test_the_errors_are_one_line_gaitforge_errors() -> None:
    assert issubclass(ServerNotBuilt, ServerLaunchError) and issubclass(ServerLaunchError, GaitforgeError)


def test_cache_root_is_the_environment_or_the_home_cache(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("GAITFORGE_CACHE", str(tmp_path / "c"))
    assert cache_root() == tmp_path / "c"
    monkeypatch.delenv("GAITFORGE_CACHE")
    monkeypatch.setenv("HOME", str(tmp_path))
    assert cache_root() == tmp_path / ".cache" / "gaitforge"


def test_no_build_names_make(cache: Path) -> None:
    _build(cache, "unfinished", stamp=None)  # a killed build (no stamp) is never used
    with pytest.raises(ServerNotBuilt, match=r"rcssserver3d is not built .*run `make rcssserver3d`"):
        find_rcssserver3d()


def test_the_current_link_wins_and_its_stamp_is_read(cache: Path) -> None:
    newer = _build(cache, "bbbb", mtime=2e9)
    older = _build(cache, "aaaa", stamp="recipe = 7\nno equals sign here\n", mtime=1e9)
    (cache / "current").symlink_to(older)
    found = find_rcssserver3d()
    assert found.prefix == older.resolve() / "install" and found.stamp == {"recipe": "7"}
    assert found.binary.is_file() and found.rcss_share == found.prefix / "share" / "rcssserver3d"
    (cache / "current").unlink()
    assert find_rcssserver3d().prefix == newer / "install"  # without the link: the newest stamp


def test_the_environment_names_a_prefix_or_the_binary(cache: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    root = _build(cache.parent / "elsewhere", "b1", stamp="recipe=3\n")
    for given in (root / "install", root / "install" / "bin" / "rcssserver3d"):
        monkeypatch.setenv("GAITFORGE_RCSSSERVER3D", str(given))
        found = find_rcssserver3d()
        assert found.prefix == root / "install" and found.stamp == {"recipe": "3"}
    monkeypatch.setenv("GAITFORGE_RCSSSERVER3D", str(cache / "nowhere"))
    with pytest.raises(ServerNotBuilt, match=r"GAITFORGE_RCSSSERVER3D=.*nowhere.* holds no bin/rcssserver3d"):
        find_rcssserver3d()


def test_rcssservermj_is_the_installed_package(monkeypatch: pytest.MonkeyPatch) -> None:
    if importlib.util.find_spec("rcsssmj") is not None:  # the optional extra "rcss"
        assert (find_rcssservermj() / "__init__.py").is_file()
    real = importlib.util.find_spec
    monkeypatch.setattr(install.importlib.util, "find_spec", lambda n, *a: None if n == "rcsssmj" else real(n, *a))
    with pytest.raises(ServerNotBuilt, match=r"rcssservermj is not installed: pip install 'gaitforge\[rcss\]'"):
        find_rcssservermj()
