"""A reconstruction of the thesis' TAIJI3D_1.0 walk: the same key poses, joined by straight lines.

Table 5-2 of the thesis compares its planner against the team's earlier walk,
"TAIJI3D_1.0", described only as *no splines, no PSO*. This module is a
**reconstruction** of that baseline, not the original code (which the thesis
does not give): every track the spline planner interpolates with a cubic
spline is replaced by **piecewise-linear interpolation through the same key
points**, at the same key times:

* foot pitch q(τ): straight lines through 0, +q_b, 0, −q_f, 0 at τ0..τ4
  (Table 3-1), instead of the clamped spline (3.5, 3.6);
* swing ankle x, z in the air (τ1–τ3): straight lines from the toe-off pose
  through the apex (x = D/2, z = L_an + lift) to the heel-strike pose,
  instead of the splines of (3.11);
* hip x: straight lines through the periodic key points of (3.12) (the
  de-trended track through d_xs − Ds at a landing and −d_xe − 2·Ds·t1/T at
  toe-off, plus the steady advance 2·Ds/T), instead of the periodic spline;
* hip y: straight lines through the seven key points of (3.18);
* start and stop: straight lines from rest through the transitions' key
  points (the first swing's lateral key points, the join with the periodic
  walk) to the periodic state, and the mirror at the stop, ending at the
  spline plan's rest point.

What is *not* a spline in the thesis stays as it is: during toe-off (τ0–τ1)
and heel strike (τ3–τ4) the ankle follows the rigid foot turning about its
toe or heel (3.7–3.10), now with the linear pitch, so the toe (heel) stays on
the floor; the hip height is constant and the knees come from the law of
cosines (3.14–3.17) as before. The tracks therefore pass through exactly the
spline planner's key points, are piecewise linear between them (velocity
jumps at the knots, zero acceleration between) and are continuous:
``tests/test_experiment.py`` checks both.

Use :func:`plan_linear_walk` where :func:`gaitforge.plan.plan_walk` is used;
the plan is a :class:`~gaitforge.plan.walk.GaitPlan` (same footsteps, same
sampling and evaluation API). Its ``evaluate(t, nu=2)`` is zero between knots
(the impulses at the knots are not representable), so a ZMP judged from it
is the static one between knots; the inverse dynamics
(:mod:`gaitforge.sim.torques`) take finite differences instead and see the
velocity jumps.
"""

from __future__ import annotations

import numpy as np

from gaitforge.errors import UnknownChoiceError
from gaitforge.plan.footsteps import Footstep
from gaitforge.plan.hip import HipTrack
from gaitforge.plan.params import GaitParams
from gaitforge.plan.swing import SwingProfile, SwingTiming
from gaitforge.plan.walk import GaitPlan
from gaitforge.robot.schema import Foot, Robot

__all__ = ["LinearGaitPlan", "LinearHipTrack", "LinearSwingProfile", "PiecewiseLinear", "plan_linear_walk"]

PLANNERS = ("spline", "linear")


class PiecewiseLinear:
    """Straight lines through knots ``t`` (increasing) and values ``y``, called like a CubicSpline.

    ``f(x)`` interpolates (constant beyond the ends, or wrapped into
    [t0, tn) with ``periodic``); ``f(x, 1)`` is the slope of the segment
    holding x (right-continuous: at a knot, the segment that starts there);
    ``f(x, 2)`` and higher are 0.
    """

    def __init__(self, t, y, periodic: bool = False) -> None:
        self.x = np.asarray(t, dtype=float)
        self.y = np.asarray(y, dtype=float)
        if self.x.ndim != 1 or self.x.size < 2 or self.y.shape != self.x.shape or (np.diff(self.x) <= 0).any():
            raise ValueError("piecewise-linear track: need at least two increasing knots and one value per knot")
        if periodic and abs(self.y[0] - self.y[-1]) > 1e-12:
            raise ValueError(f"periodic track needs y[0] == y[-1], got {self.y[0]} and {self.y[-1]}")
        self.periodic = periodic
        self.slopes = np.diff(self.y) / np.diff(self.x)

    def _wrap(self, x: np.ndarray) -> np.ndarray:
        if not self.periodic:
            return x
        t0, tn = self.x[0], self.x[-1]
        return t0 + np.mod(x - t0, tn - t0)

    def __call__(self, x, nu: int = 0) -> np.ndarray:
        x = self._wrap(np.asarray(x, dtype=float))
        if nu == 0:
            return np.interp(x, self.x, self.y)
        if nu == 1:
            seg = np.clip(np.searchsorted(self.x, x, side="right") - 1, 0, self.slopes.size - 1)
            inside = (x >= self.x[0]) & (x < self.x[-1]) if not self.periodic else np.ones(x.shape, bool)
            return np.where(inside, self.slopes[seg], 0.0)
        return np.zeros(x.shape)


class LinearSwingProfile(SwingProfile):
    """A :class:`SwingProfile` whose pitch and air phase are straight lines through its key points."""

    def __init__(
        self,
        foot: Foot,
        timing: SwingTiming,
        travel: float,
        lift: float,
        toe_off_pitch: float,
        heel_strike_pitch: float,
        c2: bool = True,
    ) -> None:
        super().__init__(foot, timing, travel, lift, toe_off_pitch, heel_strike_pitch, c2=False)
        self.pitch = PiecewiseLinear(
            [0.0, timing.toe_off, timing.apex, timing.heel_strike, timing.flat],
            [0.0, toe_off_pitch, 0.0, -heel_strike_pitch, 0.0],
        )
        start, end = np.array([timing.toe_off]), np.array([timing.heel_strike])
        (x1,), (z1,) = self._toe_phase(start, 0)
        (x3,), (z3,) = self._heel_phase(end, 0)
        knots = [timing.toe_off, timing.apex, timing.heel_strike]
        self.x_air = PiecewiseLinear(knots, [x1, self.travel / 2, x3])
        self.z_air = PiecewiseLinear(knots, [z1, foot.ankle_height + lift, z3])


class LinearHipTrack(HipTrack):
    """A :class:`HipTrack` through the same key points, by straight lines (see the module docstring)."""

    def __init__(
        self, params: GaitParams, steps: tuple[Footstep, ...], heel: float, width: float, foot_centre: float = 0.0
    ) -> None:
        super().__init__(params, steps, heel, width, foot_centre)  # the spline track: its knots and rest point
        spline_x, spline_y = self.x_periodic, self.y_periodic
        self.spline_knots = {"x": spline_x.x.copy(), "y": spline_y.x.copy()}
        self.x_periodic = PiecewiseLinear(spline_x.x, spline_x(spline_x.x), periodic=True)
        self.y_periodic = PiecewiseLinear(spline_y.x, spline_y(spline_y.x), periodic=True)
        period = params.period
        k1, k2, k3, _ = params.key_times
        first, last = steps[0].heel_off, steps[-1].heel_off
        phases = self.phases
        self.x_start = self._line([0.0, phases.join], heel, self._periodic_x, rest_first=True)
        self.y_start = self._line([0.0, first + k1 * period, first + k2 * period, phases.join], 0.0,
                                  self._periodic_y, rest_first=True)
        self.x_stop = self._line([phases.leave, phases.end], self.rest_x, self._periodic_x, rest_first=False)
        self.y_stop = self._line([phases.leave, last + k2 * period, last + k3 * period, phases.end], 0.0,
                                 self._periodic_y, rest_first=False)

    @staticmethod
    def _line(knots: list[float], rest: float, periodic, *, rest_first: bool) -> PiecewiseLinear:
        inner = [float(v) for v in periodic(np.array(knots[1:-1]), 0)]
        join = float(periodic(np.array([knots[-1] if rest_first else knots[0]]), 0)[0])
        values = [rest, *inner, join] if rest_first else [join, *inner, rest]
        return PiecewiseLinear(knots, values)


class LinearGaitPlan(GaitPlan):
    """A :class:`GaitPlan` with every spline replaced by straight lines through its key points."""

    interpolation = "linear"

    def __init__(self, robot: Robot, params: GaitParams, footsteps: tuple[Footstep, ...] | None = None) -> None:
        super().__init__(robot, params, footsteps)
        foot = self.geometry.foot
        self.hip_track = LinearHipTrack(params, self.footsteps, foot.heel, self.width, (foot.toe - foot.heel) / 2)

    def profile(self, travel: float) -> SwingProfile:
        key = round(travel, 12)
        if key not in self._profiles:
            p = self.params
            self._profiles[key] = LinearSwingProfile(
                self.geometry.foot, self.timing, travel, p.lift, p.toe_off_pitch, p.heel_strike_pitch
            )
        return self._profiles[key]

    def track_knots(self) -> dict[str, np.ndarray]:
        """The knots of each track (s), where it equals the spline plan's: ``"L"``/``"R"`` (that
        foot's ankle and pitch: its swings' key times), ``"hip_x"`` and ``"hip_y"`` (the periodic
        knots over the walk and the start and stop transitions' knots)."""
        p = self.params
        out: dict[str, list[float]] = {"L": [0.0], "R": [0.0]}
        fractions = (0.0, *p.key_times)
        for step in self.footsteps:
            out[step.foot] += [step.heel_off + f * p.period for f in fractions]
        track = self.hip_track
        first, phases = track.first_heel_off, track.phases
        for axis, ends in (("x", (self.hip_track.x_start, self.hip_track.x_stop)),
                           ("y", (self.hip_track.y_start, self.hip_track.y_stop))):
            knots = track.spline_knots[axis]
            span = knots[-1] - knots[0]
            times = [first + k * span + v for k in range(int(np.ceil((phases.end - first) / span)) + 1) for v in knots]
            times = [t for t in times if phases.join - 1e-9 <= t <= phases.leave + 1e-9]
            for line in ends:
                times += list(line.x)
            out[f"hip_{axis}"] = times
        return {k: np.unique(np.round(np.array(v), 12)) for k, v in out.items()}


def plan_linear_walk(robot: Robot, params: GaitParams) -> LinearGaitPlan:
    """The reconstruction's plan of ``params.steps`` steps (same checks as :func:`~gaitforge.plan.plan_walk`)."""
    from gaitforge.plan.walk import plan_walk  # noqa: PLC0415

    plan_walk(robot, params)  # the reach checks, on the spline plan
    plan = LinearGaitPlan(robot, params)
    plan.sample()
    return plan


def plan_for(robot: Robot, params: GaitParams, planner: str = "spline") -> GaitPlan:
    """``planner`` "spline" (the thesis' planner) or "linear" (this reconstruction)."""
    from gaitforge.plan.walk import plan_walk  # noqa: PLC0415

    if planner == "spline":
        return plan_walk(robot, params)
    if planner == "linear":
        return plan_linear_walk(robot, params)
    raise UnknownChoiceError("planner", planner, PLANNERS)
