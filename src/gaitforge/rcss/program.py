"""A fixed walk for the agent to play: joint targets for every 20 ms server cycle.

:class:`WalkProgram` is the open-loop alternative to the walk engine
(:class:`~gaitforge.rcss.motion.EngineMotion`): a planned walk, sampled once
per server cycle, that :class:`~gaitforge.rcss.motion.ProgramMotion` plays
row by row. :func:`resample` puts a trajectory sampled at another rate onto
the cycle grid.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from gaitforge.errors import GaitforgeError
from gaitforge.rcss.cycle import CYCLE_S


@dataclass(frozen=True)
class WalkProgram:
    """Joint targets for every cycle of a walk, in robot joint names and radians.

    ``angles`` and ``velocities`` are (n, J) for ``names``, one row per 20 ms
    cycle; ``hold`` gives fixed targets for other mapped joints (arms, head);
    ``swing_ends`` are the row indices at which a planned swing (one step)
    completes; ``step_length`` the planned advance per step (m);
    ``label`` says what the program is (shown in the summary).
    """

    names: tuple[str, ...]
    angles: np.ndarray
    velocities: np.ndarray
    swing_ends: tuple[int, ...] = ()
    step_length: float = 0.0
    hold: Mapping[str, float] = field(default_factory=dict)
    label: str = ""
    dt: float = CYCLE_S

    def __post_init__(self) -> None:
        angles = np.asarray(self.angles, dtype=float)
        velocities = np.asarray(self.velocities, dtype=float)
        if angles.ndim != 2 or angles.shape[1] != len(self.names) or angles.shape[0] < 1:
            raise GaitforgeError(f"walk program: angles must be (n, {len(self.names)}), got {angles.shape}")
        if velocities.shape != angles.shape:
            raise GaitforgeError(f"walk program: velocities {velocities.shape} differ from angles {angles.shape}")
        if not (np.isfinite(angles).all() and np.isfinite(velocities).all()):
            raise GaitforgeError("walk program: angles and velocities must be finite")
        if abs(self.dt - CYCLE_S) > 1e-9:
            raise GaitforgeError(f"walk program: samples must be {CYCLE_S} s apart (one cycle), got dt = {self.dt}")
        object.__setattr__(self, "angles", angles)
        object.__setattr__(self, "velocities", velocities)

    def __len__(self) -> int:
        return int(self.angles.shape[0])

    @property
    def duration(self) -> float:
        """Length of one pass (s)."""
        return len(self) * self.dt


def resample(t: np.ndarray, values: np.ndarray, dt: float = CYCLE_S) -> np.ndarray:
    """``values`` (n, J) sampled at times ``t`` → linearly interpolated every ``dt`` from ``t[0]``."""
    t = np.asarray(t, dtype=float)
    grid = t[0] + np.arange(int(np.floor((t[-1] - t[0]) / dt + 1e-9)) + 1) * dt
    return np.column_stack([np.interp(grid, t, values[:, j]) for j in range(values.shape[1])])
