"""The thesis' track figures (viz/tracks.py) draw the plan's own numbers."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from gaitforge.plan import default_params, plan_walk
from gaitforge.robot import load_robot
from gaitforge.viz.tracks import (
    DPI,
    TRACK_SIZE,
    foot_pitch_figure,
    footprint,
    footprints,
    hip_x_figure,
    save_png,
)


@pytest.fixture(scope="module")
def plan():
    robot = load_robot("nao-thesis")
    return plan_walk(robot, default_params(robot, steps=4))


def test_a_footprint_is_the_sole_around_its_ankle(plan):
    foot = plan.geometry.foot
    rect = footprint(plan, 0.5, 0.05, "L")
    assert rect.shape == (4, 2)
    assert rect[:, 0].min() == pytest.approx(0.5 - foot.heel)
    assert rect[:, 0].max() == pytest.approx(0.5 + foot.toe)
    centre_y = 0.05 + foot.lateral_offset
    assert rect[:, 1].min() == pytest.approx(centre_y - foot.width / 2)
    assert rect[:, 1].max() == pytest.approx(centre_y + foot.width / 2)
    right = footprint(plan, 0.5, -0.05, "R")  # mirrored: the offset points outward on both sides
    assert right[:, 1] == pytest.approx(-rect[:, 1][[3, 2, 1, 0]])


def test_footprints_are_both_starting_feet_and_every_landing(plan):
    prints = footprints(plan)
    assert len(prints) == 2 + len(plan.footsteps)
    assert [f for f, _ in prints[:2]] == ["L", "R"]
    assert [f for f, _ in prints[2:]] == [s.foot for s in plan.footsteps]
    final = prints[-1][1]
    assert final[:, 0].min() == pytest.approx(plan.footsteps[-1].end[0] - plan.geometry.foot.heel)


def test_the_foot_pitch_figure_plots_the_planned_pitch(plan):
    fig = foot_pitch_figure(plan)
    traj = plan.sample()
    lines = {line.get_label(): line for line in fig.axes[0].get_lines()}
    assert np.array_equal(lines["left foot"].get_ydata(), traj.lfoot_pitch)
    assert np.array_equal(lines["right foot"].get_ydata(), traj.rfoot_pitch)
    assert tuple(fig.get_size_inches()) == TRACK_SIZE


def test_the_hip_figure_draws_the_hip_x_track(plan):
    fig = hip_x_figure(plan)
    traj = plan.sample()
    ydata = [line.get_ydata() for ax in fig.axes for line in ax.get_lines()]
    assert any(len(y) == len(traj) and np.allclose(y, traj.hip[:, 0]) for y in ydata)


def test_save_png_writes_the_figure_at_its_pixel_size(plan, tmp_path):
    path = save_png(foot_pitch_figure(plan), tmp_path / "pitch.png")
    with Image.open(path) as image:
        assert image.format == "PNG"
        assert image.size == (int(TRACK_SIZE[0] * DPI), int(TRACK_SIZE[1] * DPI))
