r"""Roll-outs under a given walk command in a real server, and their score.

The server objective (:mod:`gaitforge.optimize.server_objectives`) walks each
candidate at its gait's own speed straight ahead unless commands are given
(``ServerSettings.commands``, ``optimize --command "VX,VY,VYAW;…"``). With
commands c_k = (v_x, v_y, ω), roll-out r walks the constant command c_(r mod n) instead of the gait's own
speed, so one search can tune side steps, walking backwards or turning, or an
omnidirectional gait over several of them at once (the candidate's score is
the mean over its roll-outs, so give ``rollouts`` as a multiple of n). The
score comes from the ground-truth pose (x, y, ψ) of each walk between
re-beams, in the frame of its start (the agent's per-cycle record), at its
end or, for a walk that ended in a fall, ``fall_lookback`` before it
(:func:`command_score`):

* a command that translates, u = (v_x, v_y)/‖(v_x, v_y)‖:
  ``(Σ (x, y)·u − Σ |(x, y)×u| − κ Σ |ψ − ω t|) / H``, the progress along
  the command less the drift across it and the heading error
  (κ = :data:`HEADING_WEIGHT` m/rad), in m/s;
* a turn in place (v_x = v_y = 0): ``(Σ ψ·sign ω − Σ ‖(x, y)‖) / H``, the
  turn less the distance wandered, in rad/s less m/s;

a fall subtracts 1 (the forward score's ``FALL_PENALTY["speed"]``). Without
commands the score is the forward one, to the bit.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from gaitforge.engine import WalkCommand
from gaitforge.engine.command import WalkLimits
from gaitforge.errors import GaitforgeError
from gaitforge.rcss.motion import EngineMotion

__all__ = ["HEADING_WEIGHT", "checked_command", "clamp_notes", "command_score", "parse_commands", "scored_poses"]

#: Metres of progress a radian of heading error costs a command's score (:func:`command_score`).
HEADING_WEIGHT = 0.5


def checked_command(command: Any) -> tuple[float, float, float]:
    """A command as three finite floats that move the robot (a one-line error otherwise)."""
    try:
        values = tuple(float(v) for v in command)
    except (TypeError, ValueError):
        values = ()
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise GaitforgeError(f"a roll-out command must be three finite numbers vx, vy, vyaw, got {command!r}")
    if not any(values):
        raise GaitforgeError(f"a roll-out command must move the robot, got {command!r}")
    return values  # type: ignore[return-value]


def parse_commands(text: str) -> tuple[tuple[float, float, float], ...]:
    """``"VX,VY,VYAW;VX,VY,VYAW…"`` (m/s, m/s, rad/s) as commands (a one-line error for a bad one)."""
    parts = [p for p in text.split(";") if p.strip()]
    if not parts:
        raise GaitforgeError(f"--command: give one or more 'VX,VY,VYAW' separated by ';', got {text!r}")
    out = []
    for part in parts:
        command = WalkCommand.parse(part)
        if command.stop:
            raise GaitforgeError(f"--command: a roll-out cannot stand ('stop'), in {text!r}")
        out.append(checked_command(command.as_tuple()))
    return tuple(out)


def command_score(walks: Sequence[np.ndarray], command: Sequence[float], horizon: float) -> float:
    """The score of a command's walks (before any fall penalty); see the module docstring.

    ``walks``: per walk between re-beams an (n, 4) array of (t, x, y, ψ), the
    ground-truth pose in the walk's start frame, ψ unwrapped, up to the
    sample it is scored at.
    """
    vx, vy, vyaw = (float(c) for c in command)
    speed = math.hypot(vx, vy)
    total = 0.0
    for walk in walks:
        if len(walk) == 0:
            continue
        t, x, y, psi = walk[-1] - np.array([walk[0, 0], 0.0, 0.0, 0.0])
        if speed > 0:
            ux, uy = vx / speed, vy / speed
            total += (x * ux + y * uy) - abs(x * uy - y * ux) - HEADING_WEIGHT * abs(psi - vyaw * t)
        else:
            total += psi * math.copysign(1.0, vyaw) - math.hypot(x, y)
    return total / horizon


def scored_poses(motion: EngineMotion | None, fell: bool, lookback_cycles: int) -> list[np.ndarray]:
    """The motion's walks as :func:`command_score` scores them: a walk that ended in a fall cut
    ``lookback_cycles`` before its end (the fall itself throws the torso), as the agent credits its distance."""
    walks = motion.poses() if motion is not None else []
    if fell and walks:
        walks[-1] = walks[-1][: max(1, len(walks[-1]) - lookback_cycles)]
    return walks


def clamp_notes(limits: WalkLimits, commands: Sequence[Sequence[float]]) -> list[str]:
    """One line per command the gait's limits clamp (the engine walks it clamped), naming both; [] if none."""
    notes = []
    for command in commands:
        asked = WalkCommand(*command)
        walked = limits.clamp(asked)
        if walked != asked:
            notes.append(f"--command {asked.as_tuple()} is beyond the gait's limits and is walked as "
                         f"{tuple(round(v, 4) for v in walked.as_tuple())}; raise the gait file's extra.limit_max_* "
                         "to search faster")
    return notes
