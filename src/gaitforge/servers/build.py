"""``python -m gaitforge.servers.build [SOURCE]``: build rcssserver3d (what ``make rcssserver3d`` runs).

SOURCE (or ``$RCSS_SOURCE``): a SimSpark tarball or checkout; default the
vendored ``../shared/vendor/simspark-spl-*.tar.gz`` beside the clone. The
recipe is :data:`gaitforge.servers.install.BUILD_SCRIPT` (bash); see its
header for the cache layout, the patches and the Debian packages.
"""

from __future__ import annotations

import subprocess
import sys

from gaitforge.servers.install import BUILD_SCRIPT


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) > 1 or (args and args[0].startswith("-")):
        print("usage: python -m gaitforge.servers.build [SOURCE]", file=sys.stderr)
        return 2
    return subprocess.call(["bash", str(BUILD_SCRIPT), *args])


if __name__ == "__main__":
    sys.exit(main())
