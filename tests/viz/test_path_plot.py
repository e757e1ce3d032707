"""The top view of a simulated walk (gaitforge.viz.path_plot): torso path, touch-downs, falls, waypoints."""

from types import SimpleNamespace

import matplotlib.colors
import matplotlib.image
import numpy as np

from gaitforge.engine.footsteps import Pose2
from gaitforge.viz.path_plot import plot_path

RED, GREEN = (1.0, 0.0, 0.0), matplotlib.colors.to_rgb("tab:green")


def _result(falls: int):
    t = np.linspace(0.0, 1.0, 50)
    torso = np.column_stack([t, 0.1 * np.sin(3 * t), np.full_like(t, 0.3)])
    steps = [SimpleNamespace(foot="L" if k % 2 else "R", foot_x=0.1 * k, foot_y=0.05 if k % 2 else -0.05)
             for k in range(8)]
    fall_log = [SimpleNamespace(x=0.5, y=0.0, t=0.5)] * falls
    return SimpleNamespace(torso=torso, step_log=steps, fall_log=fall_log, falls=falls, steps=len(steps), time_s=1.0)


def _has(image: np.ndarray, rgb: tuple[float, float, float]) -> bool:
    return bool((np.abs(image[..., :3] - np.asarray(rgb)).max(axis=-1) < 0.06).sum() > 20)


def test_plain_walk_has_no_falls_and_no_waypoints(tmp_path):
    out = plot_path(_result(0), tmp_path / "path.png", title="plain")
    assert out == tmp_path / "path.png" and out.stat().st_size > 5000
    image = matplotlib.image.imread(out)
    assert not _has(image, RED) and not _has(image, GREEN)


def test_falls_and_waypoints_are_drawn_in_the_start_frame(tmp_path):
    origin = Pose2(0.2, -0.1, np.pi / 2)  # the torso at the start, turned left
    out = plot_path(_result(2), tmp_path / "path.png", waypoints=[(0.5, 0.0, 0.0), (0.5, 0.5, 90.0)], origin=origin)
    image = matplotlib.image.imread(out)
    assert _has(image, RED) and _has(image, GREEN)
    # without an origin the waypoints are world coordinates: the figure differs
    world = matplotlib.image.imread(plot_path(_result(2), tmp_path / "world.png",
                                              waypoints=[(0.5, 0.0, 0.0), (0.5, 0.5, 90.0)]))
    assert image.shape != world.shape or np.abs(image - world).max() > 0.1
