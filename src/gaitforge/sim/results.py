"""What a simulation measured: the per-step and fall logs, the time series and the summary figures."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass(frozen=True)
class StepEvent:
    """One touch-down: time (s), foot ('L'/'R'), the sole centre (m), the torso (m, rad),
    the step length (m: this foot ahead of the other, in x), and falls so far."""

    index: int
    t: float
    foot: str
    foot_x: float
    foot_y: float
    torso_x: float
    torso_y: float
    torso_yaw: float
    step_length: float
    falls: int

    CSV_FIELDS = ("index", "t", "foot", "foot_x", "foot_y", "torso_x", "torso_y", "torso_yaw", "step_length", "falls")


@dataclass(frozen=True)
class FallEvent:
    """A fall: time (s), where the torso was (m), and why (``tilt`` or ``height``)."""

    t: float
    x: float
    y: float
    reason: str


@dataclass
class SimResult:
    """What a simulation measured. Time series are per control tick (``t``)."""

    robot: str
    time_s: float
    control_dt: float
    timestep: float
    steps: int
    falls: int
    distance_m: float
    speed_mps: float
    lateral_drift_m: float
    heading_drift_rad: float
    energy_j: float
    step_log: list[StepEvent]
    fall_log: list[FallEvent]
    t: np.ndarray
    torso: np.ndarray  # (n, 3) m
    torso_up_z: np.ndarray  # (n,)
    torso_yaw: np.ndarray  # (n,) rad
    cop: np.ndarray  # (n, 2) m, NaN while no sole touches
    foot_force: np.ndarray  # (n, 2) N, normal force per sole
    torques: np.ndarray  # (n, nu) N·m
    joint_names: tuple[str, ...]
    torque_limits: np.ndarray  # (nu,)
    program_time: np.ndarray  # (n,) s since the program (re)started; NaN while settling
    wall_s: float = 0.0
    frames: list[np.ndarray] = field(default_factory=list)  # qpos snapshots for rendering
    frame_dt: float = 0.0

    @property
    def realtime_factor(self) -> float:
        return self.time_s / self.wall_s if self.wall_s > 0 else math.inf

    @property
    def path_m(self) -> float:
        """Length of the torso's path (m), from touch-down to touch-down (not across a fall):
        unlike ``distance_m`` (torso x), it counts a walk that curves away from +x."""
        total = 0.0
        for a, b in zip(self.step_log, self.step_log[1:]):
            if a.falls == b.falls:
                total += math.hypot(b.torso_x - a.torso_x, b.torso_y - a.torso_y)
        return total

    @property
    def peak_torque_ratio(self) -> float:
        """Largest |τ| / limit over joints and time (1.0: a servo saturated)."""
        if self.torques.size == 0:
            return 0.0
        return float((np.abs(self.torques).max(axis=0) / self.torque_limits).max())

    def saturation_fraction(self, joints: Sequence[str] | None = None) -> float:
        """Fraction of control ticks with any (chosen) servo at its torque limit (to 0.1 %)."""
        cols = [self.joint_names.index(n) for n in joints] if joints else slice(None)
        sat = np.abs(self.torques[:, cols]) >= 0.999 * self.torque_limits[cols]
        return float(sat.any(axis=1).mean()) if len(sat) else 0.0

    def summary(self) -> dict[str, Any]:
        """The figures of ``summary.json``."""
        return {
            "time_s": self.time_s,
            "steps": self.steps,
            "falls": self.falls,
            "distance_m": self.distance_m,
            "speed_mps": self.speed_mps,
            "path_m": self.path_m,
            "lateral_drift_m": self.lateral_drift_m,
            "heading_drift_rad": self.heading_drift_rad,
            "energy_j": self.energy_j,
            "peak_torque_ratio": self.peak_torque_ratio,
            "torque_saturation_fraction": self.saturation_fraction(),
            "control_dt": self.control_dt,
            "timestep": self.timestep,
            "fall_times_s": [f.t for f in self.fall_log],
        }

    def write_step_log(self, path) -> None:
        """The per-step log as CSV (:attr:`StepEvent.CSV_FIELDS`)."""
        with open(path, "w") as handle:
            handle.write(",".join(StepEvent.CSV_FIELDS) + "\n")
            for e in self.step_log:
                handle.write(
                    f"{e.index},{e.t:.4f},{e.foot},{e.foot_x:.6f},{e.foot_y:.6f},{e.torso_x:.6f},{e.torso_y:.6f},"
                    f"{e.torso_yaw:.6f},{e.step_length:.6f},{e.falls}\n"
                )
