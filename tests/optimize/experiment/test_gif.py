"""The experiment's GIF: MuJoCo's renderer, or a stick figure of the same frames without offscreen OpenGL."""

from __future__ import annotations

from PIL import Image

from gaitforge.errors import GaitforgeError
from gaitforge.optimize.experiment.gif import write_gif
from gaitforge.optimize.experiment.runs import Job
from gaitforge.plan import default_params
from gaitforge.robot import load_robot
from gaitforge.sim import render
from gaitforge.sim.program import walk_program
from gaitforge.sim.runner import simulate


def test_without_offscreen_opengl_the_gif_is_a_stick_figure_and_says_so(tmp_path, monkeypatch):
    def no_gl(*args, **kwargs):
        raise GaitforgeError("cannot render offscreen (tried egl: no display)")

    monkeypatch.setattr(render, "render_video", no_gl)
    robot = load_robot("nao")
    result = simulate(robot, walk_program(robot, default_params(robot)).program, 0.5, frame_rate=10)
    job = Job("splines", "main", 0, "nao", {}, str(tmp_path), 0.5, "spline", 0.0, 1.0, 1.0)
    info = write_gif(robot, result, tmp_path / "walk.gif", job)
    assert info["renderer"].startswith("matplotlib stick figure") and "egl: no display" in info["renderer"]
    with Image.open(tmp_path / "walk.gif") as image:
        assert image.n_frames == len(result.frames) == 5
