"""--resume: the checkpoint of a folder, the gait from it unless the command line sets one."""

from __future__ import annotations

import argparse

import numpy as np
import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.jobs.options import add_plan_options
from gaitforge.jobs.resume import checkpoint_of, gait_flags_given, load_checkpoint, robot_and_gait
from gaitforge.optimize import Bounds, make_optimizer
from gaitforge.optimize.checkpoint import write_checkpoint
from gaitforge.plan import default_params
from gaitforge.robot import load_robot


def _args(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    add_plan_options(parser, robot_default=None)
    parser.add_argument("--out")
    parser.add_argument("--resume")
    return parser.parse_args(list(argv))


@pytest.fixture
def folder(tmp_path):
    robot = load_robot("nao")
    params = default_params(robot, steps=6)
    box = Bounds(np.zeros(2), np.ones(2), ("a", "b"))
    config = {"robot": "nao", "robot_source": "nao", "params": params.to_dict(), "seed": 3}
    write_checkpoint(tmp_path, config, make_optimizer("random", box, seed=3, budget=80), wall_s=1.5)
    return tmp_path, params


def test_a_fresh_run_needs_out_and_a_resumed_one_reads_its_checkpoint(folder, tmp_path):
    path, _ = folder
    assert checkpoint_of(_args("--out", str(tmp_path / "new")), ("seed",)) is None
    with pytest.raises(GaitforgeError, match=r"--out DIR is required \(or --resume DIR\)"):
        checkpoint_of(_args(), ())
    checkpoint = checkpoint_of(_args("--resume", str(path)), ("seed", "params"))
    assert checkpoint["config"]["seed"] == 3 and checkpoint["wall_s"] == 1.5
    with pytest.raises(GaitforgeError, match="^--resume .*budget"):
        load_checkpoint(path, ("budget",))  # a setting the checkpoint lacks: the error names --resume


def test_the_gait_comes_from_the_checkpoint_unless_the_command_line_sets_one(folder):
    path, params = folder
    saved = load_checkpoint(path, ())["config"]
    args = _args("--resume", str(path))
    source, robot, gait = robot_and_gait(args, saved, "nao-thesis")
    assert source == args.robot == "nao" and robot.name == "nao" and gait == params
    flagged = _args("--resume", str(path), "--steps", "4")
    assert gait_flags_given(flagged) and not gait_flags_given(args)
    assert robot_and_gait(flagged, saved, "nao-thesis")[2].steps == 4
    fresh = _args()
    assert robot_and_gait(fresh, None, "nao-thesis")[:2][0] == "nao-thesis"
    planned = robot_and_gait(_args(), None, "nao", plan=lambda a: (load_robot(a.robot), params.replace(steps=9)))
    assert planned[2].steps == 9
