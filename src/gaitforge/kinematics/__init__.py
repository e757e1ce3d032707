"""Kinematics of robot descriptions: forward kinematics, the Nao-leg inverse kinematics, joint trajectories.

A planned walk becomes leg angles by one path, :func:`solve_legs` (:mod:`gaitforge.kinematics.leg_angles`).

The names are imported from their home modules on first use, so a module that needs one
record (a joint trajectory, a joint-limit error) does not load every solver.
"""

from __future__ import annotations

# ``leg_model`` is bound at import, not on first use: importing its module (as the IK does) binds the
# package attribute ``leg_model`` to the module, so the function would never be looked up lazily.
from gaitforge.kinematics.leg_model import leg_model as leg_model
from gaitforge.lazy import lazy_exports

#: Public name → the module it lives in (imported on first use).
_HOMES = {
    "LinkPoses": "gaitforge.kinematics.fk",
    "axis_rotation": "gaitforge.kinematics.fk",
    "centres_of_mass": "gaitforge.kinematics.fk",
    "forward_kinematics": "gaitforge.kinematics.fk",
    "joint_order": "gaitforge.kinematics.fk",
    "angles_by_name": "gaitforge.kinematics.ik",
    "ankle_poses": "gaitforge.kinematics.ik",
    "fk_residual": "gaitforge.kinematics.ik",
    "hip_yaw_pitch_mismatch": "gaitforge.kinematics.ik",
    "LegTargets": "gaitforge.kinematics.ik",
    "leg_ik": "gaitforge.kinematics.ik",
    "leg_targets": "gaitforge.kinematics.ik",
    "legs_ik": "gaitforge.kinematics.ik",
    "root_from_hip": "gaitforge.kinematics.ik",
    "trajectory_ik": "gaitforge.kinematics.ik",
    "LegAngles": "gaitforge.kinematics.leg_angles",
    "closed_form_legs": "gaitforge.kinematics.leg_angles",
    "leg_method": "gaitforge.kinematics.leg_angles",
    "solve_legs": "gaitforge.kinematics.leg_angles",
    "JointLimitError": "gaitforge.kinematics.joints",
    "JointLimitViolation": "gaitforge.kinematics.joints",
    "JointTrajectory": "gaitforge.kinematics.joints",
    "check_joint_limits": "gaitforge.kinematics.joints",
    "clamp_to_limits": "gaitforge.kinematics.joints",
    "joint_summary": "gaitforge.kinematics.joints",
    "joint_trajectory": "gaitforge.kinematics.joints",
    "read_joint_csv": "gaitforge.kinematics.joints",
    "LegModel": "gaitforge.kinematics.leg_model",
    "leg_model": "gaitforge.kinematics.leg_model",
    "foot_rotation": "gaitforge.kinematics.rotations",
}

__getattr__, __dir__, __all__ = lazy_exports(__name__, _HOMES, globals())
