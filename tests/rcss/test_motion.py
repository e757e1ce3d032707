"""What the agent plays: server sensors in the robot frame, a fixed program looped, the walk engine per cycle."""

from __future__ import annotations

import numpy as np
import pytest

from gaitforge.engine import Pose2, WalkCommand, walk_limits
from gaitforge.engine.navigate import ConstantCommand, RandomCommands, ScheduledCommands
from gaitforge.errors import GaitParamsError
from gaitforge.plan import default_params
from gaitforge.rcss.cycle import CYCLE_S
from gaitforge.rcss.motion import (
    EngineMotion,
    ProgramMotion,
    engine_motion,
    sensors_from,
    to_robot_frame,
)
from gaitforge.rcss.perception import FRP, Perception
from gaitforge.rcss.program import CycleProgram
from gaitforge.robot import load_robot


def test_simspark_axes_turn_into_the_robot_frame_and_mujoco_axes_stay() -> None:
    """rcssserver3d's Nao: x right, y forward → (x, y, z)_robot = (y, −x, z)_server."""
    assert to_robot_frame((1.0, 2.0, 3.0), "rcssserver3d") == (2.0, -1.0, 3.0)
    assert to_robot_frame((1.0, 2.0, 3.0), "rcssservermj") == (1.0, 2.0, 3.0)
    assert to_robot_frame(None, "rcssserver3d") is None


def test_sensors_of_a_perception() -> None:
    p = Perception(gyro=(0.1, 0.2, 0.3), accel=(0.0, 1.0, 9.8), torso_quat=(1.0, 0.0, 0.0, 0.0),
                   force_resistance={"lf": FRP((0.0, 0.0, 0.0), (1.0, 2.0, 20.0))})  # fmt: skip
    spark = sensors_from(p, "rcssserver3d", {"LKneePitch": 0.5})
    assert spark.gyro == (0.2, -0.1, 0.3) and spark.accel == (1.0, -0.0, 9.8)
    assert spark.foot_force == (20.0, 0.0)  # the right foot sent no FRP: in the air
    assert spark.orientation == (1.0, 0.0, 0.0, 0.0) and spark.joints == {"LKneePitch": 0.5}
    mj = sensors_from(p, "rcssservermj")
    assert mj.gyro == (0.1, 0.2, 0.3) and mj.foot_force is None and mj.joints == {}


def test_a_program_is_played_row_by_row_and_loops() -> None:
    angles = np.arange(6.0).reshape(3, 2)
    program = CycleProgram(names=("a", "b"), angles=angles, velocities=-angles, swing_ends=(2,), step_length=0.04,
                          hold={"arm": 1.0}, label="three rows")  # fmt: skip
    motion = ProgramMotion(program)
    assert motion.names == ("a", "b") and motion.hold == {"arm": 1.0} and motion.label == "three rows"
    assert motion.step_length == 0.04 and list(motion.first_pose) == [0.0, 1.0]
    rows = [motion.next(None, None, CYCLE_S) for _ in range(4)]  # type: ignore[arg-type]  # sensors unread
    assert [list(q) for q, _, _ in rows] == [[0, 1], [2, 3], [4, 5], [0, 1]]
    assert [list(v) for _, v, _ in rows][1] == [-2, -3] and [s for _, _, s in rows] == [False, False, True, False]
    motion.reset()
    assert list(motion.next(None, None, CYCLE_S)[0]) == [0, 1]  # type: ignore[arg-type]


@pytest.fixture(scope="module")
def nao_motion() -> EngineMotion:
    robot = load_robot("nao-simspark")
    return engine_motion(robot, default_params(robot, dt=CYCLE_S, steps=20))


def test_the_engine_walks_one_step_a_cycle_and_reports_its_landings(nao_motion: EngineMotion) -> None:
    motion = nao_motion
    motion.reset()
    assert motion.names == motion.engine.names and np.allclose(motion.first_pose, motion.engine.stand_angles())
    period = motion.engine.params.period
    cycles = int(round(3 * period / CYCLE_S))
    sensors = sensors_from(Perception(accel=(0.0, 0.0, 9.81)), "rcssserver3d")
    landed = 0
    for _ in range(cycles):
        angles, velocities, step = motion.next(sensors, None, CYCLE_S)
        assert angles.shape == velocities.shape == (len(motion.names),) and np.isfinite(angles).all()
        landed += step
    assert motion.t == pytest.approx(cycles * CYCLE_S)
    assert 3 <= landed <= 6  # two landings per gait cycle, minus the start from standing
    motion.reset()
    assert motion.t == 0.0


def test_the_arms_hang_down_and_unknown_robots_hold_nothing() -> None:
    robot = load_robot("nao-simspark")
    motion = engine_motion(robot, default_params(robot, dt=CYCLE_S, steps=4))
    assert motion.hold == {"LShoulderPitch": pytest.approx(np.pi / 2), "RShoulderPitch": pytest.approx(np.pi / 2)}
    motion.hold["LShoulderPitch"] = 0.0  # a copy: the robot's description stays as it is
    assert robot.rest_pose["LShoulderPitch"] == pytest.approx(np.pi / 2)
    assert load_robot("nao-thesis").rest_pose == {}
    assert load_robot("K1").rest_pose["Left_Shoulder_Roll"] == -1.3


def test_the_engine_walks_straight_at_the_gaits_own_speed() -> None:
    robot = load_robot("nao-simspark")
    params = default_params(robot, dt=CYCLE_S, steps=20)
    motion = engine_motion(robot, params)
    command = motion.commands(0.0, None)
    assert command.vx == pytest.approx(2 * params.step_length / params.period) and command.vy == command.vyaw == 0
    assert motion.label.startswith("walk engine (open loop)") and motion.hold == robot.rest_pose


def test_tracking_comes_from_the_ground_truth_poses_walk_by_walk() -> None:
    robot = load_robot("nao-simspark")
    params = default_params(robot, dt=CYCLE_S, steps=20)
    motion = engine_motion(robot, params, ConstantCommand(WalkCommand(0.0, 0.0, 0.2)))
    assert motion.tracking() == {}  # no ground truth given: nothing to report
    sensors = sensors_from(Perception(accel=(0.0, 0.0, 9.81)), "rcssserver3d")
    for walk in range(2):  # a beam between two walks: each its own track
        motion.reset()
        for k in range(400):  # a "measured" pose turning at 0.15 rad/s, 0.05 rad/s short of the command
            motion.next(sensors, Pose2(0.0, 0.01 * walk, 0.15 * k * CYCLE_S), CYCLE_S)
    out = motion.tracking()
    assert out["command_tracking"]["walks"] == 2 and out["command_tracking"]["samples"] > 0
    assert out["mean_yaw_rate_radps"] == pytest.approx(0.15, rel=1e-6)
    assert out["command_tracking"]["vyaw_rms_radps"] == pytest.approx(0.05, abs=0.01)
    assert out["drift_walk_s"] == pytest.approx(399 * CYCLE_S)


def test_poses_are_the_ground_truth_of_each_walk_with_the_heading_unwrapped() -> None:
    robot = load_robot("nao-simspark")
    motion = engine_motion(robot, default_params(robot, dt=CYCLE_S, steps=20), ConstantCommand(WalkCommand(0, 0, 0.5)))
    sensors = sensors_from(Perception(accel=(0.0, 0.0, 9.81)), "rcssserver3d")
    assert motion.poses() == []
    for walk in range(2):
        motion.reset()
        for k in range(300):  # 6 s at 0.5 rad/s: 3 rad, past pi, as the server reports it (wrapped)
            yaw = 0.5 * k * CYCLE_S
            motion.next(sensors, Pose2(0.01 * k, -0.02 * walk, (yaw + np.pi) % (2 * np.pi) - np.pi), CYCLE_S)
    walks = motion.poses()
    assert len(walks) == 2 and all(w.shape == (300, 4) for w in walks)
    assert walks[1][-1, 1] == pytest.approx(0.01 * 299) and walks[1][-1, 2] == pytest.approx(-0.02)
    assert walks[0][-1, 3] == pytest.approx(0.5 * 299 * CYCLE_S)  # 2.99 rad, not wrapped to -3.29
    assert walks[0][0, 0] == 0.0 and walks[0][-1, 0] == pytest.approx(299 * CYCLE_S)


def test_each_walks_switches_are_timed_from_the_ground_truth() -> None:
    robot = load_robot("nao-simspark")
    params = default_params(robot, dt=CYCLE_S)
    schedule = ScheduledCommands([(0.0, WalkCommand(0.0, 0.0, 0.0)), (4.0, WalkCommand(0.0, 0.0, 0.2))])
    motion = engine_motion(robot, params, schedule)
    sensors = sensors_from(Perception(accel=(0.0, 0.0, 9.81)), "rcssserver3d")
    for lag in (0.5, 1.5):  # a "measured" turn that begins 0.5 s, then 1.5 s, after the command
        motion.reset()
        yaw = 0.0
        for _ in range(500):
            yaw += 0.2 * CYCLE_S if motion.t >= 4.0 + lag else 0.0
            motion.next(sensors, Pose2(0.0, 0.0, yaw), CYCLE_S)
    turns = [entry for entry in motion.tracking()["switch_response"] if entry["command"][2] == 0.2]
    assert [entry["walk"] for entry in turns] == [0, 1]
    half = params.period / 2  # the yaw rate is measured over one step: inside ±20 % 0.8 of it after the turn began
    for entry, lag in zip(turns, (0.5, 1.5)):
        assert entry["t_s"] == pytest.approx(4.0, abs=CYCLE_S)
        assert entry["vyaw_s"] == pytest.approx(lag + 0.8 * half, abs=2 * CYCLE_S)


def test_random_commands_go_on_over_a_beam_and_a_schedule_starts_again() -> None:
    robot = load_robot("nao-simspark")
    params = default_params(robot, dt=CYCLE_S)
    sensors = sensors_from(Perception(accel=(0.0, 0.0, 9.81)), "rcssserver3d")
    limits = walk_limits(robot, params)

    def walk_starts(source) -> list[WalkCommand]:
        """The command at the start of each of two 2 s walks, a beam between them."""
        motion = engine_motion(robot, params, source)
        starts = []
        for _ in range(2):
            motion.reset()
            starts.append(motion._command(None))
            for _ in range(100):
                motion.next(sensors, Pose2(0.0, 0.0, 0.0), CYCLE_S)
        return starts

    fresh = RandomCommands(limits, seed=3, every=0.7)
    first, second = walk_starts(RandomCommands(limits, seed=3, every=0.7))
    assert first == fresh(0.0, None) and second == fresh(2.0, None) != first  # the run's next, not the first again
    schedule = ScheduledCommands([(0.0, WalkCommand(0.1, 0.0, 0.0)), (1.0, WalkCommand(0.0, 0.0, 0.2))])
    assert walk_starts(schedule) == [WalkCommand(0.1, 0.0, 0.0)] * 2  # each walk runs the schedule from its start


@pytest.mark.parametrize("ramp", [None, 0.25])
def test_a_stop_slows_down_walks_on_the_spot_then_stands(ramp) -> None:
    robot = load_robot("nao-simspark")
    params = default_params(robot, dt=CYCLE_S)
    if ramp is not None:  # a gait whose steps change by a quarter step at most
        step = ramp * params.step_length
        params = params.replace(extra={"limit_max_start_step": step, "limit_max_step_change_x": step})
    motion = engine_motion(robot, params)
    sensors = sensors_from(Perception(accel=(0.0, 0.0, 9.81)), "rcssserver3d")
    for _ in range(int(3 * params.period / CYCLE_S)):
        motion.next(sensors, None, CYCLE_S)
    assert motion.engine.walking and not motion.stopped
    assert motion.stop() and not motion.stopped
    asked, advances, t_stop = [], [], motion.t
    while not motion.stopped and motion.t - t_stop < 8 * params.period:
        motion.next(sensors, None, CYCLE_S)
        asked.append(motion.engine.command)
        advances.append(motion.engine.planner.advance[0])
    assert motion.stopped and motion.engine.standing
    stops = [c.stop for c in asked]
    first_stop = stops.index(True)
    assert all(stops[first_stop:]) and not any(stops[:first_stop])  # slowing, on the spot, then the stop for good
    vx = np.array([c.vx for c in asked[:first_stop]])
    ramp_cycles = int(round(motion.stop_ramp * params.period / CYCLE_S))
    assert np.all(np.diff(vx) <= 1e-12) and vx[0] > 0 and np.all(vx[ramp_cycles:] == 0.0)
    assert np.all(np.diff(advances[:first_stop]) <= 1e-12)  # the steps only shorten
    zero = next(i for i, a in enumerate(advances) if a == 0.0)
    assert (first_stop - zero) * CYCLE_S >= motion.stop_on_the_spot * params.period - CYCLE_S


def test_a_gait_file_sets_the_stop_and_a_bad_setting_is_refused_by_value() -> None:
    robot = load_robot("nao-simspark")
    params = default_params(robot, dt=CYCLE_S)
    plain = engine_motion(robot, params)
    assert (plain.stop_ramp, plain.stop_on_the_spot) == (2.0, 0.5)
    motion = engine_motion(robot, params.replace(extra={"stop_ramp": 4.0, "stop_on_the_spot": 0.0}))
    assert (motion.stop_ramp, motion.stop_on_the_spot) == (4.0, 0.0)
    for bad in (-1.0, float("nan"), 21.0):
        with pytest.raises(GaitParamsError, match=r"stop_ramp.*got"):
            engine_motion(robot, params.replace(extra={"stop_ramp": bad}))


def test_a_cadence_gait_says_its_slow_period_and_stops_at_it() -> None:
    robot = load_robot("nao-simspark")
    params = default_params(robot, dt=CYCLE_S)
    params = params.replace(extra={"slow_period": 1.4 * params.period})
    motion = engine_motion(robot, params)
    assert f"T = {1.4 * params.period:.3f} s when slow" in motion.label
    sensors = sensors_from(Perception(accel=(0.0, 0.0, 9.81)), "rcssserver3d")
    for _ in range(int(3 * params.period / CYCLE_S)):
        motion.next(sensors, None, CYCLE_S)
    motion.stop()
    while not motion.stopped and motion.t < 20 * params.period:
        motion.next(sensors, None, CYCLE_S)
    assert motion.stopped
    # The ramp's last steps and the stop at the slow cadence: longer steps than the gait's T/2.
    durations = np.diff([t for t, _ in motion.engine.step_log])
    assert durations.max() > 0.6 * params.period
