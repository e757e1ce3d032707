"""The hip strategy: a push the next step cannot catch in time is slowed by turning the upper body about the hips.

Plain numbers only (the stepper's capture-point error, a :class:`~gaitforge.engine.stabiliser.Stabiliser`'s joint
indices, signs and gains, the feet's loads); the engine's side is :mod:`~gaitforge.engine.capture_stepping`. It is
off unless a gait file's ``extra`` sets ``hip_strategy`` 1 (:class:`HipSettings`): a gait without it walks as
before, to the bit.

**Why angular momentum.** Of Stephens' (2007) three push-recovery strategies the *ankle* one moves the centre of
pressure p within the stance sole, the *step* one moves the sole, and the *hip* one moves the centroidal moment
pivot beyond the sole by a torque τ that spins the upper body. With the linear inverted pendulum of height z_c and
mass m (ω = √(g/z_c)) and a torque τ about the centre of mass (Pratt, Carff, Drakunov, Goswami 2006, "Capture
Point: A Step toward Humanoid Push Recovery", the flywheel model)::

    ẍ = ω²(x − p) − τ/(m·z_c)        ⇒        ξ̇ = ω(ξ − p − τ/(m·g)),   ξ = x + ẋ/ω

so while the torque acts, the capture point ξ runs away as if the centre of pressure stood τ/(m·g) farther out
(the centroidal moment pivot). A bang-bang torque +τ_max for t₁, then −τ_max for t₁ (the body ends at rest,
turned), captures ξ₀ − p up to (Pratt et al. 2006, the flywheel capture point)::

    Δξ = (τ_max/(m·g))·(1 − e^{−ω·t₁})²

and only the part before the torque turns back, e^{−ωt}-weighted, helps. The sign: τ must spin the upper body
*toward* where ξ runs (pitch forward for a push from behind; for a push to the left its top to the left, a
negative roll here), which pushes the legs and the floor the other way.

**What the engine does** (:class:`HipStrategy`): when a push is on (the detector's level ≥ ``level``; with
``only`` 1 only a push a step cannot catch in time: toward the stance foot's side, the crossing case, or from the
front, where the capture step goes backwards; with ``only`` 2 the crossing case alone, 3 only if not also from the
front; and no later than ``within`` s into the step), once per push (a new one, after ``quiet`` s without) and only
in the step it is first seen in, the torso's lean (heading frame) is planned as::

    λ(t) = A·s((t − t₀)/T)                       t₀ ≤ t < t₀ + T            (turn)
         = A                                    ... + H                    (hold)
         = A·(1 − s((t − t₀ − T − H)/R))         ... + R                    (turn back), 0 after

    s(u) = 2u² (u < ½),  1 − 2(1 − u)² (u ≥ ½)         (bang-bang: s″ = ±4, s′(0) = s′(1) = 0)

A = (k_p·g_h·e_x, −g_h·e_y) (pitch, roll) from the error e at the trigger (k_p = ``pitch``), ``gain`` g_h
(rad/m; < 0 leans away from the push instead, a measured alternative: that moves the upper body's mass back over
the sole rather than spinning it), its size bounded by ``max`` (|λ| ≤ max); λ is C¹ with |λ̇| ≤ 2|A|/T,
|λ̈| ≤ 4|A|/T² — a torque τ ≈ I·λ̈ ≤ 4·I·max/T² (I the upper body's inertia about the hips), the turn's two
halves being Pratt's ±τ_max and the slower turn back (R > T) the return.

The joints (:func:`hip_offsets`): with a foot on the floor turning a leg joint by δ turns the torso by −s·δ
(s the joint axis' sign, :mod:`~gaitforge.engine.stabiliser`), so each hip pitch and roll joint gets
δ = −s·(w + (1 − w)·k)·λ, w the leg's load share and k = ``swing`` (1: the swing leg keeps its attitude in the world,
so the step lands where it was planned; 0: it turns with the torso). The attitude feedback sees the lean in its
measured θ; its reference moves with λ: the stance hips and ankles also get −s·w·(kp·λ + kd·λ̇) of their own
gains. The stepper's error and the swing foot's levelling are read from the attitude less the lean (the lean is
not the body tipping).

Measured (``nao``, MuJoCo, ``gaits/nao-push.json``; docs/balance.md, session 12): the lean's sign is right (turned
toward a sideways push the centre of mass moves 0.6–1 cm less in 0.3 s, away 1 cm more), but it is small against a
3 N·s push and its static part costs where the step would have caught the push. The best setting found
(``only`` 2, ``pitch`` 0, ``gain`` 3) saves 4 more of the 33 crossing phases and 168 of 240 trials at 3 N·s (164
without) but 215 at 2.5 N·s (219), so no shipped gait turns it on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gaitforge.engine.extra_keys import Choice, Number, check_settings, read_settings, reject_unknown

#: Defaults: the lean's gain (rad per m of capture-point error), its bound (rad), the times (s) to turn, hold and
#: turn back, the trigger level (threshold units), the swing leg's share of the counter-turn.
GAIN, MAX, TIME, HOLD, BACK, LEVEL, SWING = 5.0, 0.2, 0.1, 0.1, 0.3, 1.0, 1.0
#: A push is a new one (not the error swinging back after a capture step) when the detector was off this long (s).
QUIET = 1.0
#: A lean this large (rad) is no longer a small turn about the hips (Nao's hip pitch and roll span ~±0.4–0.8 rad).
MAX_LEAN = 0.5
#: The keys of a gait file's ``extra`` and the fields they set; ``hip_strategy_max`` at most :data:`MAX_LEAN`.
KEYS = (
    Choice("hip_strategy", "on"),
    Choice("hip_strategy_only", "only", (0, 1, 2, 3), int),
    Number("hip_strategy_gain", "gain"),
    Number("hip_strategy_max", "max", 0.0, closed=False, high=MAX_LEAN),
    Number("hip_strategy_time", "time", 0.0, closed=False),
    Number("hip_strategy_hold", "hold", 0.0),
    Number("hip_strategy_back", "back", 0.0, closed=False),
    Number("hip_strategy_level", "level", 0.0),
    Number("hip_strategy_swing", "swing", 0.0),
    Number("hip_strategy_quiet", "quiet", 0.0),
    Number("hip_strategy_within", "within", 0.0, closed=False, infinite=True),  # inf: any time in the step
    Number("hip_strategy_pitch", "pitch", 0.0),
)
WHERE = "hip strategy"
#: ``hip_strategy_only``'s cases: every push, the crossing case or a push from the front, the crossing case alone,
#: the crossing case of a push not from the front (e_x ≥ 0).
EVERY, CROSSING_OR_FRONT, CROSSING, CROSSING_NOT_FRONT = 0, 1, 2, 3


@dataclass(frozen=True)
class HipSettings:
    """The strategy's knobs (module docstring), each ``hip_strategy_*`` of the same name in ``extra``: ``on``
    (``hip_strategy``), ``only`` (``hip_strategy_only``: 0 every push, 1 the crossing case and pushes from the
    front, 2 the crossing case alone, 3 the crossing case of a push not from the front), ``gain`` (rad/m, < 0: away
    from the push), ``max`` (rad, ≤ 0.5), ``time`` / ``hold`` / ``back`` (s), ``level`` (threshold units),
    ``swing`` (the swing leg's counter-turn share), ``quiet`` (s), ``within`` (s after the step's start: the early
    swing only; default any time), ``pitch`` (the pitch part's weight, 0: a sideways lean only)."""

    on: bool = False
    only: int = CROSSING_OR_FRONT
    gain: float = GAIN
    max: float = MAX
    time: float = TIME
    hold: float = HOLD
    back: float = BACK
    level: float = LEVEL
    swing: float = SWING
    quiet: float = QUIET
    within: float = math.inf
    pitch: float = 1.0

    def __post_init__(self) -> None:
        check_settings(self, KEYS, WHERE)

    @classmethod
    def from_extra(cls, extra: dict) -> HipSettings:
        """The settings from a gait file's ``extra`` (keys in :data:`KEYS`), else the defaults (off); a value of
        the wrong type or range is an error naming the key and the value, and so is a ``hip_strategy*`` key that
        is none of them (a typo)."""
        reject_unknown(extra, "hip_strategy", (spec.key for spec in KEYS), WHERE)
        return read_settings(cls, extra, KEYS, WHERE)


def bang_bang(u: float) -> tuple[float, float]:
    """(s(u), s′(u)) of the bang-bang turn (module docstring): 0 → 1 over u ∈ [0, 1], C¹, s″ = ±4."""
    if u <= 0.0:
        return 0.0, 0.0
    if u >= 1.0:
        return 1.0, 0.0
    if u < 0.5:
        return 2.0 * u * u, 4.0 * u
    return 1.0 - 2.0 * (1.0 - u) ** 2, 4.0 * (1.0 - u)


class HipStrategy:
    """The planned lean of one walk (module docstring): :meth:`update` each cycle with the stepper's state, which
    starts a lean once per push; :meth:`lean` the lean and its rate at a time."""

    def __init__(self, settings: HipSettings) -> None:
        self.settings = settings
        self.reset()

    def reset(self) -> None:
        """No lean, no push handled (a new walk)."""
        self.start: float | None = None
        self.amplitude = (0.0, 0.0)  # A: (pitch, roll), rad
        self.push = 0  # the detector's push count at the last lean
        self.leans = 0
        self.seen = 0  # the push count last seen on
        self.last_on: float | None = None  # the last time the detector was on
        self.fresh = False  # the push now on came after ``quiet`` s of none
        self.push_step = 0  # the step it was first seen in

    @property
    def duration(self) -> float:
        s = self.settings
        return s.time + s.hold + s.back

    def scale(self, now: float) -> tuple[float, float]:
        """(λ/A, λ̇/A) at ``now``: the profile's shape, 0 outside a lean."""
        if self.start is None:
            return 0.0, 0.0
        s, t = self.settings, now - self.start
        if t < s.time:
            value, rate = bang_bang(t / s.time)
            return value, rate / s.time
        if t < s.time + s.hold:
            return 1.0, 0.0
        value, rate = bang_bang((t - s.time - s.hold) / s.back)
        return 1.0 - value, -rate / s.back

    def lean(self, now: float) -> tuple[float, float, float, float]:
        """(pitch, roll, pitch rate, roll rate) of the planned lean at ``now`` (rad, rad/s; pitch > 0 forward,
        roll > 0 to the right, as the stabiliser's)."""
        value, rate = self.scale(now)
        a_pitch, a_roll = self.amplitude
        return a_pitch * value, a_roll * value, a_pitch * rate, a_roll * rate

    def update(self, now: float, pushes: int, active: bool, level: float, error_heading, crossing: bool,
               into_step: float = 0.0, step: int = 0) -> bool:  # fmt: skip
        """Start a lean now (True) when a push is on (``active``, the detector's count ``pushes``) that has had
        none and came after ``quiet`` s without one (not the error swinging back after a capture step), ``level`` ≥
        the trigger level, in the step (the walk's ``step``-th) the push was first seen in, ``into_step`` s into it
        (< ``within``) and, with ``only``, the push goes toward the stance foot (``crossing``) or comes from the front
        (e_x < 0); never while a lean is still going on. (A later step's crossing is the recovery's own: the error
        that a sideways capture step leaves toward the new stance foot, which a lean there made fall; session 12.)"""
        s = self.settings
        if active:
            if pushes != self.seen:  # a push's first cycle: new, or the error swinging back after the last one
                self.seen = pushes
                self.fresh = self.last_on is None or now - self.last_on >= s.quiet
                self.push_step = step
            self.last_on = now
        if self.start is not None and now < self.start + self.duration:
            return False
        if not active or not self.fresh or pushes == self.push or level < s.level or into_step >= s.within or (
                step != self.push_step):  # fmt: skip
            return False
        ex, ey = float(error_heading[0]), float(error_heading[1])
        wanted = {EVERY: True, CROSSING_OR_FRONT: crossing or ex < 0.0, CROSSING: crossing,
                  CROSSING_NOT_FRONT: crossing and ex >= 0.0}  # fmt: skip
        if not wanted[s.only]:
            return False
        pitch, roll = s.pitch * s.gain * ex, -s.gain * ey
        size = math.hypot(pitch, roll)
        if size > s.max:
            pitch, roll = pitch * s.max / size, roll * s.max / size
        self.start, self.amplitude, self.push = now, (pitch, roll), pushes
        self.leans += 1
        return True


def hip_offsets(lean: tuple[float, float, float, float], stabiliser, shares: tuple[float, float],
                swing: float) -> np.ndarray:  # fmt: skip
    """Offsets (n_leg_joints,) that turn the torso by the ``lean`` (module docstring, the joints): per leg
    (``shares`` its load share w), δ_hip = −s·((w + (1 − w)·k)·λ + w·(kp·λ + kd·λ̇)), δ_ankle = −s·w·(kp·λ + kd·λ̇),
    with the ``stabiliser``'s joints (``index``, ``sign``) and gains (``kp``, ``kd``), k = ``swing``."""
    pitch, roll, pitch_rate, roll_rate = lean
    out = np.zeros(stabiliser.n)
    for target, value, rate in (("hip_pitch", pitch, pitch_rate), ("hip_roll", roll, roll_rate),
                                ("ankle_pitch", pitch, pitch_rate), ("ankle_roll", roll, roll_rate)):  # fmt: skip
        feedback = stabiliser.kp[target] * value + stabiliser.kd[target] * rate
        for leg, w in enumerate(shares):
            turn = (w + (1.0 - w) * swing) * value if target.startswith("hip") else 0.0
            out[stabiliser.index[target][leg]] -= stabiliser.sign[target][leg] * (turn + w * feedback)
    return out
