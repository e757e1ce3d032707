"""3D stick figures of the robot from its joint angles (FK), after the thesis' Fig. 3-17.

The figure is drawn from the joint trajectory by forward kinematics, not
from the planner's points, so it shows what the IK makes the robot do: trunk
(upright, from the hip centre up to the neck or, for the seven-link model, to
twice the upper body's centre-of-mass height), pelvis, thighs, shanks, the
ankle roll offset and the soles.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from matplotlib.figure import Figure

from gaitforge.kinematics.fk import forward_kinematics
from gaitforge.kinematics.ik import root_from_hip, trajectory_ik
from gaitforge.kinematics.leg_model import leg_model
from gaitforge.plan.walk import GaitPlan
from gaitforge.viz.tracks import CENTRE, KEY_LABELS, LEFT, RIGHT, new_figure, periodic_cycle

SIDES = (("left", LEFT), ("right", RIGHT))


@dataclass(frozen=True)
class Skeleton:
    """Points of the stick figure per sample: ``chains`` (n, k, 3) polylines by name, with colours."""

    t: np.ndarray
    chains: dict[str, np.ndarray]
    colors: dict[str, str]
    com: np.ndarray

    def at(self, i: int) -> dict[str, np.ndarray]:
        """The polylines of sample ``i``."""
        return {name: pts[i] for name, pts in self.chains.items()}


def skeleton(plan: GaitPlan, joints, index: np.ndarray | None = None) -> Skeleton:
    """The stick figure at the samples ``index`` of ``joints`` (default all)."""
    traj = plan.sample()
    index = np.arange(len(joints)) if index is None else np.asarray(index)
    return skeleton_at(plan, joints.angles[index], traj.hip[index], traj.t[index], joints.names)


def skeleton_at(plan: GaitPlan, angles: np.ndarray, hip: np.ndarray, t: np.ndarray, names=None) -> Skeleton:
    """The stick figure for joint ``angles`` (k, 12) with the hip centre at ``hip`` (k, 3) at times ``t``."""
    robot = plan.robot
    names = tuple(names or robot.leg_joint_names)
    angles = {name: angles[:, i] for i, name in enumerate(names)}
    root = root_from_hip(robot, hip)
    poses = forward_kinematics(robot, angles, root)
    chains: dict[str, np.ndarray] = {}
    colors: dict[str, str] = {}
    foot = robot.foot
    hips = []
    for side, color in SIDES:
        model = leg_model(robot, side)
        _, _, thigh, shank, ankle, sole_link = model.links
        out = 1.0 if side == "left" else -1.0
        hip_pt = poses.position[thigh]
        hips.append(hip_pt)
        c = model.ankle_point
        cy = c[1] + out * foot.lateral_offset
        corners = np.array([
            [c[0] - foot.heel, cy - foot.width / 2, c[2] - foot.ankle_height],
            [c[0] + foot.toe, cy - foot.width / 2, c[2] - foot.ankle_height],
            [c[0] + foot.toe, cy + foot.width / 2, c[2] - foot.ankle_height],
            [c[0] - foot.heel, cy + foot.width / 2, c[2] - foot.ankle_height],
        ])
        sole = np.stack([poses.point(sole_link, corner) for corner in corners[[0, 1, 2, 3, 0]]], axis=1)
        chains[f"{side} leg"] = np.stack(
            [
                hip_pt,
                poses.position[shank],
                poses.position[ankle],
                poses.position[sole_link],
                poses.point(sole_link, c - np.array([0.0, 0.0, foot.ankle_height])),
            ],
            axis=1,
        )
        chains[f"{side} sole"] = sole
        colors[f"{side} leg"] = colors[f"{side} sole"] = color
    chains["pelvis"] = np.stack(hips, axis=1)
    top = _trunk_top(robot, poses, root)
    chains["trunk"] = np.stack([hip, top], axis=1)
    colors["pelvis"] = colors["trunk"] = CENTRE
    try:
        ls, rs = robot.joint("LShoulderPitch"), robot.joint("RShoulderPitch")
        chains["shoulders"] = np.stack([poses.position[ls.child], top, poses.position[rs.child]], axis=1)
        colors["shoulders"] = CENTRE
    except Exception:  # noqa: BLE001 - the seven-link model has no arms
        pass
    com = poses.point(robot.root, robot.link(robot.root).com)
    return Skeleton(np.asarray(t), chains, colors, com)


def _trunk_top(robot, poses, root: np.ndarray) -> np.ndarray:
    names = {j.name for j in robot.joints}
    if "HeadYaw" in names:
        return poses.position[robot.joint("HeadYaw").child]
    com = np.asarray(robot.link(robot.root).com, dtype=float)
    return root + np.array([0.0, 0.0, max(2 * com[2], 0.1)])


def draw_skeleton(ax, parts: dict[str, np.ndarray], colors: dict[str, str], com: np.ndarray | None = None) -> list:
    """Draw one pose on a 3D axes; returns the artists."""
    artists = []
    for name, pts in parts.items():
        lw = 1.2 if "sole" in name else 2.2
        (line,) = ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], color=colors[name], lw=lw,
                          marker="o" if "leg" in name else None, ms=2.5)
        artists.append(line)
    if com is not None:
        (dot,) = ax.plot([com[0]], [com[1]], [com[2]], "o", color="tab:orange", ms=5)
        artists.append(dot)
    return artists


def style_3d(ax, centre_x: float, half: float, height: float, zoom: float = 1.0) -> None:
    """Equal-scale limits around ``centre_x`` (x ± half, y ± half, z 0..height) and a light look."""
    top = max(height, 2 * half)
    ax.set_xlim(centre_x - half, centre_x + half)
    ax.set_ylim(-half, half)
    ax.set_zlim(0.0, top)
    ax.set_box_aspect((1.0, 1.0, top / (2 * half)), zoom=zoom)
    ax.set_xlabel("x (m)", fontsize=7, labelpad=-6)
    ax.set_ylabel("y (m)", fontsize=7, labelpad=-6)
    ax.set_zlabel("z (m)", fontsize=7, labelpad=-6)
    ax.locator_params(axis="x", nbins=3)
    ax.locator_params(axis="y", nbins=3)
    ax.locator_params(axis="z", nbins=4)
    ax.tick_params(labelsize=6, pad=-2)
    ax.view_init(elev=15, azim=-60)


def robot_height(plan: GaitPlan, skel: Skeleton) -> float:
    """Highest point of the figure (m)."""
    return float(max(np.max(pts[..., 2]) for pts in skel.chains.values()))


def key_times_figure(plan: GaitPlan, joints=None) -> Figure:
    """Fig. 3-17: the robot at the key times t0–t6 of one periodic cycle, one 3D panel each.

    The poses are solved at the exact key times (not the nearest samples);
    each panel names the contact phase each foot enters at that time.
    """
    times, first = periodic_cycle(plan)
    key = plan.sample(times)
    skel = skeleton_at(plan, trajectory_ik(plan.robot, key), key.hip, times)
    after = plan.sample(times + 1e-6)
    height = robot_height(plan, skel)
    half = max(0.36 * height, 0.15)
    fig = new_figure((15.0, 4.0), layout=None)
    fig.subplots_adjust(left=0.0, right=0.985, bottom=0.0, top=0.84, wspace=0.02)
    contact = {"F": "flat", "T": "toe", "S": "swing", "H": "heel"}
    for k, label in enumerate(KEY_LABELS):
        ax = fig.add_subplot(1, 7, k + 1, projection="3d")
        draw_skeleton(ax, skel.at(k), skel.colors, skel.com[k])
        for ankle, color in ((key.lankle, LEFT), (key.rankle, RIGHT)):
            ax.plot([ankle[k, 0]], [ankle[k, 1]], [0.0], "x", color=color, ms=3)
        style_3d(ax, float(key.hip[k, 0]), half, height * 1.05, zoom=1.12)
        if k < 6:
            ax.set_zlabel("")
        ax.set_title(
            f"{label} = {times[k]:.2f} s\nL {contact[after.lcontact[k]]}, R {contact[after.rcontact[k]]}", fontsize=8
        )
    p = plan.params
    fig.suptitle(
        f"Fig. 3-17: the planned gait at t0–t6 of one periodic cycle (steps {first}–{first + 1}), 3D\n"
        f"{plan.robot.name}, T = {p.period:.4g} s, Ds = {p.step_length:.4g} m; drawn by FK from the IK joint angles "
        f"(blue left, red right, orange: upper-body centre of mass; each foot's phase from that time on)",
        fontsize=10,
    )
    return fig
