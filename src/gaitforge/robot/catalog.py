"""The robot presets shipped with gaitforge, by name (no NumPy: the CLI's help lists them)."""

from __future__ import annotations

from importlib import resources

PRESET_DIR = "presets"


def preset_names() -> list[str]:
    """Names of the robot presets shipped with gaitforge."""
    folder = resources.files("gaitforge.robot").joinpath(PRESET_DIR)
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".json"))
