"""The ZMP picture (viz/zmp_plot.py): footprints from the contacts, and the PNG."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from gaitforge.plan import default_params, plan_walk
from gaitforge.robot import load_robot
from gaitforge.stability.judge import judge_plan
from gaitforge.viz.zmp_plot import footprints, write_zmp_png, zmp_figure


@pytest.fixture(scope="module")
def robot():
    return load_robot("nao-thesis")


def test_one_rectangle_per_run_of_flat_samples(robot):
    foot = robot.foot
    ankle = np.zeros((9, 3))
    ankle[5:, 0] = 0.2  # the foot swings, then lands 0.2 m on
    ankle[:, 1] = 0.05
    contact = np.array(list("FFFTSHFFF"))
    rects = footprints(foot, ankle, contact, "left")
    assert len(rects) == 2
    (x0, y0, w, h), (x1, _, _, _) = rects
    assert x0 == pytest.approx(-foot.heel) and x1 == pytest.approx(0.2 - foot.heel)
    assert (w, h) == pytest.approx((foot.length, foot.width))
    assert y0 == pytest.approx(0.05 + foot.lateral_offset - foot.width / 2)


def test_a_foot_standing_still_across_runs_is_drawn_once(robot):
    ankle = np.zeros((5, 3))
    rects = footprints(robot.foot, ankle, np.array(list("FFTFF")), "right")  # a toe wiggle, same place
    assert len(rects) == 1


@pytest.mark.slow
def test_the_zmp_png_is_written(robot, tmp_path):
    plan = plan_walk(robot, default_params(robot, steps=3))
    judgement = judge_plan(plan)
    fig = zmp_figure(judgement, title="three steps")
    assert len(fig.axes) >= 2  # the ZMP over the footprints, the margin beneath
    path = write_zmp_png(judgement, tmp_path / "zmp.png", title="three steps")
    with Image.open(path) as image:
        assert image.format == "PNG" and image.size[0] > 500
