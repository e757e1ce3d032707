"""The preview-control walk: a :class:`GaitPlan` whose hip comes from ZMP preview control.

The feet are the spline planner's; the hip centre is the cart-table CoM of
the preview controller (:mod:`gaitforge.plan.preview`) for the ZMP reference
of the footsteps (:mod:`gaitforge.plan.zmp_reference`), less the standing
robot's CoM offset from the hip centre.

From the cart-table CoM to the multibody ZMP
---------------------------------------------
The judged ZMP is the multibody one (legs, arms, feet), not the cart's. As in
Kajita et al. 2003 (its second stage of preview control), the error of the multibody ZMP from
the reference is fed back through the same preview controller: with the hip
h = CoM − (the standing robot's CoM offset from the hip centre), repeat
``iterations`` times: p_mb = ZMP of the plan (exact accelerations,
the ``plan_zmp`` the plan is given), Δx = the preview controller's CoM for
the reference p^ref − p_mb from rest, h ← h + Δx.

The planner does not compute that ZMP itself: it sits below the link models
(kinematics, masses) that do, so it is handed a :data:`PlanZmp`;
:mod:`gaitforge.stability.preview_walk` hands it the judged multibody ZMP.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import Any

import numpy as np
from scipy.interpolate import PPoly

from gaitforge.errors import GaitParamsError
from gaitforge.plan.footsteps import Footstep
from gaitforge.plan.hip import HipPhases
from gaitforge.plan.params import GaitParams
from gaitforge.plan.preview import HORIZON, Q_ERROR, R_JERK, preview_gains, preview_track
from gaitforge.plan.walk import GaitPlan
from gaitforge.plan.zmp_reference import SETTLE, lead_bump, rest_consistent, zmp_reference
from gaitforge.robot.schema import Robot

#: The ZMP a preview plan is corrected by: ``plan_zmp(plan, t)`` → (ZMP (n, 2), CoM (n, 3)) of
#: ``plan`` at times ``t`` (n,), with exact accelerations.
PlanZmp = Callable[[GaitPlan, np.ndarray], tuple[np.ndarray, np.ndarray]]


class PreviewHipTrack:
    """The hip centre of a preview-control plan: a C² piecewise cubic (x, y), constant z.

    Same interface as :class:`gaitforge.plan.hip.HipTrack`: ``evaluate(t, nu)`` → (n, 3) and
    ``phases`` (``end``: when the hip is at rest). Before 0 and after ``end`` it rests.
    """

    def __init__(self, xy: PPoly, hip_height: float, phases: HipPhases) -> None:
        self.xy = xy
        self.hip_height = float(hip_height)
        self.phases = phases
        self._ends = (float(xy.x[0]), float(xy.x[-1]))

    def evaluate(self, t: np.ndarray, nu: int = 0) -> np.ndarray:
        """Hip centre (n, 3), or its ``nu``-th time derivative, at times ``t``."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        lo, hi = self._ends
        out = np.zeros((t.size, 3))
        inside = (t >= lo) & (t <= hi)
        if nu == 0:
            out[:, :2] = self.xy(np.clip(t, lo, hi))
            out[:, 2] = self.hip_height
        elif inside.any():
            out[inside, :2] = self.xy(t[inside], nu)
        return out


class PreviewGaitPlan(GaitPlan):
    """A :class:`GaitPlan` whose hip track comes from ZMP preview control (the module docstring).

    The feet, footsteps, ``sample()``, ``evaluate(t, nu)`` and ``times()`` are the spline planner's;
    only the hip differs. ``plan_zmp`` is the ZMP the hip is corrected by (:data:`PlanZmp`; the
    judged multibody one from :func:`gaitforge.stability.preview_walk.preview_gait_plan`). Extra
    attributes: ``reference`` (the :class:`~gaitforge.plan.zmp_reference.ZmpReference`), ``gains``,
    ``com_offset`` (standing CoM − hip centre, m), ``iterations_run`` and ``zmp_error`` (largest
    |``plan_zmp`` − reference| over the walk after each iteration, m).
    """

    pattern = "preview"

    def __init__(
        self,
        robot: Robot,
        params: GaitParams,
        footsteps: tuple[Footstep, ...] | None = None,
        *,
        plan_zmp: PlanZmp,
        horizon: float = HORIZON,
        q_error: float = Q_ERROR,
        r_jerk: float = R_JERK,
        iterations: int = 4,
        tolerance: float = 2e-4,
        ss_shift: float = 0.3,
        settle: float = SETTLE,
        edge_contact: bool = True,
        handover: str = "deepest",
    ) -> None:
        super().__init__(robot, params, footsteps)
        if iterations < 0:
            raise GaitParamsError(f"preview control: iterations must be >= 0, got {iterations}")
        self.spline_hip_track = self.hip_track
        zmp0, com0 = plan_zmp(self, np.array([0.0]))  # the spline plan stands at t = 0 as this one
        start, com0 = zmp0[0], com0[0]
        self.com_offset = com0 - self.spline_hip_track.evaluate(np.array([0.0]))[0]
        self.reference = zmp_reference(self, start, ss_shift=ss_shift, edge_contact=edge_contact,
                                       settle=settle, handover=handover)
        self.handover = handover
        self.gains = preview_gains(float(com0[2]), params.dt, horizon, q_error, r_jerk)
        dt = params.dt
        n = int(math.ceil(self.reference.times[-1] / dt + settle / (2 * dt) - 1e-9))
        grid = dt * np.arange(n + 1)
        lead = self.footsteps[0].heel_off  # the standing phase: both soles flat, a wide region
        amplitude = rest_consistent(grid, self.reference(grid), start, self.gains.omega, lead)
        self.reference = dataclasses.replace(self.reference, lead=lead,
                                             lead_amplitude=(float(amplitude[0]), float(amplitude[1])))
        self._track_reference(plan_zmp, grid, start, com0, lead, iterations, tolerance)

    def _track_reference(self, plan_zmp: PlanZmp, grid: np.ndarray, start: np.ndarray, com0: np.ndarray,
                         lead: float, iterations: int, tolerance: float) -> None:
        """The hip from the preview controller's CoM, then ``iterations`` corrections by ``plan_zmp``'s error."""
        params = self.params
        omega = self.gains.omega
        goal = self.reference(grid)
        first = self.footsteps[0].heel_off
        last = self.footsteps[-1].heel_off + params.key_times[3] * params.period
        phases = HipPhases(join=first, leave=last, end=float(grid[-1]))
        initial = np.vstack([com0[:2], np.zeros((2, 2))])
        target = goal.copy()
        zmp = goal  # (replaced by the plan's judged ZMP after the first pass)
        self.zmp_error: list[float] = []
        self.iterations_run = 0
        for it in range(iterations + 1):
            if it:
                # Kajita 2003's second stage: feed the judged ZMP's error back into the cart's reference
                target = target + (goal - zmp)
                target += lead_bump(grid, lead)[:, None] * rest_consistent(grid, target, start, omega, lead)
            run = preview_track(self.gains, target, initial)
            hip = run.ppoly()
            hip.c[-1] -= self.com_offset[:2]
            self.hip_track = PreviewHipTrack(hip, params.hip_height, phases)
            self._trajectory = None
            zmp = plan_zmp(self, grid)[0]
            self.zmp_error.append(float(np.abs(goal - zmp).max()))
            self.iterations_run = it
            if self.zmp_error[-1] <= tolerance:
                break
        self.cart_zmp = run.zmp  # the cart-table ZMP of the last run, at the grid's samples

    def zmp_reference(self, t: np.ndarray) -> np.ndarray:
        """The ZMP reference (n, 2) at times ``t``."""
        return self.reference(t)

    def summary(self) -> dict[str, Any]:
        """The pattern generator's figures for ``summary.json``."""
        g = self.gains
        return {
            "pattern": "preview",
            "handover": self.handover,
            "z_c_m": g.z_c,
            "dt_s": g.dt,
            "horizon_s": g.horizon,
            "n_preview": g.n_preview,
            "q_error": g.q_error,
            "r_jerk": g.r_jerk,
            "com_offset_m": [float(v) for v in self.com_offset],
            "iterations": self.iterations_run,
            "zmp_tracking_error_m": self.zmp_error,
            "reference_min_depth_m": float(np.nanmin(self.reference.depths)),
        }
