"""The shipped K1 MuJoCo gait (gaits/K1-omni.json): its limits; it walks backwards and switches to turning."""

from __future__ import annotations

import pytest

from gaitforge.engine import WalkCommand, WalkEngine, walk_limits
from gaitforge.gaits import gait_path
from gaitforge.plan.params import resolve_params

pytest.importorskip("rcsssmj", reason="rcsssmj (Booster K1) is not installed")


def _gait(name: str = "K1-omni.json"):
    from gaitforge.kinematics.foot_pitch import fit_foot_pitch  # noqa: PLC0415
    from gaitforge.robot import load_robot  # noqa: PLC0415

    robot = fit_foot_pitch(load_robot("K1"))
    return robot, resolve_params(robot, gait_path(name))


def test_the_k1_omni_gait_is_the_server_gait_with_its_mujoco_limits():
    robot, params = _gait()
    server = _gait("K1-rcssservermj.json")[1]
    assert (params.period, params.step_length, params.hip_height) == (server.period, server.step_length,
                                                                      server.hip_height)  # fmt: skip
    assert params.lift == pytest.approx(0.055) and params.lift > server.lift
    lim = walk_limits(robot, params)
    limits = (lim.max_vx, lim.max_vx_back, lim.max_step_change_x, lim.max_start_step)
    # session 12: the forward advance changes by 0.012 m a step and a slowing step by 0.015 m (with 0.02 and 0.03:
    # 4 falls in seeds 0-5 of 300 s random commands, those recorded forward tips after slowing; docs/engine_k1.md)
    assert limits == pytest.approx((0.33, 0.2, 0.012, 0.015))
    assert walk_limits(robot, server).max_vx > 0.48  # the scaled limit K1 could not walk in MuJoCo
    engine = WalkEngine(robot, params)
    assert engine.heading_cap == 1.0 and engine.stabiliser.heading_gain == 2.0
    # every gain written out: the walk is the same with or without --closed-loop
    from gaitforge.engine.stabiliser import DEFAULT_GAINS  # noqa: PLC0415

    assert params.with_default_feedback(DEFAULT_GAINS).feedback == params.feedback


def _walk(params, robot, commands, duration: float):
    pytest.importorskip("mujoco")
    from gaitforge.sim.engine_driver import drive  # noqa: PLC0415
    from gaitforge.sim.runner import Simulator  # noqa: PLC0415

    result, driver = drive(Simulator(robot), WalkEngine(robot, params), commands, duration)
    return result.summary(), driver


def test_k1_walks_backwards_at_its_limit_in_mujoco():
    """20 s closed loop at −0.2 m/s (the server gait fell 17 times a minute at −0.24, 3 at −0.15): no fall, and
    faster than 0.1 m/s backwards after the first 2 s."""
    import numpy as np  # noqa: PLC0415

    from gaitforge.engine.stabiliser import DEFAULT_GAINS  # noqa: PLC0415

    robot, params = _gait()
    summary, driver = _walk(params.with_default_feedback(DEFAULT_GAINS), robot, WalkCommand(-0.2, 0.0, 0.0), 20.0)
    assert summary["falls"] == 0
    t, poses = np.asarray(driver.t), np.asarray(driver.pose_log)
    k = int(np.searchsorted(t, 2.0))
    assert -(poses[-1, 0] - poses[k, 0]) / (t[-1] - t[k]) >= 0.1


def test_k1_switches_from_full_speed_forward_to_turning_without_a_fall():
    from gaitforge.engine.navigate import ScheduledCommands  # noqa: PLC0415

    robot, params = _gait()
    summary, driver = _walk(params, robot, ScheduledCommands.parse("0.33,0,0@0;0,0,0.599@6"), 10.0)
    assert summary["falls"] == 0
    assert driver.pose_log[-1][0] > 1.0  # it walked forward before it turned


def test_k1_stops_from_full_speed_down_its_stop_ramp():
    """Stopping from 0.33 m/s down the gait's stop ramp, without a fall (in one step it fell twice in 20 s)."""
    from gaitforge.engine.navigate import ScheduledCommands  # noqa: PLC0415

    robot, params = _gait()
    assert (params.extra["stop_ramp"], params.extra["stop_on_the_spot"]) == (2.0, 0.5)
    summary, driver = _walk(params, robot, ScheduledCommands.parse("0.33,0,0@0;stop@4"), 8.0)
    assert summary["falls"] == 0 and driver.engine.standing
