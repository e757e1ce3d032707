"""A fixed walk for the agent to play: joint targets for every 20 ms server cycle.

:class:`CycleProgram` is the open-loop alternative to the walk engine
(:class:`~gaitforge.rcss.motion.EngineMotion`): a planned walk, sampled once
per server cycle, that :class:`~gaitforge.rcss.motion.ProgramMotion` plays
row by row. :func:`planned_program` makes one from the thesis' planner and a leg IK;
:func:`resample` puts a trajectory sampled at another rate onto the cycle grid.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from gaitforge.errors import GaitforgeError
from gaitforge.rcss.cycle import CYCLE_S

if TYPE_CHECKING:
    from gaitforge.plan import GaitParams
    from gaitforge.robot.schema import Robot

#: A leg IK for :func:`planned_program`: a Cartesian trajectory → its (n, 12) leg angles and the method's name.
LegSolver = Callable[[Any], tuple[np.ndarray, str]]


@dataclass(frozen=True)
class CycleProgram:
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


def planned_program(robot: Robot, params: GaitParams, solve: LegSolver) -> CycleProgram:
    """The thesis' planned straight walk (:func:`~gaitforge.plan.plan_walk`) as a :class:`CycleProgram`, its legs
    by ``solve`` (the agent's job passes the closed form or the numerical IK, which needs MuJoCo: the agent
    itself does not).

    The plan is resampled onto the 20 ms cycle where its ``dt`` differs; velocities are central
    differences of the angles; a step is counted where a planned swing ends (a foot's contact code
    leaves ``S``).
    """
    from gaitforge.plan import plan_walk  # noqa: PLC0415 - the planner's SciPy splines only for a program

    plan = plan_walk(robot, params)
    traj = plan.sample()
    angles, method = solve(traj)
    t = np.asarray(traj.t, dtype=float)
    swing_ends: list[int] = []
    for contact in (traj.lcontact, traj.rcontact):
        swinging = np.asarray(contact) == "S"
        swing_ends += [int(i) for i in np.flatnonzero(swinging[:-1] & ~swinging[1:]) + 1]
    if abs(params.dt - CYCLE_S) > 1e-12:
        scale = params.dt / CYCLE_S
        swing_ends = [int(round(i * scale)) for i in swing_ends]
        angles = resample(t, angles)
    velocities = np.gradient(angles, CYCLE_S, axis=0) if len(angles) > 1 else np.zeros_like(angles)
    label = f"planned gait: {params.steps} steps of {params.step_length:.3f} m, T = {params.period:.3f} s, {method} IK"
    return CycleProgram(names=tuple(robot.leg_joint_names), angles=angles, velocities=velocities,
                        swing_ends=tuple(sorted(swing_ends)), step_length=params.step_length,
                        hold=dict(robot.rest_pose), label=label)  # fmt: skip
