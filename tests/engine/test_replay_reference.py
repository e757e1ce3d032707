"""The engine's joint targets on fixed walks against reference values recorded before the speed work of
session 7 (``tests/engine/data/replay_reference.npz``): a change meant to be exact must keep them.

Each walk is a fresh engine fed a fixed command schedule and a fixed sensor stream (a deterministic
function of time, as a recorded MuJoCo walk is replayed): the torso's heading drifts, so the heading
feedback turns every step (the swing's clearance checks, the free HipYawPitch solution); its pitch and
roll sway (the attitude feedback); a fast turn bulges the swing around the support foot; the foot forces
alternate; and one walk is pushed with the step stabiliser on (its swing re-plans and quick steps). The
file keeps, per cycle, a weighted sum of the angles and of the velocities (Σ (j+1)·q_j, so a change of one
target shows) and every 10th cycle's full rows. Regenerate (only with the code that is to be the
reference): ``python tests/engine/test_replay_reference.py``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import gaitforge as gf
from gaitforge.engine import DEFAULT_GAINS, Sensors, WalkCommand, WalkEngine, walk_limits
from gaitforge.engine.command import STOP
from gaitforge.engine.navigate import RandomCommands, ScheduledCommands

DATA = Path(__file__).parent / "data" / "replay_reference.npz"
#: name: (robot, control period s, seconds, commands "schedule" or "random", step stabiliser, pushed at s)
WALKS = {
    "nao_schedule": ("nao", 0.01, 9.0, "schedule", False, None),
    "nao_random_push": ("nao", 0.01, 8.0, "random", True, 3.0),
    "nao-simspark_random": ("nao-simspark", 0.02, 10.0, "random", False, None),
    "K1_schedule": ("K1", 0.02, 8.0, "schedule", False, None),
}
EVERY = 10
ANGLE_TOL = 1e-12  # rad
VELOCITY_TOL = 1e-9  # rad/s: finite differences over the control period of angles equal to ANGLE_TOL
#: Newton's legs (K1): the last Newton step is unchecked (engine.leg_ik.*LAST_STEP_BELOW), within 5e-5 rad
NEWTON_TOLS = (1e-4, 1e-3)


def _commands(robot, params, kind: str):
    limits = walk_limits(robot, params)
    if kind == "random":
        return RandomCommands(limits, seed=5, every=1.5)
    v = 2 * params.step_length / params.period
    return ScheduledCommands([
        (0.0, WalkCommand(v, 0.0, 0.0)), (2.0, WalkCommand(0.5 * limits.max_vx, 0.0, limits.max_vyaw)),
        (3.5, WalkCommand(0.0, 0.6 * limits.max_vy, 0.0)), (5.0, STOP),
        (6.0, WalkCommand(-0.5 * limits.max_vx_back, 0.0, -0.4 * limits.max_vyaw)), (7.5, WalkCommand(v, 0.0, 0.0)),
    ])  # fmt: skip


def _sensors(t: float, push_at: float | None) -> Sensors:
    """The fixed stream: heading drift, pitch and roll sway, alternating foot forces, a push's velocity."""
    yaw = 0.02 * t + 0.03 * math.sin(0.9 * t)
    pitch, roll = 0.02 * math.sin(4.1 * t), 0.015 * math.sin(5.3 * t + 0.4)
    cy, sy, cp, sp, cr, sr = (f(a / 2) for a in (yaw, pitch, roll) for f in (math.cos, math.sin))
    quat = (cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy)  # fmt: skip
    gyro = (0.0795 * math.cos(5.3 * t + 0.4), 0.082 * math.cos(4.1 * t), 0.02 + 0.027 * math.cos(0.9 * t))
    load = 0.5 + 0.45 * math.sin(2 * math.pi * t / 0.5)
    vx = 0.1 + (0.6 if push_at is not None and push_at <= t < push_at + 0.15 else 0.0)
    return Sensors.of(gyro, (0.1, 0.0, 9.8), quat, (40.0 * load, 40.0 * (1.0 - load)), (vx, 0.02, 0.0))


def walk(name: str) -> dict[str, np.ndarray]:
    """The walk's record: per-cycle sums, every EVERY-th cycle's rows, and the engine's report figures."""
    robot_name, dt, seconds, kind, stepper, push_at = WALKS[name]
    robot = gf.load_robot(robot_name)
    params = gf.default_params(robot)
    engine = WalkEngine(robot, params, gains=DEFAULT_GAINS, step_adjust=stepper)
    commands = _commands(robot, params, kind)
    angles, velocities = [], []
    for k in range(int(round(seconds / dt))):
        t = k * dt
        out = engine.step(dt, commands(t, None), _sensors(t, push_at))
        angles.append(out.angles.copy())
        velocities.append(out.velocities.copy())
    a, v = np.array(angles), np.array(velocities)
    weights = np.arange(1, a.shape[1] + 1)
    report = engine.report
    figures = [report.steps, report.steps_adjusted, report.pushes_detected, report.swing_replans,
               report.quick_steps, report.ik_clipped_samples, report.ik_pulled_in, report.ik_failures]  # fmt: skip
    return {"angle_sums": a @ weights, "velocity_sums": v @ weights, "angles": a[::EVERY],
            "velocities": v[::EVERY], "report": np.array(figures, dtype=float)}  # fmt: skip


@pytest.fixture(scope="module")
def reference():
    with np.load(DATA) as data:
        return {k: data[k] for k in data.files}


@pytest.mark.parametrize("name", sorted(WALKS))
def test_the_walk_is_as_recorded(reference, name):
    got = walk(name)
    want = {key: reference[f"{name}/{key}"] for key in got}
    np.testing.assert_array_equal(got["report"], want["report"])
    weight = float(np.arange(1, got["angles"].shape[1] + 1).sum())
    angle_tol, velocity_tol = NEWTON_TOLS if WALKS[name][0] == "K1" else (ANGLE_TOL, VELOCITY_TOL)
    np.testing.assert_allclose(got["angles"], want["angles"], rtol=0, atol=angle_tol)
    np.testing.assert_allclose(got["angle_sums"], want["angle_sums"], rtol=0, atol=angle_tol * weight)
    np.testing.assert_allclose(got["velocities"], want["velocities"], rtol=0, atol=velocity_tol)
    np.testing.assert_allclose(got["velocity_sums"], want["velocity_sums"], rtol=0, atol=velocity_tol * weight)


def test_the_walks_exercise_what_they_should(reference):
    """The pushed walk re-planned swings, and every walk planned its steps (a record of standing proves little)."""
    steps, adjusted, pushes = (reference["nao_random_push/report"][i] for i in range(3))
    assert pushes >= 1 and adjusted >= 1
    for name in WALKS:
        assert reference[f"{name}/report"][0] >= 10, name


if __name__ == "__main__":
    DATA.parent.mkdir(exist_ok=True)
    records = {f"{name}/{key}": value for name in WALKS for key, value in walk(name).items()}
    np.savez_compressed(DATA, **records)
    for name in WALKS:
        print(name, "report", records[f"{name}/report"].tolist())
