"""A whole walk judged: ZMP, support regions, margins and the thesis' J, for ``gaitforge zmp`` and the reports."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from gaitforge.plan.support_region import SupportRegions, plan_regions, support_regions
from gaitforge.plan.walk import GaitPlan
from gaitforge.robot.schema import Robot
from gaitforge.stability.cycle import CYCLE_MIN_STEPS, cycle_score, cycle_times
from gaitforge.stability.margin import signed_margin
from gaitforge.stability.objective import StabilityScore, outside_intervals, score_stability
from gaitforge.stability.zmp import plan_zmp, trajectory_zmp


@dataclass(frozen=True)
class WalkJudgement:
    """Everything ``gaitforge zmp`` reports about one walk.

    ``walk`` scores every sample of the walk (start and stop included, no
    wrap-around); ``cycle`` the periodic cycle (:func:`cycle_times`, the
    thesis' J) when the walk has one (a plan of at least 5 steps), else None.
    ``foot_yaw``: the left and right soles' headings where the regions turn them
    (:func:`gaitforge.stability.posed_walk.judge_posed_walk`); None: they face +x.
    """

    robot: Robot
    traj: Any
    zmp: Any  # ZmpResult
    regions: SupportRegions
    margin: np.ndarray
    walk: StabilityScore
    cycle: StabilityScore | None
    cycle_window: tuple[float, float] | None
    foot_yaw: tuple[np.ndarray, np.ndarray] | None = None  # the soles' headings (n,) each, where they turn

    @property
    def outside(self) -> list[tuple[float, float]]:
        """Time intervals (first, last sample) where the ZMP leaves the support region."""
        return outside_intervals(self.traj.t, self.margin)

    @property
    def objective(self) -> StabilityScore:
        """The figures J is reported from: the cycle's if there is one, else the walk's."""
        return self.cycle if self.cycle is not None else self.walk

    def summary(self) -> dict[str, Any]:
        """The figures for ``summary.json``."""
        obj = self.objective
        walk = self.walk
        zres = self.zmp
        out: dict[str, Any] = {
            "model": "seven-link" if self.robot.model == "seven-link" else "multibody",
            "soles": "facing +x" if self.foot_yaw is None else "turned by the feet's headings",
            "accel": zres.accel,
            "rotational": zres.rotational,
            "samples": int(len(self.traj)),
            "min_margin": float(walk.min_margin),
            "mean_margin": float(walk.mean_margin),
            "J": float(obj.J),
            "J_s": float(obj.J_s),
            "J_d": float(obj.J_d),
            "score": float(obj.score),
            "J_window": "cycle" if self.cycle is not None else "walk",
            "J_units": "m^2, summed over the window's samples (alpha=0.67, beta=0.33)",
            "no_flight": bool(zres.no_flight),
            "min_fz_N": float(np.min(zres.fz)),
            "outside_intervals": [list(i) for i in self.outside],
            "violations": {
                "outside_samples": int(walk.outside_samples),
                "outside_m": float(walk.outside_m),
                "handover_m": float(walk.handover_m),
                "flight_samples": int(walk.flight_samples),
                "penalty": float(walk.penalty),
            },
            "walk": walk.as_dict(),
        }
        if self.cycle is not None and self.cycle_window is not None:
            out["cycle"] = {"t_start": self.cycle_window[0], "t_end": self.cycle_window[1], **self.cycle.as_dict()}
        return out


def judge_plan(
    plan: GaitPlan, *, accel: str = "spline", rotational: bool = False, edge_contact: bool = True, **weights: float
) -> WalkJudgement:
    """ZMP, support, margins and objectives of a planned walk (every sample at dt, and its periodic cycle)."""
    traj = plan.sample()
    zres = plan_zmp(plan, traj.t, accel=accel, rotational=rotational)
    regions = plan_regions(plan, traj.t, edge_contact=edge_contact)
    margin = signed_margin(regions, zres.zmp)
    walk = score_stability(zres.zmp, zres.fz, regions, margin=margin, **weights)
    cycle = window = None
    if plan.params.steps >= CYCLE_MIN_STEPS:
        cycle = cycle_score(plan.robot, plan.params, accel=accel, rotational=rotational, edge_contact=edge_contact,
                            **weights)
        times = cycle_times(plan.params)
        window = (float(times[0]), float(times[-1] + plan.params.dt))
    return WalkJudgement(plan.robot, traj, zres, regions, margin, walk, cycle, window)


def judge_trajectory(
    robot: Robot, traj, *, rotational: bool = False, edge_contact: bool = True, **weights: float
) -> WalkJudgement:
    """The same for a sampled trajectory (a ``cartesian.csv``): three-point accelerations, J over all samples."""
    zres = trajectory_zmp(robot, traj, rotational=rotational)
    regions = support_regions(
        robot.foot, traj.lankle, traj.rankle, traj.lfoot_pitch, traj.rfoot_pitch, traj.lcontact, traj.rcontact,
        edge_contact=edge_contact,
    )
    margin = signed_margin(regions, zres.zmp)
    walk = score_stability(zres.zmp, zres.fz, regions, margin=margin, **weights)
    return WalkJudgement(robot, traj, zres, regions, margin, walk, None, None)
