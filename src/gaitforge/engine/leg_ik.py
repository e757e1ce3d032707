"""One leg IK behind one protocol: the pattern's hip and feet → the 12 leg joint angles.

:class:`LegIK` is the contract: ``solve(frame) -> (n, 12)`` angles in
``robot.leg_joint_names`` order, within the joints' ranges. :func:`leg_ik_for`
picks the solver a robot's legs allow:

* :class:`NaoLegIK` — the Nao family (closed form, :mod:`gaitforge.kinematics.ik`).
  The two HipYawPitch joints are one motor on the real Nao, so both are held
  at one angle: 0 while the feet and the trunk share a heading (a straight
  walk: the thesis' pitched feet on a rolled leg would ask ±0.05 rad of
  the two legs, which one motor cannot give), else the mean of the two
  legs' exact solutions, clipped to the
  joint's range (SimSpark's Nao allows only −90°..1°, so it turns with its
  toes out, never in); the other five joints of each leg then place the
  ankle point and the sole's normal exactly (:func:`~gaitforge.kinematics.ik_closed_form.held_leg_ik`),
  and the foot's yaw about that normal is what the shared joint gives.
* :class:`NewtonLegIK` — any other six-joint leg (Booster's K1/T1: hip
  pitch → roll → yaw), by vectorised Newton steps on the FK Jacobian,
  warm-started from the previous solution.

The trunk is upright and yawed with the hip; the feet are rolled 0,
pitched and yawed as planned. Both solvers are vectorised over samples. A
foot target beyond a Nao-family leg's reach is pulled toward the hip (to
99.8 % of the longest reach) and counted, never an exception mid-walk; the
engine keeps its last angles (and counts it) if a solve still fails, as
Newton's does when a target is out of reach.
"""

from __future__ import annotations

import weakref
from typing import Protocol

import numpy as np

from gaitforge.engine.frame import PatternFrame
from gaitforge.errors import GaitforgeError
from gaitforge.kinematics.ik import leg_ik
from gaitforge.kinematics.ik_closed_form import held_leg_ik
from gaitforge.kinematics.ik_paired import PairedNaoIK
from gaitforge.kinematics.leg_angles import HIP_YAW_PITCH, closed_form_legs, joint_ranges, leg_method
from gaitforge.kinematics.leg_model import leg_model
from gaitforge.kinematics.rotations import foot_rotation, rot_z
from gaitforge.robot.schema import SIDES, Robot


class LegIK(Protocol):
    """Hip and feet (a :class:`PatternFrame`) → leg joint angles (n, 12), within the ranges."""

    robot: Robot

    def solve(self, frame: PatternFrame) -> np.ndarray: ...


#: Newton's last step is taken unchecked once every error is below this (m, rad): it lands within ~1e-9
#: (:func:`~gaitforge.kinematics.ik_newton.newton_iterate`), and the engine's cycle saves a chain evaluation.
LAST_STEP_BELOW = 1e-5
#: The same from a warm start at the same phase of a step (NewtonLegIK), whose first error is ~4e-4 m under a
#: constant command: one Newton step then lands within ≈ C·e² (C ≤ 5 measured on K1), 8e-7 m and 2e-6 rad at the
#: feet over the agent bench's replay, the angles within 5e-5 rad (0.003°) of the exact solution over
#: tests/engine/test_replay_reference.py's schedule of turns, side steps and stops — servos track to degrees —
#: for one chain evaluation a step table instead of two (K1's step boundary 1.26 -> 0.93 ms, docs/benchmarks.md).
WARM_LAST_STEP_BELOW = 1e-3
REACH = 0.998  # of the leg's longest hip-to-ankle distance: a target beyond it is pulled in


def _within_reach(robot: Robot, side: str, ankle: np.ndarray, rot: np.ndarray, root: np.ndarray,
                  root_rot: np.ndarray) -> tuple[np.ndarray, int]:  # fmt: skip
    """The ankle targets pulled toward the hip where the leg cannot reach them; and how many were."""
    model = leg_model(robot, side)
    if not model.closed_form:  # its reach is not one number (offsets between the hip joints): Newton reports
        return ankle, 0
    hip = root + np.einsum("nij,j->ni", root_rot, model.hip)
    origin = ankle - np.einsum("nij,j->ni", rot, model.ankle_point)
    v = origin - hip
    length = np.linalg.norm(v, axis=1)
    longest = REACH * model.reach[1]
    far = length > longest
    if not far.any():
        return ankle, 0
    ankle = ankle.copy()
    pulled = hip[far] + v[far] * (longest / length[far])[:, None]
    ankle[far] = pulled + np.einsum("nij,j->ni", rot[far], model.ankle_point)
    return ankle, int(far.sum())


def _targets(robot: Robot, frame: PatternFrame, counter: _Ranges):
    root_rot = rot_z(frame.hip_yaw)
    # root_from_hip with the hip offset computed once per solver (it derives the legs' geometry each call)
    root = frame.hip - np.einsum("nij,j->ni", root_rot, counter.hip_offset)
    lrot = foot_rotation(frame.lpitch, 0.0, frame.lyaw)
    rrot = foot_rotation(frame.rpitch, 0.0, frame.ryaw)
    lankle, nl = _within_reach(robot, "left", frame.lankle, lrot, root, root_rot)
    rankle, nr = _within_reach(robot, "right", frame.rankle, rrot, root, root_rot)
    counter.pulled_in += nl + nr
    return root, root_rot, lankle, lrot, rankle, rrot


#: Per robot (a frozen record, by identity), what its solvers derive from it once: the ranges, the hip
#: offset and the paired closed form (an engine per walk made them again: ≈ 0.35 ms). Read-only, shared.
_DERIVED: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _derived(robot: Robot) -> dict:
    derived = _DERIVED.get(robot)
    if derived is None:
        low, high = joint_ranges(robot)
        hx, _, hz = robot.leg_geometry().hip_offset
        derived = _DERIVED[robot] = {
            "low": low,
            "high": high,
            "hip_offset": np.array([hx, 0.0, hz]),  # the hip centre in the root frame (kinematics.ik.root_from_hip)
        }
        for array in derived.values():
            array.flags.writeable = False
    return derived


class _Ranges:
    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        derived = _derived(robot)
        self.low, self.high, self.hip_offset = derived["low"], derived["high"], derived["hip_offset"]
        self._low_tol, self._high_tol = self.low - 1e-9, self.high + 1e-9
        self.clipped = 0  # samples that needed a joint beyond its range
        self.pulled_in = 0  # foot targets beyond the leg's reach, pulled toward the hip

    def clip(self, angles: np.ndarray) -> np.ndarray:
        """The angles clipped to the ranges; the samples with a joint beyond one (by 1e-9 rad) counted."""
        below, above = angles < self._low_tol, angles > self._high_tol
        if below.any() or above.any():
            self.clipped += int((below | above).any(axis=1).sum())
        return np.minimum(np.maximum(angles, self.low), self.high)


def _no_turn(frame: PatternFrame) -> bool:
    return bool(np.abs(frame.lyaw - frame.hip_yaw).max(initial=0.0) < 1e-9
                and np.abs(frame.ryaw - frame.hip_yaw).max(initial=0.0) < 1e-9)  # fmt: skip


class NaoLegIK(_Ranges):
    """Closed-form IK with the HipYawPitch pair held at one shared angle (see the module docstring).

    Both legs and all the samples of a step are solved at once by
    :class:`~gaitforge.kinematics.ik_paired.PairedNaoIK` (the targets in the root frame: the ankle
    points Rz(−ψ)(ankle − hip centre) + the hip offset, the feet's yaw relative to the trunk's ψ);
    :meth:`solve_general` is the same solution by the one-leg solvers of :mod:`gaitforge.kinematics`."""

    def __init__(self, robot: Robot) -> None:
        super().__init__(robot)
        names = robot.leg_joint_names
        self.hyp = [names.index(n) for n in HIP_YAW_PITCH]
        self.hyp_range = (max(self.low[self.hyp]), min(self.high[self.hyp]))
        derived = _derived(robot)
        if "paired" not in derived:
            try:
                derived["paired"] = PairedNaoIK(robot, REACH)
            except GaitforgeError:  # an ankle roll offset sideways: the one-leg solvers (which then say why)
                derived["paired"] = None
        self.paired: PairedNaoIK | None = derived["paired"]

    def solve(self, frame: PatternFrame) -> np.ndarray:
        paired = self.paired
        if paired is None:
            return self.solve_general(frame)
        yaw = frame.hip_yaw
        c, s = np.cos(yaw), np.sin(yaw)
        d = np.array([frame.lankle, frame.rankle]) - frame.hip  # (2, n, 3): hip centre → ankle, world
        dx, dy = d[..., 0], d[..., 1]
        ox, _, oz = self.hip_offset
        ankle = [c * dx + s * dy, c * dy - s * dx, d[..., 2] + oz]
        if ox:
            ankle[0] = ankle[0] + ox
        feet_yaw = np.array([frame.lyaw, frame.ryaw]) - yaw  # relative to the trunk
        trig = paired.rotation(np.array([frame.lpitch, frame.rpitch]), feet_yaw)
        p, rel, pulled = paired.hip_to_foot(ankle, trig)
        self.pulled_in += pulled
        low, high = self.hyp_range
        if np.maximum.reduce(np.abs(feet_yaw), axis=None, initial=0.0) < 1e-9:  # _no_turn: the shared joint at 0
            held = np.clip(np.zeros(len(frame)), low, high)
        else:
            free = paired.free_hip_yaw_pitch(p, trig, frame.t)
            held = np.minimum(np.maximum(0.5 * (free[0] + free[1]), low), high)
        return self.clip(paired.held(rel, trig, held, frame.t))

    def solve_general(self, frame: PatternFrame) -> np.ndarray:
        """:meth:`solve` by :func:`~gaitforge.kinematics.ik.leg_ik` and
        :func:`~gaitforge.kinematics.ik_closed_form.held_leg_ik`, one leg at a time."""
        robot = self.robot
        root, root_rot, lankle, lrot, rankle, rrot = _targets(robot, frame, self)
        if _no_turn(frame):
            held = np.clip(np.zeros(len(frame)), *self.hyp_range)
        else:
            free_l = leg_ik(robot, "left", lankle, lrot, root, root_rot, times=frame.t)[:, 0]
            free_r = leg_ik(robot, "right", rankle, rrot, root, root_rot, times=frame.t)[:, 0]
            held = np.clip(0.5 * (free_l + free_r), *self.hyp_range)
        left = held_leg_ik(robot, "left", lankle, lrot, root, held, root_rot, times=frame.t)
        right = held_leg_ik(robot, "right", rankle, rrot, root, held, root_rot, times=frame.t)
        return self.clip(np.hstack([left, right]))


class _NewtonLegs:
    """Both legs for Newton in one batch: :func:`~gaitforge.kinematics.ik_newton.newton_leg_ik`'s iteration over
    the left leg's samples and then the right's (:class:`~gaitforge.kinematics.ik_newton.LegChain` of the two),
    with the chains' base poses (a whole-robot FK per call there) found once. One batch of 2n samples costs
    about what one leg's n did: numpy's per-call cost dominates at a step's size."""

    def __init__(self, robot: Robot) -> None:
        from gaitforge.kinematics.ik_newton import LegChain, chain_base  # noqa: PLC0415

        self.robot = robot
        self.models = [leg_model(robot, side) for side in SIDES]
        bases = [chain_base(robot, model) for model in self.models]
        self.bases = bases
        self.chain = LegChain(self.models)

    def solve(self, ankles, foot_rots, root, root_rot, times, initial,
              last_step_below: float = LAST_STEP_BELOW) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
        """The left and right legs' angles (n, 6) each for ankle targets ``ankles`` (2, n, 3), foot rotations
        (2, n, 3, 3), the trunk's pose ``root`` (n, 3), ``root_rot`` (n, 3, 3), from ``initial`` (2, n, 6) or a
        crouch; a :class:`~gaitforge.errors.GaitParamsError` naming the leg and time where it fails."""
        from gaitforge.errors import GaitParamsError  # noqa: PLC0415
        from gaitforge.kinematics.ik_newton import initial_guess, newton_iterate  # noqa: PLC0415
        from gaitforge.kinematics.rotations import wrap_angle  # noqa: PLC0415

        n = ankles.shape[1]
        base_p = np.concatenate([root + np.einsum("nij,j->ni", root_rot, rel_p) for rel_p, _ in self.bases])
        base_r = np.concatenate([root_rot @ rel_r for _, rel_r in self.bases])
        if initial is None:
            initial = [initial_guess(model, n) for model in self.models]
        q = np.concatenate(initial).astype(float)
        q, worst = newton_iterate(lambda q: self.chain.fk(base_p, base_r, q), ankles.reshape(2 * n, 3),
                                  foot_rots.reshape(2 * n, 3, 3), q, last_step_below=last_step_below)  # fmt: skip
        if worst is not None:
            i = int(np.argmax(worst))
            raise GaitParamsError(
                f"{self.robot.name}: the {SIDES[i // n]} leg's IK did not converge at t = {times[i % n]:.3f} s "
                f"(error {worst[i]:.2e}): the foot target is probably out of reach"
            )
        q = wrap_angle(q)
        return q[:n], q[n:]


class NewtonLegIK(_Ranges):
    """Newton IK for any six-joint legs (:class:`_NewtonLegs`), warm-started sample by sample from the
    last table solved at the same phase of a step (the same feet's contacts; two steps ago, the same
    swing foot), interpolated to this table's times since its step began (``start``, when the engine gives
    it), else from the last solution. A walk repeats its steps, so the same phase's angles are close to
    the new ones (within ~0.01 rad: the table's first sample, before its step began, differs most) and
    Newton needs fewer steps to its 1e-13 tolerance (K1: 4 instead of 7 under a constant command, 6
    instead of 11 under random ones); it converges to the same angles from either start."""

    PHASES = 16  # tables remembered by their phase

    def __init__(self, robot: Robot) -> None:
        super().__init__(robot)
        self._legs = _NewtonLegs(robot)
        self._last: dict[str, np.ndarray] = {}
        self._phases: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}

    def solve(self, frame: PatternFrame, start: float | None = None) -> np.ndarray:
        root, root_rot, lankle, lrot, rankle, rrot = _targets(self.robot, frame, self)
        n = len(frame)
        guesses = self._guesses(frame, start)
        below = LAST_STEP_BELOW if guesses is None else WARM_LAST_STEP_BELOW
        if guesses is None and self._last:
            guesses = [np.tile(self._last[side], (n, 1)) for side in SIDES]
        ankles = np.stack([np.atleast_2d(lankle), np.atleast_2d(rankle)])
        rots = np.stack([lrot.reshape(n, 3, 3), rrot.reshape(n, 3, 3)])
        out = self._legs.solve(ankles, rots, np.broadcast_to(root, (n, 3)), np.broadcast_to(root_rot, (n, 3, 3)),
                               frame.t, guesses, below)  # fmt: skip
        self._last = {side: q[-1] for side, q in zip(SIDES, out)}
        if start is not None:
            self._remember(frame, start, list(out))
        return self.clip(np.hstack(out))

    @staticmethod
    def _phase(frame: PatternFrame) -> str:
        """Both feet's contacts at the table's first sample after now and at its middle."""
        n = len(frame)
        i, j = min(1, n - 1), n // 2
        return frame.lcontact[i] + frame.rcontact[i] + frame.lcontact[j] + frame.rcontact[j]

    def _guesses(self, frame: PatternFrame, start: float | None) -> list[np.ndarray] | None:
        if start is None:
            return None
        same = self._phases.get(self._phase(frame))
        if same is None:
            return None
        tau, left, right = same
        return list(np.split(_interpolated(frame.t - start, tau, np.hstack([left, right])), 2, axis=1))

    def _remember(self, frame: PatternFrame, start: float, out: list[np.ndarray]) -> None:
        phase = self._phase(frame)
        if len(self._phases) >= self.PHASES and phase not in self._phases:
            self._phases.pop(next(iter(self._phases)))
        self._phases[phase] = (frame.t - start, out[0], out[1])


def _interpolated(x: np.ndarray, xs: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """``rows`` (m, k), sampled at the increasing ``xs`` (m,), linearly interpolated at ``x`` (n,), held at
    the ends: np.interp for every column in one pass."""
    if len(xs) < 2:
        return np.repeat(rows[:1], len(x), axis=0)
    i = np.clip(np.searchsorted(xs, x, side="right") - 1, 0, len(xs) - 2)
    w = np.clip((x - xs[i]) / (xs[i + 1] - xs[i]), 0.0, 1.0)[:, None]
    return rows[i] + w * (rows[i + 1] - rows[i])


def leg_ik_for(robot: Robot) -> LegIK:
    """The IK a robot's legs allow, chosen as every planned walk's IK chooses
    (:func:`~gaitforge.kinematics.leg_angles.leg_method`): the closed form with a shared HipYawPitch for the
    Nao family (the ``shared`` method, on legs the closed form fits), else Newton."""
    if leg_method(robot) == "shared" and closed_form_legs(robot):
        return NaoLegIK(robot)
    return NewtonLegIK(robot)
