"""The zero-moment point of a walk from the robot's link masses (thesis 2.6–2.12, 3.28–3.32).

For links i with mass m_i, centre of mass (x_i, y_i, z_i), CoM acceleration
(ẍ_i, ÿ_i, z̈_i) and rate of angular momentum about the CoM L̇_i, the point on
the ground where the moments of gravity and inertia forces have no horizontal
component is::

    F_z   = Σ m_i (z̈_i + g)
    x_zmp = (Σ m_i (z̈_i + g) x_i − Σ m_i ẍ_i z_i − Σ L̇_iy) / F_z
    y_zmp = (Σ m_i (z̈_i + g) y_i − Σ m_i ÿ_i z_i + Σ L̇_ix) / F_z

(:func:`zmp_from_masses`). The thesis drops the L̇ terms (``rotational=False``,
the default here). Its (2.7) writes both rotational terms with a minus sign
and pairs I_x with x; the signs above follow from the moment balance
Σ (r_i − p) × m_i (g − a_i) − Σ L̇_i = 0 about the ZMP p. F_z > 0 is the
no-flight condition (2.12).

The link CoMs come from a link model (:mod:`gaitforge.stability.link_models`:
the thesis' seven links, or every link of the tree through IK and FK), their
accelerations from :mod:`gaitforge.stability.accelerations` (exact along the
plan's splines, or the thesis' three-point differences 3.32). Rotational terms
(``rotational=True``) use the links' inertias about their CoMs: for the
seven-link model planar, I_xx·φ̈ and I_yy·θ̈ with φ, θ the roll and pitch of
each thigh and shank (from its end points) and the foot pitch; for the
multibody model the full rigid-body rate L̇ = I_w ω̇ + ω × I_w ω with
I_w = R I Rᵀ and ω, ω̇ from Ṙ, R̈.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from gaitforge.plan.state import PlanState
from gaitforge.plan.trajectory import CartesianTrajectory
from gaitforge.robot.schema import Robot
from gaitforge.stability.accelerations import check_accel_mode, jet_derivatives, sample_derivatives
from gaitforge.stability.link_models import LinkFrames, SevenLinkModel, link_model

if TYPE_CHECKING:  # a plan is only read (sampled) here; its module loads SciPy's splines
    from gaitforge.plan.walk import GaitPlan

#: Gravity (m/s²). The thesis (3.7.1) states 9.80; 9.81 is the standard value.
G = 9.81


def zmp_from_masses(
    masses: np.ndarray,
    positions: np.ndarray,
    accelerations: np.ndarray,
    g: float = G,
    angular_momentum_rate: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """ZMP (..., 2) and vertical force F_z = Σ m (z̈ + g) (..., ) (N) from link CoMs.

    ``masses`` (L,) in kg; ``positions`` and ``accelerations`` (..., L, 3) in m
    and m/s²; ``angular_momentum_rate`` (..., L, 3) or (..., 3), the rate of
    each link's angular momentum about its CoM (N·m), or None to drop the
    rotational terms (the thesis' choice). Where F_z ≤ 0 (flight) the ZMP is NaN.
    """
    m = np.asarray(masses, dtype=float)
    p = np.asarray(positions, dtype=float)
    a = np.asarray(accelerations, dtype=float)
    weight = m * (a[..., 2] + g)  # (..., L)
    fz = weight.sum(axis=-1)
    mx = (weight * p[..., 0]).sum(axis=-1) - (m * a[..., 0] * p[..., 2]).sum(axis=-1)
    my = (weight * p[..., 1]).sum(axis=-1) - (m * a[..., 1] * p[..., 2]).sum(axis=-1)
    if angular_momentum_rate is not None:
        ldot = np.asarray(angular_momentum_rate, dtype=float)
        if ldot.ndim == p.ndim:
            ldot = ldot.sum(axis=-2)
        mx = mx - ldot[..., 1]
        my = my + ldot[..., 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        safe = np.where(fz > 0, fz, np.nan)
        zmp = np.stack([mx / safe, my / safe], axis=-1)
    return zmp, fz


def centre_of_mass(masses: np.ndarray, positions: np.ndarray) -> np.ndarray:
    """Centre of mass (..., 3) of links with ``masses`` (L,) at ``positions`` (..., L, 3)."""
    m = np.asarray(masses, dtype=float)
    return np.einsum("l,...lk->...k", m, np.asarray(positions, dtype=float)) / m.sum()


@dataclass(frozen=True)
class ZmpResult:
    """ZMP and centre of mass of a walk at sample times ``t``.

    ``zmp`` (n, 2) m; ``com`` (n, 3) m; ``com_acc`` (n, 3) m/s²; ``fz`` (n,) N,
    the vertical ground force Σ m (z̈ + g); ``links`` the link CoMs (n, L, 3).
    """

    t: np.ndarray
    zmp: np.ndarray
    com: np.ndarray
    com_acc: np.ndarray
    fz: np.ndarray
    links: np.ndarray
    names: tuple[str, ...]
    masses: np.ndarray
    accel: str = "spline"
    rotational: bool = False

    @property
    def no_flight(self) -> bool:
        """The no-flight condition (2.12): Σ m (z̈ + g) > 0 at every sample."""
        return bool(np.all(self.fz > 0))


def zmp_of_frames(model, frames: LinkFrames, first: LinkFrames, second: LinkFrames, *, rotational: bool, g: float = G):
    """ZMP (…, 2) and F_z (…) of link frames with their time derivatives."""
    ldot = model.angular_momentum_rate(frames, first, second) if rotational else None
    return zmp_from_masses(model.masses, frames.com, second.com, g, ldot)


def zmp_result(model, t, frames: LinkFrames, first: LinkFrames, second: LinkFrames, accel, rotational, g) -> ZmpResult:
    """The :class:`ZmpResult` of link frames and their time derivatives at times ``t`` under ``model``."""
    zmp, fz = zmp_of_frames(model, frames, first, second, rotational=rotational, g=g)
    total = model.masses.sum()
    return ZmpResult(
        t=t,
        zmp=zmp,
        com=centre_of_mass(model.masses, frames.com),
        com_acc=np.einsum("l,...lk->...k", model.masses, second.com) / total,
        fz=fz,
        links=frames.com,
        names=tuple(model.names),
        masses=model.masses,
        accel=accel,
        rotational=rotational,
    )


def plan_zmp(
    plan: GaitPlan,
    t: np.ndarray | None = None,
    *,
    accel: str = "spline",
    rotational: bool = False,
    g: float = G,
    model=None,
) -> ZmpResult:
    """ZMP and CoM of a planned walk at times ``t`` (default: the plan's samples at dt).

    ``accel="spline"``: exact accelerations (see the module notes);
    ``"three-point"``: the thesis' differences (3.32) on the samples ``t``.
    """
    check_accel_mode(accel)
    model = model or link_model(plan.robot)
    t = plan.times() if t is None else np.atleast_1d(np.asarray(t, dtype=float))
    if accel == "spline":
        frames, first, second = jet_derivatives(model, *(plan.evaluate(t, nu) for nu in range(3)), rotation=rotational)
    else:
        frames = model.frames(plan.evaluate(t, 0), rotation=rotational)
        first, second = sample_derivatives(frames, t)
    return zmp_result(model, t, frames, first, second, accel, rotational, g)


def trajectory_zmp(
    robot: Robot,
    traj: CartesianTrajectory,
    *,
    rotational: bool = False,
    g: float = G,
    model=None,
) -> ZmpResult:
    """ZMP and CoM of a sampled trajectory (e.g. a ``cartesian.csv``): three-point accelerations.

    The seven-link model takes the file's knees as they are.
    """
    model = model or link_model(robot)
    state = PlanState(traj.hip, traj.lankle, traj.rankle, traj.lfoot_pitch, traj.rfoot_pitch)
    if isinstance(model, SevenLinkModel):
        frames = model.frames(state, knees=(traj.lknee, traj.rknee), rotation=rotational)
    else:
        frames = model.frames(state, rotation=rotational)
    t = np.asarray(traj.t, dtype=float)
    first, second = sample_derivatives(frames, t)
    return zmp_result(model, t, frames, first, second, "three-point", rotational, g)
