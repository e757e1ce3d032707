"""gaitforge.servers.launcher against the real servers: launch, connect, ground truth, referee, trainer, cleanup.

The rcssserver3d tests need ``make rcssserver3d`` (``make test`` runs it
first); without the build they fail saying so, they never skip.
"""

from __future__ import annotations

import math
import os
import socket
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from gaitforge.rcss.framing import Connection
from gaitforge.rcss.monitor import Trainer
from gaitforge.rcss.perception import Perception, parse_perception
from gaitforge.servers import Rcssserver3dInstall, ServerLaunchError, ServerNotBuilt, launch
from gaitforge.servers.launcher import live_servers, port_state, prepare_rcssserver3d_home
from gaitforge.servers.process import free_ports, pid_alive


def _listen_addresses(port: int) -> set[str]:
    """The local addresses (hex, as /proc/net/tcp writes them) of the sockets listening on ``port``."""
    found = set()
    for line in Path("/proc/net/tcp").read_text().splitlines()[1:]:
        fields = line.split()
        address, _, hex_port = fields[1].partition(":")
        if fields[3] == "0A" and int(hex_port, 16) == port:
            found.add(address)
    return found


def _wait_gone(pid: int, seconds: float = 10.0) -> bool:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if not pid_alive(pid):
            return True
        time.sleep(0.05)
    return False


def _last_see(perceptions: list[Perception]) -> Perception:
    seen = [p for p in perceptions if p.see is not None]
    assert seen, f"no See in {len(perceptions)} perceptions"
    return seen[-1]


# --- fast: no server started ---------------------------------------------------------------------


def test_missing_build_fails_naming_make(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("GAITFORGE_CACHE", str(tmp_path / "empty-cache"))
    monkeypatch.delenv("GAITFORGE_RCSSSERVER3D", raising=False)
    with pytest.raises(ServerNotBuilt, match=r"make rcssserver3d"):
        launch("rcssserver3d")
    monkeypatch.setenv("GAITFORGE_RCSSSERVER3D", str(tmp_path / "nowhere"))
    with pytest.raises(ServerNotBuilt, match=r"GAITFORGE_RCSSSERVER3D=.*nowhere"):
        launch("rcssserver3d")


def test_bad_launch_arguments_are_one_line_errors() -> None:
    with pytest.raises(ServerLaunchError, match=r"unknown server 'rcssserver2d'"):
        launch("rcssserver2d")
    with pytest.raises(ServerLaunchError, match=r"timeout must be positive, got 0"):
        launch("rcssservermj", timeout=0)


def test_private_home_holds_the_edited_scripts(rcssserver3d_install: Rcssserver3dInstall, tmp_path: Path) -> None:
    home = prepare_rcssserver3d_home(tmp_path, 4100, 4200, ground_truth=True, referee=False)
    spark = (home / ".simspark" / "spark.rb").read_text()
    for line in ("$agentPort = 4100", "$serverPort = 4200", "$agentSyncMode = true",
                 "$threadedAgentControl = false", "$serverMultiThreadedMode = false"):  # fmt: skip
        assert f"\n{line}\n" in spark, line
    assert "\n$enableRealTimeMode = false\n" in (home / ".simspark" / "rcssserver3d.rb").read_text()
    soccer = (home / ".simspark" / "naosoccersim.rb").read_text()
    assert "# (gaitforge: referee off) gameControlServer.initControlAspect('SoccerRuleAspect')" in soccer
    rsg = (home / ".simspark" / "rsg" / "agent" / "nao" / "naoneckhead.rsg").read_text()
    assert "(setSenseMyPos true)" in rsg and "(setSenseMyOrien true)" in rsg and "false)" in rsg
    # With the referee on and no ground truth, those stay as installed.
    home2 = prepare_rcssserver3d_home(tmp_path / "b", 4101, 4201, ground_truth=False, referee=True)
    installed = (rcssserver3d_install.rcss_share / "naosoccersim.rb").read_text()
    assert (home2 / ".simspark" / "naosoccersim.rb").read_text() == installed
    home3 = prepare_rcssserver3d_home(tmp_path / "c", 4102, 4202, ground_truth=False, referee=True, beam_noise=False)
    soccer3 = (home3 / ".simspark" / "naosoccersim.rb").read_text()
    assert "addSoccerVar('BeamNoiseXY', 0.0)" in soccer3 and "addSoccerVar('BeamNoiseAngle', 0.0)" in soccer3
    assert not (home2 / ".simspark" / "rsg").exists()


# --- slow: real servers --------------------------------------------------------------------------


@pytest.mark.slow
def test_rcssserver3d_launches_on_loopback_and_an_agent_joins(
    rcssserver3d_install: Rcssserver3dInstall, spark_client: type
) -> None:
    with launch("rcssserver3d") as server:
        pid, folder = server.pid, server.folder
        assert server.alive() and pid_alive(pid) and server in live_servers()
        assert server.agent_port != server.monitor_port
        # The bind patch: both ports listen on 127.0.0.1 only, never on all interfaces (00000000).
        assert _listen_addresses(server.agent_port) == {"0100007F"}
        assert _listen_addresses(server.monitor_port) == {"0100007F"}
        client = spark_client.join(server.agent_port)
        try:
            perceptions = list(client.run(30))
        finally:
            client.close()
        times = [p.time for p in perceptions if p.time is not None]
        # Sync mode: one 20 ms step per (syn).
        assert len(times) == 30 and times[-1] - times[0] == pytest.approx(29 * 0.02, abs=0.01)
        assert {"hj1", "hj2", "llj1", "rlj6"} <= set(perceptions[-1].joints)
        assert perceptions[-1].play_mode == "BeforeKickOff"
        assert _last_see(perceptions).see.my_pos is None  # no ground truth unless asked
    assert _wait_gone(pid, 5.0), "rcssserver3d survived stop()"
    assert not folder.exists() and server not in live_servers()


def test_readiness_counts_only_the_servers_own_listening_socket() -> None:
    with socket.socket() as mine:
        mine.bind(("127.0.0.1", 0))
        mine.listen()
        port = mine.getsockname()[1]
        assert port_state(port, os.getpid()) == "ours"
        other = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
        try:
            assert port_state(port, other.pid) == "other"  # someone else's socket on the port is not readiness
        finally:
            other.kill()
            other.wait()
    assert port_state(port, os.getpid()) == "none"  # closed: nobody listens


@pytest.mark.slow
def test_a_port_taken_meanwhile_is_retried_on_new_ports(
    rcssserver3d_install: Rcssserver3dInstall, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The first ports the launcher picks are held by another listener: the server cannot bind; a retry can."""
    holders = [socket.socket(), socket.socket()]
    for holder in holders:
        holder.bind(("127.0.0.1", 0))
        holder.listen()
    taken = [h.getsockname()[1] for h in holders]
    calls: list[list[int]] = []

    def ports(count: int) -> list[int]:
        calls.append(taken if not calls else free_ports(count))
        return calls[-1]

    monkeypatch.setattr("gaitforge.servers.launcher.free_ports", ports)
    try:
        with launch("rcssserver3d") as server:
            assert len(calls) == 2 and [server.agent_port, server.monitor_port] == calls[1]
            assert port_state(server.agent_port, server.pid) == "ours"
    finally:
        for holder in holders:
            holder.close()


@pytest.mark.slow
def test_rcssservermj_launches_and_an_agent_joins() -> None:
    with launch("rcssservermj") as server:
        pid = server.pid
        assert server.alive()
        with Connection.connect(port=server.agent_port) as agent:
            agent.send("(init K1 T 1)")
            perceptions = []
            for _ in range(10):
                perceptions.append(parse_perception(agent.recv(20.0)))
                agent.send("(syn)")
        last = perceptions[-1]
        assert last.torso_pos is not None and last.torso_quat is not None
        assert last.play_mode == "BeforeKickOff" and last.joints
    assert _wait_gone(pid, 5.0), "rcssservermj survived stop()"


@pytest.mark.slow
def test_ground_truth_in_see(rcssserver3d_install: Rcssserver3dInstall, spark_client: type) -> None:
    """(mypos x y z) and (myorien θ) arrive in See and match where the robot was beamed."""
    with launch("rcssserver3d", ground_truth=True, beam_noise=False) as server:
        client = spark_client.join(server.agent_port)
        try:
            client.cycle("(beam -5 2 90)")
            perceptions = list(client.run(45))
        finally:
            client.close()
    see = _last_see(perceptions).see
    assert see.my_pos is not None and see.my_orien_rad is not None, see.raw
    x, y, z = see.my_pos
    # The head of a Nao standing at the beam point: x, y as beamed, z about 0.4 + 0.155 m.
    assert x == pytest.approx(-5.0, abs=0.05) and y == pytest.approx(2.0, abs=0.05)
    assert 0.45 < z < 0.65
    assert math.degrees(see.my_orien_rad) == pytest.approx(90.0, abs=2.0)
    assert any(item[0] == "mypos" for item in see.raw if isinstance(item, list))


@pytest.mark.slow
def test_beams_are_exact_without_beam_noise_and_the_trainer_places_by_heading(
    rcssserver3d_install: Rcssserver3dInstall, spark_client: type
) -> None:
    """beam_noise=False: (beam x y θ) lands where asked; Trainer.place_nao takes beam's heading convention."""
    with launch("rcssserver3d", ground_truth=True, beam_noise=False) as server:
        client = spark_client.join(server.agent_port)
        try:
            client.cycle("(beam -4 1.5 30)")
            beamed = _last_see(list(client.run(30))).see
            with Trainer.for_server(server) as trainer:
                trainer.place_nao("Left", 1, -2.0, -1.0, heading_deg=-60.0)
                placed = _last_see(list(client.run(30))).see
        finally:
            client.close()
    assert beamed.my_pos[:2] == pytest.approx((-4.0, 1.5), abs=0.02)
    assert math.degrees(beamed.my_orien_rad) == pytest.approx(30.0, abs=1.0)
    assert placed.my_pos[:2] == pytest.approx((-2.0, -1.0), abs=0.02)
    assert math.degrees(placed.my_orien_rad) == pytest.approx(-60.0, abs=1.0)


@pytest.mark.slow
@pytest.mark.parametrize("referee", [False, True])
def test_trainer_moves_the_robot_and_the_referee_clears_it(
    rcssserver3d_install: Rcssserver3dInstall, spark_client: type, referee: bool
) -> None:
    """A trainer move into the opponent half: it stays there without a referee; SoccerRuleAspect clears it."""
    with launch("rcssserver3d", ground_truth=True, referee=referee) as server:
        client = spark_client.join(server.agent_port)
        try:
            client.cycle("(beam -5 0 0)")
            list(client.run(10))
            with Trainer.for_server(server) as trainer:
                trainer.move_agent(1, "Left", 3.0, 0.0, 0.4, 0.0)
                perceptions = list(client.run(60))
                if not referee:  # would kill a referee-less rcssserver3d: refused before it is sent
                    with pytest.raises(ValueError, match=r"dropBall needs the referee"):
                        trainer.send("( dropBall )")
                list(client.run(5))
                assert server.alive()
        finally:
            client.close()
    x = _last_see(perceptions).see.my_pos[0]
    if referee:
        assert x < 0.5, f"the referee left the robot at x = {x:.2f} m in the opponent half"
    else:
        assert x == pytest.approx(3.0, abs=0.2)


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["rcssserver3d", "rcssservermj"])
def test_no_orphan_when_the_parent_is_killed(kind: str, tmp_path: Path, request: pytest.FixtureRequest) -> None:
    """A process launches a server and is SIGKILLed: the kernel (PR_SET_PDEATHSIG) ends the server too."""
    if kind == "rcssserver3d":
        request.getfixturevalue("rcssserver3d_install")
    child_code = textwrap.dedent(f"""
        import time
        from gaitforge.servers import launch
        server = launch({kind!r}, folder={str(tmp_path / 'server')!r})
        print(server.pid, flush=True)
        time.sleep(600)
    """)
    parent = subprocess.Popen([sys.executable, "-c", child_code], stdout=subprocess.PIPE, text=True)
    try:
        line = parent.stdout.readline() if parent.stdout else ""
        assert line.strip().isdigit(), f"the child printed no server pid (exit status {parent.poll()})"
        server_pid = int(line)
        assert pid_alive(server_pid)
        parent.kill()  # SIGKILL: no atexit, no finally, no __del__ runs in the child
        parent.wait(10)
        assert _wait_gone(server_pid, 10.0), f"{kind} (pid {server_pid}) outlived its killed parent"
    finally:
        if parent.poll() is None:
            parent.kill()
            parent.wait(10)
