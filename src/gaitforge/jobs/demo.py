"""``gaitforge demo``: the main job on the default setup (the thesis' Nao), written to ``out/demo``.

Each stage writes its own folder, as its command would:

* ``plan/`` — the thesis gait planned: Cartesian tracks, joint angles, figures, GIF;
* ``zmp/``  — judged: ZMP and CoM over the footprints, margins, the thesis' J;
* ``experiment/`` — a short Table 5-2 experiment in MuJoCo (``gaitforge experiment``): the
  MuJoCo Nao (``nao``) walks the spline gait for 20 s open and closed loop, and
  ``experiment/walk.gif`` shows the closed-loop walk's first 10 s (MuJoCo's offscreen
  renderer, or a matplotlib stick figure where no offscreen OpenGL exists; the summary
  says which).

Then ``report.html``: every stage on one self-contained page (``gaitforge report``).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from gaitforge.jobs.plan import SUMMARY_KEYS as PLAN_KEYS
from gaitforge.jobs.plan import write_plan
from gaitforge.jobs.zmp import SUMMARY_KEYS as ZMP_KEYS
from gaitforge.jobs.zmp import write_judgement
from gaitforge.plan import default_params
from gaitforge.results import format_summary, prepare_out_dir
from gaitforge.robot import load_robot

EXPERIMENT_ROBOT = "nao"
EXPERIMENT_VARIANTS = ("splines", "splines+closed-loop")
EXPERIMENT_SECONDS = 20.0
STAGE_KEYS = {
    "plan": PLAN_KEYS,
    "zmp": ZMP_KEYS,
    "experiment": ["robot", "duration_s", *EXPERIMENT_VARIANTS, "gif"],
}


def run_demo(
    out: str | Path = "out/demo", robot_name: str = "nao-thesis", steps: int = 10, experiment: bool = True
) -> dict[str, Any]:
    """Plan and judge the thesis gait for ``robot_name``, then (``experiment``) the short MuJoCo
    experiment on ``nao``; every stage's files under ``out``."""
    from gaitforge.stability.judge import judge_plan  # noqa: PLC0415 - SciPy and shapely, not for --help

    out = prepare_out_dir(out)
    robot = load_robot(robot_name)
    params = default_params(robot, steps=steps)
    plan, plan_summary = write_plan(robot, params, out / "plan")
    zmp_dir = prepare_out_dir(out / "zmp")
    zmp_summary = write_judgement(judge_plan(plan), zmp_dir, [], source="plan")
    results = {"plan": plan_summary, "zmp": zmp_summary}
    if experiment:
        results["experiment"] = experiment_stage(out / "experiment")
    return results


def experiment_stage(out: Path) -> dict[str, Any]:
    """The demo's short experiment (see the module docstring); a flat summary for printing."""
    from gaitforge.optimize.experiment import ExperimentConfig, run_experiment  # noqa: PLC0415

    robot = load_robot(EXPERIMENT_ROBOT)
    config = ExperimentConfig(duration=EXPERIMENT_SECONDS, seed=0, variants=EXPERIMENT_VARIANTS,
                              gif=str(Path(out) / "walk.gif"), gif_variant=EXPERIMENT_VARIANTS[-1], gif_seconds=10.0,
                              progress=False)
    summary = run_experiment(EXPERIMENT_ROBOT, default_params(robot), out, config)
    block: dict[str, Any] = {"robot": summary["robot"], "duration_s": summary["duration_s"]}
    for name, row in summary["variants"].items():
        block[name] = (f"{row['steps']} steps, {row['falls']} falls, {row['speed_mps']:.3f} m/s, "
                       f"torso pitch RMS {row['torso_pitch_rms_rad']:.3f} rad")
    gif = summary.get("gif") or {}
    block["gif"] = f"walk.gif ({gif.get('renderer', 'not written')})"
    return block


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", default="out/demo", metavar="DIR", help="output folder (default out/demo)")
    parser.add_argument("--robot", default="nao-thesis", help="robot preset (default nao-thesis)")


def run(args: argparse.Namespace) -> int:
    results = run_demo(args.out, args.robot)
    print(f"gaitforge demo → {args.out}")
    for stage, summary in results.items():
        print(f"{stage} ({Path(args.out) / stage}):")
        print(format_summary(summary, STAGE_KEYS[stage]))
    from gaitforge.report import write_report  # noqa: PLC0415 - the HTML page, after every stage

    print(f"report → {write_report(args.out)} (every stage on one page)")
    return 0
