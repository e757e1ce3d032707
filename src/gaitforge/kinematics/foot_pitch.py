"""Default foot pitches that keep a robot's default walk within its joint ranges.

The planner's default gait pitches the foot by the thesis' π/20 at toe-off
and heel strike. A robot read from an MJCF file states no gait of its own,
and on some the default walk then takes a leg joint beyond its range
(Booster's K1: the ankle pitch reaches −0.90 rad at heel strike, its limit
is −0.87). Such descriptions ask for a fit (``robot.fit_foot_pitch``, set by
:mod:`gaitforge.robot.mjcf`); :func:`fit_foot_pitch` does it:

    q_k = π/20 − k·Δ,  k = 0, 1, …,  Δ = :data:`PITCH_STEP` = 0.02 rad, while q_k > 0,

and the first q_k for which the default walk's joint angles (closed-form or
Newton IK, :func:`gaitforge.kinematics.joint_trajectory`) keep within every
range becomes both foot pitches (K1: 0.13708 rad). When π/20 fits, or none
does, the pitches stay (and ``plan`` names the joint at fault).

Fitting plans a walk, so it lives here, above the planner, and not in the
robot loader: a description only states that it wants the fit.
"""

from __future__ import annotations

import dataclasses
import math
from functools import lru_cache

from gaitforge.errors import GaitforgeError
from gaitforge.kinematics.joints import joint_trajectory
from gaitforge.plan import default_params, plan_walk
from gaitforge.robot.schema import Robot

#: Step (rad) by which the default foot pitches shrink until the default walk fits the joint ranges.
PITCH_STEP = 0.02
#: The thesis' foot pitch at toe-off and heel strike (rad), where the fit starts.
START_PITCH = math.pi / 20


def fitted_foot_pitch(robot: Robot) -> dict[str, float]:
    """The foot pitches that keep the default walk of ``robot`` within its joint ranges (see the module
    docstring): ``{"heel_strike_pitch": q, "toe_off_pitch": q}``, or {} when π/20 fits or nothing does."""
    for k in range(int(START_PITCH / PITCH_STEP) + 1):
        pitch = round(START_PITCH - k * PITCH_STEP, 6) if k else START_PITCH
        if pitch <= 0:
            break
        try:
            joint_trajectory(plan_walk(robot, default_params(robot, heel_strike_pitch=pitch, toe_off_pitch=pitch)))
        except GaitforgeError:
            continue
        return {} if k == 0 else {"heel_strike_pitch": pitch, "toe_off_pitch": pitch}
    return {}


@lru_cache(maxsize=32)
def fit_foot_pitch(robot: Robot) -> Robot:
    """``robot`` ready to walk by default: where its description asks for the fit
    (``robot.fit_foot_pitch``), a copy whose ``gait_defaults`` hold the fitted pitches (the fit
    done: ``fit_foot_pitch`` false); otherwise ``robot`` itself. The same robot gives the same object."""
    if not robot.fit_foot_pitch:
        return robot
    fitted = fitted_foot_pitch(robot)
    sources = dict(robot.sources)
    sources.pop("fit_foot_pitch", None)
    if fitted:
        sources["gait_defaults.foot_pitch"] = (
            f"reduced from pi/20 to {fitted['heel_strike_pitch']:.2f} rad so the default walk keeps "
            f"within the joint ranges (gaitforge.kinematics.foot_pitch)"
        )
    return dataclasses.replace(
        robot, gait_defaults={**robot.gait_defaults, **fitted}, sources=sources, fit_foot_pitch=False
    )
