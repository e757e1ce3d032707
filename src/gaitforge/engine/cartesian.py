"""The engine's pattern as the planner's Cartesian trajectory: what the judge (ZMP, support polygon) reads.

Its own module so that a pattern generator can judge itself (the preview pattern's standing CoM) without
importing the offline runner, which imports the engine.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from gaitforge.engine.frame import PatternFrame
from gaitforge.plan.knee import knee_positions
from gaitforge.plan.trajectory import CartesianTrajectory
from gaitforge.robot.schema import Robot

__all__ = ["thesis_frame", "to_cartesian"]


def thesis_frame(robot: Robot, frame: PatternFrame) -> PatternFrame:
    """``frame`` moved into the thesis' frame (origin midway between the heels): +heel along x."""
    shift = np.array([robot.leg_geometry().foot.heel, 0.0, 0.0])
    return dataclasses.replace(frame, hip=frame.hip + shift, lankle=frame.lankle + shift, rankle=frame.rankle + shift)


def to_cartesian(robot: Robot, frame: PatternFrame) -> CartesianTrajectory:
    """The pattern as the planner's Cartesian trajectory (thesis frame: origin midway between the heels).

    The hip points are the hip centre ± W_hip/2 across the hip's heading; knees by the two-link geometry.
    """
    g = robot.leg_geometry()
    moved = thesis_frame(robot, frame)
    hip = moved.hip
    across = np.column_stack([-np.sin(frame.hip_yaw), np.cos(frame.hip_yaw), np.zeros(len(frame))]) * g.hip_width / 2
    lhip, rhip = hip + across, hip - across
    lankle, rankle = moved.lankle, moved.rankle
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
