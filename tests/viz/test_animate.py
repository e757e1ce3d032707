"""The walk as a GIF (viz/animate.py): frames at the asked rate, first and last sample included."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from gaitforge.kinematics import joint_trajectory
from gaitforge.plan import default_params, plan_walk
from gaitforge.robot import load_robot
from gaitforge.viz.animate import GIF_SIZE, frame_indices, write_gif


@pytest.mark.parametrize("n, dt, fps, every", [(733, 0.01, 10.0, 10), (100, 0.01, 25.0, 4), (50, 0.1, 20.0, 1)])
def test_frames_are_evenly_spaced_and_end_on_the_last_sample(n, dt, fps, every):
    index = frame_indices(n, dt, fps)
    assert index[0] == 0 and index[-1] == n - 1
    assert np.all(np.diff(index)[:-1] == every)  # every 1/(fps·dt) samples, the last step may be shorter
    assert 0 < index[-1] - index[-2] <= every


def test_a_single_sample_is_a_single_frame():
    assert frame_indices(1, 0.01, 10.0).tolist() == [0]


def test_the_gif_has_one_frame_per_index_at_its_pixel_size(tmp_path):
    robot = load_robot("nao-thesis")
    plan = plan_walk(robot, default_params(robot, steps=2))
    joints = joint_trajectory(plan)
    fps = 2.0  # a few frames: the drawing, not the frame count, is what costs
    path = write_gif(plan, joints, tmp_path / "walk.gif", fps=fps)
    with Image.open(path) as gif:
        assert gif.format == "GIF"
        assert gif.size == (int(GIF_SIZE[0] * 100), int(GIF_SIZE[1] * 100))
        assert gif.n_frames == len(frame_indices(len(joints), plan.params.dt, fps))
        assert gif.info["duration"] == 500 and gif.info["loop"] == 0
