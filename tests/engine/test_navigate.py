"""Command sources and tracking figures (engine/navigate.py)."""

from __future__ import annotations

import argparse
import math

import numpy as np
import pytest

from gaitforge.engine import STOP, Pose2, WalkCommand, WalkEngine
from gaitforge.engine.command import WalkLimits
from gaitforge.engine.navigate import (
    ConstantCommand,
    RandomCommands,
    ScheduledCommands,
    WaypointNavigator,
    heading_and_drift,
    parse_waypoints,
    switch_response,
    tracking_summary,
)
from gaitforge.errors import GaitforgeError
from gaitforge.jobs.options import command_source
from gaitforge.plan import default_params
from gaitforge.robot import load_robot

LIMITS = WalkLimits(
    max_vx=0.2, max_vx_back=0.1, max_vy=0.05, max_vyaw=0.4,
    max_step_change_x=0.08, max_step_change_y=0.01, max_step_change_yaw=0.15,
)  # fmt: skip
PERIOD = 1.081066


def test_constant_command():
    c = WalkCommand(0.1, 0.0, 0.2)
    source = ConstantCommand(c)
    assert source(0.0, None) == c and source(123.4, Pose2(1, 2, 3)) == c


def test_random_commands_are_deterministic_by_seed_and_within_the_limits():
    a, b, other = RandomCommands(LIMITS, seed=7), RandomCommands(LIMITS, seed=7), RandomCommands(LIMITS, seed=8)
    times = np.arange(0.0, 60.0, 0.02)
    seq_a = [a(t, None) for t in times]
    seq_b = [b(t, None) for t in times]
    assert seq_a == seq_b
    assert [other(t, None) for t in times] != seq_a
    for c in seq_a:
        assert not c.stop
        assert -LIMITS.max_vx_back <= c.vx <= LIMITS.max_vx
        assert abs(c.vy) <= LIMITS.max_vy and abs(c.vyaw) <= LIMITS.max_vyaw
    # They cover the range (uniform): both signs on every axis over 30 draws.
    distinct = list(dict.fromkeys(seq_a))
    assert len(distinct) == 30
    for axis in ("vx", "vy", "vyaw"):
        values = [getattr(c, axis) for c in distinct]
        assert min(values) < 0 < max(values)


def test_random_commands_change_every_two_seconds_only():
    source = RandomCommands(LIMITS, seed=1)
    times = np.arange(0.0, 20.0, 0.01)
    commands = [source(t, None) for t in times]
    changes = [times[i] for i in range(1, len(times)) if commands[i] != commands[i - 1]]
    assert changes == pytest.approx([2.0 * k for k in range(1, 10)], abs=0.011)
    # Asking out of order (a late time first) gives the same commands.
    late = RandomCommands(LIMITS, seed=1)
    assert late(19.0, None) == commands[1900] and late(0.5, None) == commands[50]
    assert RandomCommands(LIMITS, seed=1, every=0.5)(0.6, None) == RandomCommands(LIMITS, seed=1, every=0.5)(0.9, None)
    with pytest.raises(GaitforgeError, match="0"):
        RandomCommands(LIMITS, every=0.0)


def test_parse_waypoints():
    poses = parse_waypoints("1,0,0;1,1,90; 0,1,180 ;0,0,270;")
    assert [(p.x, p.y) for p in poses] == [(1, 0), (1, 1), (0, 1), (0, 0)]
    assert [p.yaw for p in poses] == pytest.approx([0.0, math.pi / 2, math.pi, 1.5 * math.pi])
    assert parse_waypoints("-0.5,0.25,-45")[0] == Pose2(-0.5, 0.25, math.radians(-45))


@pytest.mark.parametrize("text, names", [("1,0", "'1,0'"), ("1,0,0;a,b,c", "waypoint 2"), ("1,0,0,0", "'1,0,0,0'"),
                                         ("0,0,nan", "'0,0,nan'"), ("", "''"), (" ; ;", "' ; ;'")])  # fmt: skip
def test_parse_waypoints_errors_name_the_value(text, names):
    with pytest.raises(GaitforgeError) as info:
        parse_waypoints(text)
    message = str(info.value)
    assert names in message and "\n" not in message and "--waypoints" in message


ORIGIN = Pose2(0.0, 0.0, 0.0)


def _kinematic_run(source, duration: float, dt: float = 0.02, start: Pose2 = ORIGIN):
    """Integrate the commanded velocity exactly (a body that does what it is told); the poses per cycle."""
    x, y, yaw = start.x, start.y, start.yaw
    poses, commands = [], []
    for k in range(int(round(duration / dt))):
        command = source(k * dt, Pose2(x, y, yaw))
        poses.append((x, y, yaw))
        commands.append((math.nan,) * 3 if command.stop else command.as_tuple())
        if command.stop:
            continue
        # Exact integration of a constant body-frame twist over dt (an arc).
        w = command.vyaw
        if abs(w) < 1e-12:
            dx, dy = command.vx * dt, command.vy * dt
        else:
            s, c = math.sin(w * dt), 1.0 - math.cos(w * dt)
            dx, dy = (command.vx * s - command.vy * c) / w, (command.vy * s + command.vx * c) / w
        x += math.cos(yaw) * dx - math.sin(yaw) * dy
        y += math.sin(yaw) * dx + math.cos(yaw) * dy
        yaw += w * dt
    return np.array(poses), np.array(commands)


def test_waypoint_navigator_walks_the_square_on_a_kinematic_body():
    nav = WaypointNavigator(parse_waypoints("1,0,0;1,1,90;0,1,180;0,0,270"), LIMITS)
    poses, commands = _kinematic_run(nav, 90.0)
    assert nav.done
    times = []
    for result in nav.results:
        assert result.reached
        assert result.error_m < nav.tolerance_m and result.error_deg < math.degrees(nav.tolerance_rad)
        times.append(result.time_s)
    assert times == sorted(times) and times[-1] < 60.0
    final = poses[-1]
    assert math.hypot(final[0], final[1]) < 0.03
    assert abs(math.remainder(final[2] - 1.5 * math.pi, 2 * math.pi)) < math.radians(3)
    # Every command is within the limits, and the body stopped once done.
    moving = ~np.isnan(commands).any(axis=1)
    assert (commands[moving, 0] <= LIMITS.max_vx + 1e-12).all()
    assert (commands[moving, 0] >= -LIMITS.max_vx_back - 1e-12).all()
    assert (np.abs(commands[moving, 1]) <= LIMITS.max_vy + 1e-12).all()
    assert (np.abs(commands[moving, 2]) <= LIMITS.max_vyaw + 1e-12).all()
    assert np.isnan(commands[-10:]).all()
    d = nav.results[0].to_dict()
    assert d["target"] == [1.0, 0.0, 0.0] and d["reached"] is True
    assert set(d) == {"target", "reached", "error_m", "error_deg", "time_s", "how"} and d["how"] == "standing"


def test_pass_through_stops_on_the_last_waypoint_only():
    square = parse_waypoints("1,0,0;1,1,90;0,1,180;0,0,270")
    stopping = WaypointNavigator(square, LIMITS, average_s=0.5)
    _, stopped = _kinematic_run(stopping, 90.0)
    passing = WaypointNavigator(square, LIMITS, average_s=0.5, pass_through=True)
    poses, commands = _kinematic_run(passing, 90.0)
    assert passing.done and all(r.reached for r in passing.results)
    assert [r.walking for r in passing.results] == [True, True, True, False]
    assert [r.to_dict()["how"] for r in passing.results] == ["walking"] * 3 + ["standing"]
    for r in passing.results:
        assert r.error_m < passing.tolerance_m and r.error_deg < math.degrees(passing.tolerance_rad)
    # no stop before the last waypoint's: the walk goes on from one target to the next
    last = passing.results[-1].time_s
    first_stop = int(np.argmax(np.isnan(commands).any(axis=1)))
    assert first_stop * 0.02 > passing.results[2].time_s
    assert last <= stopping.results[-1].time_s - 3 * stopping.settle_s + 1e-9  # it saved the three settles
    assert math.hypot(poses[-1][0], poses[-1][1]) < 0.03


def test_pass_through_without_waypoints_is_a_one_line_error():
    args = argparse.Namespace(walk_command="0.1,0,0", waypoints=None, pass_through=True, seed=0)
    robot = load_robot("nao")
    with pytest.raises(GaitforgeError, match="--pass-through walks through --waypoints"):
        command_source(args, robot, default_params(robot))


def _creeping_run(nav, duration: float, *, creep: float, swing_deg: float, x: float = 0.0, dt: float = 0.02,
                  period: float = 0.5) -> None:  # fmt: skip
    """A body that walks ``creep`` m/s further forward than it is told while it steps (K1 in MuJoCo: 2–3
    cm/s) and whose torso swings each gait period about where it walks: its heading by ±``swing_deg``
    (K1: ±4–8°), and sideways by ±4 cm a quarter period later; it stands still, unswung, on a stop."""
    y = yaw = 0.0
    walking = False
    for k in range(int(round(duration / dt))):
        t = k * dt
        phase = 2 * math.pi * t / period
        swing = math.radians(swing_deg) * math.sin(phase) if walking else 0.0
        sway = 0.04 * math.cos(phase) if walking and swing_deg else 0.0
        command = nav(t, Pose2(x - math.sin(yaw) * sway, y + math.cos(yaw) * sway, yaw + swing))
        walking = not command.stop
        if command.stop:
            continue
        vx = command.vx + creep
        x += (math.cos(yaw) * vx - math.sin(yaw) * command.vy) * dt
        y += (math.sin(yaw) * vx + math.cos(yaw) * command.vy) * dt
        yaw += command.vyaw * dt


@pytest.mark.parametrize("average_s", [0.5, 0.0])
def test_the_stop_test_reads_the_pose_averaged_over_a_period(average_s):
    """A torso swinging ±8° and ±4 cm each step: its pose of one instant is never within 3 cm and 3° together
    while it walks."""
    nav = WaypointNavigator([Pose2(1.0, 0.0, 0.0)], LIMITS, average_s=average_s, max_speed=0.2)
    _creeping_run(nav, 30.0, creep=0.0, swing_deg=8.0)
    assert nav.done == (average_s > 0)
    if nav.done:
        assert nav.results[0].reached and nav.results[0].error_m < nav.accept_m


@pytest.mark.parametrize("integral_gain", [0.5, 0.0])
def test_the_error_integral_takes_out_a_creep(integral_gain):
    """Past the target, a body creeping 2.5 cm/s forward: the proportional term alone (0.6 /s this close)
    holds it ≈ 4 cm out, beyond the 3 cm stop tolerance; the integral brings it in."""
    nav = WaypointNavigator([Pose2(1.0, 0.0, 0.0)], LIMITS, integral_gain=integral_gain, max_speed=0.2)
    _creeping_run(nav, 30.0, creep=0.025, swing_deg=0.0, x=1.06)
    assert nav.done == (integral_gain > 0)
    if nav.done:
        assert nav.results[0].reached and nav.results[0].error_m < nav.tolerance_m


def test_a_negative_averaging_time_is_a_one_line_error():
    with pytest.raises(GaitforgeError, match="average_s must be a time >= 0 s, got -1"):
        WaypointNavigator([Pose2(1.0, 0.0, 0.0)], LIMITS, average_s=-1)


def test_waypoint_navigator_respects_max_speed():
    nav = WaypointNavigator([Pose2(3.0, 0.0, 0.0)], LIMITS, max_speed=0.05)
    _, commands = _kinematic_run(nav, 5.0)
    assert np.nanmax(commands[:, 0]) == pytest.approx(0.05)


def test_waypoint_navigator_without_a_pose_is_a_one_line_error():
    nav = WaypointNavigator([Pose2(1.0, 0.0, 0.0)], LIMITS)
    with pytest.raises(GaitforgeError, match="pose"):
        nav(0.0, None)


def test_waypoint_navigator_finish_records_the_unreached_target():
    nav = WaypointNavigator([Pose2(5.0, 0.0, 0.0), Pose2(0.0, 0.0, 0.0)], LIMITS)
    poses, _ = _kinematic_run(nav, 4.0)
    nav.finish(4.0, Pose2(*poses[-1]))
    first = nav.results[0]
    assert not first.reached and first.time_s == 4.0
    assert first.error_m == pytest.approx(5.0 - poses[-1][0], abs=1e-9)
    assert math.isnan(nav.results[1].error_m)


def _synthetic(commands: np.ndarray, dt: float, offset=(0.0, 0.0, 0.0), sway: float = 0.0):
    """Poses of a body that moves at command + offset (body frame), swaying sideways at the gait period."""
    n = commands.shape[0]
    poses = np.zeros((n, 3))
    for k in range(1, n):
        c = commands[k - 1]
        v = np.zeros(3) if np.isnan(c).any() else c + offset
        x, y, yaw = poses[k - 1]
        poses[k] = (x + (math.cos(yaw) * v[0] - math.sin(yaw) * v[1]) * dt,
                    y + (math.sin(yaw) * v[0] + math.cos(yaw) * v[1]) * dt, yaw + v[2] * dt)  # fmt: skip
    t = np.arange(n) * dt
    if sway:
        side = sway * np.sin(2 * math.pi * t / PERIOD)
        poses[:, 0] -= np.sin(poses[:, 2]) * side
        poses[:, 1] += np.cos(poses[:, 2]) * side
    return t, poses


def test_tracking_summary_perfect_tracking_of_one_command_is_zero():
    dt = 0.01
    for command in ([0.1, 0.0, 0.0], [0.05, -0.03, 0.2]):
        commands = np.tile(command, (1000, 1))
        t, poses = _synthetic(commands, dt)
        s = tracking_summary(t, commands, poses, PERIOD)
        assert s["samples"] > 700
        # (a turning body's chord is 0.2 % shorter than its arc over one period: 1e-4 m/s)
        assert s["vx_rms_mps"] < 2e-4 and s["vy_rms_mps"] < 2e-4 and s["vyaw_rms_radps"] < 1e-9
    # The sideways sway of the walk (one gait period) averages out.
    commands = np.tile([0.1, 0.0, 0.0], (1000, 1))
    t, swaying = _synthetic(commands, dt, sway=0.02)
    s = tracking_summary(t, commands, swaying, PERIOD)
    assert s["vy_rms_mps"] < 2e-3 and s["vx_rms_mps"] < 1e-9


def test_tracking_summary_perfect_tracking_across_a_command_change_is_zero():
    """A body that follows each command exactly tracks perfectly: the cycles whose one-period window
    spans the change (half a period before it as well as after it) must be left out, not scored against
    the old command."""
    dt = 0.01
    commands = np.tile([0.1, 0.0, 0.0], (2000, 1))
    commands[1000:] = [0.05, -0.03, 0.2]
    t, poses = _synthetic(commands, dt)
    s = tracking_summary(t, commands, poses, PERIOD)
    assert s["samples"] > 1000
    assert s["vx_rms_mps"] < 2e-4 and s["vy_rms_mps"] < 2e-4 and s["vyaw_rms_radps"] < 1e-9, s


def test_tracking_summary_perfect_tracking_of_random_commands_is_zero():
    """``--command random`` (a new command every 2 s): with nao's T = 1.08 s, every cycle left after
    1 s + T/2 of settling lies within T/2 before the next change; none may be scored across it."""
    source = RandomCommands(LIMITS, seed=3)
    dt = 0.02
    t = np.arange(0.0, 60.0, dt)
    commands = np.array([source(x, None).as_tuple() for x in t])
    t, poses = _synthetic(commands, dt)
    s = tracking_summary(t, commands, poses, PERIOD)
    assert s["vx_rms_mps"] < 1e-3 and s["vy_rms_mps"] < 1e-3 and s["vyaw_rms_radps"] < 1e-3, s


def test_tracking_summary_a_known_offset_is_that_rms():
    dt = 0.01
    commands = np.tile([0.1, 0.02, 0.0], (1500, 1))
    t, poses = _synthetic(commands, dt, offset=(0.03, -0.01, 0.05))
    s = tracking_summary(t, commands, poses, PERIOD)
    assert s["vx_rms_mps"] == pytest.approx(0.03, rel=0.02)
    assert s["vy_rms_mps"] == pytest.approx(0.01, rel=0.05)
    assert s["vyaw_rms_radps"] == pytest.approx(0.05, rel=1e-6)


def test_tracking_summary_leaves_out_settling_and_stops():
    dt = 0.02
    n = 1000
    commands = np.tile([0.1, 0.0, 0.0], (n, 1))
    commands[500:] = np.nan  # a stop after 10 s: the body stands
    t, poses = _synthetic(commands, dt)
    s = tracking_summary(t, commands, poses, PERIOD, settle=1.0)
    first_ok = int(math.ceil(max(1.0, PERIOD / 2) / dt - 1e-9))  # 1 s of settling (the window has left the change)
    assert 0 < s["samples"] <= 500 - first_ok  # nothing in the settling, nothing in the stop
    assert tracking_summary(t[:2], commands[:2], poses[:2], PERIOD) == {"samples": 0}
    assert tracking_summary(t, np.full((n, 3), np.nan), poses, PERIOD)["samples"] == 0
    # A longer settle leaves out more.
    assert tracking_summary(t, commands, poses, PERIOD, settle=3.0)["samples"] == s["samples"] - int(round(2.0 / dt))


def test_tracking_summary_does_not_score_the_slowing_into_a_stop():
    """The cycles whose window reaches into a stop see the body slow down: they are not tracking errors."""
    dt = 0.02
    commands = np.tile([0.1, 0.0, 0.0], (1000, 1))
    commands[500:] = np.nan
    t, poses = _synthetic(commands, dt)
    s = tracking_summary(t, commands, poses, PERIOD)
    assert s["vx_rms_mps"] < 1e-9, s


def test_heading_and_drift():
    dt = 0.02
    commands = np.tile([0.1, 0.0, 0.0], (500, 1))
    t, poses = _synthetic(commands, dt, offset=(0.0, 0.01, 0.0))  # drifts 1 cm/s to the left
    out = heading_and_drift(poses, commands, dt)
    assert out["lateral_drift_m"] == pytest.approx(0.01 * 499 * dt)
    assert out["along_m"] == pytest.approx(0.1 * 499 * dt)
    assert out["heading_drift_deg"] == pytest.approx(0.0, abs=1e-9)
    turning = np.tile([0.0, 0.0, 0.2], (500, 1))
    t, poses = _synthetic(turning, dt, offset=(0.0, 0.0, 0.01))
    out = heading_and_drift(poses, turning, dt)
    # the body turns 0.01 rad/s more than the commands before each pose: the last pose is 499 cycles in
    assert out["heading_drift_deg"] == pytest.approx(math.degrees(0.01 * 499 * dt), abs=1e-6)
    assert heading_and_drift(np.zeros((0, 3)), np.zeros((0, 3)), dt) == {
        "heading_drift_deg": 0.0,
        "lateral_drift_m": 0.0,
    }
    stop = np.full((10, 3), np.nan)
    assert heading_and_drift(np.zeros((10, 3)), stop, dt)["heading_drift_deg"] == 0.0
    assert STOP.stop


def test_heading_drift_averages_the_steps_swing_over_a_period():
    """A walk whose trunk swings ±10° each step about a heading that holds: no drift over a period,
    the swing and the wander reported beside it; the last sample alone reads the swing's phase."""
    dt, period = 0.01, 0.5
    t = np.arange(1000) * dt
    commands = np.tile([0.2, 0.0, 0.0], (t.size, 1))
    creep = np.radians(1.0) * np.clip((t - 5.0) / 4.0, 0.0, 1.0)  # 1° of real drift between 5 s and 9 s
    swing = np.radians(10.0) * np.clip(t - 0.5, 0.0, 1.0)  # standing, then the steps' swing grows to ±10°
    yaw = swing * np.sin(2 * np.pi * t / period + 1.0) + creep
    poses = np.column_stack([0.2 * t, np.zeros_like(t), yaw])
    out = heading_and_drift(poses, commands, dt, period)
    assert out["heading_drift_deg"] == pytest.approx(1.0, abs=0.01)
    assert out["heading_final_deg"] == pytest.approx(math.degrees(yaw[-1] - yaw[0]), abs=1e-9)
    assert abs(out["heading_final_deg"] - 1.0) > 5.0  # the swing's phase at the end
    assert out["heading_swing_deg"] == pytest.approx(10.0, abs=0.1)
    assert out["heading_wander_deg"] == pytest.approx(1.0, abs=0.3)  # the growing swing's means, and the creep
    turning = np.tile([0.0, 0.0, 0.4], (t.size, 1))
    spun = np.column_stack([np.zeros_like(t), np.zeros_like(t), 0.4 * t + yaw])
    assert heading_and_drift(spun, turning, dt, period)["heading_drift_deg"] == pytest.approx(
        out["heading_drift_deg"], abs=1e-6)


@pytest.mark.parametrize("name", ["nao", "nao-simspark", pytest.param("K1", marks=pytest.mark.slow)])
def test_engine_in_the_loop_stands_within_5cm_and_5deg_of_each_waypoint(name):
    """The navigator driving the real engine, on a body that is exactly where the engine plans its hip
    (perfect odometry, no physics): once it has stopped and settled at each pose of the square, the
    torso is within the issue's 5 cm and 5°. (The stop step moves the hip to the middle of the feet and
    its heading to theirs, after the navigator judged the pose close enough.)"""
    robot = load_robot(name)
    engine = WalkEngine(robot, default_params(robot))
    nav = WaypointNavigator(parse_waypoints("1,0,0;1,1,90;0,1,180;0,0,270"), engine.limits)
    dt, pose = 0.02, Pose2(0.0, 0.0, 0.0)
    for k in range(int(90 / dt)):
        engine.step(dt, nav(k * dt, pose))
        f = engine.frame
        pose = Pose2(float(f.hip[0, 0]), float(f.hip[0, 1]), float(f.hip_yaw[0]))
        if nav.done and not engine.walking:
            break
    assert nav.done
    errors = [(round(r.error_m, 3), round(r.error_deg, 1)) for r in nav.results]
    assert all(r.reached for r in nav.results)
    assert all(e_m <= 0.05 and e_deg <= 5.0 for e_m, e_deg in errors), errors


def test_scheduled_commands_parse_and_switch_at_their_times():
    source = ScheduledCommands.parse("0.15,0,0@0; 0,0,0.5@10;stop@12.5")
    assert source(0.0, None) == WalkCommand(0.15, 0.0, 0.0)
    assert source(9.99, None) == WalkCommand(0.15, 0.0, 0.0)
    assert source(10.0, None) == WalkCommand(0.0, 0.0, 0.5)
    assert source(12.5, None).stop and source(100.0, None).stop
    assert source.change_times == [10.0, 12.5]


@pytest.mark.parametrize(("text", "names"), [
    ("0.1,0,0@0;0,0,x@5", "'0,0,x@5'"),
    ("0.1,0,0@0;0,0,0.5", "'0,0,0.5'"),
    ("0.1,0,0@0;0,0,0.5@-1", "'0,0,0.5@-1'"),
    ("0.1,0,0@1", "[1.0]"),
    ("0.1,0,0@0;0,0,0.5@5;0,0,0@5", "[0.0, 5.0, 5.0]"),
    ("0.1,0@0", "'0.1,0@0'"),
])  # fmt: skip
def test_scheduled_commands_errors_name_the_value(text, names):
    with pytest.raises(GaitforgeError) as info:
        ScheduledCommands.parse(text)
    assert names in str(info.value) and "\n" not in str(info.value)


def _body(t: np.ndarray, velocity) -> np.ndarray:
    """Poses of a body moving with ``velocity(t) -> (vx, vy, vyaw)`` in its own frame (Euler-integrated)."""
    poses = np.zeros((t.size, 3))
    for k in range(1, t.size):
        x, y, yaw = poses[k - 1]
        vx, vy, vyaw = velocity(t[k - 1])
        dt = t[k] - t[k - 1]
        poses[k] = (x + (math.cos(yaw) * vx - math.sin(yaw) * vy) * dt,
                    y + (math.sin(yaw) * vx + math.cos(yaw) * vy) * dt, yaw + vyaw * dt)  # fmt: skip
    return poses


def test_switch_response_of_a_perfect_step_is_the_windows_fill():
    """A body that follows a switch at once: the trailing means (vx, vy over T, vyaw over T/2) are inside
    ±20 % once 80 % of their window lies after the change."""
    t = np.arange(0, 8, 0.01)
    command = lambda s: (0.2, 0.0, 0.0) if s < 4 else (0.0, 0.0, 0.5)  # noqa: E731
    commands = np.array([command(s) for s in t])
    out = switch_response(t, commands, _body(t, command), period=0.6)
    assert len(out) == 1 and out[0]["t_s"] == pytest.approx(4.0) and out[0]["command"] == [0.0, 0.0, 0.5]
    # vyaw: 0.8·T/2 to reach 80 % (the first sample at which the mean of the window is ≥ 0.4)
    assert out[0]["vyaw_s"] == pytest.approx(0.8 * 0.3, abs=0.015)
    # vx falls into its ±0.02 m/s band around 0 once the window holds ≤ 10 % of the old 0.2
    assert out[0]["vx_s"] == pytest.approx(0.9 * 0.6, abs=0.015)
    assert out[0]["vy_s"] == 0.0 and out[0]["window_s"] == [0.6, 0.6, 0.3]


def test_switch_response_of_a_slow_ramp_and_a_never():
    """A turn that ramps up over 2 s comes into the band later; one that stays at half the rate never."""
    t = np.arange(0, 10, 0.01)
    ramp = lambda s: (0.0, 0.0, 0.0) if s < 3 else (0.0, 0.0, 0.5 * min(1.0, (s - 3) / 2))  # noqa: E731
    half = lambda s: (0.0, 0.0, 0.0) if s < 3 else (0.0, 0.0, 0.25)  # noqa: E731
    asked = np.array([(0.0, 0.0, 0.0) if s < 3 else (0.0, 0.0, 0.5) for s in t])
    late = switch_response(t, asked, _body(t, ramp), period=0.6)[0]["vyaw_s"]
    # the ramp is at 80 % at 1.6 s, its trailing 0.3 s mean 0.15 s later
    assert late == pytest.approx(1.75, abs=0.02)
    assert switch_response(t, asked, _body(t, half), period=0.6)[0]["vyaw_s"] is None


def test_switch_response_leaves_out_stops_and_scores_each_change_until_the_next():
    t = np.arange(0, 9, 0.01)
    plan = lambda s: (0.1, 0.0, 0.0) if s < 3 else ((0.0, 0.1, 0.0) if s < 6 else (math.nan,) * 3)  # noqa: E731
    commands = np.array([plan(s) for s in t])
    poses = _body(t, lambda s: (0.0, 0.0, 0.0) if s >= 6 else plan(s))
    out = switch_response(t, commands, poses, period=0.5)
    assert [o["t_s"] for o in out] == [pytest.approx(3.0)]  # the start (no change) and the stop: none
    assert out[0]["vy_s"] == pytest.approx(0.4, abs=0.015) and out[0]["vx_s"] == pytest.approx(0.4, abs=0.015)
    assert switch_response(t[:2], commands[:2], poses[:2], period=0.5) == []


def test_a_schedule_in_mujoco_reports_its_switch_response():
    """simulate's summary gains ``switch_response`` for a schedule: forward, then turning in place on the
    omnidirectional gait; the turn is followed (within ±20 %) a little over a second after the switch."""
    pytest.importorskip("mujoco")
    from gaitforge.engine.stabiliser import DEFAULT_GAINS  # noqa: PLC0415
    from gaitforge.gaits import gait_path  # noqa: PLC0415
    from gaitforge.plan.params import resolve_params  # noqa: PLC0415
    from gaitforge.robot.load import load_robot  # noqa: PLC0415
    from gaitforge.sim.engine_driver import drive  # noqa: PLC0415
    from gaitforge.sim.runner import Simulator  # noqa: PLC0415

    robot = load_robot("nao")
    params = resolve_params(robot, gait_path("nao-omni.json")).with_default_feedback(DEFAULT_GAINS)
    engine = WalkEngine(robot, params)
    result, driver = drive(Simulator(robot), engine, ScheduledCommands.parse("0.2,0,0@0;0,0,0.6@4"), 7.0)
    summary = driver.summary()
    assert result.summary()["falls"] == 0
    (switch,) = summary["switch_response"]
    assert switch["t_s"] == pytest.approx(4.0) and switch["command"] == [0.0, 0.0, 0.6]
    assert switch["vyaw_s"] is not None and 0.3 < switch["vyaw_s"] < 2.0
    assert switch["vx_s"] is not None and switch["vx_s"] < 2.0


def test_tracking_summary_leaves_out_a_stop_inside_a_window():
    """A lone stop cycle between two commands (its window's ends both command) is not scored: no NaN RMS."""
    t = np.arange(0, 6, 0.01)
    commands = np.tile([0.1, 0.0, 0.0], (t.size, 1))
    commands[300] = np.nan
    poses = np.column_stack([0.1 * t, np.zeros_like(t), np.zeros_like(t)])
    out = tracking_summary(t, commands, poses, period=0.5, settle=0.0)
    assert out["samples"] > 0 and math.isfinite(out["vx_rms_mps"])


def test_switch_response_leaves_out_commands_held_shorter_than_a_period():
    dt, period = 0.02, 0.5
    t = np.arange(0, 6, dt)
    commands = np.zeros((t.size, 3))
    commands[:, 0] = np.where(t < 2.0, 0.1, 0.2)
    nav = (t >= 3.0) & (t < 4.0)  # a navigator's: a new command every cycle for 1 s
    commands[nav, 0] = 0.2 + 0.001 * np.arange(nav.sum())
    poses = np.column_stack([np.cumsum(commands[:, 0]) * dt, np.zeros(t.size), np.zeros(t.size)])
    out = switch_response(t, commands, poses, period)
    assert [round(e["t_s"], 2) for e in out] == [2.0, 4.0]  # the 50 one-cycle commands are not switches


def test_navigator_settings_from_a_gait_files_extra():
    from gaitforge.engine.navigate import navigator_settings  # noqa: PLC0415

    assert navigator_settings({"limit_max_vx": 0.3}) == {}
    extra = {"nav_steer_average": 1, "nav_integral_m": 0.15, "nav_max_speed": 0.25, "nav_still_s": 0.2,
             "nav_stop_lead_m": 0.05}  # fmt: skip
    settings = navigator_settings(extra)
    assert settings == {"steer_average": True, "integral_m": 0.15, "max_speed": 0.25, "still_s": 0.2,
                        "stop_lead_m": 0.05}  # fmt: skip
    nav = WaypointNavigator(parse_waypoints("1,0,0"), LIMITS, **settings)
    assert nav.steer_average is True and nav.stop_lead_m == 0.05


@pytest.mark.parametrize(("key", "value"), [("nav_steer_average", 2), ("nav_steer_average", 0.5),
                                            ("nav_steer_average", True), ("nav_integral_m", 0.0),
                                            ("nav_max_speed", -0.1), ("nav_still_s", math.nan),
                                            ("nav_stop_lead_m", -0.05)])  # fmt: skip
def test_navigator_settings_errors_name_the_key_and_value(key, value):
    from gaitforge.engine.navigate import navigator_settings  # noqa: PLC0415

    with pytest.raises(GaitforgeError) as info:
        navigator_settings({key: value})
    message = str(info.value)
    assert f"extra: {key} must be" in message and repr(value) in message and "\n" not in message


def _swaying(t: float, x: float = 0.0) -> Pose2:
    """A body at x on the x axis whose heading swings ±0.15 rad once per 0.5 s period (a step's yaw swing)."""
    return Pose2(x, 0.0, 0.15 * math.sin(2 * math.pi * t / 0.5))


def test_steering_on_the_averaged_heading_leaves_out_the_steps_yaw_swing():
    """Walking to a far waypoint with a heading that swings ±0.15 rad a step: steering on the heading of the
    moment turns the command with the swing (up to 1.5 × 0.15 rad/s); on its average over the period, hardly."""
    turns = {}
    for steer in (False, True):
        nav = WaypointNavigator(parse_waypoints("5,0,0"), LIMITS, average_s=0.5, steer_average=steer)
        commands = [nav(k * 0.02, _swaying(k * 0.02)) for k in range(200)]
        turns[steer] = max(abs(c.vyaw) for c in commands[25:])  # once a whole period is averaged
    assert turns[False] > 0.2 and turns[True] < 0.02


def test_the_standing_error_is_read_once_the_body_stands_still():
    """Stopped on the target, a body still stepping (its heading swinging) until 2.5 s, then standing 2 cm on:
    by default the error is read 1.2 s after the stop, mid-step; with ``still_s`` once the pose has kept still
    that long, the standing 2 cm; a body that never stands still is read ``settle_max_s`` after the stop."""
    def run(nav, settles_at):
        for k in range(400):
            t = k * 0.02
            nav(t, _swaying(t) if t < settles_at else Pose2(0.02, 0.0, 0.0))
            if nav.done:
                return nav.results[0]
        raise AssertionError("never read")

    first = run(WaypointNavigator(parse_waypoints("0,0,0"), LIMITS, retries=0), 2.5)
    assert first.time_s == pytest.approx(1.2) and first.error_m == 0.0
    still = run(WaypointNavigator(parse_waypoints("0,0,0"), LIMITS, retries=0, still_s=0.2), 2.5)
    assert still.time_s == pytest.approx(2.7) and still.error_m == pytest.approx(0.02) and still.reached
    never = run(WaypointNavigator(parse_waypoints("0,0,0"), LIMITS, retries=0, still_s=0.2, settle_max_s=4.0), 99)
    assert never.time_s == pytest.approx(4.0)


def test_stop_lead_stops_short_of_a_waypoint_to_stop_on_but_not_of_one_walked_through():
    lead = WaypointNavigator(parse_waypoints("1,0,0"), LIMITS, retries=0, stop_lead_m=0.05)
    poses, _ = _kinematic_run(lead, 30.0)
    assert lead.done and poses[-1][0] == pytest.approx(0.95, abs=0.03)
    assert lead.results[0].error_m == pytest.approx(0.05, abs=0.03) and not lead.results[0].reached
    passing = WaypointNavigator(parse_waypoints("1,0,0;2,0,0"), LIMITS, pass_through=True, stop_lead_m=0.05)
    _kinematic_run(passing, 40.0)
    assert passing.results[0].walking and passing.results[0].error_m < passing.tolerance_m


def test_switch_response_over_a_cycle_averages_a_yaw_swing_each_step():
    """A turn at once to 0.6 rad/s with the trunk's yaw swinging ±0.05 rad at the step rate (as on
    rcssserver3d): per step (T/2) the rate never settles within ±20 %, over the cycle (T) it does 0.8·T on."""
    period = 0.5
    t = np.arange(0, 10, 0.01)
    asked = np.array([(0.3, 0.0, 0.0) if s < 4 else (0.0, 0.0, 0.6) for s in t])
    poses = _body(t, lambda s: (0.3, 0.0, 0.0) if s < 4 else (0.0, 0.0, 0.6))
    poses[:, 2] += 0.05 * np.sin(2 * np.pi * t / (period / 2) * 0.5)  # one swing a step: period T
    out = switch_response(t, asked, poses, period=period)[0]
    assert out["vyaw_s"] is None or out["vyaw_s"] > 5.0  # (in the band by chance at the record's last samples)
    assert out["vyaw_cycle_s"] == pytest.approx(0.8 * period, abs=0.02)
