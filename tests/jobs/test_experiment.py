"""The thesis' walking experiment (Table 5-2): the straight-line reconstruction, the command, its files."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from gaitforge.cli import main
from gaitforge.plan import default_params, plan_walk
from gaitforge.plan.linear import PiecewiseLinear, plan_linear_walk
from gaitforge.robot import load_robot

VARIANTS = ["taiji-reconstruction", "splines", "splines+pso", "splines+closed-loop", "splines+pso+closed-loop"]


@pytest.fixture(scope="module", params=["nao-thesis", "nao"])
def plans(request):
    robot = load_robot(request.param)
    params = default_params(robot, steps=10)
    return plan_walk(robot, params), plan_linear_walk(robot, params)


def _tracks(traj):
    """name → (n,) track; the foot tracks per side."""
    return {
        "hip_x": traj.hip[:, 0], "hip_y": traj.hip[:, 1],
        "L_pitch": traj.lfoot_pitch, "R_pitch": traj.rfoot_pitch,
        "L_x": traj.lankle[:, 0], "L_z": traj.lankle[:, 2], "R_x": traj.rankle[:, 0], "R_z": traj.rankle[:, 2],
    }


def test_the_reconstruction_passes_through_the_splines_key_points(plans):
    spline, linear = plans
    knots = linear.track_knots()
    assert len(knots["L"]) >= 20 and len(knots["hip_y"]) >= 20
    for group, names in (("hip_x", ["hip_x"]), ("hip_y", ["hip_y"]), ("L", ["L_pitch", "L_x", "L_z"]),
                         ("R", ["R_pitch", "R_x", "R_z"])):
        a, b = _tracks(spline.sample(knots[group])), _tracks(linear.sample(knots[group]))
        for name in names:
            np.testing.assert_allclose(b[name], a[name], atol=1e-12, err_msg=name)
    # ... and is a different walk between them
    t = spline.times()
    assert np.abs(spline.sample(t).hip[:, 1] - linear.sample(t).hip[:, 1]).max() > 1e-3


def test_the_reconstruction_is_piecewise_linear_between_its_key_points(plans):
    _, linear = plans
    knots = linear.track_knots()
    t = np.linspace(0.0, linear.duration, 4001)
    traj = linear.sample(t)
    tracks = _tracks(traj)
    at = {g: _tracks(linear.sample(k)) for g, k in knots.items()}
    for name in ("hip_x", "hip_y"):
        np.testing.assert_allclose(tracks[name], np.interp(t, knots[name], at[name][name]), atol=1e-12)
    for side in "LR":
        np.testing.assert_allclose(tracks[f"{side}_pitch"], np.interp(t, knots[side], at[side][f"{side}_pitch"]),
                                   atol=1e-12)
        air = getattr(traj, f"{side.lower()}contact") == "S"  # the ankle in the air; on the toe/heel it turns
        assert air.sum() > 100
        for axis in "xz":
            line = np.interp(t, knots[side], at[side][f"{side}_{axis}"])
            np.testing.assert_allclose(tracks[f"{side}_{axis}"][air], line[air], atol=1e-12)
    # continuous: no jumps between neighbouring samples (dt = linear.duration / 4000)
    for name, track in tracks.items():
        assert np.abs(np.diff(track)).max() < 0.005, name


def test_a_piecewise_linear_track_has_the_slope_of_its_segment():
    f = PiecewiseLinear([0.0, 1.0, 3.0], [0.0, 2.0, 0.0], periodic=True)
    assert f(np.array([0.5, 2.0, 3.5]), 0) == pytest.approx([1.0, 1.0, 1.0])
    assert f(np.array([0.5, 1.0, 2.9]), 1) == pytest.approx([2.0, -1.0, -1.0])
    assert not f(np.array([0.5, 2.0]), 2).any()


def _rows(path):
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


@pytest.fixture(scope="module")
def experiment(tmp_path_factory):
    out = tmp_path_factory.mktemp("exp") / "a"
    argv = ["experiment", "--robot", "nao", "--duration", "5", "--seed", "3", "--pso-budget", "80", "--out", str(out)]
    assert main(argv) == 0
    return out, argv


@pytest.mark.slow
def test_experiment_writes_table_5_2_for_the_five_variants(experiment, capsys):
    out, _ = experiment
    rows = _rows(out / "results.csv")
    assert [r["variant"] for r in rows] == VARIANTS
    assert list(rows[0])[:6] == ["variant", "time_s", "steps", "falls", "distance_m", "speed_mps"]
    for r in rows:
        assert float(r["time_s"]) == pytest.approx(5.0) and int(r["steps"]) > 0 and int(r["falls"]) >= 0
        assert float(r["speed_mps"]) == pytest.approx(float(r["distance_m"]) / 5.0)
    assert [r["closed_loop"] for r in rows] == ["False", "False", "False", "True", "True"]
    assert rows[0]["planner"] == "linear" and {r["planner"] for r in rows[1:]} == {"spline"}
    assert rows[2]["d_xs"] == rows[4]["d_xs"] != rows[1]["d_xs"]  # the PSO's hip parameters, in both +pso variants
    table = (out / "results.md").read_text()
    for number in ("163", "234", "276", "25", "17", "12"):
        assert f"| {number} |" in table
    summary = json.loads((out / "summary.json").read_text())
    assert summary["command"] == "experiment" and set(summary["variants"]) == set(VARIANTS)
    assert summary["pso"]["evaluations"] == 80
    for v in VARIANTS:
        sub = json.loads((out / v / "summary.json").read_text())
        assert sub["command"] == "simulate" and (out / v / "steps.csv").exists() and (out / v / "cop.png").exists()
        assert "planned_torque_peak" in sub and "over_limit" in sub
        assert sub["closed_loop"] == v.endswith("closed-loop")
    assert (out / "pso" / "best_gait.json").exists()


@pytest.mark.slow
def test_experiment_is_deterministic_for_a_seed(experiment, tmp_path):
    out, argv = experiment
    again = tmp_path / "b"
    assert main([*argv[:-1], str(again)]) == 0
    assert (again / "results.csv").read_text() == (out / "results.csv").read_text()
    assert (again / "splines+pso" / "steps.csv").read_text() == (out / "splines+pso" / "steps.csv").read_text()


@pytest.mark.slow
def test_robustness_runs_every_variant_with_pushes_mass_and_friction_over_seeds(tmp_path):
    out = tmp_path / "r"
    argv = ["experiment", "--robot", "nao", "--duration", "2", "--variants", "splines,splines+closed-loop",
            "--robustness", "--seeds", "2", "--push-force", "15", "--pushes", "--out", str(out), "--jobs", "2"]
    assert main(argv) == 0
    rows = _rows(out / "robustness.csv")
    assert len(rows) == 2 * (4 + 5 * 2)
    pushed = [r for r in rows if r["condition"].startswith("pushes")]
    assert {r["seed"] for r in pushed} == {"0", "1"} and {r["push_force_n"] for r in pushed} == {"15.0"}
    assert {r["mass_scale"] for r in rows} == {"0.9", "1.0", "1.1"}
    table = (out / "robustness.md").read_text()
    assert "| splines+closed-loop |" in table and "friction x1.1" in table
    summary = json.loads((out / "summary.json").read_text())
    assert summary["robustness"]["splines"]["pushes"]["runs"] == 2
    assert summary["pushes"]["on"] and summary["pushes"]["force_n"] == 15.0


@pytest.mark.parametrize("argv, message", [
    (["--variants", "splines,walk-fast"], "unknown variant 'walk-fast' (choose from taiji-reconstruction"),
    (["--duration", "-5"], "duration must be positive, got -5.0"),
    (["--seeds", "0", "--robustness"], "seeds must be a positive whole number, got 0"),
    (["--push-force", "5"], "--push-force needs --pushes or --robustness"),
    (["--field-end", "beam"], "field end 'beam' is a RoboCup 3D server's re-beam: name the server"),
])
def test_experiment_bad_input_is_a_one_line_error(tmp_path, capsys, argv, message):
    assert main(["experiment", "--robot", "nao", "--out", str(tmp_path / "x"), *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]
