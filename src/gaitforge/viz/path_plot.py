"""The walk seen from above: the torso's path, the footsteps, the falls and the waypoints."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np


def plot_path(result: Any, path: str | Path, *, waypoints: Sequence[Sequence[float]] = (), origin: Any = None,
              title: str = "") -> Path:  # fmt: skip
    """Write a top view of a :class:`~gaitforge.sim.results.SimResult` (torso path, touch-downs by foot,
    falls as crosses); ``waypoints`` (x, y, θ in degrees) are in the frame ``origin`` (a Pose2: the
    torso at the start), drawn as arrows."""
    import matplotlib  # noqa: PLC0415

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    fig, ax = plt.subplots(figsize=(6.5, 6.0))
    torso = np.asarray(result.torso)
    ax.plot(torso[:, 0], torso[:, 1], lw=1.2, color="0.3", label="torso")
    for foot, colour in (("L", "tab:blue"), ("R", "tab:orange")):
        pts = np.array([(s.foot_x, s.foot_y) for s in result.step_log if s.foot == foot]).reshape(-1, 2)
        if len(pts):
            ax.scatter(pts[:, 0], pts[:, 1], s=9, color=colour,
                       label=f"{'left' if foot == 'L' else 'right'} touch-downs")
    for fall in result.fall_log:
        ax.plot(fall.x, fall.y, "x", color="red", ms=9)
    for i, (wx, wy, theta) in enumerate(waypoints):
        if origin is not None:
            world = origin.compose(type(origin)(wx, wy, math.radians(theta)))
            x, y, yaw = world.x, world.y, world.yaw
        else:
            x, y, yaw = wx, wy, math.radians(theta)
        ax.annotate("", xy=(x + 0.15 * math.cos(yaw), y + 0.15 * math.sin(yaw)), xytext=(x, y),
                    arrowprops={"arrowstyle": "->", "color": "tab:green", "lw": 2})
        ax.text(x, y, f" {i + 1}", color="tab:green")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x, m")
    ax.set_ylabel("y, m")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(f"{title}\n{result.falls} falls, {result.steps} steps in {result.time_s:g} s", fontsize=10)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
