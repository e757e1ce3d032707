"""The checkpoint store of an optimisation run: one JSON file, rewritten atomically after every generation.

``checkpoint.json`` holds ``{"format": CHECKPOINT_FORMAT, "config": {...},
"wall_s": s, "state": optimizer.state_dict()}``: the run's configuration (what
a resumed run must share with it), the wall time spent so far, and the
optimiser's exact state (its random generator included), so that
:func:`gaitforge.optimize.restore_optimizer` continues *bit for bit* as an
uninterrupted run would. The file is written to a temporary name and
``os.replace``-d over the old one, so a kill at any instant leaves either the
previous generation's checkpoint or this one, never half a file; a run loses
at most the generation being evaluated.

The ZMP hip problem and the physics problem (``gaitforge optimize``) both
checkpoint through :func:`drive_with_checkpoints`.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from gaitforge.errors import GaitforgeError
from gaitforge.optimize.base import Optimizer, OptimizeResult, run
from gaitforge.optimize.problem import Problem

#: The file name inside a run's folder.
CHECKPOINT = "checkpoint.json"
#: The ``format`` tag a checkpoint must carry.
CHECKPOINT_FORMAT = "gaitforge.optimize.checkpoint/1"

__all__ = [
    "CHECKPOINT",
    "CHECKPOINT_FORMAT",
    "CheckpointError",
    "drive_with_checkpoints",
    "first_difference",
    "read_checkpoint",
    "write_checkpoint",
    "write_json_atomic",
]


class CheckpointError(GaitforgeError):
    """A checkpoint is missing, unreadable, of another format, or lacks part of its configuration."""


def write_json_atomic(path: Path, data: Any) -> Path:
    """Write JSON to a temporary file beside ``path``, then ``os.replace`` it: never half a file."""
    tmp = path.parent / f".{path.name}.tmp"
    try:
        with tmp.open("w") as handle:
            json.dump(data, handle)
            handle.write("\n")
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def write_checkpoint(folder: Path, config: Mapping[str, Any], optimizer: Optimizer, wall_s: float) -> Path:
    """Write ``folder/checkpoint.json`` from the run's ``config``, the wall time so far and ``optimizer``'s state."""
    return write_json_atomic(folder / CHECKPOINT, {
        "format": CHECKPOINT_FORMAT,
        "config": dict(config),
        "wall_s": wall_s,
        "state": optimizer.state_dict(),
    })


def read_checkpoint(folder: str | Path, required: Sequence[str] = ()) -> dict[str, Any]:
    """The checkpoint in ``folder``, checked: its format, a ``state``, and every ``required`` config key.

    Raises :class:`CheckpointError` naming the folder and the problem.
    """
    where = repr(str(folder))
    path = Path(folder) / CHECKPOINT
    if not path.is_file():
        raise CheckpointError(f"{where}: no {CHECKPOINT} there, nothing to resume")
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise CheckpointError(f"{where}: cannot read {CHECKPOINT}: {exc}") from None
    if not isinstance(data, dict) or data.get("format") != CHECKPOINT_FORMAT or "state" not in data:
        raise CheckpointError(f"{where}: {CHECKPOINT} is not a {CHECKPOINT_FORMAT} checkpoint")
    config = data.get("config")
    missing = [k for k in required if not isinstance(config, dict) or k not in config]
    if missing:
        raise CheckpointError(f"{where}: {CHECKPOINT} lacks {', '.join(missing)} in its config")
    return data


def first_difference(saved: Any, given: Any, where: str) -> str | None:
    """The first place where two JSON-like values differ, as ``"where.key: checkpoint A, command line B"``.

    Dictionaries are walked key by key (``saved``'s keys first, then keys only
    ``given`` has); anything else is compared with ``==``. ``None`` if equal.
    """
    if isinstance(saved, dict) and isinstance(given, dict):
        for key in [*saved, *(k for k in given if k not in saved)]:
            diff = first_difference(saved.get(key), given.get(key), f"{where}.{key}")
            if diff:
                return diff
        return None
    if saved != given:
        return f"{where}: checkpoint {saved!r}, command line {given!r}"
    return None


def drive_with_checkpoints(
    problem: Problem,
    optimizer: Optimizer,
    folder: Path,
    config: Mapping[str, Any],
    wall_before: float,
    on_generation: Callable[[Optimizer], None] | None,
    progress: bool,
) -> tuple[OptimizeResult, float]:
    """Run ``optimizer`` on ``problem`` with a checkpoint after every generation; (result, total wall s).

    The total wall time is ``wall_before`` (spent before a resume) plus this
    run's. The final state is checkpointed too, also after a Ctrl-C raised
    before a generation's checkpoint, so a resume loses at most one generation.
    ``on_generation(optimizer)`` runs after each generation's checkpoint.
    """
    loop_start = time.perf_counter()

    def callback(opt: Optimizer) -> None:
        write_checkpoint(folder, config, opt, wall_before + time.perf_counter() - loop_start)
        if on_generation is not None:
            on_generation(opt)

    result = run(problem, optimizer, callback=callback, progress=progress)
    wall_s = wall_before + result.wall_s
    write_checkpoint(folder, config, optimizer, wall_s)
    return result, wall_s
