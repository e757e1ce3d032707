"""Offscreen video of a simulation: bad requests are one-line errors; a GIF has the frames asked for."""

from __future__ import annotations

import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest
from PIL import Image

from gaitforge.errors import GaitforgeError
from gaitforge.robot import load_robot
from gaitforge.sim.model import build_mjcf, load_model
from gaitforge.sim.program import constant_program
from gaitforge.sim.render import render_video
from gaitforge.sim.runner import simulate


@pytest.fixture(scope="module")
def standing() -> tuple[str, list[np.ndarray]]:
    """The thesis Nao's model and three frames of it, its left knee bent a little more in each
    (identical frames would be one GIF picture)."""
    robot = load_robot("nao-thesis")
    model = load_model(robot)
    knee = model.jnt_qposadr[model.joint("LKneePitch").id]
    frames = []
    for bend in (0.0, 0.6, 1.2):
        qpos = mujoco.MjData(model).qpos.copy()
        qpos[knee] = bend
        frames.append(qpos)
    return build_mjcf(robot), frames


def render_or_skip(*args, **kwargs) -> str:
    try:
        return render_video(*args, **kwargs)
    except GaitforgeError as exc:
        if "cannot render offscreen" in str(exc) and "imageio" not in str(exc):
            pytest.skip(f"no offscreen OpenGL here: {exc}")
        raise


@pytest.mark.parametrize(("name", "frames", "message"), [
    ("walk.avi", 3, "the video must end in .gif or .mp4"),
    ("walk.gif", 0, "no frames to render"),
])
def test_a_bad_request_is_a_one_line_error_before_any_rendering(tmp_path, standing, name, frames, message):
    xml, poses = standing
    with pytest.raises(GaitforgeError, match=message) as info:
        render_video(xml, poses[:frames], 0.1, tmp_path / name)
    assert "\n" not in str(info.value) and not (tmp_path / name).exists()


def test_a_gif_has_one_picture_per_frame_and_the_folder_is_made(tmp_path, standing):
    xml, poses = standing
    path = tmp_path / "new" / "stand.gif"
    backend = render_or_skip(xml, poses, 0.1, path, width=64, height=48)
    assert backend in ("egl", "osmesa", "glfw")
    with Image.open(path) as image:
        assert image.size == (64, 48) and image.n_frames == 3
        assert image.info["duration"] == 100  # ms between frames
        assert np.asarray(image.convert("RGB")).any()  # not black


def test_an_unusable_backend_falls_back_to_the_next(tmp_path, standing, monkeypatch):
    xml, poses = standing
    monkeypatch.setenv("MUJOCO_GL", "no-such-backend")
    backend = render_or_skip(xml, poses[:1], 0.1, tmp_path / "one.gif", width=32, height=24)
    assert backend in ("egl", "osmesa")


def test_an_mp4_without_the_video_extra_names_the_extra(tmp_path, standing, monkeypatch):
    for name in ("imageio", "imageio.v2", "imageio_ffmpeg"):  # as if the video extra were not installed
        monkeypatch.setitem(sys.modules, name, None)
    xml, poses = standing
    with pytest.raises(GaitforgeError, match=r"gaitforge\[video\]"):
        render_or_skip(xml, poses, 0.1, tmp_path / "stand.mp4", width=32, height=24)


def test_an_mp4_with_the_video_extra(tmp_path, standing):
    xml, poses = standing
    render_or_skip(xml, poses, 0.1, tmp_path / "stand.mp4", width=32, height=24)
    assert (tmp_path / "stand.mp4").stat().st_size > 0


@pytest.mark.slow
def test_a_simulation_renders_from_the_tracking_camera(tmp_path):
    robot = load_robot("nao-thesis")
    result = simulate(robot, constant_program(robot.leg_joint_names, [0.0] * 12), 0.2, frame_rate=10)
    path = Path(tmp_path, "stand.gif")
    backend = render_or_skip(build_mjcf(robot), result.frames, result.frame_dt, path, width=96, height=72)
    assert backend in ("egl", "osmesa", "glfw") and path.stat().st_size > 1000
    with Image.open(path) as image:
        assert image.size == (96, 72) and image.n_frames == len(result.frames)
