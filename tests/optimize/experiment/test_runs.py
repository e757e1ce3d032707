"""The experiment's simulations: one job per variant and condition, the same results in a pool as in order."""

from __future__ import annotations

import pytest

from gaitforge.optimize.experiment.config import ExperimentConfig, variant_params
from gaitforge.optimize.experiment.runs import Job, Progress, job_summary, main_jobs, robustness_jobs, run_jobs, slug
from gaitforge.plan import default_params
from gaitforge.robot import load_robot


@pytest.fixture(scope="module")
def gaits():
    robot = load_robot("nao")
    base = default_params(robot)
    return {"splines": base, "splines+closed-loop": base}


def test_one_main_job_per_variant_and_frames_only_for_the_gifs(gaits, tmp_path):
    config = ExperimentConfig(duration=4.0, variants=tuple(gaits), pushes=True, push_force=12.0, gif="walk.gif")
    jobs = main_jobs("nao", gaits, tmp_path, config)
    assert [j.variant for j in jobs] == list(gaits) and {j.condition for j in jobs} == {"main"}
    assert [j.frame_rate for j in jobs] == [None, 10.0]  # the last variant unless another is named
    assert {j.push_force for j in jobs} == {12.0} and jobs[0].out == str(tmp_path / "splines")
    assert main_jobs("nao", gaits, tmp_path, ExperimentConfig(variants=tuple(gaits)))[0].push_force == 0.0


def test_the_robustness_jobs_cover_every_condition_and_seed(gaits, tmp_path):
    config = ExperimentConfig(duration=4.0, variants=tuple(gaits), seed=5, seeds=2, robustness=True,
                              robustness_duration=3.0, mass_scale=1.1)
    jobs = robustness_jobs("nao", gaits, tmp_path, config)
    assert len(jobs) == 2 * (4 + 5 * 2)  # per variant: 4 conditions once, 5 pushed ones over 2 seeds
    assert {j.duration for j in jobs} == {3.0} and not any(j.plots or j.series for j in jobs)
    pushed = [j for j in jobs if j.condition.startswith("pushes")]
    assert {j.seed for j in pushed} == {5, 6} and {j.push_force for j in pushed} == {config.push_force}
    assert {j.push_force for j in jobs if j not in pushed} == {0.0}
    assert {round(j.mass_scale, 6) for j in jobs} == {0.99, 1.1, 1.21}  # the ±10 % on top of --mass-scale
    assert len({j.out for j in jobs}) == len(jobs)
    assert slug("pushes, mass x0.9") == "pushes-mass-x0-9"


def test_a_pool_returns_the_summaries_in_the_jobs_order(gaits, tmp_path):
    params = gaits["splines"].to_dict()
    jobs = [Job("splines", "mass x0.9", 0, "nao", params, str(tmp_path / f"j{k}"), 0.6, "spline", 0.0, m, 1.0,
                plots=False, series=False) for k, m in enumerate((0.9, 1.1))]
    serial = run_jobs(jobs, 1, Progress(1.2, enabled=False))
    pooled = run_jobs(jobs, 2, Progress(1.2, enabled=False))
    strip = [{k: v for k, v in s.items() if k not in ("wall_s", "realtime_factor")} for s in serial]
    assert strip == [{k: v for k, v in s.items() if k not in ("wall_s", "realtime_factor")} for s in pooled]
    assert [s["mass_scale"] for s in serial] == [0.9, 1.1]
    assert "timeseries.csv" not in serial[0]["files"] and not (tmp_path / "j0" / "timeseries.csv").exists()
    assert job_summary(jobs[0])["time_s"] == pytest.approx(0.6)


def test_an_engine_job_is_walked_by_the_walk_engine_with_its_stepping(gaits, tmp_path):
    params = variant_params("engine+step", gaits["splines"], None).to_dict()
    job = Job("engine+step", "main", 0, "nao", params, str(tmp_path / "e"), 1.0, "engine", 20.0, 1.0, 1.0,
              plots=False, series=False)  # fmt: skip
    (summary,) = run_jobs([job], 1, Progress(1.0, enabled=False))
    assert summary["player"] == "engine" and summary["stabiliser"] == "step" and summary["steps"] > 0
