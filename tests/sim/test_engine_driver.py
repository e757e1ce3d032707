"""The walk engine in MuJoCo (sim/engine_driver.py): sensors in, targets out, the summary's figures."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitforge.engine import DEFAULT_GAINS, STOP, Pose2, WalkCommand, WalkEngine
from gaitforge.engine.navigate import ConstantCommand, RandomCommands, WaypointNavigator
from gaitforge.plan import default_params
from gaitforge.sim.balance import chain
from gaitforge.sim.engine_driver import EngineDriver, drive

SUMMARY_KEYS = {"command_tracking", "heading_drift_deg", "heading_final_deg", "heading_swing_deg", "heading_wander_deg",
                "lateral_drift_m", "engine"}


@pytest.fixture(scope="module")
def params(nao):
    return default_params(nao)


@pytest.fixture(scope="module")
def straight(nao, nao_sim, params):
    """nao, 8 s straight at the gait's own speed, open loop (as planned)."""
    engine = WalkEngine(nao, params)
    v = 2 * params.step_length / params.period
    result, driver = drive(nao_sim, engine, WalkCommand(v, 0.0, 0.0), 8.0)
    return v, result, driver


def test_a_short_straight_walk_does_not_fall(straight):
    v, result, driver = straight
    assert result.falls == 0
    assert result.steps >= 8
    assert result.distance_m > 0.6 * v * (8.0 - 1.5)  # it walked (minus the start and the settling)


def test_summary_has_the_engine_figures(straight, params):
    v, result, driver = straight
    summary = driver.summary()
    assert SUMMARY_KEYS <= set(summary)
    engine = summary["engine"]
    assert engine["steps_planned"] >= 10 and engine["ik_failures"] == 0
    assert engine["sensors_held_total"] == 0 and engine["clamp_reports"] == []
    tracking = summary["command_tracking"]
    assert tracking["samples"] > 100
    # The body follows the command: forward speed within 20 % of it, no sideways or turning speed to speak of.
    assert tracking["vx_rms_mps"] < 0.2 * v
    assert tracking["vy_rms_mps"] < 0.02 and tracking["vyaw_rms_radps"] < 0.05
    assert abs(summary["heading_drift_deg"]) < 5.0
    assert abs(summary["lateral_drift_m"]) < 0.1
    assert summary["along_m"] == pytest.approx(result.distance_m, abs=0.05)
    assert summary["engine_restarts"] == 1
    assert "waypoints" not in summary
    assert math.isfinite(summary["torso_pitch_rms_rad"]) and summary["torso_pitch_max_rad"] < 0.5


def test_driver_logs_each_tick_from_the_start_pose(straight, nao_sim):
    _, result, driver = straight
    n = len(driver.t)
    assert n == len(driver.command_log) == len(driver.pose_log) == len(driver.frames) > 300
    assert np.allclose(np.diff(driver.t), nao_sim.control_dt)
    first = driver.pose_log[0]
    assert abs(first[0]) < 1e-9 and abs(first[1]) < 1e-9 and abs(first[2]) < 1e-9  # the start frame
    assert driver.pose_log[-1][0] > 0.3
    assert all(c == pytest.approx(driver.command_log[0]) for c in driver.command_log)
    # The engine saw the body's sensors: its heading is the simulated torso's.
    assert driver.engine.stabiliser.yaw is not None
    assert driver.describe_commands().startswith("command vx")


def test_the_engine_targets_reach_the_actuators(nao, nao_sim, params):
    engine = WalkEngine(nao, params)
    seen: list[np.ndarray] = []
    driver_ref: list[EngineDriver] = []

    def after(tick, data):  # runs after the driver: ctrl holds the engine's targets
        if driver_ref and nao_sim.program_tick >= 0:
            seen.append(np.array(data.ctrl[driver_ref[0].cols]))

    driver = EngineDriver(nao_sim, engine, ConstantCommand(WalkCommand(0.05, 0.0, 0.0)))
    driver_ref.append(driver)
    nao_sim.run(driver.program(), 2.0, control=chain(driver, after))
    assert len(seen) == len(driver.frames) > 50
    angles = np.array(seen)
    assert np.isfinite(angles).all()
    assert np.ptp(angles, axis=0).max() > 0.05  # the legs move
    names = nao.leg_joint_names
    # The one HipYawPitch motor: both leg entries equal.
    assert np.array_equal(angles[:, names.index("LHipYawPitch")], angles[:, names.index("RHipYawPitch")])


def test_an_arm_swing_gait_swings_the_simulated_arms_against_the_legs(nao, nao_sim, params):
    import dataclasses  # noqa: PLC0415

    engine = WalkEngine(nao, dataclasses.replace(params, extra={**params.extra, "arm_swing": 10.0}))
    model = nao_sim.model
    left, right = (int(model.joint(n).qposadr[0]) for n in ("LShoulderPitch", "RShoulderPitch"))
    arms: list[tuple[float, float]] = []

    def after(tick, data):
        if nao_sim.program_tick >= 0:
            arms.append((float(data.qpos[left]), float(data.qpos[right])))

    driver = EngineDriver(nao_sim, engine, ConstantCommand(WalkCommand(0.15, 0.0, 0.0)))
    assert {"LShoulderPitch", "RShoulderPitch"} <= set(model.actuator(int(c)).name for c in driver.cols)
    nao_sim.run(driver.program(), 4.0, control=chain(driver, after))
    q = np.array(arms[len(arms) // 2 :]) - np.pi / 2  # from the rest angle, the second half of the walk
    assert np.ptp(q[:, 0]) > 0.2 and np.ptp(q[:, 1]) > 0.2  # both arms swing
    assert np.corrcoef(q[:, 0], q[:, 1])[0, 1] < -0.8  # against each other


def test_closed_loop_turn_in_place_does_not_fall(nao, nao_sim, params):
    engine = WalkEngine(nao, params, gains=DEFAULT_GAINS)
    turn = engine.limits.max_vyaw
    result, driver = drive(nao_sim, engine, WalkCommand(0.0, 0.0, turn), 10.0)
    assert result.falls == 0
    tracking = driver.summary()["command_tracking"]
    assert tracking["vyaw_rms_radps"] < 0.25 * turn
    yaw = np.unwrap(result.torso_yaw)
    assert (yaw[-1] - yaw[0]) / result.time_s > 0.5 * turn


def test_closed_loop_side_step_at_the_limit_does_not_fall(nao, nao_sim, params):
    """A side step at the robot's own max_vy (0.039 m/s on nao; the issue asks ≥ 0.1 m/s) keeps its feet."""
    engine = WalkEngine(nao, params, gains=DEFAULT_GAINS)
    vy = engine.limits.max_vy
    result, driver = drive(nao_sim, engine, WalkCommand(0.0, vy, 0.0), 10.0)
    first = result.fall_log[0].t if result.fall_log else math.nan
    assert result.falls == 0, f"{result.falls} falls side-stepping at {vy:.3f} m/s (the first at {first:.1f} s)"


def test_closed_loop_random_commands_within_the_limits_do_not_fall(nao, nao_sim, params):
    """``--command random``: a new command within the limits every 2 s; the walk must keep its feet."""
    engine = WalkEngine(nao, params, gains=DEFAULT_GAINS)
    result, driver = drive(nao_sim, engine, RandomCommands(engine.limits, seed=0), 30.0)
    summary = driver.summary()
    assert summary["command_tracking"]["samples"] > 0
    assert result.falls == 0, f"{result.falls} falls in 30 s (at {[round(f.t, 1) for f in result.fall_log]} s)"


def test_waypoints_in_the_summary(nao, nao_sim, params):
    engine = WalkEngine(nao, params, gains=DEFAULT_GAINS)
    nav = WaypointNavigator([Pose2(0.3, 0.0, 0.0)], engine.limits)
    result, driver = drive(nao_sim, engine, nav, 10.0)
    summary = driver.summary()
    assert result.falls == 0
    (point,) = summary["waypoints"]
    assert point["target"] == [0.3, 0.0, 0.0]
    assert point["reached"] and point["error_m"] < 0.05 and point["error_deg"] < 5.0
    assert 0.0 < point["time_s"] < 10.0
    assert driver.describe_commands() == "1 waypoints"
    assert np.isnan(driver.command_log[-1]).all()  # standing at the end: a stop
    assert STOP.stop


def test_after_a_fall_the_command_source_time_goes_on(nao, nao_sim, params):
    """A push that makes the robot fall: the engine restarts, but the command source's clock must not
    (else ``--command random`` replays its first commands after every fall, and a waypoint's settle
    timer and ``time_s`` restart from 0)."""
    seen: list[float] = []

    def source(t, pose):
        seen.append(t)
        return WalkCommand(0.1, 0.0, 0.0)

    def push(tick, data):  # 60 N forward on the torso for 0.3 s, 3 s into the run
        data.xfrc_applied[nao_sim.root] = [60.0, 0, 0, 0, 0, 0] if 300 <= tick < 330 else 0.0

    result, driver = drive(nao_sim, WalkEngine(nao, params), source, 10.0, on_tick=push)
    assert result.falls >= 1 and driver.restarts >= 2  # the push did its job
    backwards = np.flatnonzero(np.diff(seen) < 0)
    assert backwards.size == 0, (
        f"the command time went back from {seen[backwards[0]]:.2f} s to {seen[backwards[0] + 1]:.2f} s"
    )


def test_the_driver_reads_the_body_as_pose_and_the_sensor_names_say(nao, nao_sim, params):
    """Each tick the engine gets the model's sensors (imu_gyro, imu_acc, imu_quat, imu_vel, the sole
    touches) and the command source the torso's pose in the first start's frame: to the bit what
    ``EngineDriver.pose`` and a plain read of ``data.sensordata`` by name give (the driver keeps its views
    of the data and the start frame's cos and sin instead)."""
    engine = WalkEngine(nao, params, gains=DEFAULT_GAINS)
    m = nao_sim.model
    read = lambda data, name: tuple(float(v) for v in data.sensor(name).data)  # noqa: E731
    got, want = [], []
    step = engine.step

    def spy(dt, command, sensors):
        got.append(sensors)
        return step(dt, command, sensors)

    engine.step = spy
    poses: list[tuple[float, float, float]] = []

    def source(t, pose):
        poses.append((pose.x, pose.y, pose.yaw))
        return WalkCommand(0.05, 0.0, 0.1)

    def after(tick, data):  # after the driver, before the tick's physics: the same data it read
        if nao_sim.program_tick >= 0:
            force = (read(data, "left_touch")[0], read(data, "right_touch")[0])
            want.append(((read(data, "imu_gyro"), read(data, "imu_acc"), read(data, "imu_quat"), force,
                          read(data, "imu_vel")), driver.pose(data)))  # fmt: skip

    driver = EngineDriver(nao_sim, engine, source)
    nao_sim.run(driver.program(), 3.0, control=chain(driver, after))
    assert len(got) == len(want) == len(poses) > 100 and m.nsensor >= 6
    for sensors, (values, _) in zip(got, want):
        assert (sensors.gyro, sensors.accel, sensors.orientation, sensors.foot_force, sensors.velocity) == values
        assert sensors.joints == {}
    assert poses == [(p.x, p.y, p.yaw) for _, p in want] == driver.pose_log
    assert abs(poses[-1][2]) > 0.05  # it turned: the heading is the start frame's


def test_a_constant_command_s_pose_log_is_the_torso_s_pose_at_each_tick(nao, nao_sim, params):
    """Under a constant command the driver makes no pose in the loop, only when ``pose_log`` is read: the
    same poses, to the bit, as ``EngineDriver.pose`` of the data at each tick (and read twice, the same)."""
    want = []

    def after(tick, data):  # after the driver, before the tick's physics: the data it read
        if nao_sim.program_tick >= 0:
            pose = driver.pose(data)
            want.append((pose.x, pose.y, pose.yaw))

    engine = WalkEngine(nao, params, gains=DEFAULT_GAINS)
    driver = EngineDriver(nao_sim, engine, WalkCommand(0.08, 0.0, 0.2))
    nao_sim.run(driver.program(), 2.0, control=chain(driver, after))
    assert len(want) > 100 and driver.pose_log == want == driver.pose_log
    assert abs(want[-1][2]) > 0.05 and want[-1][0] > 0.01  # it walked and turned
