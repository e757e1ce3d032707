"""What every export starts from: the planned walk and its joint trajectory at a chosen rate.

Only the public API is used (:func:`gaitforge.plan_walk`,
:func:`gaitforge.kinematics.joint_trajectory`), so an export follows whatever
the planner and the IK do.

The rate is the sampling rate of the export (Hz); the walk is planned with
``dt = 1 / rate`` (the planner's tracks are analytic in time, so ``dt`` only
chooses where they are sampled; joint velocities stay exact).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from gaitforge.errors import GaitforgeError

if TYPE_CHECKING:
    from gaitforge.kinematics import JointTrajectory
    from gaitforge.plan import GaitParams, GaitPlan
    from gaitforge.robot.schema import Robot

#: Highest export rate accepted (Hz); a real servo loop runs at 50–1000 Hz.
MAX_RATE_HZ = 2000.0


class ExportError(GaitforgeError):
    """An export that cannot be made: a bad option, or a gait the target cannot follow."""


@dataclass(frozen=True)
class Exported:
    """The walk to export: its robot, parameters (``dt`` set to the rate), plan and joint trajectory."""

    robot: Robot
    params: GaitParams
    plan: GaitPlan
    joints: JointTrajectory


def check_rate(rate: float | None, params: GaitParams) -> float:
    """The export rate (Hz): ``rate``, or the gait's own ``1 / dt`` when None; one-line errors otherwise."""
    if rate is None:
        return 1.0 / params.dt
    if not (isinstance(rate, (int, float)) and math.isfinite(rate) and 0 < rate <= MAX_RATE_HZ):
        raise ExportError(f"rate must be a number of Hz in (0, {MAX_RATE_HZ:g}], got {rate}")
    if 1.0 / rate >= params.period:
        raise ExportError(f"rate {rate:g} Hz samples less than once per gait period ({params.period:g} s)")
    return float(rate)


def export_walk(robot: Robot, params: GaitParams, rate: float | None = None, hip_yaw_pitch: str = "auto") -> Exported:
    """Plan the walk with ``dt = 1 / rate`` and solve its joints (raises on a joint limit, see ``joint_trajectory``)."""
    # the planner's SciPy splines and the IK when exporting, not when a format's options are read
    from gaitforge.kinematics import JointLimitError, joint_trajectory  # noqa: PLC0415
    from gaitforge.plan import plan_walk  # noqa: PLC0415

    rate = check_rate(rate, params)
    params = params.replace(dt=1.0 / rate)
    plan = plan_walk(robot, params)
    try:
        joints = joint_trajectory(plan, robot, hip_yaw_pitch=hip_yaw_pitch)
    except JointLimitError as exc:  # the IK's hint names plan's --clamp-joints, which an export must not do
        first, more = exc.violations[0].message(), len(exc.violations) - 1
        raise ExportError(f"robot {robot.name!r} cannot follow this gait: {first}"
                          + (f" (and {more} more)" if more else "")) from None
    return Exported(robot, params, plan, joints)
