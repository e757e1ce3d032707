"""A walk seen from above: the footprints, turned by each foot's yaw, and the hip's path and heading.

The thesis' figures look at a straight walk along x; a turning or side-stepping
walk (the walk engine's, ``gaitforge plan --command``) needs the plane. A sole
is the rectangle of :class:`~gaitforge.robot.schema.Foot` about its ankle: from
``heel`` behind to ``toe`` ahead, ``width`` across, its centre
``lateral_offset`` outwards (left +y, right −y), rotated by the foot's yaw ψ::

    corner = ankle + R(ψ)·(dx, dy),   R(ψ) = [[cos ψ, −sin ψ], [sin ψ, cos ψ]]

Arrows along the hip path show its heading (unit vector (cos ψ_hip, sin ψ_hip)).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Polygon

from gaitforge.robot.schema import Foot
from gaitforge.viz.tracks import CENTRE, LEFT, RIGHT, new_figure

#: One footprint: (foot "L" or "R", ankle x, ankle y, yaw in rad).
Footprint = tuple[str, float, float, float]


def sole_outline(foot: Foot, x: float, y: float, yaw: float, side: str) -> np.ndarray:
    """The sole's rectangle (4, 2) in the ground plane of a flat foot with its ankle at (x, y), turned by ``yaw``."""
    out = 1.0 if side == "L" else -1.0
    cy = out * foot.lateral_offset
    local = np.array([
        [-foot.heel, cy - foot.width / 2],
        [foot.toe, cy - foot.width / 2],
        [foot.toe, cy + foot.width / 2],
        [-foot.heel, cy + foot.width / 2],
    ])
    c, s = np.cos(yaw), np.sin(yaw)
    return local @ np.array([[c, s], [-s, c]]) + np.array([x, y])


def top_view_figure(t: np.ndarray, hip: np.ndarray, hip_yaw: np.ndarray, prints: Sequence[Footprint], foot: Foot,
                    *, title: str = "", heading_every_s: float = 0.5) -> Figure:  # fmt: skip
    """Footprints (blue left, red right, numbered in order) and the hip centre's path with its heading every
    ``heading_every_s`` s; ``hip`` is (n, ≥2), ``hip_yaw`` (n,), lengths in m."""
    fig = new_figure((7.5, 6.5))
    ax = fig.add_subplot()
    for k, (side, x, y, yaw) in enumerate(prints):
        colour = LEFT if side == "L" else RIGHT
        outline = sole_outline(foot, x, y, yaw, side)
        ax.add_patch(Polygon(outline, closed=True, facecolor=colour, alpha=0.12, edgecolor=colour, lw=0.8))
        ax.annotate(str(k), outline.mean(axis=0), fontsize=6, ha="center", va="center", color=colour)
    ax.plot(hip[:, 0], hip[:, 1], color=CENTRE, lw=1.2, label="hip centre")
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 1.0
    idx = np.arange(0, len(t), max(1, int(round(heading_every_s / dt))))
    ax.quiver(hip[idx, 0], hip[idx, 1], np.cos(hip_yaw[idx]), np.sin(hip_yaw[idx]), color="0.35", width=0.003,
              scale=25, label=f"hip heading every {heading_every_s:g} s")  # fmt: skip
    ax.plot(*hip[0, :2], "o", color="tab:green", ms=6, label="start")
    ax.plot(*hip[-1, :2], "s", color="tab:purple", ms=6, label="end")
    ax.plot([], [], color=LEFT, lw=4, alpha=0.4, label="left footprints")
    ax.plot([], [], color=RIGHT, lw=4, alpha=0.4, label="right footprints")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(True, lw=0.3, alpha=0.6)
    ax.legend(loc="best", fontsize=7)
    ax.set_title(title or "the walk from above", fontsize=9)
    return fig
