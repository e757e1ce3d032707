"""The walk engine's preview-control pattern: the hip from ZMP preview control, re-planned at every step.

The thesis' splines (:mod:`gaitforge.engine.pattern`) plan the hip through key points and are then
judged by the ZMP; this pattern plans it from the ZMP (Kajita et al. 2003), online. At each step
boundary t₀ (:meth:`PreviewPattern.plan_step`):

1. **The footsteps it knows**: the step just planned from the current command, and the next ones at
   the same command by a copy of the engine's footstep planner (its limits; a stop: slow down, then the
   stop step) over the preview window (:func:`upcoming_steps`); when the command changes mid-step, the
   rest of the step is re-planned once from then (:meth:`PreviewPattern.follow`), unless the engine
   re-times the swing (``extra["max_joint_speed"]``): it re-times only a table made at a step's start, so
   such a gait re-plans at step boundaries only.
2. **A ZMP reference inside the feet** (:func:`zmp_waypoints`): each foot's contact at any time
   follows the swing's key times (heel-off, toe-off τ₁, heel strike τ₃ = T/2, flat τ₄; F flat, T on
   the toe edge, S in the air, H on the heel edge); the support region is the convex hull of the
   contacts (the judge's edge contacts, :mod:`gaitforge.plan.support_region`, with the soles turned
   as the feet are). At each key time the reference passes the point deepest inside both the region
   before and the region after (the Chebyshev centre of their intersection,
   :func:`~gaitforge.plan.zmp_reference.deepest_inside`), in single support the stance sole's centre
   for the middle of the phase, joined by minimum-jerk moves s(τ) = 10τ³ − 15τ⁴ + 6τ⁵: each phase's
   region is convex and holds both ends of each move, so the reference stays inside the soles in
   single support and moves from sole to sole in double support.
   From standing it starts at the standing ZMP (the CoM), with a consistent start: the counter-swing
   a·sin²(πt/t_h) over the wait before the first heel-off, a chosen so that the reference's capture point
   ω∫e^{−ωs}p(s)ds is the resting CoM (:func:`~gaitforge.plan.zmp_reference.rest_consistent`);
   the stop ends at the rest point over the middle of the ankles ``settle/2`` after the last foot
   is flat.
3. **The CoM from the preview controller** (:func:`~gaitforge.plan.preview.preview_continue`): per
   horizontal axis Kajita et al. 2003's cart-table model, its exact discretisation with the jerk u held
   over each dt, and their preview control law (the gains' derivation: :mod:`gaitforge.plan.preview`)::

       p = x − (z_c/g)·ẍ,   x_{k+1} = A x_k + b u_k,   p_k = c x_k,
       u_k = −G_i Σ_{i≤k} e_i − G_x x_k − Σ_{j=1..N} G_d(j) p^ref_{k+j}     (the preview control law)

   at the gait's ``dt`` over a 1.6 s preview (``extra["preview_horizon"]``), gains once per (z_c, dt)
   (:func:`~gaitforge.plan.preview.preview_gains`, cached by value). The controller runs on from its state at
   t₀ (CoM position, velocity and acceleration, and the error sum), so the CoM is C² at every join whatever
   the command did; only its jerk jumps. With the jerk constant over each dt the CoM is an exact piecewise cubic.
4. **The hip** is the CoM less the standing robot's CoM offset from the hip centre, turned with the
   trunk's heading ψ (the feet's bisector, C²): h = x_CoM − R(ψ)·o, o and z_c from the multibody
   model of the standing robot (:func:`standing_com`), o's forward part trimmed by the gait's
   ``extra["preview_com_trim"]`` (m, default 0): the hip, and with it the body, is held that much further
   back over the planned ZMP. The walking robot's CoM is not the standing model's (the legs swing, the
   servos lag), and on ``nao`` in MuJoCo a 2 cm trim takes a 3 N·s push from behind 0 → 7 of 10
   (docs/balance.md, session 15). The stop blends the CoM's small remaining
   motion into rest with a quintic q(s) = a₃s³ + a₄s⁴ + a₅s⁵ (zero with its first two derivatives
   where it starts, cancelling the CoM's position error, velocity and acceleration at the end), so the
   walk comes to stand C².

The swing foot, the step timing and the footsteps are the spline pattern's (:class:`PatternGenerator`),
and the legs come from the engine's same leg IK; only the hip differs.
"""

from __future__ import annotations

import copy
import dataclasses
import math

import numpy as np
from scipy.interpolate import PPoly

from gaitforge.engine.cartesian import to_cartesian
from gaitforge.engine.command import STOP, WalkCommand
from gaitforge.engine.extra_keys import Number, check_settings, read_settings
from gaitforge.engine.footsteps import ORIGIN, Footstep, FootstepPlanner, Pose2, corner_list
from gaitforge.engine.pattern import ZERO_TRACK, HipSegment, PatternFrame, PatternGenerator
from gaitforge.plan.params import GaitParams
from gaitforge.plan.preview import HORIZON, preview_continue, preview_gains
from gaitforge.plan.zmp_reference import SETTLE, DeepestPoints, ZmpReference, convex_hull, rest_consistent
from gaitforge.robot.schema import Foot, Robot

#: Where an error in the gait's settings of this stage says it is.
WHERE = "preview pattern: extra"

#: Fraction of a flat single support over which the reference moves to and from the sole's centre.
SS_SHIFT = 0.3


@dataclasses.dataclass(frozen=True)
class PreviewSettings:
    """What a gait file may set of the preview pattern (its ``extra``, :data:`KEYS`)."""

    com_trim: float = 0.0  # m, the CoM's offset ahead of the hip trimmed by it (module docstring, 4)
    horizon: float = HORIZON  # s, the preview window of the controller (module docstring, 3)
    ss_shift: float = SS_SHIFT  # share of a flat single support the reference takes to and from the sole's centre

    def __post_init__(self) -> None:
        check_settings(self, KEYS, WHERE)


#: The gait file's keys (``extra``): the CoM trim |x| ≤ 0.1 m, the preview window 0.2–5 s (Kajita's gains fade
#: within about 1 s at Nao's height; much shorter and the controller no longer sees the next foot), the single
#: support's shift in (0, 0.45] (the two waypoints at the sole's centre stay apart, and apart from the key times).
KEYS = (Number("preview_com_trim", "com_trim", -0.1, high=0.1, what="the CoM's trim ahead of the hip (m)"),
        Number("preview_horizon", "horizon", 0.2, high=5.0, what="the preview window (s)"),
        Number("preview_ss_shift", "ss_shift", 0.0, closed=False, high=0.45,
               what="the share of a single support the reference takes to reach the sole's centre"))


@dataclasses.dataclass(frozen=True)
class TimedStep:
    """A footstep with its heel-off time: ``foot`` leaves ``start`` at ``heel_off`` and lands at ``end``."""

    foot: str
    start: Pose2
    end: Pose2
    heel_off: float


def upcoming_steps(planner: FootstepPlanner, step: Footstep, command: WalkCommand,
                   stop_from: tuple[float, float, float], count: int) -> list[tuple[Footstep, bool]]:  # fmt: skip
    """The ``count`` footsteps after ``step`` at the same ``command`` (a copy of ``planner``: the engine's is
    untouched), each with True for the stop step; a stop first slows within ``stop_from`` as the engine does."""
    scratch = copy.copy(planner)
    swing = "L" if step.foot == "R" else "R"
    poses = {step.foot: step.end, swing: step.support}
    out: list[tuple[Footstep, bool]] = []
    for _ in range(count):
        stop = command.stop and all(abs(a) <= d + 1e-9 for a, d in zip(scratch.advance, stop_from))
        other = "L" if swing == "R" else "R"
        use = STOP if stop else (WalkCommand() if command.stop else command)
        nxt = scratch.next_step(swing, poses[other], poses[swing], use)
        out.append((nxt, stop))
        poses[swing], swing = nxt.end, other
        if stop:
            break
    return out


def contact_points(foot: Foot, side: str, code: str, pose: Pose2) -> list[tuple[float, float]]:
    """Where a foot touches the floor: the sole's corners (F), its toe edge (T), its heel edge (H), none (S)."""
    corners = corner_list(foot, pose, side)  # heel-inner, heel-outer, toe-outer, toe-inner
    return {"F": corners, "T": corners[2:], "H": corners[:2]}.get(code, [])


class ContactPlan:
    """Both feet's contacts over known steps (in heel-off order), from the swing's key times; the regions are
    kept in ``hulls`` by the contacts (codes and poses), which the pattern shares between its plans."""

    def __init__(self, foot: Foot, timing, steps: list[TimedStep], rest: dict[str, Pose2],
                 hulls: dict | None = None) -> None:  # fmt: skip
        self.foot, self.steps = foot, steps
        self.keys = (timing.toe_off, timing.heel_strike, timing.flat)
        self.rest = {f: next((s.start for s in steps if s.foot == f), rest[f]) for f in ("L", "R")}
        self._regions: dict[float, tuple] = {}
        self.hulls = {} if hulls is None else hulls
        self._own = {f: [s for s in steps if s.foot == f] for f in ("L", "R")}  # each foot's steps, in order

    def contact(self, side: str, t: float) -> tuple[str, Pose2]:
        """(code, pose) of foot ``side`` at time ``t``."""
        pose = self.rest[side]
        toe_off, strike, flat = self.keys
        for s in self._own[side]:
            if t < s.heel_off:
                continue
            tau = t - s.heel_off
            if tau < flat:
                return ("T", s.start) if tau < toe_off else ("S", s.end) if tau < strike else ("H", s.end)
            pose = s.end
        return "F", pose

    def region(self, t: float) -> tuple[np.ndarray, Pose2, np.ndarray | None, tuple]:
        """The support region at ``t`` (CCW hull), the left foot's pose, in a flat single support the sole's centre
        (its corners' mean; None otherwise) and the contacts it comes from (kept by ``t``: a key time's region
        after is the next one's region before)."""
        if t not in self._regions:
            key = (self.contact("L", t), self.contact("R", t))
            if key not in self.hulls:
                if len(self.hulls) > 4096:
                    self.hulls.clear()
                points = [p for side, (code, pose) in zip("LR", key)
                          for p in contact_points(self.foot, side, code, pose)]  # fmt: skip
                hull = convex_hull(points)
                single = len(points) == 4 and any(code == "F" for code, _ in key)
                centre = np.mean(hull, axis=0) if single else None
                self.hulls[key] = (hull, key[0][1], centre, key)
            self._regions[t] = self.hulls[key]
        return self._regions[t]

    def events(self) -> list[float]:
        """Every key time (heel-off, toe-off, heel strike and flat of every step), sorted."""
        return sorted({round(s.heel_off + k, 9) for s in self.steps for k in (0.0, *self.keys)})


def zmp_waypoints(contacts: ContactPlan, deepest: DeepestPoints, t0: float, start: np.ndarray,
                  finish: np.ndarray | None, settle: float,
                  ss_shift: float = SS_SHIFT) -> tuple[list[float], list[np.ndarray]]:  # fmt: skip
    """The reference's waypoints from ``t0`` (module docstring, 2): ``start`` at t₀ (the cart's ZMP now)
    unless a key time falls there, the deepest point of the regions before and after each key time,
    the sole's centre in a flat single support from ``ss_shift`` of it to ``1 − ss_shift`` (also the one under
    way at t₀, so a re-plan mid-step keeps it); ``finish`` (the rest point) ``settle/2`` after the last key."""
    every = contacts.events()
    events = every[max(0, sum(e <= t0 + 1e-9 for e in every) - 1):]  # from the key time at or before t0
    times, points = [], []
    for i, e in enumerate(events):
        before = (events[i - 1] + e) / 2 if i else (t0 + e) / 2 if e > t0 + 1e-9 else e - 1e-6
        after = (e + events[i + 1]) / 2 if i + 1 < len(events) else e + 1e-6
        region_before, _, _, key_before = contacts.region(before)
        region_after, left, centre, key_after = contacts.region(after)
        times.append(e)
        points.append(deepest(left, region_before, region_after, key=(key_before, key_after)))
        if centre is not None and i + 1 < len(events):
            span = events[i + 1] - e
            times += [e + ss_shift * span, events[i + 1] - ss_shift * span]
            points += [centre, centre]
    at_t0 = [p for t, p in zip(times, points) if abs(t - t0) <= 1e-9]
    ahead = [k for k, t in enumerate(times) if t > t0 + 1e-9]
    times, points = [t0] + [times[k] for k in ahead], [at_t0[0] if at_t0 else start] + [points[k] for k in ahead]
    if finish is not None:
        times.append((events[-1] if events else t0) + settle / 2)
        points.append(np.asarray(finish, dtype=float))
    return times, points


_OFFSETS: dict[tuple, tuple[np.ndarray, float]] = {}


def standing_com(robot: Robot, params: GaitParams, width: float) -> tuple[np.ndarray, float]:
    """The standing robot's CoM offset (2,) from the hip centre (in the hip's heading frame) and its height z_c
    (m), from the multibody model (:func:`~gaitforge.stability.zmp.trajectory_zmp`); cached per robot and gait."""
    from gaitforge.stability.zmp import trajectory_zmp  # noqa: PLC0415 - the link models, once per robot

    key = (robot.name, repr(robot.leg_geometry()), params.hip_height, float(width))
    if key not in _OFFSETS:
        stand = PatternGenerator(params, robot.leg_geometry().foot, width)
        traj = to_cartesian(robot, stand.evaluate(params.dt * np.arange(3)))
        com = trajectory_zmp(robot, traj).com[0]
        _OFFSETS[key] = (np.asarray(com[:2] - traj.hip[0, :2], dtype=float), float(com[2]))
    return _OFFSETS[key][0].copy(), _OFFSETS[key][1]


class BlendedTrack:
    """A CoM axis ``base`` (PPoly, local time) plus the stop's quintic q over [``t_s``, ``t_s + span``]
    (zero with its rate and acceleration at ``t_s``; ``coeffs`` = (a₃, a₄, a₅) in s = (τ − t_s)/span)."""

    def __init__(self, base: PPoly, t_s: float, span: float, coeffs: np.ndarray) -> None:
        self.base, self.t_s, self.span, self.coeffs = base, float(t_s), float(span), np.asarray(coeffs)

    def __call__(self, tau, nu: int = 0):
        tau = np.asarray(tau, dtype=float)
        s = np.clip((tau - self.t_s) / self.span, 0.0, 1.0)
        a3, a4, a5 = self.coeffs
        q = (a3 * s**3 + a4 * s**4 + a5 * s**5, 3 * a3 * s**2 + 4 * a4 * s**3 + 5 * a5 * s**4,
             6 * a3 * s + 12 * a4 * s**2 + 20 * a5 * s**3, 0.0)[min(nu, 3)]  # fmt: skip
        return self.base(tau, nu) + q / self.span**nu


class Spliced:
    """A CoM axis that follows ``old`` before ``split`` (local time) and ``new`` (its time from ``split``) after."""

    def __init__(self, old, new, split: float) -> None:
        self.old, self.new, self.split = old, new, float(split)

    def __call__(self, tau, nu: int = 0):
        tau = np.asarray(tau, dtype=float)
        before = tau < self.split
        if before.all():  # one side only (a step's start, the rest of a step): evaluate that one
            return self.old(tau, nu)
        if not before.any():
            return self.new(np.maximum(tau - self.split, 0.0), nu)
        return np.where(before, self.old(tau, nu), self.new(np.maximum(tau - self.split, 0.0), nu))


def rest_blend(base: PPoly, duration: float, span: float, target: float) -> BlendedTrack:
    """``base`` brought to rest at ``target`` at ``duration``: q(1) = target − x(D), q'(1) = −x'(D)·span,
    q''(1) = −x''(D)·span² (s-derivatives), solved for (a₃, a₄, a₅)."""
    end = [float(base(duration, nu)) for nu in range(3)]
    rhs = np.array([target - end[0], -end[1] * span, -end[2] * span**2])
    coeffs = np.linalg.solve(np.array([[1.0, 1.0, 1.0], [3.0, 4.0, 5.0], [6.0, 12.0, 20.0]]), rhs)
    return BlendedTrack(base, duration - span, span, coeffs)


class PreviewPattern(PatternGenerator):
    """The spline pattern's feet and timing with the hip from ZMP preview control (module docstring)."""

    def __init__(self, robot: Robot, params: GaitParams, foot: Foot, width: float, start_pose: Pose2 = ORIGIN,
                 min_gap: float = 0.0, horizon: float | None = None, settle: float = SETTLE) -> None:  # fmt: skip
        self.settings = read_settings(PreviewSettings, params.extra, KEYS, WHERE)
        self.com_offset, z_c = standing_com(robot, params, width)
        self.com_offset[0] += self.settings.com_trim
        self.gains = preview_gains(z_c, params.dt, self.settings.horizon if horizon is None else horizon)
        self.settle = max(float(settle), params.start_time * params.period)
        self.deepest = DeepestPoints()
        self.hulls: dict[tuple, tuple] = {}  # the support regions by their contacts (ContactPlan), over the walk
        # The engine re-times the swing (extra.max_joint_speed) only in a table made at a step's start: a re-plan
        # in flight would swap the re-timed swing for the plan's, a jump of the swing leg's joints (K1 at
        # 0.66 m/s in rcssservermj fell in the first cycle of every stop so, docs/rcss.md).
        self.follows_in_flight = "max_joint_speed" not in params.extra
        super().__init__(params, foot, width, start_pose, min_gap)

    def window_steps(self, first: bool) -> int:
        """How many steps after the current one the preview window reaches."""
        span = (self.rest_time if first else 0.0) + self.half_period + self.gains.horizon
        return int(math.ceil(span / self.half_period))  # the last one's heel-off at or past the window's end

    def upcoming(self, planner: FootstepPlanner, step: Footstep, command: WalkCommand,
                 stop_from: tuple[float, float, float], first: bool) -> list[tuple[Footstep, bool]]:  # fmt: skip
        """The footsteps after ``step`` at ``command`` over the window (:func:`upcoming_steps`), remembered as the
        command the step is planned for."""
        self._planned_for, self._followed = command, False
        return upcoming_steps(planner, step, command, stop_from, self.window_steps(first))

    def follow(self, now: float, planner: FootstepPlanner, step: Footstep, command: WalkCommand,
               stop_from: tuple[float, float, float]) -> bool:  # fmt: skip
        """Once per step, when the command differs from the one the step was planned for: re-plan its rest from
        ``now`` for the footsteps after it at the new command (:meth:`replan`), so the preview sees them half a
        step earlier. True when re-planned (the engine then solves the step's IK again); never for a gait whose
        swing the engine re-times (:attr:`follows_in_flight`)."""
        if self._followed or not self.follows_in_flight or command == self._planned_for:
            return False
        self._followed = True
        return self.replan(now, upcoming_steps(planner, step, command, stop_from, self.window_steps(False)))

    # -- state ---------------------------------------------------------------------------
    def reset(self, pose: Pose2) -> None:
        super().reset(pose)
        self.segment = self._rest_segment(0.0, self._com_at(pose))
        self._sums: tuple[float, np.ndarray] | None = None  # (start, Σe after each sample) of the last run
        self._previous: TimedStep | None = None
        self._base: list[TimedStep] = []
        self._last = False
        self._planned_for, self._followed = WalkCommand(), False
        self.reference: tuple[float, ZmpReference] | None = None

    def _com_at(self, hip: Pose2) -> Pose2:
        """The CoM over the hip pose ``hip`` (x, y, heading)."""
        c, s = math.cos(hip.yaw), math.sin(hip.yaw)
        o = self.com_offset
        return Pose2(hip.x + c * o[0] - s * o[1], hip.y + s * o[0] + c * o[1], hip.yaw)

    def finish_stop(self) -> None:
        """After the stop step: stand where the CoM came to rest (the hip over the middle of the ankles)."""
        end = self.segment.t1
        (x, _, _), (y, _, _), _ = self.segment.state(end)
        self.segment = self._rest_segment(end, Pose2(x, y, 0.0))
        self.standing = True
        self._sums, self._previous, self._last = None, None, False

    # -- planning ------------------------------------------------------------------------
    def plan_step(self, t0: float, step: Footstep, *, first: bool = False, last: bool = False,
                  recover: bool = False, upcoming: list[tuple[Footstep, bool]] | tuple = ()) -> HipSegment:  # fmt: skip
        """Plan the step that starts at ``t0``: its swing (the spline pattern's) and the CoM over it from the
        preview controller, for the reference of this step and the ``upcoming`` ones (:func:`upcoming_steps`).
        A landing the step stabiliser moved in flight is the reference's support sole from this step on (the
        controller then takes the CoM over it within the step); ``recover`` is the spline hip's and has no use
        here: moving the CoM's start with the foot as well (blended over the step, tried) puts it behind the
        moved foot in mid-step, not ahead."""
        delay = self.rest_time if first else 0.0
        frame = step.support
        profile = self.profile(frame.relative(step.end).x - frame.relative(step.start).x,
                               step.planned[2])
        self.feet[step.foot].start_swing(self._clear_swing(step, t0 + delay, profile))
        duration = delay + self.half_period + (self.settle if last else 0.0)
        current = TimedStep(step.foot, step.start, step.end, t0 + delay)
        self._landed(step)
        self._base = ([] if self._previous is None else [self._previous]) + [current]
        self._previous, self._last = current, last
        self.segment = self._plan_from(t0, duration, () if last else upcoming, lead=delay if first else 0.0)
        self.standing = False
        return self.segment

    def _landed(self, step: Footstep) -> None:
        """The last step remembered where it landed (``step``'s support), which the step stabiliser may have moved
        in flight from where it was planned: the reference's support sole is then the real one."""
        last = self._previous
        if last is not None and last.foot != step.foot and last.end != step.support:
            self._previous = dataclasses.replace(last, end=step.support)

    def replan(self, now: float, upcoming: list[tuple[Footstep, bool]]) -> bool:
        """Re-plan the rest of the current step from ``now`` for new ``upcoming`` footsteps (a command changed
        mid-step): the controller goes on from its state now (C²); the step's own footstep stays. Not in the
        stop step nor outside a step; True when re-planned."""
        seg = self.segment
        if self.standing or self._last or not seg.t0 < now < seg.t1 - 1e-9:
            return False
        rest = self._plan_from(now, seg.t1 - now, upcoming, lead=0.0)
        x, y = (Spliced(old, new, now - seg.t0) for old, new in ((seg.x, rest.x), (seg.y, rest.y)))
        self.segment = HipSegment(seg.t0, seg.duration, ORIGIN, x, y, ZERO_TRACK)
        return True

    def _plan_from(self, t0: float, duration: float, upcoming, lead: float) -> HipSegment:
        """The CoM from ``t0`` for ``duration`` s: the reference of the known steps and the upcoming ones."""
        steps = list(self._base)
        heel_off = steps[-1].heel_off
        for k, (nxt, _) in enumerate(upcoming, start=1):
            steps.append(TimedStep(nxt.foot, nxt.start, nxt.end, heel_off + k * self.half_period))
        stopping = self._last or any(stop for _, stop in upcoming)
        now = np.array(self.segment.state(t0)[:2]).T  # (3, 2): x, ẋ, ẍ of the CoM's two axes
        reference = self._reference(t0, steps, now, stopping, lead)
        self.reference = (t0, reference)
        return self._track(t0, duration, reference, now, self._last)

    def _reference(self, t0: float, steps: list[TimedStep], now: np.ndarray, stopping: bool,
                   lead: float) -> ZmpReference:  # fmt: skip
        """The ZMP reference (local time from ``t0``) over the known steps; from standing, the consistent start."""
        rest = {side: self.feet[side].pose for side in ("L", "R")}
        contacts = ContactPlan(self.foot, self.timing, steps, rest, self.hulls)
        finish = self._rest_point(contacts) if stopping else None
        start = self.gains.c @ now  # the cart's ZMP now
        times, points = zmp_waypoints(contacts, self.deepest, t0, start, finish, self.settle, self.settings.ss_shift)
        reference = ZmpReference(np.array(times) - t0, np.array(points), np.full(len(times), np.nan))
        if lead <= 0.0:
            return reference
        grid = self.gains.dt * np.arange(int(math.ceil((times[-1] - t0 + self.gains.horizon) / self.gains.dt)) + 1)
        amplitude = rest_consistent(grid, reference(grid), now[0], self.gains.omega, lead)
        return dataclasses.replace(reference, lead=lead, lead_amplitude=(float(amplitude[0]), float(amplitude[1])))

    def _rest_point(self, contacts: ContactPlan) -> np.ndarray:
        """The CoM's rest point after the last known step: over the middle of the two ankles, as the engine stands."""
        late = max(s.heel_off for s in contacts.steps) + 10.0
        left, right = contacts.contact("L", late)[1], contacts.contact("R", late)[1]
        yaw = left.yaw + math.atan2(math.sin(right.yaw - left.yaw), math.cos(right.yaw - left.yaw)) / 2
        com = self._com_at(Pose2((left.x + right.x) / 2, (left.y + right.y) / 2, yaw))
        return np.array([com.x, com.y])

    def _error_at(self, t: float) -> np.ndarray:
        """The controller's error sum Σe at ``t``: after the last run's samples before ``t`` (0 standing)."""
        if self._sums is None:
            return np.zeros(2)
        start, sums = self._sums
        k = int(math.ceil((t - start) / self.gains.dt - 1e-9))
        return sums[min(max(k, 1), len(sums)) - 1]

    def _track(self, t0: float, duration: float, reference: ZmpReference, now: np.ndarray, last: bool) -> HipSegment:
        """The CoM over [t0, t0 + duration] from the controller's state ``now``; the stop blended into rest."""
        gains = self.gains
        n = max(1, int(math.ceil(duration / gains.dt - 1e-9)))
        values = reference(gains.dt * np.arange(n + gains.n_preview + 1))
        run, sums = preview_continue(gains, values, n, now, self._error_at(t0))
        self._sums = (t0, sums)
        axes = run.axes()
        if last:
            span = min(0.5, self.settle / 2)
            final = reference.points[-1]
            axes = [rest_blend(axes[axis], duration, span, float(final[axis])) for axis in range(2)]
        return HipSegment(t0, duration, ORIGIN, axes[0], axes[1], ZERO_TRACK)

    # -- evaluation ----------------------------------------------------------------------
    def evaluate(self, t: np.ndarray) -> PatternFrame:
        """The pattern at times ``t`` inside the current step: the hip is the CoM less R(ψ)·o."""
        frame = super().evaluate(t)
        c, s = np.cos(frame.hip_yaw), np.sin(frame.hip_yaw)
        o = self.com_offset
        frame.hip[:, 0] -= c * o[0] - s * o[1]
        frame.hip[:, 1] -= s * o[0] + c * o[1]
        return frame

    def zmp_reference(self, t: np.ndarray) -> np.ndarray:
        """The current plan's ZMP reference (n, 2) at world times ``t`` (the standing CoM before any plan)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if self.reference is None:
            (x, _, _), (y, _, _), _ = self.segment.state(0.0)
            return np.tile([x, y], (t.size, 1))
        t0, reference = self.reference
        return reference(t - t0)
