"""What ``gaitforge optimize --resume DIR`` shares between the ZMP, the physics and the server runs.

A resumed run takes each setting from the command line where given, else from
the checkpoint (:func:`gaitforge.jobs.explicit.resolve`); the gait comes from
the checkpoint unless a gait flag (or ``--params``) is on the command line.
The checkpoint store itself is :mod:`gaitforge.optimize.checkpoint`.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from gaitforge.errors import GaitforgeError
from gaitforge.jobs.explicit import resolve
from gaitforge.jobs.options import PLAN_OPTIONS, plan_inputs
from gaitforge.optimize.checkpoint import CHECKPOINT, CheckpointError, read_checkpoint
from gaitforge.plan.params import GaitParams, params_from_dict
from gaitforge.robot import load_robot
from gaitforge.robot.schema import Robot

__all__ = ["checkpoint_of", "gait_flags_given", "load_checkpoint", "robot_and_gait"]


def load_checkpoint(folder: str | Path, required: Sequence[str]) -> dict[str, Any]:
    """:func:`~gaitforge.optimize.checkpoint.read_checkpoint`, its errors naming ``--resume``."""
    try:
        return read_checkpoint(folder, required)
    except CheckpointError as exc:
        raise GaitforgeError(f"--resume {exc}") from None


def checkpoint_of(args: argparse.Namespace, keys: Sequence[str]) -> dict[str, Any] | None:
    """The checkpoint of ``--resume DIR`` (holding ``keys`` and ``robot_source`` in its config), or None for a
    fresh run, which then needs ``--out``."""
    if args.resume:
        return load_checkpoint(args.resume, (*keys, "robot_source"))
    if not args.out:
        raise GaitforgeError("--out DIR is required (or --resume DIR)")
    return None


def gait_flags_given(args: argparse.Namespace) -> bool:
    """Does the command line set the gait (``--params``, ``--smoothness`` or a gait-parameter flag)?"""
    if getattr(args, "params", None) or getattr(args, "gait_smoothness", None) is not None:
        return True
    return any(getattr(args, f"gait_{dest}", None) is not None for _, dest, _, _ in PLAN_OPTIONS)


def robot_and_gait(args: argparse.Namespace, saved: dict[str, Any] | None, default_robot: str,
                   plan: Callable[[argparse.Namespace], tuple[Robot, GaitParams]] = plan_inputs,
                   ) -> tuple[str, Robot, GaitParams]:
    """(robot source, robot, gait) of a run: ``--robot`` or the checkpoint's or ``default_robot``; the
    checkpoint's gait unless the command line sets one, else ``plan(args)`` (``args.robot`` set first)."""
    robot_source = resolve(args, "robot", {"robot": saved["robot_source"]} if saved else None, default=default_robot)
    args.robot = robot_source
    if saved is not None and not gait_flags_given(args):
        return robot_source, load_robot(robot_source), params_from_dict(saved["params"], where=f"{CHECKPOINT} params")
    robot, params = plan(args)
    return robot_source, robot, params
