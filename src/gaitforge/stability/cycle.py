"""One gait cycle: the periodic window the thesis' J is summed over, and its score through the planner.

The cycle (:func:`cycle_times`) is one period T of the periodic gait: from
the heel-off of step 2 (a right swing; the left foot has just struck with
its heel) to that of step 4, ``[(start_time + 1)·T, (start_time + 2)·T)``
sampled every dt. There every foot motion and the hip are periodic (the
first and last steps, which travel Ds instead of 2·Ds, lie outside), so the
window needs a walk of at least 5 steps; it is treated as periodic (the
sample before the first is the last).
"""

from __future__ import annotations

import numpy as np

from gaitforge.errors import GaitParamsError
from gaitforge.plan.params import GaitParams
from gaitforge.plan.support_region import SupportRegions, plan_regions
from gaitforge.plan.walk import GaitPlan
from gaitforge.robot.schema import Robot
from gaitforge.stability.accelerations import check_accel_mode
from gaitforge.stability.objective import StabilityScore, score_stability
from gaitforge.stability.zmp import plan_zmp

#: Steps a walk needs for :func:`cycle_times`' periodic window.
CYCLE_MIN_STEPS = 5


def cycle_times(params: GaitParams) -> np.ndarray:
    """Sample times of the periodic gait cycle: ``(start_time + 1)·T + k·dt`` for k·dt < T."""
    period, dt = params.period, params.dt
    start = (params.start_time + 1.0) * period
    count = int(np.floor(period / dt + 1e-9))
    if count < 3:
        raise GaitParamsError(f"dt {dt} leaves fewer than 3 samples in the period {period}")
    return start + dt * np.arange(count)


def cycle_params(params: GaitParams) -> GaitParams:
    """``params`` with at least :data:`CYCLE_MIN_STEPS` steps, so the periodic cycle exists."""
    if params.steps >= CYCLE_MIN_STEPS:
        return params
    return params.replace(steps=CYCLE_MIN_STEPS)



def plan_cycle_regions(plan: GaitPlan, t: np.ndarray, *, edge_contact: bool = True) -> SupportRegions:
    """Support regions of a plan at the cycle's times, wrapping around (periodic)."""
    return plan_regions(plan, t, periodic=True, edge_contact=edge_contact)


def cycle_score(
    robot: Robot,
    params: GaitParams,
    *,
    accel: str = "spline",
    rotational: bool = False,
    edge_contact: bool = True,
    **weights: float,
) -> StabilityScore:
    """The stability figures of one periodic cycle, through the full planner (one parameter set).

    This is the reference the batch evaluator is tested against.
    """
    params = cycle_params(params)
    plan = GaitPlan(robot, params)  # only the cycle must be in reach (as in the batch), not start and stop
    t = cycle_times(params)
    check_accel_mode(accel)
    if accel == "three-point":
        # the thesis' differences need the neighbours of the first and last sample
        ext = np.concatenate([[t[0] - params.dt], t, [t[-1] + params.dt]])
        res = plan_zmp(plan, ext, accel="three-point", rotational=rotational)
        xy, fz = res.zmp[1:-1], res.fz[1:-1]
    else:
        res = plan_zmp(plan, t, accel=accel, rotational=rotational)
        xy, fz = res.zmp, res.fz
    return score_stability(xy, fz, plan_cycle_regions(plan, t, edge_contact=edge_contact), **weights)
