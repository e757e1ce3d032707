"""A posed walk judged as it turns: the links by FK of the walk's own joint angles, the soles turned.

The thesis' judge (:func:`~gaitforge.stability.judge.judge_trajectory`) takes the Cartesian tracks of a
straight walk: the trunk faces +x and the legs' angles come from the IK of hip and ankle positions, so
a walk that turns is misjudged twice — its soles are placed facing +x, and its links' CoMs are those
of an un-turned body. This judge takes a *posed* walk instead: the samples of a :class:`WalkPose`
(the walk engine's ``PatternFrame`` is one) and the leg joint angles that are played with it (the
engine's ``OfflineWalk.angles``):

* **links** (multibody robots): forward kinematics of the whole tree with the engine's 12 leg angles,
  the other joints at the robot's rest pose, the root upright at the planned hip, turned by the
  planned trunk heading ψ_h: root = hip − R_z(ψ_h)·hip_offset, R_root = R_z(ψ_h). A seven-link robot
  keeps its model (a point trunk over the hip and the legs on their hip–knee–ankle lines, which the
  Cartesian tracks already place in the world), so only its soles turn;
* **ZMP** (2.6–2.8) from those CoMs with three-point accelerations at the samples' dt, the links'
  rotational terms optional, as for a ``cartesian.csv``;
* **support regions**: each foot's contact points turned about its ankle by its heading ψ_L, ψ_R
  (:func:`~gaitforge.plan.support_region.support_regions` with ``lyaw``/``ryaw``), and the thesis'
  r_x, r_y (4.2) measured in the stance sole's own frame.

For a straight walk the links' CoMs are those of the Cartesian judge to the IK's rounding (K1), or
within 0.5 mm where the engine's Nao legs hold HipYawPitch, which that judge's IK does not; margins and
J agree as closely (tests/stability/test_posed_walk.py).
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from gaitforge.errors import GaitforgeError
from gaitforge.kinematics.ik import root_from_hip
from gaitforge.kinematics.rotations import rot_z
from gaitforge.plan.support_region import support_regions
from gaitforge.robot.schema import Robot
from gaitforge.stability.accelerations import sample_derivatives
from gaitforge.stability.judge import WalkJudgement
from gaitforge.stability.link_models import LinkFrames, MultibodyModel, link_model, multibody_frames
from gaitforge.stability.margin import signed_margin
from gaitforge.stability.objective import score_stability
from gaitforge.stability.zmp import G, ZmpResult, trajectory_zmp, zmp_result


class WalkPose(Protocol):
    """n samples of a walk's pose, in one world frame: what :func:`judge_posed_walk` reads."""

    t: np.ndarray  # (n,) s
    hip: np.ndarray  # (n, 3) hip centre
    hip_yaw: np.ndarray  # (n,) the trunk's heading
    lankle: np.ndarray  # (n, 3)
    rankle: np.ndarray
    lyaw: np.ndarray  # (n,) the feet's headings
    ryaw: np.ndarray
    lpitch: np.ndarray  # (n,) the feet's pitch, + toe down
    rpitch: np.ndarray
    lcontact: np.ndarray  # (n,) F, T, H or S
    rcontact: np.ndarray

    def __len__(self) -> int: ...


def posed_link_frames(model: MultibodyModel, frame: WalkPose, angles: np.ndarray, names: tuple[str, ...],
                      *, rotation: bool = True) -> LinkFrames:  # fmt: skip
    """The massive links' CoMs (n, L, 3) (and rotations) of ``frame``'s body with the leg ``angles`` (n, J)."""
    robot = model.robot
    angles = np.asarray(angles, dtype=float)
    n = len(frame)
    if angles.shape != (n, len(names)):
        raise GaitforgeError(f"the joint angles are {angles.shape}, but the pattern has {n} samples of "
                             f"{len(names)} joints")  # fmt: skip
    q = {k: np.full(n, v) for k, v in model.pose.items()}
    q.update({name: angles[:, i] for i, name in enumerate(names)})
    turn = rot_z(np.asarray(frame.hip_yaw, dtype=float))
    root = root_from_hip(robot, frame.hip, turn)
    link_names, frames = multibody_frames(robot, q, root, turn)
    order = [link_names.index(name) for name in model.names]
    return LinkFrames(com=frames.com[:, order], rotation=frames.rotation[:, order] if rotation else None)


def posed_walk_zmp(robot: Robot, frame: WalkPose, angles: np.ndarray, names: tuple[str, ...], *,
                   rotational: bool = False, traj=None) -> ZmpResult:  # fmt: skip
    """ZMP and CoM of the posed walk (module docstring); ``traj``: its Cartesian tracks, which a
    seven-link robot's model reads (the engine's ``to_cartesian``)."""
    model = link_model(robot)
    t = np.asarray(frame.t, dtype=float)
    if not isinstance(model, MultibodyModel):
        if traj is None:
            raise GaitforgeError(f"robot {robot.name!r} is a seven-link model: its ZMP needs the walk's "
                                 "Cartesian tracks (traj=)")  # fmt: skip
        return trajectory_zmp(robot, traj, rotational=rotational, model=model)
    frames = posed_link_frames(model, frame, angles, names, rotation=rotational)
    first, second = sample_derivatives(frames, t)
    return zmp_result(model, t, frames, first, second, "three-point", rotational, G)


def posed_walk_regions(robot: Robot, frame: WalkPose, *, edge_contact: bool = True):
    """The support regions of ``frame``'s feet, each sole turned by its heading."""
    return support_regions(robot.foot, frame.lankle, frame.rankle, frame.lpitch, frame.rpitch, frame.lcontact,
                           frame.rcontact, edge_contact=edge_contact, lyaw=np.asarray(frame.lyaw, dtype=float),
                           ryaw=np.asarray(frame.ryaw, dtype=float))  # fmt: skip


def judge_posed_walk(robot: Robot, frame: WalkPose, angles: np.ndarray, names: tuple[str, ...], traj, *,
                     rotational: bool = False, edge_contact: bool = True,
                     **weights: float) -> WalkJudgement:  # fmt: skip
    """ZMP, turned support regions, margins and J of a posed walk (J over all its samples).

    ``traj``: the walk's Cartesian tracks in the same frame as ``frame`` (the engine's ``to_cartesian``
    of the frame moved by its ``thesis_frame``), which the judgement keeps for its CSV and picture; the
    ZMP itself comes from the joint angles (module docstring).
    """
    zres = posed_walk_zmp(robot, frame, angles, names, rotational=rotational, traj=traj)
    regions = posed_walk_regions(robot, frame, edge_contact=edge_contact)
    margin = signed_margin(regions, zres.zmp)
    walk = score_stability(zres.zmp, zres.fz, regions, margin=margin, **weights)
    yaws = (np.asarray(frame.lyaw, dtype=float), np.asarray(frame.ryaw, dtype=float))
    return WalkJudgement(robot, traj, zres, regions, margin, walk, None, None, foot_yaw=yaws)
