"""What the servos play: joint targets over time, and walks made playable.

:class:`JointProgram` holds joint targets over time, of which one periodic
window (one gait cycle) repeats after the first pass, so a walk of any
duration is *start + cycles, forever*; :func:`program_from_plan` makes one from a
planned walk (the legs by IK), :func:`walk_program` from the spline planner's. Joints a program does
not name hold the robot's rest pose (``Robot.rest_pose``: arms hanging
down). :class:`~gaitforge.sim.runner.Simulator` plays programs.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from gaitforge.errors import GaitforgeError
from gaitforge.robot.schema import Robot


@dataclass(frozen=True)
class JointProgram:
    """Joint targets: ``t`` (n,) increasing from 0, ``names`` (k,), ``angles`` (n, k) in rad.

    With ``loop = (start, end)``, times from ``start`` on wrap into
    [start, end): the window repeats for ever (its end pose must equal its
    start pose). Without, the last pose is held after the end.
    """

    t: np.ndarray
    names: tuple[str, ...]
    angles: np.ndarray
    loop: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        angles = np.asarray(self.angles, dtype=float)
        if t.ndim != 1 or t.size < 1 or angles.shape != (t.size, len(self.names)):
            raise GaitforgeError(
                f"joint program: expected t (n,) and angles (n, {len(self.names)}), got {t.shape} and {angles.shape}"
            )
        if t.size > 1 and (np.diff(t) <= 0).any():
            raise GaitforgeError("joint program: times must increase")
        if not np.isfinite(angles).all():
            raise GaitforgeError("joint program: angles must be finite")
        if self.loop is not None and not (t[0] <= self.loop[0] < self.loop[1] <= t[-1] + 1e-12):
            raise GaitforgeError(f"joint program: loop {self.loop} must lie within the times {t[0]}..{t[-1]}")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "angles", angles)
        object.__setattr__(self, "names", tuple(self.names))

    @classmethod
    def from_trajectory(cls, traj: Any, loop: tuple[float, float] | None = None) -> JointProgram:
        """From any object with ``t``, ``names`` and ``angles`` (a joint trajectory)."""
        return cls(np.asarray(traj.t), tuple(traj.names), np.asarray(traj.angles), loop)

    @property
    def first_pose(self) -> np.ndarray:
        return self.angles[0]

    def at(self, tau: np.ndarray) -> np.ndarray:
        """Targets (m, k) at program times ``tau`` (m,), looping and holding as documented."""
        tau = np.asarray(tau, dtype=float)
        if self.loop is not None:
            start, end = self.loop
            tau = np.where(tau >= start, start + np.mod(tau - start, end - start), tau)
        tau = np.clip(tau, self.t[0], self.t[-1])
        return np.column_stack([np.interp(tau, self.t, self.angles[:, j]) for j in range(len(self.names))])


def constant_program(names: Sequence[str], pose: Sequence[float]) -> JointProgram:
    """A program that holds one pose."""
    return JointProgram(np.array([0.0]), tuple(names), np.asarray(pose, dtype=float)[None, :])


@dataclass(frozen=True)
class WalkProgram:
    """A planned walk made playable: the program, the plan, and the IK's report."""

    program: JointProgram
    plan: Any
    ik_method: str
    ik_max_error: float
    ik_clipped: int
    ik_foot_yaw: float = 0.0


def program_from_plan(robot: Robot, plan: Any, *, ik: str = "auto", cycle: tuple[float, float] | None = None,
                      dt: float | None = None) -> WalkProgram:  # fmt: skip
    """A planned walk (any planner's: ``times()``, ``sample(times)``) made playable: its legs by
    :func:`~gaitforge.sim.numeric_ik.walk_angles` (``ik``: the one plan-to-angles path,
    :func:`~gaitforge.kinematics.leg_angles.solve_legs`, with MuJoCo's numerical solver). Without ``cycle``
    the program plays the plan once at its own samples; with ``cycle = (start, period)`` it plays the plan up
    to ``start`` every ``dt``, then the gait cycle ``[start, start + period)`` for ever."""
    from gaitforge.sim.numeric_ik import walk_angles  # noqa: PLC0415

    window = None
    if cycle is None:
        times = plan.times()
    else:
        start, period = cycle
        times = np.concatenate([np.arange(0.0, start, dt), start + np.arange(0.0, period, dt), [start + period]])
        times = np.unique(np.round(times, 12))
        window = (float(start), float(start + period))
    solved = walk_angles(robot, plan.sample(times), ik)
    program = JointProgram(times, robot.leg_joint_names, solved.angles, window)
    return WalkProgram(program, plan, solved.method, solved.max_error, solved.clipped, solved.foot_yaw)


def repeated_cycle(plan: Any, period: float) -> tuple[float, float]:
    """The gait cycle a looped program repeats: from the heel-off of step 2 to that of step 4 (both inside
    the periodic part), as ``(start, period)``."""
    return plan.footsteps[2].heel_off, period


def walk_program(robot: Robot, params: Any, *, ik: str = "auto", loop: bool = True, min_steps: int = 8) -> WalkProgram:
    """Plan a straight walk, solve its legs, and make a :class:`JointProgram`.

    With ``loop`` the plan has at least ``min_steps`` steps and the program
    repeats one gait cycle (:func:`repeated_cycle`) after the start: the robot walks for
    as long as it is simulated. Without, it plays the walk of
    ``params.steps`` steps once and then stands.
    """
    import dataclasses  # noqa: PLC0415

    from gaitforge.plan import plan_walk  # noqa: PLC0415

    if loop and params.steps < min_steps:
        params = dataclasses.replace(params, steps=min_steps)
    plan = plan_walk(robot, params)
    cycle = repeated_cycle(plan, params.period) if loop else None
    walk = program_from_plan(robot, plan, ik=ik, cycle=cycle, dt=params.dt)
    if cycle is not None:
        program = walk.program
        first = program.angles[int(np.argmin(np.abs(program.t - cycle[0])))]
        mismatch = float(np.abs(program.angles[-1] - first).max())
        if mismatch > 1e-6:
            raise GaitforgeError(
                f"{robot.name}: the planned gait cycle is not periodic in joint space ({mismatch:.3g} rad); "
                f"use more steps"
            )
    return walk
