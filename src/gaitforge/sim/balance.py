"""Closed-loop stabilisation from the IMU, and the pushes that test it.

:class:`BalanceController` is a ``control(tick, data)`` hook for
:meth:`gaitforge.sim.runner.Simulator.run`. Once per control tick, after the
program's servo targets are written to ``data.ctrl``, it reads the simulated
IMU — the torso's orientation (``imu_quat``) and angular rate
(``imu_gyro``) — and adds a PD correction on the torso's attitude error with
respect to upright (the planner keeps the trunk upright, so upright is the
reference) to four servo targets of each leg:

======================  ================================  =======================
target                  correction (rad)                  gains (params.feedback)
======================  ================================  =======================
ankle pitch             s·w·(kp·θ + kd·ω_y)               fb_ankle_pitch_kp/kd
ankle roll              s·w·(kp·φ + kd·ω_x)               fb_ankle_roll_kp/kd
hip pitch               s·w·(kp·θ + kd·ω_y)               fb_hip_pitch_kp/kd
hip roll                s·w·(kp·φ + kd·ω_x)               fb_hip_roll_kp/kd
======================  ================================  =======================

* θ, φ: the torso's pitch (forward tilt, about its own y axis) and roll
  (about its own x axis), rad, from the gravity direction in the torso frame
  (independent of the heading: θ = atan2(−R₂₀, R₂₂), φ = atan2(R₂₁, R₂₂));
  ω_x, ω_y: the gyro's body rates, rad/s. Gains: kp in rad/rad, kd in rad per
  rad/s.
* s = ±1, the sign of the joint axis' y (pitch) or x (roll) component: with
  the foot on the ground, turning a leg joint by Δ about its axis a turns the
  torso by −Δ·a, so Δ = s·(…) turns a tilt back toward upright.
* w: the leg's share of the weight, from the sole touch sensors
  (``left_touch``, ``right_touch``): w_L = F_L / (F_L + F_R). **Only stance
  legs are corrected**, in proportion to the load they carry: a correction of
  a swing leg would not turn the torso (there is nothing to push against) and
  would tilt the swing foot, which then lands on its toe or heel. With no
  sole loaded (a flight, a fall) nothing is corrected.
* Each correction is clipped to ±``max_correction`` (0.3 rad), and MuJoCo
  clips the target to the joint's range.

All gains default to 0: the gait is then open loop, exactly as planned.
:data:`DEFAULT_GAINS` (what ``--closed-loop`` uses) were chosen by
:func:`tune` on ``nao`` (``python -m gaitforge.sim.balance --tune``; the
procedure and its numbers are in ``docs/experiment.md``).

:class:`PushSchedule` is the robustness test's disturbance: horizontal forces
on the torso, documented there and in the class.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from gaitforge.engine.stabiliser import (
    LOAD_FRACTION,
    MAX_CORRECTION,
    attitude_from_up,
    attitude_summary,
    feedback_joints,
    up_from_quaternion,
)
from gaitforge.errors import GaitforgeError
from gaitforge.plan.feedback import FEEDBACK, BalanceGains
from gaitforge.robot.schema import SIDES

# ---------------------------------------------------------------------------------------
# The controller
# ---------------------------------------------------------------------------------------


class BalanceController:
    """The attitude feedback as a ``control(tick, data)`` hook for a :class:`~gaitforge.sim.runner.Simulator`.

    ``pitch`` and ``roll`` (lists, rad) record the torso's measured attitude at every tick it ran.
    """

    def __init__(self, sim: Any, gains: BalanceGains, *, max_correction: float = MAX_CORRECTION) -> None:
        m = sim.model
        self.gains = gains
        self.max_correction = float(max_correction)
        joints = feedback_joints(sim.robot)
        self.index = {}
        self.sign = {}
        for target in FEEDBACK:
            self.index[target] = np.array([sim.act_index[joints[side][target][0]] for side in SIDES])
            self.sign[target] = np.array([joints[side][target][1] for side in SIDES])
        self.kp = {t: getattr(gains, f"{t}_kp") for t in FEEDBACK}
        self.kd = {t: getattr(gains, f"{t}_kd") for t in FEEDBACK}
        self._quat = int(m.sensor_adr[m.sensor("imu_quat").id])
        self._gyro = int(m.sensor_adr[m.sensor("imu_gyro").id])
        self._touch = [int(m.sensor_adr[m.sensor(f"{side}_touch").id]) for side in SIDES]
        self._min_load = LOAD_FRACTION * sim.weight
        self.pitch: list[float] = []
        self.roll: list[float] = []
        self.weights = np.zeros(2)

    @staticmethod
    def attitude(quat: Sequence[float]) -> tuple[float, float]:
        """(pitch, roll) in rad of a torso orientation quaternion (w, x, y, z): see the module docstring."""
        return attitude_from_up(up_from_quaternion(tuple(quat)))

    def __call__(self, tick: int, data: Any) -> None:
        s = data.sensordata
        pitch, roll = self.attitude(s[self._quat : self._quat + 4])
        self.pitch.append(pitch)
        self.roll.append(roll)
        fl, fr = float(s[self._touch[0]]), float(s[self._touch[1]])
        total = fl + fr
        if total < self._min_load:
            return
        w = self.weights
        w[0], w[1] = fl / total, fr / total
        rate_x, rate_y = float(s[self._gyro]), float(s[self._gyro + 1])
        ctrl = data.ctrl
        limit = self.max_correction
        for target in FEEDBACK:
            kp, kd = self.kp[target], self.kd[target]
            if kp == 0.0 and kd == 0.0:
                continue
            u = kp * pitch + kd * rate_y if target.endswith("pitch") else kp * roll + kd * rate_x
            idx = self.index[target]
            ctrl[idx] += np.clip(self.sign[target] * w * u, -limit, limit)

    def summary(self) -> dict[str, float]:
        """RMS and largest |pitch|, |roll| of the torso over the ticks recorded (rad)."""
        return attitude_summary(self.pitch, self.roll)


# ---------------------------------------------------------------------------------------
# Pushes
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Push:
    """A horizontal force (N, world frame) on the torso from ``t`` for ``duration`` s."""

    t: float
    fx: float
    fy: float
    duration: float

    @property
    def impulse(self) -> float:
        return math.hypot(self.fx, self.fy) * self.duration


class PushSchedule:
    """Random pushes, from a seed: every ``interval`` = 5–10 s (uniform) a horizontal force of
    ``force`` N for ``duration`` = 0.1 s on the torso (the root body, at its centre of mass),
    in a uniformly random direction. The first push comes after one interval; the clock is the
    simulation's (it keeps running through falls). A ``control(tick, data)`` hook; it must run
    before the physics of each tick, so combine it with a controller by :func:`chain`.

    Default 10 N × 0.1 s = 1 N·s: for the 5.3 kg Nao a change of 0.19 m/s of its centre of mass.
    """

    def __init__(
        self,
        robot: Any,
        body: int,
        control_dt: float,
        duration_s: float,
        *,
        force: float = 10.0,
        seed: int = 0,
        interval: tuple[float, float] = (5.0, 10.0),
        push_duration: float = 0.1,
    ) -> None:
        if not (math.isfinite(force) and force >= 0):
            raise GaitforgeError(f"push_force must be a number >= 0, got {force}")
        if not (0 < interval[0] <= interval[1]):
            raise GaitforgeError(f"push interval must be 0 < low <= high, got {interval}")
        rng = np.random.default_rng(np.random.SeedSequence([int(seed), 0x9005]))
        pushes = []
        t = float(rng.uniform(*interval))
        while t < duration_s:
            angle = float(rng.uniform(0.0, 2.0 * math.pi))
            pushes.append(Push(t, force * math.cos(angle), force * math.sin(angle), push_duration))
            t += float(rng.uniform(*interval))
        self.pushes = pushes
        self.body = int(body)
        self.dt = float(control_dt)
        self._ticks = {}
        for p in pushes:
            first = int(round(p.t / self.dt))
            for k in range(first, first + max(1, int(round(p.duration / self.dt)))):
                self._ticks[k] = p
        self._on = False

    def __call__(self, tick: int, data: Any) -> None:
        push = self._ticks.get(tick)
        if push is not None:
            data.xfrc_applied[self.body, 0] = push.fx
            data.xfrc_applied[self.body, 1] = push.fy
            self._on = True
        elif self._on:
            data.xfrc_applied[self.body, :3] = 0.0
            self._on = False

    def describe(self) -> list[dict[str, float]]:
        return [{"t": p.t, "fx": p.fx, "fy": p.fy, "duration": p.duration} for p in self.pushes]


def chain(*hooks: Callable[[int, Any], None] | None) -> Callable[[int, Any], None] | None:
    """One hook that calls each of ``hooks`` (None skipped) in order; None if there are none."""
    live = [h for h in hooks if h is not None]
    if not live:
        return None
    if len(live) == 1:
        return live[0]

    def both(tick: int, data: Any) -> None:
        for hook in live:
            hook(tick, data)

    return both


# ---------------------------------------------------------------------------------------
# Tuning
# ---------------------------------------------------------------------------------------

#: The grid :func:`tune` searches, stage by stage (each stage keeps the best of the previous).
TUNING_GRID: tuple[tuple[tuple[str, str], tuple[tuple[float, float], ...]], ...] = (
    (("ankle_pitch_kp", "ankle_pitch_kd"),
     tuple((kp, kd) for kp in (0.0, 0.5, 1.0, 2.0, 3.0) for kd in (0.0, 0.1, 0.2, 0.3))),
    (("ankle_roll_kp", "ankle_roll_kd"),
     tuple((kp, kd) for kp in (0.0, 0.5, 1.0, 2.0, 3.0) for kd in (0.0, 0.1, 0.2, 0.3))),
    (("hip_pitch_kp", "hip_pitch_kd"), tuple((kp, kd) for kp in (0.0, 0.25, 0.5, 1.0) for kd in (0.0, 0.05, 0.1))),
    (("hip_roll_kp", "hip_roll_kd"), tuple((kp, kd) for kp in (0.0, 0.25, 0.5, 1.0) for kd in (0.0, 0.05, 0.1))),
)
# push seeds of the tuning, apart from the experiment's and the tests'
TUNING_SEEDS = (1000, 1001, 1002, 1003, 1004, 1005)


def tune(
    robot_name: str = "nao",
    duration: float = 30.0,
    force: float = 20.0,
    seeds: Sequence[int] = TUNING_SEEDS,
    log: Callable[[str], None] | None = print,
) -> tuple[BalanceGains, list[dict[str, Any]]]:
    """Choose feedback gains by a staged grid search on ``robot_name``'s default spline gait:
    ``duration`` s walks with pushes of ``force`` N (seeds ``seeds``, every 5–10 s); the cost of a
    gain set is (falls summed over the seeds, then the mean RMS torso tilt). Stages search the
    (kp, kd) pairs of :data:`TUNING_GRID` one target at a time, each keeping the best so far.
    Returns the gains and every row evaluated."""
    from gaitforge.kinematics.foot_pitch import fit_foot_pitch  # noqa: PLC0415
    from gaitforge.plan import default_params  # noqa: PLC0415
    from gaitforge.robot import load_robot  # noqa: PLC0415
    from gaitforge.sim.program import walk_program  # noqa: PLC0415
    from gaitforge.sim.runner import Simulator  # noqa: PLC0415

    robot = fit_foot_pitch(load_robot(robot_name))
    sim = Simulator(robot)
    program = walk_program(robot, default_params(robot)).program

    def cost(gains: BalanceGains) -> tuple[int, float]:
        falls, tilt = 0, []
        for seed in seeds:
            pushes = PushSchedule(robot, sim.root, sim.control_dt, duration, force=force, seed=seed)
            hook = chain(BalanceController(sim, gains) if gains.active else None, pushes)
            result = sim.run(program, duration, control=hook)
            falls += result.falls
            tilt.append(float(np.sqrt(np.mean(np.arccos(np.clip(result.torso_up_z, -1, 1)) ** 2))))
        return falls, float(np.mean(tilt))

    best = BalanceGains()
    best_cost = cost(best)
    rows = [{"gains": best.named(), "falls": best_cost[0], "tilt_rms_rad": best_cost[1]}]
    if log:
        log(f"open loop: {best_cost[0]} falls, tilt RMS {best_cost[1]:.4f} rad")
    for names, pairs in TUNING_GRID:
        for pair in pairs:
            trial = dataclasses.replace(best, **dict(zip(names, pair)))
            if trial == best:
                continue
            c = cost(trial)
            rows.append({"gains": trial.named(), "falls": c[0], "tilt_rms_rad": c[1]})
            if log:
                log(f"{names[0]}={pair[0]:g} {names[1]}={pair[1]:g}: {c[0]} falls, tilt RMS {c[1]:.4f} rad")
            if c < best_cost:
                best, best_cost = trial, c
        if log:
            log(f"-> keep {best.named()} ({best_cost[0]} falls, {best_cost[1]:.4f} rad)")
    return best, rows


def main(argv: Sequence[str] | None = None) -> int:  # pragma: no cover - a maintenance tool
    parser = argparse.ArgumentParser(prog="python -m gaitforge.sim.balance", description="tune the feedback gains")
    parser.add_argument("--tune", action="store_true", help="run the staged grid search of tune()")
    parser.add_argument("--robot", default="nao")
    parser.add_argument("--duration", type=float, default=30.0)
    parser.add_argument("--force", type=float, default=20.0)
    args = parser.parse_args(argv)
    if not args.tune:
        parser.print_help()
        return 2
    gains, _ = tune(args.robot, args.duration, args.force)
    print("chosen:", gains.named())
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
