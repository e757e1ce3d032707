"""``gaitforge experiment``: the thesis' 300-second walking experiment (Table 5-2) in MuJoCo, and robustness runs.

    gaitforge experiment --robot nao --duration 300 --seed 0 --out DIR [plan options] [--params FILE]
        [--variants taiji-reconstruction,splines,...] [--pushes [--push-force N]]
        [--mass-scale X] [--friction-scale X] [--robustness [--seeds N]] [--pso-budget B] [--jobs J]

The variants, the runs and the files written into ``DIR`` are
:mod:`gaitforge.optimize.experiment`; ``--server rcssserver3d|rcssservermj``
walks the variants in a privately launched RoboCup 3D server instead of MuJoCo.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from gaitforge.errors import GaitforgeError
from gaitforge.jobs.options import add_plan_options, plan_inputs
from gaitforge.jobs.simulate import add_physics_options
from gaitforge.optimize.experiment import VARIANTS, ExperimentConfig
from gaitforge.optimize.experiment.config import THESIS_SECONDS
from gaitforge.rcss.config import FIELD_ENDS
from gaitforge.sim.playback import DEFAULT_PUSH_FORCE


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_plan_options(parser, robot_default="nao")  # the experiment's robot is the MuJoCo Nao by default
    parser.add_argument("--duration", type=float, default=THESIS_SECONDS, metavar="S",
                        help="simulated seconds per variant (default 300, the thesis')")
    parser.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the PSO and the pushes (default 0)")
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder")
    parser.add_argument("--variants", metavar="LIST",
                        help=f"comma-separated variants of {', '.join(VARIANTS)} (default: all; best, the server's "
                        "best shipped gait, only with --server)")
    add_physics_options(parser, planner=False, seed=False)  # --seed above: the PSO's and the pushes'
    parser.add_argument("--friction-scale", type=float, default=1.0, metavar="X",
                        help="scale the floor friction (default 1)")
    parser.add_argument("--robustness", action="store_true",
                        help="also run every variant with pushes and with mass and friction +-10%% over --seeds seeds")
    parser.add_argument("--seeds", type=int, default=3, metavar="N", help="seeds of the robustness runs (default 3)")
    parser.add_argument("--robustness-duration", type=float, metavar="S",
                        help="simulated seconds per robustness run (default --duration)")
    parser.add_argument("--pso-budget", type=int, default=2000, metavar="B",
                        help="evaluations of the thesis' PSO for the +pso variants (default 2000 = 40 x 50)")
    parser.add_argument("--jobs", type=int, default=1, metavar="J", help="simulations run in parallel (default 1)")
    parser.add_argument("--server", choices=("rcssserver3d", "rcssservermj"),
                        help="run Table 5-2 in this RoboCup 3D server (launched privately, ground truth) with the "
                        "agent, instead of MuJoCo: e.g. --server rcssserver3d --robot nao-simspark")
    parser.add_argument("--field-end", choices=FIELD_ENDS, default="stop",
                        help="with --server, at the field end: stop (default) walks to a stand before the beam, as "
                        "the agent does; beam beams at once (agent --field-end), and the best row walks the best "
                        "gait for that (gaitforge.gaits.BEST_BEAMED_SERVER_GAITS)")


def config_from_args(args: argparse.Namespace) -> ExperimentConfig:
    """The :class:`ExperimentConfig` the options describe."""
    if args.push_force is not None and not (args.pushes or args.robustness):
        raise GaitforgeError("--push-force needs --pushes or --robustness")
    variants = None if args.variants is None else tuple(v.strip() for v in str(args.variants).split(",") if v.strip())
    return ExperimentConfig(
        duration=args.duration,
        seed=args.seed,
        variants=variants,
        pushes=args.pushes,
        push_force=DEFAULT_PUSH_FORCE if args.push_force is None else args.push_force,
        mass_scale=args.mass_scale,
        friction_scale=args.friction_scale,
        robustness=args.robustness,
        seeds=args.seeds,
        robustness_duration=args.robustness_duration,
        pso_budget=args.pso_budget,
        jobs=args.jobs,
        server=args.server,
        field_end=args.field_end,
    )


def run(args: argparse.Namespace) -> int:
    from gaitforge.optimize.experiment import run_experiment  # noqa: PLC0415 - MuJoCo, the PSO, the GIF: not for --help

    config = config_from_args(args)
    config.check()
    robot, params = plan_inputs(args)
    summary = run_experiment(args.robot, params, args.out, config)
    print(f"experiment: {summary['robot']}, {config.duration:g} s per variant → {args.out}")
    print(summary["results_md"], end="")
    if config.robustness:
        print()
        print(Path(args.out, "robustness.md").read_text(), end="")
    return 0

