"""A whole walk: footsteps → foot, ankle and hip tracks → knees (thesis Chapter 3).

:func:`plan_walk` is the planner's entry point::

    robot = load_robot("nao-thesis")
    plan = plan_walk(robot, default_params(robot, steps=10))
    traj = plan.sample()            # CartesianTrajectory at dt
    acc = plan.evaluate(t, nu=2)    # exact second derivatives of hip, ankles, pitch

Every track is an analytic function of time (splines and the foot-rotation
formulas), so derivatives are exact, and sampling is vectorised: all periodic
swings share one :class:`~gaitforge.plan.swing.SwingProfile`.
"""

from __future__ import annotations

import numpy as np

from gaitforge.plan.footsteps import Footstep, straight_walk
from gaitforge.plan.hip import HipTrack
from gaitforge.plan.knee import knee_positions
from gaitforge.plan.params import GaitParams, validate
from gaitforge.plan.state import PlanState
from gaitforge.plan.swing import FLAT, SwingProfile, SwingTiming
from gaitforge.plan.trajectory import CartesianTrajectory
from gaitforge.robot.schema import LegGeometry, Robot


class GaitPlan:
    """A planned walk for one robot and parameter set, evaluable at any time."""

    def __init__(self, robot: Robot, params: GaitParams, footsteps: tuple[Footstep, ...] | None = None) -> None:
        self.robot = robot
        self.params = validate(params)
        self.geometry: LegGeometry = robot.leg_geometry()
        foot = self.geometry.foot
        width = params.step_width or self.geometry.hip_width
        self.width = width
        self.footsteps = footsteps or straight_walk(params, foot.heel, width)
        self.timing = SwingTiming.from_fractions(params.period, params.key_times)
        self._profiles: dict[float, SwingProfile] = {}
        self.hip_track = HipTrack(params, self.footsteps, foot.heel, width, (foot.toe - foot.heel) / 2)
        self._trajectory: CartesianTrajectory | None = None
        self._initial = {"L": (foot.heel, width / 2), "R": (foot.heel, -width / 2)}

    # -- structure -----------------------------------------------------------------------
    @property
    def duration(self) -> float:
        """Time from the first sample (standing) to rest after the stop (s)."""
        return self.hip_track.phases.end

    def profile(self, travel: float) -> SwingProfile:
        """The (cached) swing profile for a swing of ``travel`` metres."""
        key = round(travel, 12)
        if key not in self._profiles:
            p = self.params
            self._profiles[key] = SwingProfile(
                self.geometry.foot,
                self.timing,
                travel,
                p.lift,
                p.toe_off_pitch,
                p.heel_strike_pitch,
                c2=p.smoothness == "C2",
            )
        return self._profiles[key]

    def times(self) -> np.ndarray:
        """Sample times 0, dt, 2dt, … up to the end of the walk."""
        dt = self.params.dt
        return np.arange(int(np.floor(self.duration / dt + 1e-9)) + 1) * dt

    # -- evaluation ------------------------------------------------------------------------
    def foot_track(self, foot: str, t: np.ndarray, nu: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Ankle (n, 3), pitch (n,) and contact codes (n,) of ``foot`` ("L" or "R") at times ``t`` (n,).

        ``nu`` > 0 gives the time derivatives of ankle and pitch (the contact codes are the same).
        """
        steps = [s for s in self.footsteps if s.foot == foot]
        ankle = np.zeros((t.size, 3))
        pitch = np.zeros(t.size)
        contact = np.full(t.size, FLAT, dtype="<U1")
        heel_offs = np.array([s.heel_off for s in steps])
        which = np.searchsorted(heel_offs, t, side="right") - 1
        if nu == 0:
            x0, y0 = self._initial[foot]
            ankle[:, 0], ankle[:, 1] = x0, y0
            ankle[:, 2] = self.geometry.foot.ankle_height
        for travel in sorted({round(s.travel, 12) for s in steps}):
            members = np.array([round(s.travel, 12) == travel for s in steps])
            mask = (which >= 0) & members[np.maximum(which, 0)]
            if not mask.any():
                continue
            idx = which[mask]
            tau = t[mask] - heel_offs[idx]
            profile = self.profile(travel)
            x, z, q = profile.evaluate(tau, nu)
            ankle[mask, 0] = x + (np.array([s.start[0] for s in steps])[idx] if nu == 0 else 0.0)
            ankle[mask, 2] = z
            ankle[mask, 1] = np.array([s.start[1] for s in steps])[idx] if nu == 0 else 0.0
            pitch[mask] = q
            contact[mask] = profile.contact(tau)
        return ankle, pitch, contact

    def evaluate(self, t: np.ndarray, nu: int = 0) -> PlanState:
        """Hip centre, ankles and foot pitches at times ``t`` (``nu``-th derivative)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        lankle, lpitch, _ = self.foot_track("L", t, nu)
        rankle, rpitch, _ = self.foot_track("R", t, nu)
        return PlanState(self.hip_track.evaluate(t, nu), lankle, rankle, lpitch, rpitch)

    def sample(self, t: np.ndarray | None = None) -> CartesianTrajectory:
        """The Cartesian trajectory at times ``t`` (default: every dt over the walk)."""
        if t is None:
            if self._trajectory is None:
                self._trajectory = self._sample(self.times())
            return self._trajectory
        return self._sample(np.atleast_1d(np.asarray(t, dtype=float)))

    def _sample(self, t: np.ndarray) -> CartesianTrajectory:
        hip = self.hip_track.evaluate(t)
        lankle, lpitch, lcontact = self.foot_track("L", t, 0)
        rankle, rpitch, rcontact = self.foot_track("R", t, 0)
        half = np.array([0.0, self.geometry.hip_width / 2, 0.0])
        lhip, rhip = hip + half, hip - half
        g = self.geometry
        return CartesianTrajectory(
            t=t,
            hip=hip,
            lhip=lhip,
            rhip=rhip,
            lknee=knee_positions(lhip, lankle, g.thigh, g.shank, times=t, side="left"),
            rknee=knee_positions(rhip, rankle, g.thigh, g.shank, times=t, side="right"),
            lankle=lankle,
            rankle=rankle,
            lfoot_pitch=lpitch,
            rfoot_pitch=rpitch,
            lcontact=lcontact,
            rcontact=rcontact,
        )


def plan_walk(robot: Robot, params: GaitParams) -> GaitPlan:
    """Plan a straight walk of ``params.steps`` steps for ``robot``; checks the legs can reach it.

    Raises :class:`~gaitforge.errors.GaitParamsError` if the hip height is
    above what straight legs reach or any sample is out of reach.
    """
    from gaitforge.errors import GaitParamsError  # noqa: PLC0415

    geometry = robot.leg_geometry()
    if params.hip_height >= geometry.standing_hip_height:
        raise GaitParamsError(
            f"--hip-height {params.hip_height} m is out of reach for {robot.name}: straight legs give "
            f"{geometry.standing_hip_height:.4f} m (ankle {geometry.ankle_height} + thigh {geometry.thigh:.4f} "
            f"+ shank {geometry.shank:.4f})"
        )
    plan = GaitPlan(robot, params)
    plan.sample()  # raises if any sample is out of the legs' reach
    return plan
