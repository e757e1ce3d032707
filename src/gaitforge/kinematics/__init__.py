"""Kinematics of robot descriptions: forward kinematics, the Nao-leg inverse kinematics, joint trajectories."""

from gaitforge.kinematics.fk import LinkPoses, axis_rotation, centres_of_mass, forward_kinematics, joint_order
from gaitforge.kinematics.ik import (
    angles_by_name,
    ankle_poses,
    fk_residual,
    hip_yaw_pitch_mismatch,
    leg_ik,
    legs_ik,
    root_from_hip,
    trajectory_ik,
)
from gaitforge.kinematics.joints import (
    JointLimitError,
    JointLimitViolation,
    JointTrajectory,
    check_joint_limits,
    clamp_to_limits,
    joint_summary,
    joint_trajectory,
    read_joint_csv,
)
from gaitforge.kinematics.leg_model import LegModel, leg_model
from gaitforge.kinematics.rotations import foot_rotation

__all__ = [
    "JointLimitError",
    "JointLimitViolation",
    "JointTrajectory",
    "LegModel",
    "LinkPoses",
    "angles_by_name",
    "ankle_poses",
    "axis_rotation",
    "centres_of_mass",
    "check_joint_limits",
    "clamp_to_limits",
    "fk_residual",
    "foot_rotation",
    "forward_kinematics",
    "hip_yaw_pitch_mismatch",
    "joint_order",
    "joint_summary",
    "joint_trajectory",
    "leg_ik",
    "leg_model",
    "legs_ik",
    "read_joint_csv",
    "root_from_hip",
    "trajectory_ik",
]
