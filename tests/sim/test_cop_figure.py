"""The measured CoP beside the planned ZMP: the planned ZMP at the program's times, the picture, their RMS distance."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from gaitforge.plan import default_params
from gaitforge.robot import load_robot
from gaitforge.sim.cop_figure import cop_figure, planned_zmp
from gaitforge.sim.playback import make_walk_program
from gaitforge.sim.runner import simulate


@pytest.fixture(scope="module")
def walked():
    robot = load_robot("nao")
    walk = make_walk_program(robot, default_params(robot))
    return robot, walk, simulate(robot, walk.program, 2.0)


def test_the_planned_zmp_is_given_at_every_tick_the_program_plays(walked):
    robot, walk, result = walked
    zmp = planned_zmp(robot, walk, result)
    assert zmp.shape == (len(result.t), 2)
    playing = np.isfinite(result.program_time)
    assert np.isfinite(zmp[playing]).all() and np.isnan(zmp[~playing]).all()
    assert np.abs(zmp[playing]).max() < 0.2  # relative to the planned root: within the feet's reach
    assert planned_zmp(robot, None, result) is None  # a joints.csv has no plan


def test_the_figure_and_the_rms_distance(walked, tmp_path):
    robot, walk, result = walked
    error = cop_figure(robot, result, walk, tmp_path / "cop.png")
    planned = planned_zmp(robot, walk, result)
    measured = result.cop - result.torso[:, :2]
    both = np.isfinite(planned).all(axis=1) & np.isfinite(measured).all(axis=1)
    assert error == pytest.approx(np.sqrt(np.mean(np.sum((planned[both] - measured[both]) ** 2, axis=1))))
    assert 0 < error < 0.1
    with Image.open(tmp_path / "cop.png") as image:
        assert image.size[0] > 500
    assert cop_figure(robot, result, None, tmp_path / "bands.png") is None  # no plan: the soles' bands, no error
