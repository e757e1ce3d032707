"""The pattern generator: the thesis' splines, re-planned at every step from the walk's current state.

A *step* lasts half a gait cycle, ``Ts = T/2``, from the heel-off of one
foot to the heel-off of the other (the thesis' Fig. 3-1 timing: the swing
foot leaves its toe at τ1, is highest at τ2, strikes with its heel at
τ3 = Ts and is flat again at τ4, inside the next step's double support).
At each step boundary the generator receives a :class:`~gaitforge.engine.footsteps.Footstep`
and plans, in the support ankle's frame (x along the support foot's heading):

* **the swing foot** (:class:`FootSwing`): the sagittal motion is the
  thesis' swing (:class:`~gaitforge.plan.swing.SwingProfile`: pitch spline
  3.5–3.6, rotation about the toe 3.7–3.8 and the heel 3.9–3.10, air splines
  3.11) along the step's forward travel; the lateral move and the yaw are
  blended in the air phase τ1…τ3 by a quintic with zero rate and
  acceleration at both ends, so a side step or a turn adds no jerk at
  lift-off or landing; where a turning foot's heel or toe would sweep over
  the support foot, the swing bulges outwards in mid-air (64·u³(1−u)³, as
  smooth at its ends) until the soles keep their gap all the way. The toe-off and heel-strike pitches scale with the
  forward travel (full from the gait's Ds on, none in place or backwards).
* **the hip** (:class:`HipSegment`): x, y and yaw splines from the hip's
  *current* state (position, velocity, acceleration at the boundary) through
  the thesis' key points of this step, to the periodic state at its end::

      x(τ1) = −d_xe·r,            x(Ts) = d_xs·r                    (3.12, r = a_x / Ds)
      y(τ1) = −s·d_ym,  y(τ2) = −s·d_ye,  y(Ts) = −s·d_ys + e/2     (3.18; s = +1 on the left foot)

  with the end velocity and acceleration those of the thesis' periodic
  splines for this step's advance (:func:`~gaitforge.engine.hip_track.periodic_end_state`); e is how much
  wider than W the step leaves the feet (a side step), so the end key keeps
  its place relative to the point between them; with ``extra["side_drift"]`` 1 a
  side step's lateral end rate adds the drift of that point, ẏ(Ts) += (e₁ − e₀)/(2·Ts)
  (e₀, e₁ its opening at the step's start and end): walking sideways is then the
  thesis' sway plus a steady drift, as walking forward is x's periodic spline
  plus 2a/T (without it the drift's rate falls to zero at every step's end). Each spline
  is :func:`~gaitforge.plan.splines.clamped_spline` with end velocities *and*
  accelerations, so every join is C² whatever the command does; under a
  constant command the steps meet the periodic state exactly, and the
  re-planned spline *is* the thesis' periodic spline (a cubic spline is fixed
  by its knots, end slopes and, with the two inserted knots, end curvatures).
* **start** (from standing): the first step waits ``start_time·T`` before
  its heel-off while the hip moves over the support foot (the thesis' start
  transition: sagittally straight from rest, laterally through the swing's
  toe-off and apex keys). **Stop**: the last step brings the swing foot
  beside the support and the hip to rest over the centre of the two soles,
  ``start_time·T`` after the heel strike (the thesis' mirrored stop).

The hip height is constant (3.4.3); the trunk is upright, its heading the bisector of the two
feet's headings at every instant (so both legs turn their feet by the same angle, toes out:
what the Nao's one HipYawPitch motor can do; the feet's yaw blends are C², so is the trunk's).
"""

from __future__ import annotations

import math

import numpy as np

from gaitforge.engine.extra_keys import Choice, Number
from gaitforge.engine.fastspline import c2_spline
from gaitforge.engine.footsteps import ORIGIN, Footstep, Pose2, corner_list, sole_gap
from gaitforge.engine.frame import PatternFrame
from gaitforge.engine.hip_track import (
    ZERO_TRACK,
    HipSegment,
    State,
    c1_spline,
    end_basis,
    to_frame,
)
from gaitforge.engine.swing import FastSwingProfile, FootSwing, FootTrack, angle_diff
from gaitforge.errors import GaitforgeError
from gaitforge.plan.params import GaitParams
from gaitforge.plan.swing import SwingProfile, SwingTiming
from gaitforge.robot.schema import Foot

#: A step whose foot turns this much (rad) swings at the gait's full lift (:meth:`PatternGenerator.lift`).
FULL_LIFT_TURN = 0.1

#: How far below a full step (a share of Ds) ``extra["turn_flat"]``'s flat turning steps blend back to the
#: gait's pitches (:meth:`PatternGenerator.profile`).
TURN_FLAT_BAND = 0.05
#: The keys of a gait file's ``extra`` the pattern reads; ``lift_slow`` at most the gait's lift, too.
KEYS = (Number("lift_slow", "lift_slow", 0.0, what="a lift (m)"), Choice("side_drift", "side_drift"),
        Number("turn_flat", "turn_flat", 0.0, closed=False, what="a turn per step (rad)"))
WHERE = "pattern: extra"


class PatternGenerator:
    """Plans each step's hip segment and swing from the current state; evaluates the pattern at any time.

    ``start_pose``: the point between the ankles (x, y, heading) when standing.
    """

    def __init__(self, params: GaitParams, foot: Foot, width: float, start_pose: Pose2 = ORIGIN,
                 min_gap: float = 0.0) -> None:  # fmt: skip
        self.params = params
        self.foot = foot
        self.width = float(width)
        self.half_period = params.period / 2
        self.timing = SwingTiming.from_fractions(params.period, params.key_times)
        self.rest_time = params.start_time * params.period
        self.centre = (foot.toe - foot.heel) / 2  # the sole's centre ahead of the ankle
        self.min_gap = min_gap
        self._profiles: dict[tuple[float, float], SwingProfile] = {}
        self._ends: dict[tuple[float, float], tuple[State, State]] = {}
        self.end_basis: tuple | None = None  # for _periodic_end_linear, built on first use
        self._corners: dict[str, tuple[np.ndarray, np.ndarray]] = {}  # _sole_corners
        self._air_grid: tuple[SwingTiming, np.ndarray] | None = None  # _air_samples
        self._base_params = params
        self._timed: dict[tuple[float, int], tuple] = {}  # retime: each (period, base)'s params, timing, caches
        self._timed_key = (float(params.period), id(params))
        lift_slow, side_drift, turn_flat = (spec.value(params.extra, WHERE) for spec in KEYS)
        if lift_slow is not None and not lift_slow <= max(params.lift, 0.0):
            raise GaitforgeError(f"{WHERE}: lift_slow must be a lift in [0, lift = {params.lift}] m, got {lift_slow!r}")
        self.side_drift = bool(side_drift)
        self.turn_flat = turn_flat
        self.reset(start_pose)

    # -- state ---------------------------------------------------------------------------
    def reset(self, pose: Pose2) -> None:
        """Stand with the ankles ±W/2 beside ``pose`` and the hip above it, at rest."""
        h = self.foot.ankle_height
        self.feet = {
            "L": FootTrack(pose.compose(Pose2(0.0, self.width / 2, 0.0)), h),
            "R": FootTrack(pose.compose(Pose2(0.0, -self.width / 2, 0.0)), h),
        }
        self.segment = self._rest_segment(0.0, pose)
        self.standing = True
        self._side_open = 0.0  # how much wider than W the last step's side step left the feet (toward its swing)

    def _rest_segment(self, t0: float, pose: Pose2) -> HipSegment:
        return HipSegment(t0, math.inf, pose, ZERO_TRACK, ZERO_TRACK, ZERO_TRACK)

    def stand_pose(self) -> Pose2:
        """Where the hip rests when the two feet are where they are now: over the soles' centre."""
        left, right = self.feet["L"].pose, self.feet["R"].pose
        yaw = left.yaw + angle_diff(right.yaw, left.yaw) / 2
        mid = Pose2((left.x + right.x) / 2, (left.y + right.y) / 2, yaw)
        return mid.compose(Pose2(self.centre if self._rests_on_centre else 0.0, 0.0, 0.0))

    _rests_on_centre = False  # the thesis stands with the hip over the ankles

    def hip_state(self, t: float) -> tuple[State, State, State]:
        """World (x, y, yaw) states of the hip at time ``t``."""
        return self.segment.state(t)

    # -- planning ------------------------------------------------------------------------
    def retime(self, period: float, base: GaitParams | None = None) -> None:
        """Plan the next steps with the gait cycle ``period`` (s) instead of the last one: a cadence that
        follows the speed (:class:`~gaitforge.engine.cadence.Cadence`). The key times, the step's T/2 and the
        start/stop rest scale with it (they are fractions of T); the thesis' key points, the lift and the foot
        pitches stay. ``base``: the parameters to plan with, a gait mode's (:mod:`~gaitforge.engine.modes`;
        default the gait's own). The steps already planned keep their own timing; each period and base
        keeps its own caches."""
        period = float(period)
        base = self._base_params if base is None else base
        key = (period, id(base))
        if key == self._timed_key:
            return
        self._timed[self._timed_key] = (self.params, self.timing, self._profiles, self._ends, self.end_basis)
        if key in self._timed:
            self.params, self.timing, self._profiles, self._ends, self.end_basis = self._timed[key]
        else:
            if len(self._timed) > 64:
                self._timed.clear()
            self.params = base if period == base.period else base.replace(period=period)
            self.timing = SwingTiming.from_fractions(period, self.params.key_times)
            self._profiles, self._ends, self.end_basis = {}, {}, None
        self._timed_key = key
        self.half_period = period / 2
        self.rest_time = self.params.start_time * period

    def profile(self, travel: float, turn: float = 0.0) -> SwingProfile:
        """The swing profile of a step with forward ``travel`` (m) and the commanded ``turn`` (rad, the step's
        planned yaw advance, without the heading feedback's); pitches scaled by travel / Ds (up to 1), the
        lift by :meth:`lift`. With ``extra["turn_flat"]`` = θ_f a turning step shorter than a full step
        lands and leaves flat: with g = min(1, travel/Ds) the pitches' gain is

            g·(1 − s·min(1, (1 − g)/b)),   s = min(1, |turn|/θ_f),   b = :data:`TURN_FLAT_BAND`,

        so a step of at most (1 − b)·Ds turning by θ_f or more is flat, and a full step keeps its pitches.
        Why (nao-simspark in rcssserver3d, ``-omni.json``, 60 s at 0.6 rad/s asked): walking forward
        while turning it held little of the turn on its toe and heel edges — at 0.1 / 0.15 / 0.2 m/s
        0.33 / 0.20–0.22 / 0.27 rad/s turned, with flat feet 0.45 / 0.42–0.48 / 0.36 — while full steps
        turned better pitched (0.3 m/s: 0.21–0.22, flat 0.13–0.14; at 0.25 m/s 0.27–0.29 either way).
        Pitches in between turned least (0.25 m/s with half the pitches: 0.17–0.18), hence the narrow band."""
        p = self.params
        gain = min(max(travel / p.step_length, 0.0), 1.0) if p.step_length > 0 else 0.0  # np.clip's, in floats
        if self.turn_flat is not None and turn:
            share = min(1.0, abs(turn) / self.turn_flat)
            gain *= 1.0 - share * min(1.0, (1.0 - gain) / TURN_FLAT_BAND)
        lift = self.lift(travel, turn)
        key = (round(travel, 9), round(gain, 9), round(lift, 12))
        if key not in self._profiles:
            if len(self._profiles) > 256:
                self._profiles.clear()
            kind = FastSwingProfile if p.smoothness == "C2" else SwingProfile
            self._profiles[key] = kind(
                self.foot, self.timing, travel, lift, gain * p.toe_off_pitch, gain * p.heel_strike_pitch,
                c2=p.smoothness == "C2",
            )  # fmt: skip
        return self._profiles[key]

    def lift(self, travel: float, turn: float = 0.0) -> float:
        """The swing's apex for a step with forward ``travel`` turning by ``turn``: the gait's ``lift`` h, or with
        ``extra["lift_slow"]`` = h₀ a lower swing for short steps forward or sideways,

            h = h₀ + (h − h₀)·s,   s = max(travel / (2·Ds), |turn| / θ_full) up to 1, s = 1 stepping back,

        (θ_full = :data:`FULL_LIFT_TURN`; the heading feedback's small turns do not count). Why: a fast gait's
        high swing pushes the walk backwards when its steps are short (nao-simspark in rcssserver3d, lift
        0.045 m: asked 0.05 m/s forwards it walked
        −0.093 m/s, with 0.02 m +0.042 m/s), while low swings turn less (0.29 against 0.40 rad/s asked 0.45)
        and fall stepping back (1 fall in 30 s at −0.25 m/s, against none)."""
        p = self.params
        slow = p.extra.get("lift_slow")
        if slow is None or p.step_length <= 0:
            return p.lift
        share = 1.0 if travel < 0 else min(max(travel / (2 * p.step_length), abs(turn) / FULL_LIFT_TURN), 1.0)
        return slow + (p.lift - slow) * share

    def plan_step(self, t0: float, step: Footstep, *, first: bool = False, last: bool = False,
                  recover: bool = False) -> HipSegment:  # fmt: skip
        """Plan the step that starts at ``t0``: its swing and its hip segment (which it returns).

        ``first``: the walk's first step, whose heel-off waits ``start_time·T``;
        ``last``: the stop step, whose hip comes to rest after it;
        ``recover``: the step after a landing moved in flight (:meth:`shift_swing`): the hip's toe-off
        keys are left out, since from where the moved foot left the hip they would have to be reached in
        τ1 (a 7 cm longer step asked 1.4 m/s of the hip); it moves to the step's end in one C² spline.
        """
        p = self.params
        delay = self.rest_time if first else 0.0
        rest = self.rest_time if last else 0.0
        frame = step.support
        start_world = self.hip_state(t0)
        sx, sy, _ = to_frame(start_world, frame)
        swing_rel = frame.relative(step.end)
        profile = self.profile(swing_rel.x - frame.relative(step.start).x, step.planned[2])
        self.feet[step.foot].start_swing(self._clear_swing(step, t0 + delay, profile))
        s = 1.0 if step.foot == "R" else -1.0  # +1: the left foot supports
        # How much wider than W the feet stand (signed toward the swing side) at the step's end.
        opening = swing_rel.y + s * self.width
        # The side step's part of it (2·a_y when this foot leads the side step, else 0) at the step's start
        # (what the last step opened, seen from the other foot) and end: the sway follows the side step only,
        # so a walk without one (straight, turning: their landings' mm of geometry) keeps the thesis' sway.
        lead = -s * step.advance[1] > 0  # the swing foot is on the side the step moves to
        side0 = 0.0 if first else -self._side_open
        side1 = 2.0 * step.advance[1] if lead and not last else 0.0
        self._side_open = side1
        t = self.timing
        k_toe, k_apex, end = delay + t.toe_off, delay + t.apex, delay + self.half_period + rest
        if last:
            x_end, y_end = self._rest_state(swing_rel)
            x_knots, x_values = [0.0, end], [sx[0], x_end[0]]
        else:
            x_end, y_end = self._periodic_end(step.advance[0], s)
            # The end key sits d_ys inside the support foot *relative to the point between the feet*: a side
            # step that opens the feet by e moves it e/2 along, so the next step's transfer is not e longer.
            # With extra.side_drift it also ends at the rate the sway's keys move (below): side-stepping is the sway
            # plus a steady drift (ending at the sway's rate, the drift stops and restarts each step: 8 m/s²
            # at 0.2 m/s). Not the default: the gaits tuned in rcssserver3d walk the square worse with it.
            drift = (side1 - side0) / (2 * self.half_period) if self.side_drift else 0.0
            y_end = (y_end[0] + opening / 2, y_end[1] + drift, y_end[2])
            if first:
                x_knots, x_values = [0.0, end], [sx[0], x_end[0]]
            else:
                r = step.advance[0] / p.step_length if p.step_length > 0 else 0.0
                x_knots, x_values = [0.0, k_toe, end], [sx[0], -p.d_xe * r, x_end[0]]
                if recover:
                    x_knots, x_values = [0.0, end], [sx[0], x_end[0]]
        spline = c2_spline if p.smoothness == "C2" else c1_spline  # C²: clamped_spline with end accelerations, fast
        x = spline(x_knots, x_values, (sx[1], x_end[1]), (sx[2], x_end[2]))
        # The sway keys about the point between the feet, which a side step moves uniformly through the step.
        shift = [0.0 if last else (side0 + (side1 - side0) * (k - delay) / self.half_period) / 2
                 for k in (k_toe, k_apex)]  # fmt: skip
        y_knots = [0.0, k_toe, k_apex, end]
        y_values = [sy[0], -s * p.d_ym + shift[0], -s * p.d_ye + shift[1], y_end[0]]
        if recover and not last:
            y_knots, y_values = [0.0, k_apex, end], [sy[0], y_values[2], y_end[0]]
        y = spline(y_knots, y_values, (sy[1], y_end[1]), (sy[2], y_end[2]))
        yaw = ZERO_TRACK
        self.segment = HipSegment(t0, end, frame, x, y, yaw)
        self.standing = False
        return self.segment

    def _clear_swing(self, step: Footstep, t0: float, profile: SwingProfile) -> FootSwing:
        """The swing, bulged outwards in mid-air as much as needed (2.5 mm at a time, up to 4 cm) for its
        sole to keep ``min_gap`` from the support sole all the way (a turning foot's heel or toe would
        otherwise sweep across the other foot)."""
        plain = FootSwing(step, t0, profile)
        if abs(plain.yaw0) < 1e-9 and abs(plain.yaw1) < 1e-9:
            # Parallel feet: the swing's sideways motion is monotone from lift-off to landing, so the
            # soles are never closer in between than at its ends (where the footsteps put them).
            return plain
        other = "R" if step.foot == "L" else "L"
        support = corner_list(self.foot, step.support, other)
        outward = 1.0 if step.foot == "L" else -1.0
        tau = t0 + self._air_samples(profile.timing)
        if self._clearly_apart(plain, tau[1:-1], step, support, self.min_gap - 1e-9):
            return plain  # what the sideways test below would decide (the gaps' smallest need is at most this)

        def gaps(ankle: np.ndarray, yaw: np.ndarray) -> list[float]:
            poses = (Pose2(x, y, w) for (x, y, _), w in zip(ankle.tolist(), yaw.tolist()))
            soles = (corner_list(self.foot, pose, step.foot) for pose in poses)
            return [sole_gap(support, sole) for sole in soles]

        ankle, yaw = plain.plan_view(tau)  # one evaluation for the ends' gaps and the sideways test
        # The test needs min(min_gap, the ends' gaps) − 1e-9; the bound holding for min_gap − 1e-9 (the most it
        # can need) decides it without the ends' gaps, which the footsteps usually keep at min_gap or more.
        inner = ankle[1:-1], yaw[1:-1]
        if self._apart_sideways(*inner, step, support, self.min_gap - 1e-9):
            return plain
        ends = gaps(ankle[::12], yaw[::12])
        if min(ends) < self.min_gap and self._apart_sideways(*inner, step, support, min(ends) - 1e-9):
            return plain
        current = gaps(ankle, yaw)
        # At lift-off and landing the soles are where the footsteps put them; in between keep at least that.
        need = min(self.min_gap, current[0], current[-1]) - 1e-9
        swing = plain
        for k in range(1, 17):
            if current is None:
                current = gaps(*swing.plan_view(tau))
            if min(current[1:-1]) >= need:
                return swing
            swing, current = FootSwing(step, t0, profile, bulge=outward * 0.0025 * k), None
        return swing

    def _air_samples(self, timing: SwingTiming) -> np.ndarray:
        """13 times from toe-off to heel strike, local (``np.linspace``'s, kept per timing)."""
        if self._air_grid is None or self._air_grid[0] is not timing:
            self._air_grid = (timing, np.linspace(timing.toe_off, timing.heel_strike, 13))
        return self._air_grid[1]

    def _apart_sideways(self, ankle: np.ndarray, yaw: np.ndarray, step: Footstep, support: list,
                        need: float) -> bool:  # fmt: skip
        """Whether the swing's sole (at ankle positions ``ankle``, headings ``yaw``) keeps at least ``need``
        (+1e-12) from the support sole (corners ``support``) along the support foot's sideways axis alone.
        That axis is one of the separating-axis test's edge normals, so the separation along it is a lower
        bound of :func:`~gaitforge.engine.footsteps.sole_gap`: when it holds, the full test (13 soles) would
        pass too, and is skipped."""
        side = 1.0 if step.foot == "L" else -1.0  # the swing is on the support's +y side if left
        sy, cy = math.sin(step.support.yaw), math.cos(step.support.yaw)
        nx, ny = -sy * side, cy * side  # outward from the support foot, toward the swing
        reach = max(x * nx + y * ny for x, y in support)
        xs, ys = self._sole_corners(step.foot)
        c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
        proj = (xs * c - ys * s + ankle[:, :1]) * nx + (xs * s + ys * c + ankle[:, 1:2]) * ny
        return bool((proj.min(axis=1) - reach).min() >= need + 1e-12)

    def _clearly_apart(self, swing: FootSwing, tau: np.ndarray, step: Footstep, support: list, need: float) -> bool:
        """:meth:`_apart_sideways` for a plain swing (no bulge, offset or warp) at ``tau``, decided only where it
        is clear: with a margin of 1e-9 m, far beyond what rounding can move it.

        The swing's frame has the support foot's heading ψ, so along the support's sideways axis n the ankle
        lies at n·(frame origin) + side·l(τ) (the forward travel is along ψ, normal to n), with l = lateral·b(τ)
        and b the blend; a sole corner (x_k, y_k) at the foot's heading ψ + φ(τ), φ = yaw0 + (yaw1 − yaw0)·b,
        adds side·(x_k sin φ + y_k cos φ). That is the same projection without the world coordinates (whose
        rounding, at metres from the origin, is ≈ 1e-15 m) and without the profile's x, z and pitch."""
        side = 1.0 if step.foot == "L" else -1.0
        sy, cy = math.sin(step.support.yaw), math.cos(step.support.yaw)
        nx, ny = -sy * side, cy * side
        reach = max(x * nx + y * ny for x, y in support)
        enough = need + 1e-12 + 1e-9 + reach - (swing.frame.x * nx + swing.frame.y * ny)  # what side·(l + ...) needs
        if self._swing_bound(swing, step.foot, side) >= enough:
            return True
        blend = swing.blend(tau - swing.t0)
        phi = swing.yaw0 + (swing.yaw1 - swing.yaw0) * blend
        xs, ys = self._sole_corners(step.foot)
        along = xs * np.sin(phi)[:, None] + ys * np.cos(phi)[:, None] + (swing.lateral * blend)[:, None]
        lowest = float(along.min()) if side > 0 else -float(along.max())
        return lowest >= enough

    def _swing_bound(self, swing: FootSwing, foot: str, side: float) -> float:
        """A lower bound of side·(l + x_k sin φ + y_k cos φ) over the whole swing, in plain floats: b runs in [0, 1]
        and φ between yaw0 and yaw1, so the lateral part is at least min(0, side·lateral) and each corner's
        f(φ) = side·(x sin φ + y cos φ), whose |f″| = |f| ≤ R = |(x, y)|, lies above its chord less R·w²/8
        (w = |yaw1 − yaw0|), the chord above the smaller end value."""
        a, b = swing.yaw0, swing.yaw1
        sa, ca, sb, cb = math.sin(a), math.cos(a), math.sin(b), math.cos(b)
        sag = (b - a) ** 2 / 8.0
        xs, ys = self._sole_corners(foot)
        worst = min(min(side * (x * sa + y * ca), side * (x * sb + y * cb)) - math.hypot(x, y) * sag
                    for x, y in zip(xs.tolist(), ys.tolist()))  # fmt: skip
        return min(0.0, side * swing.lateral) + worst

    def _sole_corners(self, foot: str) -> tuple[np.ndarray, np.ndarray]:
        """The sole's corners (x, y) in the ankle's frame of ``foot`` (as ``corner_list`` places them), kept."""
        corners = self._corners.get(foot)
        if corners is None:
            f = self.foot
            out = f.lateral_offset if foot == "L" else -f.lateral_offset
            corners = self._corners[foot] = (np.array([-f.heel, -f.heel, f.toe, f.toe]),
                                             np.array([out - f.width / 2, out + f.width / 2] * 2))  # fmt: skip
        return corners

    def shift_swing(self, foot: str, offset, landing: Pose2) -> None:
        """Re-plan ``foot``'s swing in flight: ``offset`` (t -> (n, 2) world, C², held after the heel strike,
        e.g. :class:`~gaitforge.engine.step_adjust.SwingShift`) is added to its path, which now lands at
        ``landing`` (the planned landing plus the held offset; the next step starts from it)."""
        track = self.feet[foot]
        if track.swing is None:
            return
        track.swing.offset = offset
        track.pose = landing

    def _periodic_end(self, advance_x: float, sign: float) -> tuple[State, State]:
        """:func:`~gaitforge.engine.hip_track.periodic_end_state` for this gait, cached by the advance (a walk
        repeats a few)."""
        key = (round(advance_x, 12), sign)
        cached = self._ends.get(key)
        if cached is None:
            if len(self._ends) > 1024:
                self._ends.clear()
            cached = self._ends[key] = self._periodic_end_linear(advance_x, sign)
        return cached

    def _periodic_end_linear(self, advance_x: float, sign: float) -> tuple[State, State]:
        """:func:`~gaitforge.engine.hip_track.periodic_end_state` without a spline per advance: the periodic
        spline is linear in its values, so x's rate and curvature at T/2 are v₀·B₀ + v₁·B₁ with B the splines
        of the values (1, 0, 1) and (0, 1, 0) (built once); y's do not depend on the advance. Equal to
        rounding."""
        p = self.params
        if self.end_basis is None:
            self.end_basis = end_basis(p, self.width)
        (d0, dd0), (d1, dd1), y1, y2 = self.end_basis
        ds = p.step_length
        r = advance_x / ds if ds > 0 else 0.0
        xs, xe = p.d_xs * r, p.d_xe * r
        v0, v1 = xs - advance_x, -xe - 2 * p.key_times[0] * advance_x
        x_state = (xs, v0 * d0 + v1 * d1 + 2 * advance_x / p.period, v0 * dd0 + v1 * dd1)
        return x_state, (-sign * p.d_ys, sign * y1, sign * y2)

    def _rest_state(self, landing: Pose2) -> tuple[State, State]:
        """Rest over the middle of the two ankles (support at 0, swing at ``landing``), support frame."""
        return (landing.x / 2, 0.0, 0.0), (landing.y / 2, 0.0, 0.0)

    def finish_stop(self) -> None:
        """After the stop step: stand still where the hip came to rest."""
        end = self.segment.t1
        (x, _, _), (y, _, _), (yaw, _, _) = self.hip_state(end)
        self.segment = self._rest_segment(end, Pose2(x, y, yaw))
        self.standing = True

    # -- evaluation ----------------------------------------------------------------------
    def evaluate(self, t: np.ndarray) -> PatternFrame:
        """The pattern at times ``t`` inside the current step."""
        t = np.asarray(t, dtype=float)
        t = t.reshape(1) if t.ndim == 0 else t  # np.atleast_1d's, without its Python layer
        hip = np.empty((t.size, 3))
        hip[:, 0], hip[:, 1] = self.segment.evaluate_xy(t)
        hip[:, 2] = self.params.hip_height
        la, lyaw, lp, lc = self.feet["L"].evaluate(t)
        ra, ryaw, rp, rc = self.feet["R"].evaluate(t)
        # The trunk's heading bisects the feet's at every instant: each leg then turns its foot by
        # the same angle, toes out, which the Nao's shared HipYawPitch motor can give exactly.
        hyaw = lyaw + 0.5 * np.arctan2(np.sin(ryaw - lyaw), np.cos(ryaw - lyaw))
        return PatternFrame(t, hip, hyaw, la, ra, lyaw, ryaw, lp, rp, lc, rc)
