"""What ``gaitforge optimize --resume DIR`` shares between the ZMP and the physics runs.

A resumed run takes each setting from the command line where given, else from
the checkpoint; the gait comes from the checkpoint unless a gait flag (or
``--params``) is on the command line. The checkpoint store itself is
:mod:`gaitforge.optimize.checkpoint`.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from gaitforge.errors import GaitforgeError
from gaitforge.jobs.options import PLAN_OPTIONS
from gaitforge.optimize.checkpoint import CheckpointError, read_checkpoint


def load_checkpoint(folder: str | Path, required: Sequence[str]) -> dict[str, Any]:
    """:func:`~gaitforge.optimize.checkpoint.read_checkpoint`, its errors naming ``--resume``."""
    try:
        return read_checkpoint(folder, required)
    except CheckpointError as exc:
        raise GaitforgeError(f"--resume {exc}") from None


def gait_flags_given(args: argparse.Namespace) -> bool:
    """Does the command line set the gait (``--params``, ``--smoothness`` or a gait-parameter flag)?"""
    if getattr(args, "params", None) or getattr(args, "gait_smoothness", None) is not None:
        return True
    return any(getattr(args, f"gait_{dest}", None) is not None for _, dest, _, _ in PLAN_OPTIONS)
