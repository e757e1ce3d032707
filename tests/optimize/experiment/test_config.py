"""The experiment's variants and configuration: Table 5-2's rows, and one-line errors naming the field."""

from __future__ import annotations

import pytest

from gaitforge.engine.stabiliser import DEFAULT_GAINS
from gaitforge.errors import GaitforgeError
from gaitforge.gaits import BEST_BEAMED_SERVER_GAITS, BEST_SERVER_GAITS
from gaitforge.optimize.experiment.config import (
    MUJOCO_VARIANTS,
    SERVER_VARIANTS,
    VARIANTS,
    ExperimentConfig,
    variant_params,
)
from gaitforge.optimize.experiment.runner import best_server_gait
from gaitforge.plan import default_params
from gaitforge.robot import load_robot


def test_the_variants_are_table_5_2s_rows_and_two_closed_loop_ones():
    assert list(VARIANTS) == ["taiji-reconstruction", "splines", "splines+pso", "splines+closed-loop",
                              "splines+pso+closed-loop", "engine+feedback", "engine+step", "best"]
    assert [v.thesis[1:] for v in VARIANTS.values() if v.thesis] == [(163, 25), (234, 17), (276, 12)]
    assert {v.name for v in VARIANTS.values() if v.planner == "linear"} == {"taiji-reconstruction"}
    spline_rows = [v for v in VARIANTS.values() if v.planner != "engine"]
    assert all(v.closed_loop == v.name.endswith("closed-loop") for v in spline_rows)


def test_a_variants_gait_takes_the_pso_hip_and_the_feedback_gains_as_it_names():
    robot = load_robot("nao")
    base = default_params(robot)
    tuned = base.with_hip((0.03, 0.01, 0.04, 0.01, 0.03))
    assert variant_params("splines", base, tuned) == base
    assert variant_params("splines+pso", base, tuned).hip_vector == tuned.hip_vector
    closed = variant_params("splines+pso+closed-loop", base, tuned)
    assert closed.hip_vector == tuned.hip_vector and closed.feedback == DEFAULT_GAINS
    assert not variant_params("splines", closed, None).feedback.active  # open loop whatever the gait file says


@pytest.mark.parametrize("changes, message", [
    ({"duration": -5.0}, "duration must be positive, got -5.0"),
    ({"duration": 2e5}, "duration 200000.0 s is more than 100000 s"),
    ({"variants": ()}, "variants: name at least one variant"),
    ({"variants": ("splines", "walk-fast")}, "unknown variant 'walk-fast' (choose from taiji-reconstruction"),
    ({"variants": ("splines", "splines")}, "variants: a variant is named twice"),
    ({"mass_scale": 0.0}, "mass_scale must be positive, got 0.0"),
    ({"push_force": -1.0}, "push_force must be positive, got -1.0"),
    ({"seeds": 0}, "seeds must be a positive whole number, got 0"),
    ({"robustness_duration": 0.0}, "robustness_duration must be positive, got 0.0"),
    ({"jobs": True}, "jobs must be a positive whole number, got True"),
    ({"pso_budget": 20}, "pso_budget 20 is smaller than one swarm of 40 particles"),
    ({"server": "rcssserver3d", "field_end": "walk"}, "unknown field end 'walk' (choose from stop, beam)"),
    ({"field_end": "beam"}, "field end 'beam' is a RoboCup 3D server's re-beam: name the server"),
])
def test_bad_settings_are_one_line_errors_naming_the_field(changes, message):
    with pytest.raises(GaitforgeError) as info:
        ExperimentConfig(**changes).check()
    assert message in str(info.value) and "--" not in str(info.value)


def test_a_small_pso_budget_is_fine_without_a_pso_variant():
    ExperimentConfig(pso_budget=20, variants=("splines", "splines+closed-loop"), push_force=0.0).check()


def test_the_best_row_is_a_servers_shipped_gait_and_runs_only_with_a_server():
    assert "best" not in MUJOCO_VARIANTS and ExperimentConfig().variants == MUJOCO_VARIANTS
    assert ExperimentConfig(server="rcssserver3d").variants == SERVER_VARIANTS
    assert "best" in SERVER_VARIANTS and "engine+step" not in SERVER_VARIANTS + MUJOCO_VARIANTS  # only when named
    with pytest.raises(GaitforgeError, match=r"variant best is the best shipped gait of a RoboCup 3D server"):
        ExperimentConfig(variants=("splines", "best")).check()
    fast = best_server_gait("rcssserver3d", "nao-simspark")
    assert BEST_SERVER_GAITS["rcssserver3d", "nao-simspark"] == "nao-simspark-rcssserver3d-cadence.json"
    assert fast.feedback.ankle_pitch_kd > 0 and fast.period < 0.6  # the file's own gait and damping
    base = default_params(load_robot("nao-simspark"))
    assert variant_params("best", base, None, fast) is fast
    with pytest.raises(GaitforgeError, match=r"variant best: no shipped gait for nao on rcssserver3d"):
        best_server_gait("rcssserver3d", "nao")


def test_the_engine_variants_switch_the_capture_point_stepping_and_keep_the_feedback():
    base = default_params(load_robot("nao"))
    step = variant_params("engine+step", base, None)
    feedback = variant_params("engine+feedback", base, None)
    assert step.extra["step_adjust"] == 1 and feedback.extra["step_adjust"] == 0
    assert step.feedback.active and feedback.feedback.active
    assert VARIANTS["engine+step"].planner == "engine" and VARIANTS["engine+step"].thesis is None


def test_the_best_row_with_the_field_end_beamed_is_the_beamed_best_gait_where_one_is_named():
    ExperimentConfig(server="rcssserver3d", field_end="beam").check()
    sprint = best_server_gait("rcssserver3d", "nao-simspark", "beam")
    assert BEST_BEAMED_SERVER_GAITS["rcssserver3d", "nao-simspark"] == "nao-simspark-rcssserver3d-sprint.json"
    assert sprint.period < 0.37 and sprint != best_server_gait("rcssserver3d", "nao-simspark")
    assert best_server_gait("rcssservermj", "K1", "beam") == best_server_gait("rcssservermj", "K1")  # none named
