"""The engine's joint targets with the preview-control pattern on fixed walks against reference values recorded
before the pattern's speed work (``tests/engine/data/preview_reference.npz``): a change meant to be exact must
keep them to rounding (1e-9 rad).

Each walk is a fresh ``WalkEngine`` with the gait's ``extra["pattern"] = "preview"``, stepped at a 10 ms or a
20 ms control period under a straight walk at 2·Ds/T that stops at 3 s and sets off again at 5 s (the stop
step's blend into rest, the start's counter-swing twice) or random commands (seeded, every 1.3 s, so a
command often changes mid-step and the pattern re-plans the rest of the step), with a fixed sensor stream (a
deterministic function of time: the heading drifts, so the footsteps turn; pitch and roll sway). The file
keeps, per cycle, a weighted sum of the angles (Σ (j+1)·q_j, so a change of one target shows) and every 10th
cycle's full rows. Regenerate (only with the code that is to be the reference):
``python tests/engine/test_preview_reference.py``.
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

DATA = Path(__file__).parent / "data" / "preview_reference.npz"
#: name: (robot, control period s, seconds, commands "straight" (with a stop) or "random")
WALKS = {
    f"{robot}_{walk}_{int(dt * 1000)}ms": (robot, dt, seconds, walk)
    for robot in ("nao", "nao-simspark")
    for dt in (0.01, 0.02)
    for walk, seconds in (("straight", 8.0), ("random", 9.0))
}
EVERY = 10
ANGLE_TOL = 1e-9  # rad


def _sensors(t: float) -> Sensors:
    """The fixed stream: heading drift, pitch and roll sway, alternating foot forces."""
    yaw = 0.015 * t + 0.02 * math.sin(0.7 * t)
    pitch, roll = 0.015 * math.sin(3.7 * t), 0.01 * math.sin(4.9 * t + 0.3)
    cy, sy, cp, sp, cr, sr = (f(a / 2) for a in (yaw, pitch, roll) for f in (math.cos, math.sin))
    quat = (cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy)  # fmt: skip
    gyro = (0.049 * math.cos(4.9 * t + 0.3), 0.0555 * math.cos(3.7 * t), 0.015 + 0.014 * math.cos(0.7 * t))
    load = 0.5 + 0.45 * math.sin(2 * math.pi * t / 0.5)
    return Sensors.of(gyro, (0.1, 0.0, 9.8), quat, (40.0 * load, 40.0 * (1.0 - load)), (0.1, 0.0, 0.0))


def walk(name: str) -> dict[str, np.ndarray]:
    """The walk's record: per-cycle angle sums, every EVERY-th cycle's rows, and the step count."""
    robot_name, dt, seconds, kind = WALKS[name]
    robot = gf.load_robot(robot_name)
    params = gf.default_params(robot)
    params = params.replace(extra={**params.extra, "pattern": "preview"})
    engine = WalkEngine(robot, params, gains=DEFAULT_GAINS)
    assert engine.pattern_name == "preview"
    straight = WalkCommand(2 * params.step_length / params.period, 0.0, 0.0)
    if kind == "random":
        source = RandomCommands(walk_limits(robot, params), seed=3, every=1.3)
    else:
        source = ScheduledCommands([(0.0, straight), (3.0, STOP), (5.0, straight)])
    angles = []
    for k in range(int(round(seconds / dt))):
        t = k * dt
        out = engine.step(dt, source(t, None), _sensors(t))
        angles.append(out.angles.copy())
    a = np.array(angles)
    return {"angle_sums": a @ np.arange(1, a.shape[1] + 1), "angles": a[::EVERY],
            "steps": np.array([engine.report.steps], dtype=float)}  # fmt: skip


@pytest.fixture(scope="module")
def reference():
    with np.load(DATA) as data:
        return {k: data[k] for k in data.files}


@pytest.mark.parametrize("name", sorted(WALKS))
def test_the_preview_walk_is_as_recorded(reference, name):
    got = walk(name)
    want = {key: reference[f"{name}/{key}"] for key in got}
    np.testing.assert_array_equal(got["steps"], want["steps"])
    weight = float(np.arange(1, got["angles"].shape[1] + 1).sum())
    np.testing.assert_allclose(got["angles"], want["angles"], rtol=0, atol=ANGLE_TOL)
    np.testing.assert_allclose(got["angle_sums"], want["angle_sums"], rtol=0, atol=ANGLE_TOL * weight)


def test_the_walks_step_and_move(reference):
    """Every walk planned its steps and its joints moved (a record of standing proves little)."""
    for name in WALKS:
        assert reference[f"{name}/steps"][0] >= 8, name
        assert np.ptp(reference[f"{name}/angles"], axis=0).max() > 0.1, name


if __name__ == "__main__":
    DATA.parent.mkdir(exist_ok=True)
    records = {f"{name}/{key}": value for name in WALKS for key, value in walk(name).items()}
    np.savez_compressed(DATA, **records)
    for name in WALKS:
        print(name, "steps", records[f"{name}/steps"].tolist(), "cycles", records[f"{name}/angle_sums"].size)
