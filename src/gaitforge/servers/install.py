"""Where the rcssserver3d build lives, and the errors of the server launcher.

``make rcssserver3d`` (the script :data:`BUILD_SCRIPT`) builds SimSpark +
rcssserver3d into ``${GAITFORGE_CACHE:-~/.cache/gaitforge}/rcssserver3d/<hash>/``
and points the link ``rcssserver3d/current`` at the last finished build. The
launcher finds the server, in this order:

1. ``$GAITFORGE_RCSSSERVER3D``: an install prefix (holding ``bin/rcssserver3d``)
   or the ``rcssserver3d`` binary itself;
2. ``<cache>/rcssserver3d/current``, if its ``.built-stamp`` exists;
3. the newest stamped build under ``<cache>/rcssserver3d/``.

A build folder counts only once its stamp file exists: the build script
writes it last, so a killed build is never used.
"""

from __future__ import annotations

import importlib.util
import os
from dataclasses import dataclass
from pathlib import Path

from gaitforge.errors import GaitforgeError

BUILD_SCRIPT = Path(__file__).with_name("build_rcssserver3d.sh")
"""The build recipe (bash); ``make rcssserver3d`` and ``python -m gaitforge.servers.build`` run it."""

STAMP = ".built-stamp"


class ServerLaunchError(GaitforgeError):
    """A server could not be started, or did not start listening in time."""


class ServerNotBuilt(ServerLaunchError):
    """rcssserver3d (or rcssservermj) is not installed where gaitforge looks for it."""


def cache_root() -> Path:
    """``$GAITFORGE_CACHE`` or ``~/.cache/gaitforge``."""
    env = os.environ.get("GAITFORGE_CACHE")
    return Path(env).expanduser() if env else Path.home() / ".cache" / "gaitforge"


@dataclass(frozen=True, slots=True)
class Rcssserver3dInstall:
    """One finished rcssserver3d build: its prefix and the facts its stamp file recorded."""

    prefix: Path
    stamp: dict[str, str]

    @property
    def binary(self) -> Path:
        return self.prefix / "bin" / "rcssserver3d"

    @property
    def spark_share(self) -> Path:
        """``share/simspark``: spark.rb."""
        return self.prefix / "share" / "simspark"

    @property
    def rcss_share(self) -> Path:
        """``share/rcssserver3d``: rcssserver3d.rb, naosoccersim.rb, rsg/."""
        return self.prefix / "share" / "rcssserver3d"


def _read_stamp(path: Path) -> dict[str, str]:
    out: dict[str, str] = {}
    for line in path.read_text(errors="replace").splitlines():
        key, sep, value = line.partition("=")
        if sep:
            out[key.strip()] = value.strip()
    return out


def find_rcssserver3d() -> Rcssserver3dInstall:
    """The rcssserver3d build to launch, or :class:`ServerNotBuilt` naming ``make rcssserver3d``."""
    env = os.environ.get("GAITFORGE_RCSSSERVER3D")
    if env:
        path = Path(env).expanduser()
        prefix = path.parent.parent if path.is_file() else path
        stamp = prefix.parent / STAMP
        install = Rcssserver3dInstall(prefix, _read_stamp(stamp) if stamp.is_file() else {})
        if not install.binary.is_file():
            raise ServerNotBuilt(f"GAITFORGE_RCSSSERVER3D={env!r} holds no bin/rcssserver3d")
        return install
    base = cache_root() / "rcssserver3d"
    candidates: list[Path] = []
    current = base / "current"
    if (current / STAMP).is_file():
        candidates.append(current.resolve())
    if base.is_dir():
        stamped = [p for p in base.iterdir() if p.is_dir() and not p.is_symlink() and (p / STAMP).is_file()]
        candidates += sorted(stamped, key=lambda p: (p / STAMP).stat().st_mtime, reverse=True)
    for root in candidates:
        install = Rcssserver3dInstall(root / "install", _read_stamp(root / STAMP))
        if install.binary.is_file():
            return install
    raise ServerNotBuilt(
        f"rcssserver3d is not built (no finished build under {base}): run `make rcssserver3d` "
        "(or `python -m gaitforge.servers.build`), or set GAITFORGE_RCSSSERVER3D to an install prefix"
    )


def find_rcssservermj() -> Path:
    """Where PyPI's rcsssmj is installed for this Python (the launcher runs it with ``sys.executable``)."""
    spec = importlib.util.find_spec("rcsssmj")
    if spec is None or spec.origin is None:
        raise ServerNotBuilt("rcssservermj is not installed: pip install 'gaitforge[rcss]' (PyPI rcsssmj==0.2.1)")
    return Path(spec.origin).parent
