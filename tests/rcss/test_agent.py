"""The walking agent's per-cycle logic: protocol, measures, falls, re-beams, malformed messages.

:class:`Agent` takes messages and returns replies, no I/O; over TCP (handshakes,
servers that fail): ``test_session.py``; the command: ``tests/jobs/test_agent.py``.
"""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from gaitforge.engine import WalkCommand
from gaitforge.engine.navigate import ConstantCommand
from gaitforge.errors import GaitforgeError
from gaitforge.rcss.agent import Agent, travel_angle
from gaitforge.rcss.config import AgentConfig
from gaitforge.rcss.cycle import CYCLE_S
from gaitforge.rcss.motion import ProgramMotion
from gaitforge.rcss.program import CycleProgram
from gaitforge.rcss.servermap import JointMap
from gaitforge.robot.schema import ServerJoint, ServerMap

LEGS = [f"{side}lj{i}" for side in "lr" for i in range(1, 7)]
NAMES = tuple(f"J{k}" for k in range(12))


def mj_map() -> JointMap:
    joints = {
        name: ServerJoint(effector=p.replace("j", "e"), perceptor=f"q_{p}", kp=100.0, kd=2.5)
        for name, p in zip(NAMES, LEGS)
    }
    joints["Arm"] = ServerJoint(effector="lae2", perceptor="q_laj2", kp=50.0, kd=1.0)
    return JointMap.from_server_map(ServerMap("rcssservermj", "K1", joints), NAMES)


def spark_map() -> JointMap:
    joints = {name: ServerJoint(effector=p.replace("j", "e"), perceptor=p, sign=-1.0) for name, p in zip(NAMES, LEGS)}
    return JointMap.from_server_map(ServerMap("rcssserver3d", "0", joints), NAMES)


def program(n: int = 50) -> CycleProgram:
    t = np.arange(n) * CYCLE_S
    angles = 0.3 + 0.1 * np.sin(2 * np.pi * t[:, None] / (n * CYCLE_S) + np.arange(12))
    return CycleProgram(
        names=NAMES,
        angles=angles,
        velocities=np.gradient(angles, CYCLE_S, axis=0),
        swing_ends=(10, 35),
        step_length=0.05,
        hold={"Arm": -1.3},
        label="test program",
    )


def config(server: str = "rcssservermj", **changes) -> AgentConfig:
    base = dict(duration_s=1.0, stand_s=0.1, settle_s=0.0, timeout=2.0, beam_grace=2)
    base.update(changes)
    return AgentConfig.for_server(server, team="test", **base)


def mj_msg(t: float, x: float = -25.0, y: float = 4.0, z: float = 0.5, quat=(1.0, 0.0, 0.0, 0.0),
           pm: str = "BeforeKickOff", angle_deg: float = 10.0) -> str:
    joints = "".join(f"(HJ (n q_{p})(ax {angle_deg})(vx 0.0))" for p in LEGS + ["laj2"])
    w, qx, qy, qz = quat
    return (
        f"(time (now {t:.2f}))(GS (t 0.0)(pm {pm})(tl test)(sl 0)(sr 0))"
        f"(quat (n torso_quat) (q {w} {qx} {qy} {qz}))(pos (n torso_pos) (p {x} {y} {z}))"
        f"(GYR (n torso_gyro) (rt 0.0 0.0 0.0))(ACC (n torso_acc) (a 0.0 0.0 9.81)){joints}"
    )


def spark_msg(t: float, acc=(0.0, 0.0, 9.81), feet: tuple[str, ...] = ("lf", "rf"), angle_deg: float = -10.0,
              pm: str = "BeforeKickOff") -> str:
    joints = "".join(f"(HJ (n {p}) (ax {angle_deg}))" for p in LEGS)
    frp = "".join(f"(FRP (n {f}) (c 0.01 0.02 -0.01) (f 0.0 0.0 20.0))" for f in feet)
    return (
        f"(time (now {t:.2f}))(GS (sl 0) (sr 0) (t 0.00) (pm {pm}))(GYR (n torso) (rt 0.00 0.00 0.00))"
        f"(ACC (n torso) (a {acc[0]} {acc[1]} {acc[2]})){joints}{frp}"
    )


def tilt(angle: float) -> tuple[float, float, float, float]:
    """A quaternion pitched by ``angle`` about y."""
    return (math.cos(angle / 2), 0.0, math.sin(angle / 2), 0.0)


def drive(agent: Agent, messages) -> list[str]:
    replies = []
    for msg in messages:
        reply = agent.on_message(msg)
        if reply is None:
            break
        replies.append(reply)
    return replies


# --- the agent's logic ------------------------------------------------------------------------


def test_rcssservermj_beams_stands_and_walks_with_pd_targets() -> None:
    agent = Agent(config(), program(), mj_map())
    assert agent.handshake() == "(init K1 test 1)"
    replies = drive(agent, [mj_msg(100.0 + 0.02 * k) for k in range(60)])
    assert replies[0].startswith("(beam -25 4 0)")
    assert all(r.endswith("(syn)") for r in replies)
    # one command per mapped joint, (<effector> q° dq°/s kp kd tau), the arm held at its rest angle
    joints = re.findall(r"\((\w+) (\S+) (\S+) (\S+) (\S+) (\S+)\)", replies[-1])
    assert [j[0] for j in joints] == [p.replace("j", "e") for p in LEGS] + ["lae2"]
    assert joints[0][3:] == ("100", "2.5", "0")
    assert float(joints[-1][1]) == pytest.approx(math.degrees(-1.3), abs=1e-3)
    # the stand ends exactly on the program's first pose, then the walk plays row by row
    result = agent.result
    assert agent.done and result.complete and result.cycles == 50
    assert result.time_s == pytest.approx(1.0) and result.walking_cycles == 45
    first_walk_reply = replies[1 + 5]  # beam, then 5 stand cycles
    q0 = float(re.search(r"\(lle1 (\S+) ", first_walk_reply).group(1))
    assert q0 == pytest.approx(math.degrees(program().angles[0, 0]), abs=1e-3)


def test_each_kind_of_malformed_part_is_warned_once_and_all_are_counted(caplog) -> None:
    agent = Agent(config(), program(), mj_map())
    bad = "(FRP (n lf) (c nan 0 0) (f 0 0 1))"  # like rcssserver3d's nan in a seen foot, every few cycles
    unread = "(See (L (pol nan 1 2)))"  # the rcssservermj agent reads no vision (its truth is torso_pos)
    with caplog.at_level("WARNING", logger="gaitforge.rcss"):
        drive(agent, [mj_msg(100.0 + 0.02 * k) + bad + unread for k in range(20)])
    warned = [r.getMessage() for r in caplog.records if "skipped malformed" in r.getMessage()]
    assert len(warned) == 1 and "FRP" in warned[0]
    assert agent.result.malformed_parts == 20


def test_time_comes_from_counting_cycles_not_the_server_clock() -> None:
    agent = Agent(config(), program(), mj_map())
    drive(agent, [mj_msg(123456.7 + 0.5 * k) for k in range(60)])  # a coarse, jumping clock
    assert agent.result.time_s == pytest.approx(50 * CYCLE_S)
    assert agent.result.server_time_first == pytest.approx(123456.7)


def test_planned_swings_count_steps_and_torso_progress_is_distance() -> None:
    agent = Agent(config(duration_s=2.0), program(), mj_map())
    messages = [mj_msg(0.02 * k, x=-25.0 + 0.01 * max(0, k - 6)) for k in range(120)]
    drive(agent, messages)
    r = agent.result
    assert r.steps == 4 and r.steps_source == "planned swings completed"  # rows 10 and 35, twice in 95 rows
    assert r.falls == 0 and r.rebeams == 0
    assert r.distance_m == pytest.approx(0.95, abs=0.02) and r.distance_source.startswith("measured")
    assert r.summary()["speed_mps"] == pytest.approx(r.distance_m / 2.0)


def test_a_fall_is_counted_and_the_robot_is_beamed_back() -> None:
    agent = Agent(config(duration_s=2.0, fall_lookback=10), program(), mj_map())
    msgs = [mj_msg(0.02 * k, x=-25.0 + 0.01 * max(0, k - 6)) for k in range(40)]
    msgs += [mj_msg(0.8 + 0.02 * k, x=-24.0, quat=tilt(math.radians(70))) for k in range(3)]  # down (up z = 0.34)
    msgs += [mj_msg(0.9 + 0.02 * k, x=-25.0) for k in range(100)]
    replies = drive(agent, msgs)
    r = agent.result
    assert r.falls == 1 and r.rebeams == 0
    assert sum(reply.startswith("(beam") for reply in replies) == 2
    # credited with its progress up to 10 cycles before the fall was seen (message 32; the walk began
    # at message 7), not with the thrown torso
    assert r.walks[0]["ended"] == "fall" and r.walks[0]["distance_m"] == pytest.approx(0.25, abs=1e-6)
    # falls are not counted again while the beam takes effect (the old pose is seen for a cycle or two)
    assert r.complete and r.cycles == 100


def test_sinking_torso_is_a_fall_too() -> None:
    agent = Agent(config(duration_s=1.0), program(), mj_map())
    msgs = [mj_msg(0.02 * k, z=0.5) for k in range(20)] + [mj_msg(1.0, z=0.2)] + [mj_msg(1.0, z=0.5)] * 40
    drive(agent, msgs)
    assert agent.result.falls == 1


def test_the_end_of_the_field_rebeams_without_a_fall() -> None:
    agent = Agent(config(duration_s=2.0, rebeam_x=-24.5), program(), mj_map())
    msgs = [mj_msg(0.02 * k, x=-25.0 + 0.02 * max(0, k - 6)) for k in range(33)]  # passes -24.5 at k = 32
    msgs += [mj_msg(0.02 * k, x=-25.0 + 0.005 * max(0, k - 40)) for k in range(33, 110)]
    replies = drive(agent, msgs)
    r = agent.result
    assert r.rebeams == 1 and r.falls == 0
    assert sum(reply.startswith("(beam") for reply in replies) == 2
    assert r.walks[0]["ended"] == "field end"
    assert r.distance_m == pytest.approx(sum(w["distance_m"] for w in r.walks))
    assert r.distance_m == pytest.approx(0.52 + 0.005 * 63, abs=0.03)  # summed over both walks


class StoppingMotion:
    """A player that takes ``stop_cycles`` cycles to come to a stand once asked to stop."""

    names, hold, first_pose, step_length, label = NAMES, {}, np.full(12, 0.3), 0.05, "stopping"

    def __init__(self, stop_cycles: int) -> None:
        self.stop_cycles, self.asked, self.left = stop_cycles, 0, None

    def reset(self) -> None:
        self.left = None

    def stop(self) -> bool:
        self.asked += 1
        self.left = self.stop_cycles
        return True

    @property
    def stopped(self) -> bool:
        return self.left == 0

    def next(self, sensors, pose, dt):
        if self.left:
            self.left -= 1
        return self.first_pose, np.zeros(12), False


class BackwardsMotion(StoppingMotion):
    """A stopping player under a constant backwards command (what :func:`travel_angle` reads)."""

    commands = ConstantCommand(WalkCommand(-0.2, 0.0, 0.0))


def test_a_backwards_walk_faces_back_down_the_field_and_rebeams_at_its_end() -> None:
    """Walking backwards the robot is beamed facing −x (180°), so it walks down the field toward +x, and the
    field end is past ``rebeam_x`` along that direction of travel."""
    assert travel_angle(BackwardsMotion(1)) == pytest.approx(math.pi)
    assert travel_angle(StoppingMotion(1)) == 0.0  # no constant command: straight ahead
    motion = BackwardsMotion(stop_cycles=2)
    agent = Agent(config(duration_s=2.0, rebeam_x=-24.5), motion, mj_map())
    facing_back = (0.0, 0.0, 0.0, 1.0)  # 180° about z
    msgs = [mj_msg(0.02 * k, x=-25.0 + 0.02 * max(0, k - 6), quat=facing_back) for k in range(40)]
    replies = drive(agent, msgs)
    assert replies[0].startswith("(beam -25 4 -180)")
    assert agent.result.rebeams == 1 and agent.result.walks[0]["ended"] == "field end"
    assert agent.result.walks[0]["distance_m"] < 0  # along its start heading: backwards


def test_at_the_end_of_the_field_the_walk_stops_and_stands_before_the_beam() -> None:
    motion = StoppingMotion(stop_cycles=10)
    agent = Agent(config(duration_s=2.0, rebeam_x=-24.5, settle_s=0.1), motion, mj_map())
    msgs = [mj_msg(0.02 * k, x=-25.0 + 0.02 * max(0, k - 6)) for k in range(33)]  # passes -24.5 at k = 32
    msgs += [mj_msg(0.02 * k, x=-24.4 if k < 50 else -25.0) for k in range(33, 110)]
    replies = drive(agent, msgs)
    beams = [i for i, reply in enumerate(replies) if reply.startswith("(beam")]
    # asked to stop once at k = 32; standing 10 cycles later; beamed after 0.1 s (5 cycles) of standing
    assert motion.asked == 1 and beams[1] == 32 + 10 + 4
    assert agent.result.rebeams == 1 and agent.result.falls == 0
    assert agent.result.walks[0]["ended"] == "field end"


def test_field_end_beam_beams_at_once_folds_and_beams_again_upright() -> None:
    """``field_end="beam"``: the walk ends where it crosses the field end (ground truth), the agent beams at once
    (SimSpark zeroes the body's velocity), folds the joints for ``field_end_fold_s`` and beams again; no stop is
    asked; the joints already in the stand pose, the next walk starts after the settling alone."""
    motion = StoppingMotion(stop_cycles=10)
    agent = Agent(config("rcssserver3d", duration_s=3.0, rebeam_x=-13.5, field_end="beam", settle_s=0.1), motion,
                  spark_map())  # fmt: skip
    x = lambda k: -14.0 + 0.02 * max(0, k - 15) if k < 45 else -14.0  # noqa: E731 - 1 m/s after the stand; beamed
    see = "(See (mypos {:.3f} 4.00 0.35) (myorien 0.00))"
    replies = drive(agent, [spark_msg(0.02 * k) + see.format(x(k)) for k in range(120)])
    beams = [i for i, reply in enumerate(replies) if reply.startswith("(beam")]
    r = agent.result
    assert motion.asked == 0 and r.rebeams == 1 and r.falls == 0 and r.walks[0]["ended"] == "field end"
    assert beams[2] - beams[1] == 50  # field_end_fold_s 1 s between the beam at the field end and the upright one
    assert r.walks[0]["distance_m"] == pytest.approx(0.5, abs=0.03)
    # the first walk began after the stand (5 cycles here) and the settling (5), the second after the settling
    # alone (each gap counted from the beam's own cycle)
    gaps = (r.walks[0]["start_cycle"] - beams[0], agent._walk_cycle0 - beams[2])
    assert gaps == (9, 4), beams
    with pytest.raises(GaitforgeError, match="field end"):
        config("rcssserver3d", field_end="walk on")


def test_leaving_before_kick_off_ends_the_run() -> None:
    agent = Agent(config(), program(), mj_map())
    drive(agent, [mj_msg(0.02 * k) for k in range(10)] + [mj_msg(0.3, pm="PlayOn")] + [mj_msg(0.4)] * 5)
    assert agent.done and not agent.result.complete
    assert "PlayOn" in agent.result.reason and agent.result.cycles == 9


def test_a_malformed_message_is_skipped_and_answered() -> None:
    agent = Agent(config(), program(), mj_map())
    assert agent.on_message("(time (now 1.0)") == "(syn)"  # truncated
    assert agent.on_message("") == "(syn)"
    reply = agent.on_message(mj_msg(1.0).replace("(ax 10.0)", "(ax ten)", 1))  # a bad part: skipped alone
    assert reply is not None and reply.startswith("(beam")
    assert agent.result.skipped_messages == 2 and agent.result.malformed_parts == 1


def test_simspark_scene_init_beam_and_hinge_speeds() -> None:
    agent = Agent(config("rcssserver3d"), program(), spark_map())
    assert agent.handshake() == "(scene rsg/agent/nao/nao.rsg)"
    replies = drive(agent, [spark_msg(500.0 + 0.02 * k, angle_deg=30.0) for k in range(60)])
    assert replies[0] == "(init (unum 1)(teamname test))(syn)"
    assert replies[1].startswith("(beam -14 4 0)")
    speeds = [float(s) for s in re.findall(r"\(lle\d (\S+)\)", replies[20])]
    # P control on the angle error: server target −(0.3 ± 0.1) rad, measured +30°: clamped at −6.14 rad/s
    assert len(speeds) == 6 and all(-6.14 <= s <= 6.14 for s in speeds)
    assert min(speeds) == pytest.approx(-6.14)
    assert agent.result.complete and agent.result.cycles == 50


def test_simspark_speed_is_proportional_to_the_error() -> None:
    cfg = config("rcssserver3d", spark_gain=10.0, settle_s=1.0)
    prog = program()
    agent = Agent(cfg, prog, spark_map())
    target_server = -prog.angles[0, 0]  # sign -1
    measured = math.degrees(target_server - 0.1)
    replies = drive(agent, [spark_msg(0.02 * k, angle_deg=measured) for k in range(20)])
    speed = float(re.search(r"\(lle1 (\S+)\)", replies[8]).group(1))  # standing still on the first pose
    assert speed == pytest.approx(10.0 * 0.1, abs=1e-3)


def test_simspark_speed_takes_the_motion_s_gain_per_joint() -> None:
    """A gait's servo gains (rcss/servo.py) reach the speed law joint by joint; the others keep the config's."""
    prog = program()
    motion = ProgramMotion(prog)
    motion.servo = {"J0": 10.0}
    agent = Agent(config("rcssserver3d", spark_gain=25.0, settle_s=1.0), motion, spark_map())
    measured = -0.2
    replies = drive(agent, [spark_msg(0.02 * k, angle_deg=math.degrees(measured)) for k in range(20)])
    errors = -prog.angles[0, :2] - measured  # sign -1
    speeds = [float(re.search(rf"\(lle{i} (\S+)\)", replies[8]).group(1)) for i in (1, 2)]
    assert speeds == pytest.approx([10.0 * errors[0], 25.0 * errors[1]], abs=1e-3)


def test_simspark_steps_from_foot_contact_and_estimated_distance() -> None:
    agent = Agent(config("rcssserver3d", duration_s=2.0), program(), spark_map())
    msgs = [spark_msg(0.02 * k) for k in range(8)]
    for k in range(8, 110):  # the left foot in the air 5 cycles of every 20, the right one 10 cycles later
        phase = k % 20
        feet = tuple(f for f, off in (("lf", 0), ("rf", 10)) if not off <= phase < off + 5)
        msgs.append(spark_msg(0.02 * k, feet=feet))
    drive(agent, msgs)
    r = agent.result
    assert r.steps_source == "foot contact (FRP/TCH)"
    assert r.steps == 9
    assert r.distance_source.startswith("estimated") and r.distance_m == pytest.approx(9 * 0.05)


def test_simspark_fall_from_the_accelerometer() -> None:
    agent = Agent(config("rcssserver3d", duration_s=2.0), program(), spark_map())
    msgs = [spark_msg(0.02 * k) for k in range(20)]
    msgs += [spark_msg(0.4 + 0.02 * k, acc=(9.6, 0.0, 1.5)) for k in range(10)]  # lying on its side: down at the 9th
    msgs += [spark_msg(0.8 + 0.02 * k) for k in range(80)]
    replies = drive(agent, msgs)
    assert agent.result.falls == 1
    assert sum(r.startswith("(beam") for r in replies) == 2
    # a single jolt is no fall: the filter and the confirmation window absorb it
    agent = Agent(config("rcssserver3d"), program(), spark_map())
    drive(agent, [spark_msg(0.02 * k) for k in range(20)] + [spark_msg(0.5, acc=(30.0, 0.0, -5.0))]
          + [spark_msg(0.6 + 0.02 * k) for k in range(40)])
    assert agent.result.falls == 0


def test_the_summary_leads_with_the_table_row() -> None:
    agent = Agent(config(), program(), mj_map())
    drive(agent, [mj_msg(0.02 * k) for k in range(60)])
    summary = agent.result.summary()
    assert list(summary)[:8] == ["time_s", "steps", "falls", "distance_m", "speed_mps", "complete", "server", "cycles"]
    json.dumps(summary)


def test_a_program_the_map_cannot_drive_is_rejected() -> None:
    with pytest.raises(GaitforgeError, match="has no joints"):
        Agent(config(), CycleProgram(names=("nope",), angles=np.zeros((2, 1)), velocities=np.zeros((2, 1))), mj_map())


def _beams(replies: list[str]) -> list[tuple[float, float, float]]:
    found = [re.match(r"\(beam (\S+) (\S+) (\S+)\)", r) for r in replies]
    return [tuple(float(v) for v in m.groups()) for m in found if m]  # type: ignore[misc]


SERVER_NOISE = (0.05, math.radians(10.0))


def _spark_beams_after_falls(seed: int, jitter=SERVER_NOISE) -> list[tuple[float, float, float]]:
    cfg = config("rcssserver3d", duration_s=3.0, beam_jitter=jitter, beam_seed=seed, fold_s=0.0)
    agent = Agent(cfg, program(), spark_map())
    upright = [spark_msg(0.02 * k) for k in range(30)]
    fallen = [spark_msg(0.6 + 0.02 * k, acc=(0.0, 9.81, 0.0)) for k in range(20)]
    return _beams(drive(agent, upright + fallen + upright + fallen + upright))


def test_after_a_fall_on_rcssserver3d_the_joints_fold_into_the_stand_pose_before_the_beam() -> None:
    """SimSpark's beam turns the body upright as it lies, joints and all: the agent first moves the joints to
    the stand pose (``fold_s``), then beams; the fall is counted once and the time goes on."""
    prog = program()
    agent = Agent(config("rcssserver3d", duration_s=4.0), prog, spark_map())
    assert agent.config.fold_s == 1.0  # rcssserver3d's default
    replies = drive(agent, [spark_msg(0.02 * k) for k in range(20)])
    seen = None  # the reply of the cycle the fall was seen in
    while sum(r.startswith("(beam") for r in replies) < 2:  # lying until the agent beams it up again
        replies.append(agent.on_message(spark_msg(0.02 * len(replies), acc=(9.6, 0.0, 1.5))))
        seen = len(replies) - 1 if seen is None and agent.result.falls else seen
    beams = [k for k, r in enumerate(replies) if r.startswith("(beam")]
    replies += drive(agent, [spark_msg(0.02 * (len(replies) + k)) for k in range(60)])
    assert agent.result.falls == 1 and sum(r.startswith("(beam") for r in replies) == 2
    assert beams[1] - seen == 50  # fold_s: 1 s of 20 ms cycles
    assert agent._walk_cycle0 - beams[1] == 4  # the whole stand again (5 cycles here, no settling), not settling alone
    measured = math.radians(-10.0)  # every joint reads -10 degrees
    first = -prog.angles[0, 0]  # server sign -1: the first pose's angle in the server's frame
    speed = lambda reply: float(re.search(r"\(lle1 (\S+)\)", reply).group(1))  # noqa: E731
    assert 0 < speed(replies[beams[1] - 45]) / speed(replies[beams[1] - 1]) < 0.2  # smoothly toward the stand pose
    assert speed(replies[beams[1] - 1]) == pytest.approx(25.0 * (first - measured), rel=0.005)  # 49 of 50
    mj = Agent(config("rcssservermj", duration_s=4.0), program(), mj_map())
    assert mj.config.fold_s == 0.0  # rcssservermj sets every joint to 0 on a beam: nothing to fold


def test_every_beam_draws_its_own_jitter_from_the_seed() -> None:
    beams = _spark_beams_after_falls(seed=3)
    assert len(beams) >= 3  # the start and at least one after each fall
    assert len(set(beams)) == len(beams), beams  # each beam lands elsewhere
    for x, y, deg in beams:
        assert abs(x + 14.0) <= 0.05 + 1e-6 and abs(y - 4.0) <= 0.05 + 1e-6 and abs(deg) <= 10.0 + 1e-6
    assert _spark_beams_after_falls(seed=3) == beams  # the same seed, the same beams
    assert _spark_beams_after_falls(seed=4) != beams
    assert set(_spark_beams_after_falls(seed=3, jitter=(0.0, 0.0))) == {(-14.0, 4.0, 0.0)}


@pytest.mark.parametrize("jitter", [(-0.01, 0.0), (0.0, float("nan")), (0.1,)])
def test_a_bad_beam_jitter_is_one_clear_error(jitter) -> None:
    with pytest.raises(GaitforgeError, match="beam jitter"):
        config("rcssserver3d", beam_jitter=jitter)
