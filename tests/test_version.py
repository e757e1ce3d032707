"""The version: one place, read the same from the package, the module and the installed metadata."""

from __future__ import annotations

import re
import subprocess
import sys
from importlib import metadata

import gaitforge
from gaitforge.version import __version__


def test_the_version_is_a_release_number_and_the_packages_own():
    assert re.fullmatch(r"\d+\.\d+\.\d+", __version__)
    assert gaitforge.__version__ == __version__
    assert metadata.version("gaitforge") == __version__


def test_reading_it_imports_nothing_else_of_the_package():
    code = "import sys, gaitforge.version; print(sorted(m for m in sys.modules if m.startswith('gaitforge')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "['gaitforge', 'gaitforge.errors', 'gaitforge.version']"
