"""The ZMP picture (after the thesis' Figs 3-16 and 4-4): ZMP and CoM over the footprints, margin beneath.

Top: the ground plane (x forward, y left, in m, equal scales) with every
placed foot's sole rectangle (left feet blue, right feet red), the ground
projection of the centre of mass (dashed) and the ZMP (solid), and the
samples where the ZMP is outside the support region marked. Bottom: the
stability margin (mm) over time, double-support phases shaded grey and the
intervals with the ZMP outside shaded red. Matplotlib's object API on an
Agg canvas: no pyplot, no global state.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Patch, Rectangle

from gaitforge.robot.schema import Foot

LEFT, RIGHT = "tab:blue", "tab:red"
ZMP_COLOUR, COM_COLOUR = "tab:green", "black"
DPI = 100


def footprints(
    foot: Foot, ankle: np.ndarray, contact: np.ndarray, side: str, yaw: np.ndarray | None = None
) -> list[tuple[float, ...]]:
    """Sole rectangles (x0, y0, width, height) of each place a foot stands flat (one per run of F samples);
    with the foot's headings ``yaw``, (x0, y0, width, height, heading in degrees, ankle x, ankle y): the
    rectangle of the sole facing +x, to be turned about the ankle."""
    flat = np.asarray(contact) == "F"
    rects: list[tuple[float, ...]] = []
    edges = np.diff(np.concatenate([[0], flat.astype(int), [0]]))
    outward = 1.0 if side == "left" else -1.0
    for start, stop in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)):
        x, y = np.mean(ankle[start:stop, 0]), np.mean(ankle[start:stop, 1])
        y_mid = y + outward * foot.lateral_offset
        rect: tuple[float, ...] = (float(x - foot.heel), float(y_mid - foot.width / 2), float(foot.length),
                                   float(foot.width))  # fmt: skip
        if yaw is not None:
            rect += (float(np.degrees(np.mean(yaw[start:stop]))), float(x), float(y))
        if not rects or max(abs(a - b) for a, b in zip(rect, rects[-1])) > 1e-6:
            rects.append(rect)
    return rects


def zmp_figure(judgement, title: str = "") -> Figure:
    """The two-panel figure for a :class:`~gaitforge.stability.judge.WalkJudgement`."""
    traj, zres, margin = judgement.traj, judgement.zmp, judgement.margin
    foot = judgement.robot.foot
    t = np.asarray(traj.t)
    fig = Figure(figsize=(12.0, 7.5), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    top, bottom = fig.subplots(2, 1, height_ratios=[1.25, 1.0])

    yaws = judgement.foot_yaw or (None, None)
    for side, ankle, contact, colour, yaw in (
        ("left", traj.lankle, traj.lcontact, LEFT, yaws[0]),
        ("right", traj.rankle, traj.rcontact, RIGHT, yaws[1]),
    ):
        for x0, y0, w, h, *turn in footprints(foot, ankle, contact, side, yaw):
            angle, pivot = (turn[0], (turn[1], turn[2])) if turn else (0.0, "xy")
            top.add_patch(Rectangle((x0, y0), w, h, angle=angle, rotation_point=pivot, facecolor=colour, alpha=0.12,
                                    edgecolor=colour, linewidth=1.0))  # fmt: skip
    top.plot(zres.com[:, 0], zres.com[:, 1], color=COM_COLOUR, linestyle="--", linewidth=1.2,
             label="centre of mass (ground projection)")
    top.plot(zres.zmp[:, 0], zres.zmp[:, 1], color=ZMP_COLOUR, linewidth=1.6, label="ZMP")
    out = ~(margin >= 0)
    if out.any():
        top.plot(zres.zmp[out, 0], zres.zmp[out, 1], linestyle="none", marker=".", markersize=4, color="tab:red",
                 label=f"ZMP outside the support region ({int(out.sum())} samples)")
    handles, labels = top.get_legend_handles_labels()
    handles += [Patch(facecolor=LEFT, alpha=0.25, edgecolor=LEFT), Patch(facecolor=RIGHT, alpha=0.25, edgecolor=RIGHT)]
    labels += ["left footprints", "right footprints"]
    top.legend(handles, labels, loc="upper left", fontsize=8, ncols=3, framealpha=0.9)
    top.set_aspect("equal", adjustable="datalim")
    top.set_xlabel("x (m, forward)")
    top.set_ylabel("y (m, left)")
    top.grid(True, linewidth=0.3)
    top.set_title(title or f"{judgement.robot.name}: ZMP and centre of mass over the footprints")

    support = np.asarray(judgement.regions.support)
    _shade(bottom, t, support == "D", "0.85", "double support")
    _shade(bottom, t, out, "tab:red", "ZMP outside", alpha=0.18)
    mm = np.where(np.isfinite(margin), margin, np.nan) * 1e3
    bottom.plot(t, mm, color=ZMP_COLOUR, linewidth=1.3, label="stability margin")
    bottom.axhline(0.0, color="black", linewidth=0.8)
    window = judgement.cycle_window
    if window is not None:
        for edge in window:
            bottom.axvline(edge, color="tab:purple", linestyle=":", linewidth=1.0)
        bottom.text((window[0] + window[1]) / 2, 0.97, "periodic cycle (J)", transform=bottom.get_xaxis_transform(),
                    ha="center", va="top", fontsize=8, color="tab:purple",
                    bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8, "pad": 1.0})
    score = judgement.objective
    bottom.set_title(
        f"min margin {judgement.walk.min_margin * 1e3:.1f} mm, mean {judgement.walk.mean_margin * 1e3:.1f} mm; "
        f"J = {score.J:.4f} m² ({'cycle' if judgement.cycle is not None else 'walk'}), "
        f"no flight: {'yes' if judgement.zmp.no_flight else 'NO'}",
        fontsize=10,
    )
    bottom.set_xlabel("t (s)")
    bottom.set_ylabel("margin (mm, + inside)")
    bottom.set_xlim(t[0], t[-1])
    bottom.grid(True, linewidth=0.3)
    bottom.legend(loc="lower right", fontsize=8, ncols=3, framealpha=0.9)
    return fig


def _shade(ax, t: np.ndarray, mask: np.ndarray, colour: str, label: str, alpha: float = 1.0) -> None:
    edges = np.diff(np.concatenate([[0], np.asarray(mask, dtype=int), [0]]))
    first = True
    half = (t[1] - t[0]) / 2 if t.size > 1 else 0.0
    for a, b in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1):
        ax.axvspan(t[a] - half, t[b] + half, color=colour, alpha=alpha, linewidth=0, label=label if first else None)
        first = False


def write_zmp_png(judgement, path: str | Path, title: str = "") -> Path:
    """Draw :func:`zmp_figure` and write it as PNG."""
    path = Path(path)
    zmp_figure(judgement, title).savefig(path, dpi=DPI, format="png")
    return path
