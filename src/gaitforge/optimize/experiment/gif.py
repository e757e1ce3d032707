"""A GIF of an experiment's walk: MuJoCo's offscreen renderer, or a matplotlib stick figure without OpenGL."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from PIL import Image

from gaitforge.errors import GaitforgeError
from gaitforge.optimize.experiment.runs import Job
from gaitforge.sim import render
from gaitforge.sim.model import build_mjcf

__all__ = ["stick_figure_gif", "write_gif"]


def write_gif(robot, result, path: str | Path, job: Job) -> dict[str, Any]:
    """A GIF of ``result``'s frames: MuJoCo's offscreen renderer (EGL or OSMesa), or, if neither
    works, a matplotlib stick figure of the same frames (said in the returned info)."""
    path = Path(path)
    xml = build_mjcf(robot, friction=job.friction_scale, mass_scale=job.mass_scale)
    try:
        gl = render.render_video(xml, result.frames, result.frame_dt, path, width=320, height=240)
        return {"file": str(path), "variant": job.variant, "renderer": f"mujoco ({gl})", "frames": len(result.frames)}
    except GaitforgeError as exc:
        stick_figure_gif(xml, result.frames, result.frame_dt, path)
        return {"file": str(path), "variant": job.variant, "frames": len(result.frames),
                "renderer": f"matplotlib stick figure (offscreen OpenGL unavailable: {exc})"}


def stick_figure_gif(xml: str, frames, frame_dt: float, path: Path) -> None:
    """A side-view stick figure (bodies joined to their parents) of qpos ``frames``, as a GIF."""
    # pyplot only here, on the Agg backend, for the rare machine without offscreen OpenGL
    import matplotlib  # noqa: PLC0415

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    parents = model.body_parentid
    images = []
    fig, ax = plt.subplots(figsize=(4, 3), dpi=80)
    for qpos in frames:
        data.qpos[:] = qpos
        mujoco.mj_kinematics(model, data)
        ax.clear()
        centre = data.xpos[1, 0]
        for b in range(2, model.nbody):
            p, c = data.xpos[parents[b]], data.xpos[b]
            ax.plot([p[0], c[0]], [p[2], c[2]], "-o", color="tab:blue", ms=2, lw=2)
        ax.axhline(0.0, color="0.4", lw=1)
        ax.set_xlim(centre - 0.4, centre + 0.4)
        ax.set_ylim(-0.02, 0.6)
        ax.set_aspect("equal")
        ax.set_title("side view (stick figure)", fontsize=8)
        fig.canvas.draw()
        images.append(Image.fromarray(np.asarray(fig.canvas.buffer_rgba())[:, :, :3].copy()))
    plt.close(fig)
    images[0].save(path, save_all=True, append_images=images[1:], duration=int(round(frame_dt * 1000)), loop=0)


