"""The preset names: every shipped JSON description, found without importing NumPy."""

from __future__ import annotations

import subprocess
import sys
from importlib import resources

from gaitforge.robot.catalog import PRESET_DIR, preset_names


def test_the_names_are_the_shipped_files_sorted():
    folder = resources.files("gaitforge.robot").joinpath(PRESET_DIR)
    stems = {p.name[: -len(".json")] for p in folder.iterdir() if p.name.endswith(".json")}
    assert preset_names() == sorted(stems)
    assert {"nao", "nao-thesis", "nao-simspark"} <= set(preset_names())


def test_listing_the_presets_does_not_import_numpy():
    """The command line's help lists the presets, and --help must stay fast."""
    code = "import sys; from gaitforge.robot.catalog import preset_names; preset_names(); print('numpy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"
