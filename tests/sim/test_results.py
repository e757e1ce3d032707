"""What a simulation measured: the path, torque figures, the summary and the per-step CSV."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitforge.sim.results import FallEvent, SimResult, StepEvent


def step(index: int, x: float, y: float, falls: int) -> StepEvent:
    return StepEvent(index, 0.5 * index, "LR"[index % 2], x, y, x, y, 0.0, 0.04, falls)


def result(steps: list[StepEvent], torques: np.ndarray, wall: float = 2.0) -> SimResult:
    n = len(torques)
    return SimResult(
        robot="toy", time_s=4.0, control_dt=0.02, timestep=0.002, steps=len(steps), falls=1, distance_m=0.3,
        speed_mps=0.075, lateral_drift_m=0.0, heading_drift_rad=0.0, energy_j=12.0, step_log=steps,
        fall_log=[FallEvent(2.0, 0.3, 0.0, "tilt")], t=np.arange(1, n + 1) * 0.02, torso=np.zeros((n, 3)),
        torso_up_z=np.ones(n), torso_yaw=np.zeros(n), cop=np.zeros((n, 2)), foot_force=np.zeros((n, 2)),
        torques=torques, joint_names=("a", "b"), torque_limits=np.array([2.0, 4.0]), program_time=np.zeros(n),
        wall_s=wall,
    )


def test_the_path_runs_from_touch_down_to_touch_down_but_not_across_a_fall():
    steps = [step(1, 0.0, 0.0, 0), step(2, 0.3, 0.4, 0), step(3, 5.0, 5.0, 1), step(4, 5.0, 5.1, 1)]
    assert result(steps, np.zeros((3, 2))).path_m == pytest.approx(0.5 + 0.1)


def test_torque_figures_against_the_servo_limits():
    torques = np.array([[1.0, 0.0], [2.0, -1.0], [0.0, -4.0], [0.5, 0.5]])
    r = result([], torques)
    assert r.peak_torque_ratio == pytest.approx(1.0)
    assert r.saturation_fraction() == pytest.approx(0.5)  # ticks 2 (a at 2) and 3 (b at -4)
    assert r.saturation_fraction(["a"]) == pytest.approx(0.25)
    assert result([], np.zeros((0, 2))).peak_torque_ratio == 0.0
    assert r.realtime_factor == pytest.approx(2.0) and result([], torques, wall=0.0).realtime_factor == math.inf


def test_the_summary_and_the_step_log(tmp_path):
    r = result([step(1, 0.1, 0.05, 0), step(2, 0.2, -0.05, 0)], np.zeros((2, 2)))
    summary = r.summary()
    assert summary["steps"] == 2 and summary["falls"] == 1 and summary["fall_times_s"] == [2.0]
    assert summary["path_m"] == pytest.approx(math.hypot(0.1, 0.1))
    r.write_step_log(tmp_path / "steps.csv")
    lines = (tmp_path / "steps.csv").read_text().splitlines()
    assert lines[0] == ",".join(StepEvent.CSV_FIELDS)
    assert lines[1] == "1,0.5000,R,0.100000,0.050000,0.100000,0.050000,0.000000,0.040000,0"
    assert len(lines) == 3
