"""``gaitforge export --format json``: the splines reproduce the plan, and the C++ reader agrees with Python."""

import json
import shutil
import subprocess

import numpy as np
import pytest

import gaitforge as gf
from gaitforge.cli import main
from gaitforge.export import export_walk
from gaitforge.export.splines import (
    CARTESIAN_TRACKS,
    cpp_header,
    evaluate,
    gait_splines,
    read_splines,
    spline_document,
    write_splines,
)
from gaitforge.kinematics import joint_trajectory

CPP_MAIN = __import__("pathlib").Path(__file__).parent / "cpp" / "sample_gait.cpp"


@pytest.fixture(scope="module")
def walk():
    robot = gf.load_robot("nao")
    return export_walk(robot, gf.default_params(robot, steps=6), None, "shared")


@pytest.fixture(scope="module")
def tracks(walk):
    return gait_splines(walk)


def test_tracks_pass_through_the_plan_and_the_ik_at_their_knots(walk, tracks):
    by_name = {t.name: t for t in tracks}
    assert [t.name for t in tracks] == [n for n, *_ in CARTESIAN_TRACKS] + list(walk.joints.names)
    grid = walk.joints.t
    state = walk.plan.evaluate(grid)
    np.testing.assert_allclose(evaluate(by_name["hip_x"], grid), state.hip[:, 0], atol=1e-14)
    np.testing.assert_allclose(evaluate(by_name["lankle_z"], grid), state.lankle[:, 2], atol=1e-14)
    np.testing.assert_allclose(evaluate(by_name["rfoot_pitch"], grid), state.rfoot_pitch, atol=1e-14)
    # velocities too: the Hermite cubics take the plan's exact rates
    rate = walk.plan.evaluate(grid, nu=1)
    np.testing.assert_allclose(evaluate(by_name["hip_y"], grid, 1), rate.hip[:, 1], atol=1e-12)
    for j, name in enumerate(walk.joints.names):
        np.testing.assert_allclose(evaluate(by_name[name], grid), walk.joints.angles[:, j], atol=1e-12)
        np.testing.assert_allclose(evaluate(by_name[name], grid, 1), walk.joints.velocities[:, j], atol=1e-6)


def test_between_knots_the_splines_stay_on_the_plan(walk, tracks):
    # the hip and the pitch are the planner's own cubics (their break points are knots): exact;
    # the ankle's rotation phases and the joints are close, and the recorded error is what we measure here
    rng = np.random.default_rng(0)
    t = np.sort(rng.uniform(0, walk.plan.duration, 400))
    state = walk.plan.evaluate(t)
    by_name = {tr.name: tr for tr in tracks}
    assert np.max(np.abs(evaluate(by_name["hip_x"], t) - state.hip[:, 0])) < 1e-12
    assert np.max(np.abs(evaluate(by_name["hip_y"], t) - state.hip[:, 1])) < 1e-12
    assert np.max(np.abs(evaluate(by_name["lfoot_pitch"], t) - state.lfoot_pitch)) < 1e-12
    ankle = np.max(np.abs(evaluate(by_name["lankle_x"], t) - state.lankle[:, 0]))
    assert ankle < 1e-6 and ankle <= by_name["lankle_x"].fit_max_error * 1.5
    ik = joint_trajectory(walk.plan.sample(t), walk.robot, hip_yaw_pitch="shared")
    for j, name in enumerate(walk.joints.names):
        error = np.max(np.abs(evaluate(by_name[name], t) - ik.angles[:, j]))
        assert error < 1e-4, name
        assert 0 < by_name[name].fit_max_error < 1e-4


def test_ends_are_held(tracks):
    track = next(t for t in tracks if t.name == "LKneePitch")
    first, last = evaluate(track, [track.x[0], track.x[-1]])
    assert evaluate(track, [-1.0])[0] == first and evaluate(track, [1e3])[0] == last
    assert evaluate(track, [-1.0, 1e3], 1).tolist() == [0.0, 0.0]


def test_file_round_trips(tmp_path, walk, tracks):
    path = write_splines(tmp_path / "s.json", spline_document(walk, tracks))
    header, again = read_splines(path)
    assert header["format"] == "gaitforge.splines" and header["robot"] == "nao"
    for a, b in zip(tracks, again):
        assert a.name == b.name and np.array_equal(a.x, b.x) and np.array_equal(a.c, b.c)


@pytest.fixture(scope="module")
def sampler(tmp_path_factory):
    """The C++ sample program, compiled with the shipped header (g++, C++17, warnings as errors)."""
    compiler = shutil.which("g++")
    if compiler is None:
        pytest.fail("g++ is not installed: the C++ spline reader cannot be compiled (apt-get install g++)")
    folder = tmp_path_factory.mktemp("cpp")
    binary = folder / "sample_gait"
    done = subprocess.run(
        [compiler, "-std=c++17", "-O2", "-Wall", "-Wextra", "-Wpedantic", "-Werror",
         f"-I{cpp_header().parent}", str(CPP_MAIN), "-o", str(binary)],
        capture_output=True, text=True, timeout=300,
    )
    assert done.returncode == 0, done.stderr
    return binary


@pytest.mark.slow
def test_cpp_reader_agrees_with_python_to_1e9(tmp_path, sampler):
    assert main(["export", "--format", "json", "--robot", "nao-thesis", "--steps", "6", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "gaitforge_gait.hpp").read_bytes() == cpp_header().read_bytes()
    header, tracks = read_splines(tmp_path / "gait_splines.json")
    rng = np.random.default_rng(1)
    duration = header["duration_s"]
    # random times, every knot, and times outside the walk (held ends)
    times = np.concatenate([rng.uniform(0, duration, 300), tracks[0].x, tracks[-1].x[::7], [-0.5, duration + 2.0]])
    (tmp_path / "times.txt").write_text("\n".join(repr(float(t)) for t in times))
    done = subprocess.run([str(sampler), str(tmp_path / "gait_splines.json"), str(tmp_path / "times.txt")],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0].startswith(f"robot nao-thesis joints 12 tracks {len(tracks)} duration ")
    assert lines[-1] == "joint_angles 12"
    n = len(times)
    worst = 0.0
    for line, track in zip(lines[1:-1], tracks):
        name, *numbers = line.split()
        assert name == track.name
        values = np.array(numbers, dtype=float).reshape(3, n)
        for nu in range(3):
            python = evaluate(track, times, nu)
            scale = max(1.0, float(np.max(np.abs(python))))
            worst = max(worst, float(np.max(np.abs(values[nu] - python))) / scale)
    assert worst < 1e-9
    assert len(lines) == len(tracks) + 2


@pytest.mark.slow
@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda d: d.update(format="something"), "not a gaitforge spline file"),
        (lambda d: d["tracks"][0]["c"].pop(), "needs 4 coefficient rows"),
        (lambda d: d["tracks"][1]["x"].reverse(), "knots not increasing"),
    ],
)
def test_cpp_reader_rejects_bad_files_in_one_line(tmp_path, sampler, walk, edit, message):
    document = json.loads(json.dumps(spline_document(walk, gait_splines(walk)[:3])))
    edit(document)
    (tmp_path / "bad.json").write_text(json.dumps(document))
    (tmp_path / "t.txt").write_text("0.5")
    done = subprocess.run([str(sampler), str(tmp_path / "bad.json"), str(tmp_path / "t.txt")],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 3
    assert message in done.stderr and done.stderr.count("\n") == 1
