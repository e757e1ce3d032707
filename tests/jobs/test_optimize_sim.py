"""``gaitforge optimize --objective sim-*``: files, before/after, backends agree, kill and resume, bad input."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gaitforge.cli import main
from gaitforge.optimize.sim_space import DEFAULT_SEARCH

SRC = Path(__file__).resolve().parents[1] / "src"
# 3 parameters: CMA-ES draws 7 candidates a generation; 1 roll-out of 2 s each; 3 generations
SEARCH = {"step_length": [0.06, 0.10], "period": [0.8, 1.1], "d_ys": [0.02, 0.045]}
COMMON = ["--robot", "nao", "--objective", "sim-speed", "--optimizer", "cma", "--budget", "21", "--seed", "5",
          "--rollouts", "1", "--horizon", "2", "--eval-duration", "2", "--no-plots"]


@pytest.fixture(scope="module")
def bounds_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("bounds") / "bounds.json"
    path.write_text(json.dumps({**{n: None for n in DEFAULT_SEARCH}, **SEARCH}))
    return path


def _argv(bounds_file, out, *extra):
    return ["optimize", *COMMON, "--param-bounds", str(bounds_file), "--out", str(out), *extra]


@pytest.fixture(scope="module")
def straight(tmp_path_factory, bounds_file):
    out = tmp_path_factory.mktemp("straight")
    assert main(_argv(bounds_file, out, "--backend", "serial")) == 0
    return out


def _summary(folder):
    return json.loads((Path(folder) / "summary.json").read_text())


def _same_result(a, b):
    sa, sb = _summary(a), _summary(b)
    assert sa["after"] == sb["after"] and sa["before"] == sb["before"]
    assert sa["best_score"] == sb["best_score"] and sa["evaluations"] == sb["evaluations"]
    assert (Path(a) / "convergence.csv").read_text() == (Path(b) / "convergence.csv").read_text()
    assert (Path(a) / "best_gait.json").read_text() == (Path(b) / "best_gait.json").read_text()


@pytest.mark.slow
def test_a_run_writes_before_after_and_a_gait_simulate_reads(straight, tmp_path):
    summary = _summary(straight)
    expected = {"checkpoint.json", "gait.json", "best_gait.json", "convergence.csv", "summary.json"}
    assert expected <= set(summary["files"])
    assert summary["evaluations"] == 21 and summary["evaluations_unit"] == "roll-outs" and summary["candidates"] == 21
    assert summary["generations"] == 3 and summary["interrupted"] is False and summary["wall_s"] > 0
    for point in (summary["before"], summary["after"]):
        for key in ("speed_mps", "falls", "steps", "params", "vector", "objective_score"):
            assert key in point, key
        assert set(point["vector"]) == set(SEARCH)
    assert summary["after"]["search_score"] == summary["best_score"]
    assert summary["after"]["objective_score"] > summary["before"]["objective_score"] - 0.05
    assert not list(straight.glob(".*.tmp"))
    # best_gait.json plays in `gaitforge simulate` exactly as the after walk was measured
    assert main(["simulate", "--robot", "nao", "--params", str(straight / "best_gait.json"), "--duration", "2",
                 "--out", str(tmp_path)]) == 0
    simulated = _summary(tmp_path)
    assert simulated["speed_mps"] == pytest.approx(summary["after"]["speed_mps"], abs=1e-12)
    assert simulated["falls"] == summary["after"]["falls"] and simulated["steps"] == summary["after"]["steps"]


@pytest.mark.slow
def test_process_and_ray_backends_give_the_serial_result(straight, bounds_file, tmp_path):
    assert main(_argv(bounds_file, tmp_path / "process", "--backend", "process", "--workers", "2")) == 0
    _same_result(straight, tmp_path / "process")
    assert _summary(tmp_path / "process")["backend"] == {"name": "process", "workers": 2}
    pytest.importorskip("ray")
    assert main(_argv(bounds_file, tmp_path / "ray", "--backend", "ray", "--workers", "2")) == 0
    _same_result(straight, tmp_path / "ray")


@pytest.mark.slow
def test_a_killed_run_resumes_to_the_uninterrupted_result(straight, bounds_file, tmp_path):
    out = tmp_path / "killed"
    env = {**os.environ, "PYTHONPATH": f"{SRC}{os.pathsep}{os.environ.get('PYTHONPATH', '')}", "MPLBACKEND": "Agg"}
    proc = subprocess.Popen([sys.executable, "-m", "gaitforge.cli", *_argv(bounds_file, out, "--backend", "serial")],
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    checkpoint = out / "checkpoint.json"
    deadline = time.monotonic() + 120
    while not checkpoint.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)  # no chance to clean up: only the atomic checkpoint survives
    proc.wait()
    assert proc.returncode == -signal.SIGKILL, "the run ended before it could be killed"
    state = json.loads(checkpoint.read_text())["state"]
    assert 1 <= state["generation"] < 3 and not (out / "summary.json").exists()
    assert main(["optimize", "--resume", str(out), "--backend", "serial"]) == 0
    _same_result(straight, out)
    assert _summary(out)["resumed_at_generation"] == state["generation"]


def test_unreachable_ray_address_is_one_line_and_exit_2_at_once(bounds_file, tmp_path, capsys):
    pytest.importorskip("ray")
    start = time.monotonic()
    assert main(_argv(bounds_file, tmp_path, "--backend", "ray", "--address", "ray://127.0.0.1:1")) == 2
    assert time.monotonic() - start < 10
    err = capsys.readouterr().err
    assert "no Ray cluster at ray://127.0.0.1:1" in err and err.count("\n") == 1


@pytest.mark.parametrize("content, message", [
    ({"period": [1.0, 0.5]}, "bounds for period: low 1.0 must be below high 0.5"),
    ({"stride": [0.0, 1.0]}, "unknown parameter 'stride'"),
    ("{not json", "is not valid JSON"),
])
def test_bad_bounds_files_are_one_line_errors(tmp_path, capsys, content, message):
    path = tmp_path / "bounds.json"
    path.write_text(content if isinstance(content, str) else json.dumps(content))
    assert main(["optimize", "--robot", "nao", "--objective", "sim-speed", "--param-bounds", str(path),
                 "--backend", "serial", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


@pytest.mark.parametrize("argv, message", [
    (["--objective", "thesis-J", "--backend", "serial"], "--backend is for the physics objectives"),
    (["--objective", "sim-speed", "--bounds", "x.json"], "physics objectives take --param-bounds"),
    (["--objective", "sim-speed", "--budget", "5"], "one generation of cma needs 10 candidates"),
    (["--objective", "sim-speed", "--weights", "speed=fast"], "'fast' is not a number"),
    (["--objective", "sim-speed", "--horizon", "0.5"], "horizon must be at least 1 s"),
    (["--objective", "sim-speed", "--backend", "serial", "--address", "auto"], "use it with --backend ray"),
])
def test_bad_options_are_one_line_errors(tmp_path, capsys, argv, message):
    assert main(["optimize", "--robot", "nao", *argv, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


@pytest.mark.slow
def test_resume_refuses_other_settings(straight, capsys):
    assert main(["optimize", "--resume", str(straight), "--horizon", "3", "--backend", "serial"]) == 2
    err = capsys.readouterr().err
    assert "differs from the checkpoint's (settings.horizon: checkpoint 2.0, command line 3.0)" in err
