"""The engine's pattern as the planner's Cartesian trajectory: what the judge (ZMP, support polygon) reads.

Its own module so that a pattern generator can judge itself (the preview pattern's standing CoM) without
importing the offline runner, which imports the engine.
"""

from __future__ import annotations

import numpy as np

from gaitforge.engine.frame import PatternFrame
from gaitforge.plan.knee import knee_positions
from gaitforge.plan.trajectory import CartesianTrajectory
from gaitforge.robot.schema import Robot

__all__ = ["to_cartesian"]


def to_cartesian(robot: Robot, frame: PatternFrame) -> CartesianTrajectory:
    """The pattern as the planner's Cartesian trajectory (thesis frame: origin midway between the heels).

    The hip points are the hip centre ± W_hip/2 across the hip's heading; knees by the two-link geometry.
    """
    g = robot.leg_geometry()
    shift = np.array([g.foot.heel, 0.0, 0.0])
    hip = frame.hip + shift
    across = np.column_stack([-np.sin(frame.hip_yaw), np.cos(frame.hip_yaw), np.zeros(len(frame))]) * g.hip_width / 2
    lhip, rhip = hip + across, hip - across
    lankle, rankle = frame.lankle + shift, frame.rankle + shift
    return CartesianTrajectory(
        t=frame.t,
        hip=hip,
        lhip=lhip,
        rhip=rhip,
        lknee=knee_positions(lhip, lankle, g.thigh, g.shank, times=frame.t, side="left"),
        rknee=knee_positions(rhip, rankle, g.thigh, g.shank, times=frame.t, side="right"),
        lankle=lankle,
        rankle=rankle,
        lfoot_pitch=frame.lpitch,
        rfoot_pitch=frame.rpitch,
        lcontact=frame.lcontact,
        rcontact=frame.rcontact,
    )
