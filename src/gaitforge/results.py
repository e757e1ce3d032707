"""The output-folder conventions shared by every command.

Each command writes into its ``--out`` folder:

* ``gait.json`` — the gait file that reproduces the run (:func:`gaitforge.plan.save_gait`);
* ``summary.json`` — its results: always ``command``, ``gaitforge`` (version),
  ``robot`` and ``files`` (what it wrote), then the command's own keys (each
  issue adds its own: ``plan`` writes ``steps``, ``duration_s``, ``distance_m``…).

Summaries hold no clock time except where a command reports ``wall_s``, so the
same inputs and seed give the same files.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from gaitforge.errors import GaitforgeError
from gaitforge.version import __version__


def prepare_out_dir(path: str | Path) -> Path:
    """Create ``path`` (and parents); a clear error if it is a file or not writable."""
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise GaitforgeError(f"output folder {str(out)!r} is a file, not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise GaitforgeError(f"cannot create output folder {str(out)!r}: {exc.strerror}") from None
    return out


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        number = float(value)
        return number if math.isfinite(number) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, Path):
        return str(value)
    return value


def write_summary(out: str | Path, command: str, robot: str, files: list[str], **fields: Any) -> dict[str, Any]:
    """Write ``summary.json`` in ``out`` and return its content."""
    summary = {"command": command, "gaitforge": __version__, "robot": robot, **fields}
    summary["files"] = sorted(set(files) | {"summary.json"})
    summary = _jsonable(summary)
    Path(out, "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def format_summary(summary: dict[str, Any], keys: list[str]) -> str:
    """A short human-readable block of the chosen summary keys."""
    lines = []
    for key in keys:
        value = summary.get(key)
        if isinstance(value, float):
            value = f"{value:.4g}"
        lines.append(f"  {key:<14} {value}")
    return "\n".join(lines)
