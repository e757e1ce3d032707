"""The measured centre of pressure of a MuJoCo walk beside its planned ZMP: ``cop.png`` and their RMS distance.

Both are taken relative to the torso, since the simulated robot drifts from the
plan's world position. The planned ZMP is :func:`gaitforge.stability.plan_zmp`
at the program's time τ of each tick (the loop wrapped: τ ← s + (τ − s) mod
(e − s) past the loop's start s, e its end), minus the planned root's floor
projection; the error is

    e = sqrt( mean_k | (cop_k − torso_k) − (zmp(τ_k) − root(τ_k)) |² )

over the ticks where both are finite (the program plays and a sole carries weight).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gaitforge.errors import GaitforgeError
from gaitforge.kinematics.ik import root_from_hip
from gaitforge.stability import plan_zmp

__all__ = ["cop_figure", "planned_zmp"]


def planned_zmp(robot, walk, result) -> np.ndarray | None:
    """Planned ZMP relative to the planned root, at the simulation's program times, or None."""
    if walk is None:
        return None
    tau = result.program_time
    ok = np.isfinite(tau)
    if not ok.any():
        return None
    program = walk.program
    times = tau[ok] - result.control_dt  # targets applied during the tick that ends at tau
    if program.loop is not None:
        start, end = program.loop
        times = np.where(times >= start, start + np.mod(times - start, end - start), times)
    try:
        zmp = np.asarray(plan_zmp(walk.plan, times).zmp)[:, :2]
    except GaitforgeError:  # a pose the judge's model cannot reach: no planned ZMP to compare with
        return None
    root = root_from_hip(robot, walk.plan.sample(times).hip)[:, :2]
    rel = np.full((tau.size, 2), np.nan)
    rel[ok] = zmp - root
    return rel


def cop_figure(robot, result, walk, path: Path, *, planned=None, heading_frame: bool = False) -> float | None:
    """The measured CoP against the planned ZMP, both from the torso (``heading_frame``: in the torso's
    heading frame, as the walk engine's plans turn); returns their RMS distance, or None."""
    import matplotlib  # noqa: PLC0415

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    if planned is None:
        planned = planned_zmp(robot, walk, result)
    cop_rel = result.cop - result.torso[:, :2]
    if heading_frame:
        c, s = np.cos(result.torso_yaw), np.sin(result.torso_yaw)
        cop_rel = np.column_stack([c * cop_rel[:, 0] + s * cop_rel[:, 1], -s * cop_rel[:, 0] + c * cop_rel[:, 1]])
    fig, axes = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True)
    error = None
    for i, (ax, label) in enumerate(zip(axes, ("x (forward)", "y (left)"))):
        ax.plot(result.t, cop_rel[:, i], lw=1, label="measured CoP")
        if planned is not None:
            ax.plot(result.t, planned[:, i], lw=1, label="planned ZMP")
        ax.set_ylabel(f"{label} from torso, m")
        for fall in result.fall_log:
            ax.axvline(fall.t, color="red", lw=0.8, alpha=0.6)
        ax.grid(alpha=0.3)
    if planned is not None:
        both = np.isfinite(planned).all(axis=1) & np.isfinite(cop_rel).all(axis=1)
        if both.any():
            error = float(np.sqrt(np.mean(np.sum((planned[both] - cop_rel[both]) ** 2, axis=1))))
    else:
        _support_band(axes, result)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time, s (red: falls)")
    title = f"{robot.name}: centre of pressure, {result.steps} steps, {result.falls} falls in {result.time_s:g} s"
    if error is not None:
        title += f", CoP-ZMP RMS {error * 1000:.1f} mm"
    axes[0].set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return error


def _support_band(axes, result) -> None:
    """Shade when each foot carries weight (no planned ZMP to compare with)."""
    for k, color in ((0, "tab:green"), (1, "tab:orange")):
        on = result.foot_force[:, k] > 0.05 * np.nanmax(result.foot_force.sum(axis=1), initial=1.0)
        axes[1].fill_between(result.t, -0.02 if k else 0.0, 0.0 if k else 0.02, where=on, color=color, alpha=0.25,
                             step="mid", label="left sole down" if k == 0 else "right sole down")
    axes[1].legend(loc="upper right", fontsize=8)


