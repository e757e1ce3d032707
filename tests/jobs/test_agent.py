"""``gaitforge agent``: the options (server defaults, shipped gaits, checks), the planned program, the command.

The walk itself is tested in ``tests/rcss``; real servers: ``tests/rcss/test_agent_rcssserver3d.py``
and ``tests/rcss/test_agent_real.py`` (slow).
"""

from __future__ import annotations

import argparse
import json
import socket
import subprocess
import sys
from importlib import resources

import numpy as np
import pytest

from gaitforge.cli import main
from gaitforge.engine import WalkEngine
from gaitforge.errors import GaitforgeError
from gaitforge.gaits import SERVER_GAITS, gait_path
from gaitforge.jobs import agent as job
from gaitforge.plan import default_params, load_gait
from gaitforge.plan.params import params_from_dict
from gaitforge.rcss.cycle import CYCLE_S
from gaitforge.rcss.fakeserver import Close, Expect, FakeServer, Send
from gaitforge.rcss.program import planned_program
from gaitforge.robot import load_robot

LEGS = [f"{side}lj{i}" for side in "lr" for i in range(1, 7)]


def spark_msg(t: float) -> str:
    joints = "".join(f"(HJ (n {p}) (ax -10.0))" for p in LEGS)
    frp = "".join(f"(FRP (n {f}) (c 0.01 0.02 -0.01) (f 0.0 0.0 20.0))" for f in ("lf", "rf"))
    return (f"(time (now {t:.2f}))(GS (sl 0) (sr 0) (t 0.00) (pm BeforeKickOff))(GYR (n torso) (rt 0.00 0.00 0.00))"
            f"(ACC (n torso) (a 0.0 0.0 9.81)){joints}{frp}")  # fmt: skip


def options(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    job.add_arguments(parser)
    return parser.parse_args(["--out", "unused", *argv])


def test_each_server_walks_its_own_robot_with_its_shipped_gait() -> None:
    robot, params, config = job.agent_inputs(options("--server", "rcssserver3d"))
    assert robot.name == "nao-simspark" and config.port == 3100 and config.robot_type == "0"  # the Nao's type 0
    assert params.dt == CYCLE_S  # always the server's cycle
    _, shipped = load_gait(gait_path(SERVER_GAITS["rcssserver3d", "nao-simspark"]))
    assert params.step_length == shipped["step_length"] and params.period == shipped["period"]
    robot, params, config = job.agent_inputs(options())
    assert robot.name == "K1" and config.port == 60000 and config.server == "rcssservermj"
    _, shipped = load_gait(gait_path(SERVER_GAITS["rcssservermj", "K1"]))
    assert params.step_length == shipped["step_length"]


def test_a_launched_rcssserver3d_gets_its_beam_noise_from_the_seed_instead() -> None:
    _, _, launched = job.agent_inputs(options("--server", "rcssserver3d", "--launch", "--seed", "7"))
    assert launched.beam_jitter == pytest.approx((0.05, np.radians(10.0))) and launched.beam_seed == 7
    _, _, joined = job.agent_inputs(options("--server", "rcssserver3d"))  # a server with its own noise
    assert joined.beam_jitter == (0.0, 0.0)
    _, _, mj = job.agent_inputs(options("--launch"))  # rcssservermj has no beam noise
    assert mj.beam_jitter == (0.0, 0.0)
    _, _, given = job.agent_inputs(options("--server", "rcssserver3d", "--beam-jitter", "0.02,5"))
    assert given.beam_jitter == pytest.approx((0.02, np.radians(5.0)))


def test_field_end_is_an_option_of_the_agent() -> None:
    assert job.agent_inputs(options("--server", "rcssserver3d"))[2].field_end == "stop"
    assert job.agent_inputs(options("--server", "rcssserver3d", "--field-end", "beam"))[2].field_end == "beam"


def test_steps_default_to_enough_for_the_duration() -> None:
    robot = load_robot("nao-simspark")
    params = default_params(robot)
    assert job.auto_steps(params, 60.0) == int(np.ceil(60.0 / (params.period / 2))) + 2
    assert job.auto_steps(params, 1e6) == job.MAX_AUTO_STEPS and job.auto_steps(params, 0.1) == 4
    _, planned, _ = job.agent_inputs(options("--server", "rcssserver3d", "--duration", "60", "--period", "1.0"))
    assert planned.steps == 122
    _, given, _ = job.agent_inputs(options("--server", "rcssserver3d", "--steps", "6"))
    assert given.steps == 6


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--port", "0"], r"--port must be in 1..65535, got 0"),
        (["--duration", "-5"], r"duration must be a positive number of seconds, got -5.0"),
        (["--beam-jitter", "0.05"], r"--beam-jitter must be XY,DEG \(metres, degrees\), got '0.05'"),
        (["--beam-jitter", "0.05,x"], r"--beam-jitter must be XY,DEG \(metres, degrees\), got '0.05,x'"),
        (["--beam-jitter", "0.05,-1"], r"--beam-jitter must be two finite numbers >= 0, got '0.05,-1'"),
    ],
)
def test_bad_options_are_one_line_errors(argv: list[str], message: str) -> None:
    with pytest.raises(GaitforgeError, match=message):
        job.agent_inputs(options("--server", "rcssserver3d", *argv))


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--launch", "--port", "3100"], r"--launch starts its own server on a free port: leave out --port"),
        (["--launch", "--host", "10.0.0.1"], r"--launch starts the server on 127.0.0.1, not on --host 10.0.0.1"),
        (["--player", "program", "--command", "0.1,0,0"], r"--command and --waypoints drive the walk engine"),
    ],
)
def test_contradicting_options_are_refused_before_connecting(argv: list[str], message: str, tmp_path) -> None:
    args = options("--server", "rcssserver3d", *argv)
    args.out = str(tmp_path)
    with pytest.raises(GaitforgeError, match=message):
        job.run(args)


def test_the_planned_program_is_one_row_a_cycle_with_its_swings() -> None:
    robot = load_robot("nao-simspark")
    params = default_params(robot, dt=CYCLE_S, steps=8)
    program = planned_program(robot, params, lambda traj: job._leg_angles(robot, traj, "analytic"))
    assert program.names == tuple(robot.leg_joint_names) and program.dt == CYCLE_S
    assert program.velocities == pytest.approx(np.gradient(program.angles, CYCLE_S, axis=0))
    assert len(program.swing_ends) == 8 and "analytic IK" in program.label  # one planned swing per step
    assert program.hold == robot.rest_pose


def test_the_agents_help_names_its_own_defaults(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["agent", "--help"])
    assert exc.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "robot (default K1 for rcssservermj, nao-simspark for rcssserver3d)" in text
    assert "number of steps (default: enough to walk --duration without stopping)" in text
    assert "ignored: the agent samples the plan at the server's 20 ms cycle" in text
    assert "--server" in text and "--duration" in text and "--step-length" in text


@pytest.mark.slow
def test_agent_command_without_a_server_is_one_line_and_exit_2(tmp_path) -> None:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    proc = subprocess.run(
        [sys.executable, "-m", "gaitforge.cli", "agent", "--server", "rcssserver3d", "--port", str(port),
         "--steps", "4", "--duration", "5", "--out", str(tmp_path / "o")],
        capture_output=True, text=True, timeout=120,
    )
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and f"no server at 127.0.0.1:{port}" in lines[0]


def test_agent_command_writes_partial_results_when_the_server_dies(tmp_path, capsys) -> None:
    messages = [spark_msg(0.02 * k) for k in range(30)]
    steps = [Expect()] + [s for m in messages for s in (Send(m), Expect())] + [Close()]
    with FakeServer(steps) as server:
        code = main(["agent", "--server", "rcssserver3d", "--port", str(server.port), "--steps", "4",
                     "--duration", "10", "--out", str(tmp_path)])
    assert code == 1
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["complete"] is False and summary["server"] == "rcssserver3d"
    assert summary["cycles"] == 28 and summary["time_s"] == pytest.approx(0.56)
    assert {"steps", "falls", "distance_m", "speed_mps"} <= set(summary)
    assert summary["field_end"] == "stop"  # the default: the walk stops before the field end's beam
    assert (tmp_path / "gait.json").exists()
    assert "partial results" in capsys.readouterr().err


def test_every_shipped_gait_file_loads_for_its_robot_and_states_its_measurements() -> None:
    files = sorted(p.name for p in resources.files("gaitforge.gaits").iterdir() if p.name.endswith(".json"))
    assert {"nao-simspark-rcssserver3d-faster.json", "nao-simspark-rcssserver3d-sprint.json"} <= set(files)
    assert len(files) >= 5
    for name in files:
        robot_name, data = load_gait(gait_path(name))
        params = params_from_dict(data, name)
        WalkEngine(load_robot(robot_name), params)  # the engine takes it as it is
        notes = json.loads(gait_path(name).read_text()).get("notes", "")
        assert "300 s" in notes or "60 s" in notes, f"{name}: its notes should say what it measured"
