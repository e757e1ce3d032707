"""Pictures of a planned walk (matplotlib, Agg): the thesis' Chapter 3 figures, joints, stick figures, GIF.

:func:`write_plots` writes them all into a folder::

    from gaitforge.kinematics import joint_trajectory
    from gaitforge.viz import write_plots
    joints = joint_trajectory(plan)
    write_plots(plan, joints, "out/walk")     # → the file names of PLOT_FILES

Each figure is also available alone (``gaitforge.viz.tracks``,
``gaitforge.viz.stick``, ``gaitforge.viz.animate``), returned as a
matplotlib :class:`~matplotlib.figure.Figure` for a notebook.
"""

from __future__ import annotations

from pathlib import Path

from gaitforge.plan.walk import GaitPlan
from gaitforge.viz.animate import write_gif
from gaitforge.viz.stick import key_times_figure, skeleton
from gaitforge.viz.top_view import sole_outline, top_view_figure
from gaitforge.viz.tracks import (
    ankle_figure,
    foot_pitch_figure,
    hip_lateral_figure,
    hip_x_figure,
    joint_angles_figure,
    joint_speeds_figure,
    knee_figure,
    knee_lateral_figure,
    periodic_cycle,
    save_png,
)

#: PNG file → figure function (plan, joints) → Figure, in the order they are written.
PNG_FIGURES = {
    "fig3-04_foot_pitch.png": lambda plan, joints: foot_pitch_figure(plan),
    "fig3-07_ankle.png": lambda plan, joints: ankle_figure(plan),
    "fig3-09_hip_x.png": lambda plan, joints: hip_x_figure(plan),
    "fig3-11_knee.png": lambda plan, joints: knee_figure(plan),
    "fig3-14_hip_lateral.png": lambda plan, joints: hip_lateral_figure(plan),
    "fig3-15_knee_lateral.png": lambda plan, joints: knee_lateral_figure(plan),
    "joint_angles.png": joint_angles_figure,
    "joint_speeds.png": joint_speeds_figure,
    "fig3-17_key_times.png": key_times_figure,
}
GIF_FILE = "fig3-19_walk.gif"
#: Every file :func:`write_plots` writes.
PLOT_FILES = (*PNG_FIGURES, GIF_FILE)


def write_plots(plan: GaitPlan, joints, out: str | Path, *, gif: bool = True, fps: float = 10.0) -> list[str]:
    """Write the PNG figures (and the GIF unless ``gif=False``) into ``out``; returns the file names."""
    out = Path(out)
    written = []
    for name, draw in PNG_FIGURES.items():
        save_png(draw(plan, joints), out / name)
        written.append(name)
    if gif:
        write_gif(plan, joints, out / GIF_FILE, fps=fps)
        written.append(GIF_FILE)
    return written


__all__ = [
    "GIF_FILE",
    "PLOT_FILES",
    "PNG_FIGURES",
    "ankle_figure",
    "foot_pitch_figure",
    "hip_lateral_figure",
    "hip_x_figure",
    "joint_angles_figure",
    "joint_speeds_figure",
    "key_times_figure",
    "knee_figure",
    "knee_lateral_figure",
    "periodic_cycle",
    "save_png",
    "skeleton",
    "sole_outline",
    "top_view_figure",
    "write_gif",
    "write_plots",
]
