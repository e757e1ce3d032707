"""The network loop (:func:`~gaitforge.rcss.session.run_agent`) against scripted servers over TCP.

Handshakes, a whole run, and everything that can go wrong with a server: not
there, dying mid-run, sending garbage, going silent; and the caller's hooks.
"""

from __future__ import annotations

import socket

import numpy as np
import pytest

from gaitforge.rcss.config import AgentConfig
from gaitforge.rcss.cycle import CYCLE_S
from gaitforge.rcss.errors import ServerUnavailable
from gaitforge.rcss.fakeserver import Close, Expect, FakeServer, Send, SendRaw, Sleep, bad_length_header, raw_frame
from gaitforge.rcss.program import CycleProgram
from gaitforge.rcss.servermap import JointMap
from gaitforge.rcss.session import run_agent
from gaitforge.robot.schema import ServerJoint, ServerMap

LEGS = [f"{side}lj{i}" for side in "lr" for i in range(1, 7)]
NAMES = tuple(f"J{k}" for k in range(12))


def mj_map() -> JointMap:
    joints = {name: ServerJoint(effector=p.replace("j", "e"), perceptor=f"q_{p}", kp=100.0, kd=2.5)
              for name, p in zip(NAMES, LEGS)}  # fmt: skip
    return JointMap.from_server_map(ServerMap("rcssservermj", "K1", joints), NAMES)


def spark_map() -> JointMap:
    joints = {name: ServerJoint(effector=p.replace("j", "e"), perceptor=p, sign=-1.0) for name, p in zip(NAMES, LEGS)}
    return JointMap.from_server_map(ServerMap("rcssserver3d", "0", joints), NAMES)


def program(n: int = 50) -> CycleProgram:
    t = np.arange(n) * CYCLE_S
    angles = 0.3 + 0.1 * np.sin(2 * np.pi * t[:, None] / (n * CYCLE_S) + np.arange(12))
    return CycleProgram(names=NAMES, angles=angles, velocities=np.gradient(angles, CYCLE_S, axis=0),
                       swing_ends=(10, 35), step_length=0.05, label="test program")  # fmt: skip


def config(server: str = "rcssservermj", **changes) -> AgentConfig:
    base = dict(duration_s=1.0, stand_s=0.1, settle_s=0.0, timeout=2.0, beam_grace=2)
    base.update(changes)
    return AgentConfig.for_server(server, team="test", **base)


def mj_msg(t: float, x: float = -25.0) -> str:
    joints = "".join(f"(HJ (n q_{p})(ax 10.0)(vx 0.0))" for p in LEGS)
    return (f"(time (now {t:.2f}))(GS (t 0.0)(pm BeforeKickOff)(tl test)(sl 0)(sr 0))"
            f"(quat (n torso_quat) (q 1.0 0.0 0.0 0.0))(pos (n torso_pos) (p {x} 4.0 0.5)){joints}")  # fmt: skip


def spark_msg(t: float) -> str:
    joints = "".join(f"(HJ (n {p}) (ax -10.0))" for p in LEGS)
    return f"(time (now {t:.2f}))(GS (sl 0) (sr 0) (t 0.00) (pm BeforeKickOff))(ACC (n torso) (a 0 0 9.81)){joints}"


def run(server: FakeServer, cfg: AgentConfig, prog: CycleProgram | None = None, joint_map: JointMap | None = None):
    cfg = AgentConfig(**{**cfg.__dict__, "port": server.port})
    return run_agent(cfg, prog or program(), joint_map or (mj_map() if cfg.server == "rcssservermj" else spark_map()))


def test_a_whole_run_over_tcp() -> None:
    messages = [mj_msg(0.02 * k, x=-25.0 + 0.01 * max(0, k - 6)) for k in range(51)]
    with FakeServer.replay(messages) as server:
        result = run(server, config())
        received = server.wait_received(52)
    assert result.complete and result.cycles == 50 and result.reason == ""
    assert received[0] == "(init K1 test 1)" and received[1].startswith("(beam")
    assert len(received) == 52 and all(m.endswith("(syn)") for m in received[1:])


def test_simspark_handshake_over_tcp() -> None:
    with FakeServer.replay([spark_msg(0.02 * k) for k in range(52)]) as server:
        result = run(server, config("rcssserver3d"))
        received = server.wait_received(53)
    assert result.complete and result.cycles == 50
    assert received[:2] == ["(scene rsg/agent/nao/nao.rsg)", "(init (unum 1)(teamname test))(syn)"]


def test_no_server_is_server_unavailable() -> None:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    with pytest.raises(ServerUnavailable, match=f"no server at 127.0.0.1:{port}: connection refused"):
        run_agent(AgentConfig.for_server("rcssservermj", port=port, connect_timeout=1.0), program(), mj_map())


@pytest.mark.parametrize("reset", [False, True])
def test_the_server_dying_mid_run_keeps_the_partial_results(reset: bool) -> None:
    messages = [mj_msg(0.02 * k, x=-25.0 + 0.01 * max(0, k - 6)) for k in range(21)]
    steps = [Expect()] + [s for m in messages for s in (Send(m), Expect())] + [Close(reset=reset)]
    with FakeServer(steps) as server:
        result = run(server, config())
    assert not result.complete
    assert result.cycles == 20
    assert "closed the connection" in result.reason or "lost" in result.reason
    assert "after 20 cycles" in result.reason
    assert result.distance_m == pytest.approx(0.14, abs=0.011)  # measured up to the last perception
    assert result.walks[-1]["ended"] == "server lost"


def test_malformed_and_truncated_messages_are_logged_and_skipped(caplog) -> None:
    good = [mj_msg(0.02 * k) for k in range(51)]
    steps = [Expect(), Send(good[0]), Expect()]
    steps += [Send("(time (now 0.04))(GS (t 0.0)(pm Bef"), Expect()]  # a truncated message
    steps += [SendRaw(raw_frame(b"\xff\xfe(bad)")), Expect()]  # not UTF-8
    steps += [SendRaw(bad_length_header() + b"junk"), Send(good[1]), Expect()]  # lost framing: resynchronised
    steps += [s for m in good[2:] for s in (Send(m), Expect())] + [Close()]
    with caplog.at_level("WARNING", logger="gaitforge.rcss"):
        with FakeServer(steps) as server:
            result = run(server, config())
    assert result.complete and result.cycles == 50
    assert result.skipped_messages == 2  # the truncated and the non-UTF-8 message; the lost framing resynchronises
    messages = [rec.getMessage() for rec in caplog.records]
    assert sum("skipped a server message" in m for m in messages) == 2
    assert any("resynchronise" in m for m in messages)


def test_a_silent_server_times_out_with_a_clear_message() -> None:
    steps = [Expect()] + [s for m in [mj_msg(0.02 * k) for k in range(10)] for s in (Send(m), Expect())]
    steps += [Sleep(30.0)]
    with FakeServer(steps) as server:
        result = run(server, config(timeout=0.3))
    assert not result.complete and result.cycles == 9
    assert "sent nothing for 0.3 s" in result.reason and "went silent after 9 cycles" in result.reason


def test_on_cycle_sees_every_cycle_and_ctrl_c_ends_the_run_as_interrupted() -> None:
    seen: list[int] = []

    def on_cycle(agent) -> None:
        seen.append(agent.result.cycles)
        if agent.result.cycles == 10:
            raise KeyboardInterrupt

    with FakeServer.replay([mj_msg(0.02 * k) for k in range(51)], then="hold") as server:
        result = run_agent(AgentConfig(**{**config().__dict__, "port": server.port}), program(), mj_map(),
                           on_cycle=on_cycle)  # fmt: skip
    assert seen == list(range(11)) and result.cycles == 10  # the beam cycle (0), then one per cycle
    assert not result.complete and result.reason == "interrupted" and result.wall_s > 0
