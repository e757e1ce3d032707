"""The stabiliser: attitude and heading feedback on a plain :class:`~gaitforge.engine.sensors.Sensors` record.

Two loops, both on sensor values only (no simulator types), so the same
code stabilises the walk in MuJoCo and in both RoboCup servers:

* **Attitude** (PD on the torso's pitch θ and roll φ against upright, since
  the pattern keeps the trunk upright; θ against ``pitch_target`` where a gait
  leans the trunk, engine/trunk.py) onto four servo targets of each leg:

  ======================  ================================  =======================
  target                  correction (rad)                  gains (params.feedback)
  ======================  ================================  =======================
  ankle pitch             s·w·(kp·θ + kd·ω_y)               ankle_pitch_kp/kd
  ankle roll              s·w·(kp·φ + kd·ω_x)               ankle_roll_kp/kd
  hip pitch               s·w·(kp·θ + kd·ω_y)               hip_pitch_kp/kd
  hip roll                s·w·(kp·φ + kd·ω_x)               hip_roll_kp/kd
  ======================  ================================  =======================

  θ = atan2(−u_x, u_z), φ = atan2(u_y, u_z) with u the world's up vector in
  the torso frame: the third row of the torso's rotation where the body
  gives its orientation, else a complementary filter of the gyro's rates and
  the accelerometer's tilt (it reads +g·u at rest; :meth:`Stabiliser._fuse`). ω: the gyro (body
  rates). s = ±1: the sign of the joint axis' y (pitch) or x (roll)
  component (with the foot on the ground, turning a leg joint by Δ turns
  the torso by −Δ·a). w: the leg's share of the load, from the foot forces
  where the body has them, else from the pattern's planned contacts; only
  stance legs are corrected (a swing leg has nothing to push against).
  Each correction is clipped to ±``MAX_CORRECTION``.
* **Heading**: the torso's yaw ψ (from the orientation, else the
  integrated gyro z) against the yaw the commands asked for, ψ_ref = ∫ vyaw
  dt; the engine adds ``k_heading·(ψ_ref − ψ)`` to the commanded turn rate,
  so a straight command walks straight; with ``heading_ki`` (default 0, off)
  also an integral of that error (:meth:`Stabiliser.turn_correction`).

Gains default to 0 (open loop, exactly as planned). :data:`DEFAULT_GAINS`
(``--closed-loop``) were tuned on ``nao`` (docs/experiment.md).
"""

from __future__ import annotations

import math

import numpy as np

from gaitforge.engine.sensors import Sensors
from gaitforge.errors import GaitforgeError
from gaitforge.plan.feedback import FEEDBACK, BalanceGains
from gaitforge.robot.schema import SIDES, Robot

MAX_CORRECTION = 0.3  # rad
LOAD_FRACTION = 0.05  # of the weight: below this total sole force no leg counts as stance


#: The ``--closed-loop`` gains, chosen by :func:`tune` (docs/experiment.md).
DEFAULT_GAINS = BalanceGains(
    ankle_pitch_kp=0.5,
    ankle_pitch_kd=0.1,
    ankle_roll_kp=0.0,
    ankle_roll_kd=0.1,
    hip_pitch_kp=1.0,
    hip_pitch_kd=0.05,
    hip_roll_kp=1.0,
    hip_roll_kd=0.1,
)


def feedback_joints(robot: Robot) -> dict[str, dict[str, tuple[str, float]]]:
    """{side: {"ankle_pitch": (joint name, sign), …}}: the leg's pitch and roll joints among its
    first three (hip) and last two (ankle), found by their axes; sign = the axis' y (pitch) or x
    (roll) component's sign. A leg without them is a one-line error.

    Kept per robot (a robot is frozen; ≈ 0.4 ms of axis norms, asked for three times by every engine): each
    call returns its own copy of the dicts."""
    kept = _JOINTS.get(id(robot))
    if kept is None or kept[0] is not robot:
        if len(_JOINTS) > 64:
            _JOINTS.clear()
        kept = _JOINTS[id(robot)] = (robot, _feedback_joints(robot))
    return {side: dict(found) for side, found in kept[1].items()}


_JOINTS: dict[int, tuple[Robot, dict]] = {}  # id(robot): (the robot, so the id stays its, its joints)


def _feedback_joints(robot: Robot) -> dict[str, dict[str, tuple[str, float]]]:
    out: dict[str, dict[str, tuple[str, float]]] = {}
    for side in SIDES:
        chain = list(robot.legs[side])
        groups = {"hip": chain[:3], "ankle": chain[-2:]}
        found: dict[str, tuple[str, float]] = {}
        for group, names in groups.items():
            for kind, component in (("pitch", 1), ("roll", 0)):
                best, score = None, 0.0
                for name in names:
                    axis = np.asarray(robot.joint(name).axis, dtype=float)
                    axis = axis / np.linalg.norm(axis)
                    if abs(axis[component]) > 0.9 and abs(axis[component]) > score:
                        best, score = (name, float(np.sign(axis[component]))), abs(axis[component])
                if best is None:
                    raise GaitforgeError(
                        f"robot {robot.name!r}: the {side} leg has no {group} {kind} joint (an axis along "
                        f"{'y' if component else 'x'}) for the balance feedback"
                    )
                found[f"{group}_{kind}"] = best
        out[side] = found
    return out


HEADING_GAIN = 1.0  # (rad/s) per rad of heading error
ACCEL_TAU = 1.0  # s, how slowly the gyro's attitude is pulled to the accelerometer's


def attitude_from_up(up: tuple[float, float, float]) -> tuple[float, float]:
    """(pitch, roll) in rad from the world's up vector in the torso frame (see the module docstring)."""
    ux, uy, uz = up
    return math.atan2(-ux, uz), math.atan2(uy, uz)


def up_from_quaternion(quat: tuple[float, float, float, float]) -> tuple[float, float, float]:
    """The world's up vector in the body frame: the third row of the rotation of (w, x, y, z)."""
    w, x, y, z = quat
    return (2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y))


def yaw_from_quaternion(quat: tuple[float, float, float, float]) -> float:
    """The heading (rad) of a body orientation (w, x, y, z): the angle of its x axis in the floor plane."""
    w, x, y, z = quat
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


class Stabiliser:
    """Attitude and heading estimates from :class:`Sensors`, and the feedback they give."""

    def __init__(self, robot: Robot, gains: BalanceGains, *, heading_gain: float = HEADING_GAIN,
                 max_correction: float = MAX_CORRECTION, heading_ki: float = 0.0,
                 pitch_target: float = 0.0) -> None:  # fmt: skip
        self.gains = gains
        self.pitch_target = float(pitch_target)  # the torso pitch held (rad, forward +): a trunk lean, engine/trunk.py
        self.heading_gain = float(heading_gain)
        self.heading_ki = float(heading_ki)
        if not (math.isfinite(self.heading_ki) and self.heading_ki >= 0.0):
            raise GaitforgeError(f"heading_ki must be a finite gain >= 0 ((rad/s) per rad·s), got {heading_ki!r}")
        self.max_correction = float(max_correction)
        names = robot.leg_joint_names
        joints = feedback_joints(robot)
        self.index = {t: np.array([names.index(joints[s][t][0]) for s in SIDES]) for t in FEEDBACK}
        self.sign = {t: np.array([joints[s][t][1] for s in SIDES]) for t in FEEDBACK}
        self.kp = {t: getattr(gains, f"{t}_kp") for t in FEEDBACK}
        self.kd = {t: getattr(gains, f"{t}_kd") for t in FEEDBACK}
        self.n = len(names)
        # Per target with a non-zero gain: (pitch?, kp, kd, (left index, sign), (right index, sign)), so a
        # cycle's correction is a few float operations (NumPy's overhead on 2-vectors was most of its cost).
        self._terms = [(t.endswith("pitch"), self.kp[t], self.kd[t],
                        *(v for i, g in zip(self.index[t], self.sign[t]) for v in (int(i), float(g))))
                       for t in FEEDBACK if self.kp[t] != 0.0 or self.kd[t] != 0.0]  # fmt: skip
        self._active = gains.active
        # corrected()'s offset row for an array of angles: −0.0 where no term writes (see there); None where two
        # terms share a joint (their corrections then add to the angle one after the other, as in a list)
        joints = [j for term in self._terms for j in (term[3], term[5])]
        self._offsets = np.full(self.n, -0.0) if len(set(joints)) == len(joints) else None
        self.reset()

    def reset(self) -> None:
        """Forget the estimates (after a fall or a re-beam)."""
        self.pitch = 0.0
        self.roll = 0.0
        self.yaw: float | None = None
        self._yaw0: float | None = None
        self._up: np.ndarray | None = None
        self.heading_integral = 0.0  # rad·s: Σ e·interval of turn_correction, held within its anti-windup bound
        self.pitch_log: list[float] = []
        self.roll_log: list[float] = []

    def observe(self, sensors: Sensors, dt: float) -> None:
        """Update the attitude and heading estimates from this cycle's readings."""
        quat = sensors.orientation
        if quat is not None:  # up_from_quaternion, attitude_from_up and yaw_from_quaternion, inline
            w, x, y, z = quat
            ux, uy, uz = 2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)
            self.pitch, self.roll = math.atan2(-ux, uz), math.atan2(uy, uz)
            yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
        else:
            self._fuse(sensors, dt)
            if sensors.gyro is None:  # no heading without an orientation or a gyro: no heading feedback
                self.pitch_log.append(self.pitch)
                self.roll_log.append(self.roll)
                return
            yaw = (self.yaw if self.yaw is not None else 0.0) + sensors.gyro[2] * dt
        if self._yaw0 is None:
            self._yaw0 = yaw
        self.yaw = yaw
        self.pitch_log.append(self.pitch)
        self.roll_log.append(self.roll)

    def _fuse(self, sensors: Sensors, dt: float) -> None:
        """Attitude without an orientation sensor: a complementary filter.

        The gyro's rates are integrated (θ += ω_y·dt, φ += ω_x·dt: fast, but they drift) and
        pulled toward the accelerometer's tilt (atan2(−a_x, a_z), atan2(a_y, a_z): right on
        average, but a walking body's own accelerations of ±2 m/s² read as ±0.2 rad of tilt)
        with time constant ``ACCEL_TAU``: x ← x + (x_acc − x)·dt/(τ + dt).
        """
        accel = None
        if sensors.accel is not None:
            a = np.asarray(sensors.accel, dtype=float)
            if float(np.linalg.norm(a)) > 1e-6:
                accel = attitude_from_up(tuple(a))
        if self._up is None:  # the first reading: start from the accelerometer's tilt
            if accel is not None:
                self.pitch, self.roll = accel
                self._up = np.ones(1)
            return
        if sensors.gyro is not None:
            self.pitch += sensors.gyro[1] * dt
            self.roll += sensors.gyro[0] * dt
        if accel is not None:
            k = dt / (ACCEL_TAU + dt)
            self.pitch += (accel[0] - self.pitch) * k
            self.roll += (accel[1] - self.roll) * k

    @property
    def heading(self) -> float:
        """The heading since the walk began (rad, unwrapped only through small steps)."""
        if self.yaw is None or self._yaw0 is None:
            return 0.0
        return math.atan2(math.sin(self.yaw - self._yaw0), math.cos(self.yaw - self._yaw0))

    def turn_correction(self, reference: float, interval: float = 0.0, limit: float = math.inf) -> float:
        """The turn rate (rad/s) to add to the command: k_p·e, e = wrap(reference − heading), k_p =
        ``heading_gain``; with ``heading_ki`` k_i > 0 it is k_p·e + k_i·I, the integral updated first,

            I ← clip(I + e·interval, −limit/k_i, limit/k_i)        (rad·s; ``interval``: the time e acts for)

        The bound is the anti-windup: the integral alone never asks more than ``limit`` rad/s (the engine
        passes its cap on the feedback's turn), so after a long saturation it unwinds within a few calls.
        Why an integral: against a steady yaw disturbance d (rad/s, e.g. a foot that slips one way
        every step) a P-only loop settles at e = d/k_p; with k_i the steady error is 0 and I → d/k_i.
        :meth:`reset_heading_integral` forgets I (the engine does when a commanded turn starts a new reference)."""
        if (self.heading_gain == 0.0 and self.heading_ki == 0.0) or self.yaw is None:
            return 0.0
        error = reference - self.heading
        error = math.atan2(math.sin(error), math.cos(error))
        if self.heading_ki == 0.0:
            return self.heading_gain * error
        bound = limit / self.heading_ki
        integral = self.heading_integral + error * interval
        self.heading_integral = bound if integral > bound else (-bound if integral < -bound else integral)
        return self.heading_gain * error + self.heading_ki * self.heading_integral

    def reset_heading_integral(self) -> None:
        """Forget the heading error's integral (a new heading to hold: a walk's start, a commanded turn)."""
        self.heading_integral = 0.0

    def corrections(self, sensors: Sensors, planned_load: tuple[float, float]) -> np.ndarray:
        """Offsets (n_leg_joints,) to add to the leg targets: the attitude PD on the stance legs."""
        return self.corrected([0.0] * self.n, sensors, planned_load)

    def corrected(self, angles, sensors: Sensors, planned_load: tuple[float, float]) -> np.ndarray:
        """``angles + corrections(sensors, planned_load)`` (``angles``: an array or a list of floats, left as it
        is), each corrected joint's sum the same one addition (every correction has a joint of its own); the
        offsets clipped to ±max_correction.

        An array comes back as one NumPy addition of an offset row kept between cycles: −0.0 at every joint
        not corrected (x + (−0.0) is x to the bit, a −0.0 included), the cycle's correction at the others,
        written as plain floats. Inside a simulator's loop (after its physics step) a list's copy and its
        conversion back to an array cost several µs more than that."""
        weights = load_shares(sensors, planned_load) if self._active else None
        if weights is None:
            return np.array(angles, dtype=np.float64)  # a copy: the caller owns what it gets
        gyro = sensors.gyro
        wx, wy = (gyro[0], gyro[1]) if gyro is not None else (0.0, 0.0)
        limit = self.max_correction
        pitch, roll = self.pitch - self.pitch_target, self.roll
        wl, wr = weights
        fast = self._offsets is not None and isinstance(angles, np.ndarray)
        out = self._offsets if fast else (angles.tolist() if isinstance(angles, np.ndarray) else list(angles))
        for is_pitch, kp, kd, il, sl, ir, sr in self._terms:
            u = kp * pitch + kd * wy if is_pitch else kp * roll + kd * wx
            left, right = sl * wl * u, sr * wr * u
            left = limit if left > limit else (-limit if left < -limit else left)  # clipped to ±limit
            right = limit if right > limit else (-limit if right < -limit else right)
            if fast:
                out[il], out[ir] = left, right
            else:
                out[il] += left
                out[ir] += right
        if fast:
            return angles + out
        return np.array(out, dtype=np.float64)  # (the dtype spares NumPy the list's type discovery)

    def summary(self) -> dict[str, float]:
        """RMS and largest |pitch|, |roll| of the torso over the cycles observed (rad)."""
        return attitude_summary(self.pitch_log, self.roll_log)


def attitude_summary(pitch, roll) -> dict[str, float]:
    """RMS and largest |pitch|, |roll| (rad) of a record of the torso's attitude; {} when empty."""
    p, r = np.asarray(pitch), np.asarray(roll)
    if p.size == 0:
        return {}
    return {
        "torso_pitch_rms_rad": float(np.sqrt(np.mean(p**2))),
        "torso_roll_rms_rad": float(np.sqrt(np.mean(r**2))),
        "torso_pitch_max_rad": float(np.abs(p).max()),
        "torso_roll_max_rad": float(np.abs(r).max()),
    }


def load_shares(sensors: Sensors, planned: tuple[float, float]) -> tuple[float, float] | None:
    """Each leg's share of the load: measured where the feet report forces, else as planned; None when
    neither foot carries load (a flight, a fall)."""
    force = sensors.foot_force
    if force is not None:
        fl, fr = force
        fl, fr = float(fl), float(fr)
        fl, fr = (fl if fl > 0.0 else 0.0), (fr if fr > 0.0 else 0.0)  # max(0.0, f), a NaN as 0 too
        total = fl + fr
        if total <= 1e-6:
            return None
        return (fl / total, fr / total)
    total = planned[0] + planned[1]
    return None if total <= 0 else (planned[0] / total, planned[1] / total)
