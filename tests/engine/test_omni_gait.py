"""The shipped omnidirectional nao gait (gaits/nao-omni.json): its limits; it side-steps and turns in MuJoCo."""

from __future__ import annotations

import math

import pytest

from gaitforge.engine import WalkCommand, WalkEngine, walk_limits
from gaitforge.gaits import gait_path
from gaitforge.plan.params import resolve_params
from gaitforge.robot import load_robot


def _gait():
    robot = load_robot("nao")
    return robot, resolve_params(robot, gait_path("nao-omni.json"))


def test_the_omni_gait_is_the_fast_gait_with_its_measured_limits():
    robot, params = _gait()
    assert params.period == pytest.approx(0.6)
    assert 2 * params.step_length / params.period == pytest.approx(0.1333, abs=1e-4)
    lim = walk_limits(robot, params)
    assert (lim.max_vy, lim.max_vyaw, lim.max_vx_back) == pytest.approx((0.12, 0.6, 0.1))
    # the legs' roll model alone (no gait-file limits) already allows ~0.11 m/s sideways at this gait
    model = walk_limits(robot, resolve_params(robot, None, period=0.6, step_length=0.04, lift=0.02, d_xs=0.024,
                                              d_xe=0.0072, d_ys=0.045, d_ym=0.04, d_ye=0.035))  # fmt: skip
    assert 0.1 <= model.max_vy <= 0.12


@pytest.mark.parametrize("command, axis, at_least", [
    (WalkCommand(0.0, 0.12, 0.0), "vy", 0.095),
    (WalkCommand(0.0, 0.0, -0.6), "vyaw", -0.52),
])  # fmt: skip
def test_the_omni_gait_side_steps_and_turns_in_mujoco(command, axis, at_least):
    """8 s closed loop: no fall, and (after the first 2 s) at least ``at_least`` of the asked speed."""
    pytest.importorskip("mujoco")
    import numpy as np  # noqa: PLC0415

    from gaitforge.engine.stabiliser import DEFAULT_GAINS  # noqa: PLC0415
    from gaitforge.sim.engine_driver import drive  # noqa: PLC0415
    from gaitforge.sim.runner import Simulator  # noqa: PLC0415

    robot, params = _gait()
    engine = WalkEngine(robot, params.with_default_feedback(DEFAULT_GAINS))
    result, driver = drive(Simulator(robot), engine, command, 8.0)
    assert result.summary()["falls"] == 0
    t, poses = np.asarray(driver.t), np.asarray(driver.pose_log)
    k = int(np.searchsorted(t, 2.0))
    span = t[-1] - t[k]
    if axis == "vy":
        measured = (poses[-1, 1] - poses[k, 1]) / span  # the heading stays ~0 (checked below)
        assert abs(math.degrees(poses[-1, 2])) < 5
        assert measured >= at_least
    else:
        measured = (np.unwrap(poses[:, 2])[-1] - np.unwrap(poses[:, 2])[k]) / span
        assert measured <= at_least
