"""The capture point in the walk engine: its error from the sensors, the push it reveals, the landing that captures it.

Plain numbers only (a :class:`~gaitforge.engine.sensors.Sensors` record's attitude and velocity, the pattern's
planned hip), no simulator types; :class:`~gaitforge.engine.step_adjust.CaptureStepper` runs them each cycle.

**1. The capture-point error** (:class:`CaptureError`). The pattern keeps the
trunk upright and its hip on the plan, so what a push changes is seen as the
whole body tipping about the stance foot and moving faster than planned. With
the linear inverted pendulum of height z_c, ω = √(g/z_c), the divergent
component of motion (the capture point, Pratt et al. 2006; Englsberger et al.
2015) is ξ = x + ẋ/ω, and its deviation from the plan's is estimated as::

    e = z_c·(sin θ, −sin φ) + (v_m − v_n)/ω                      (in the heading frame)

θ, φ the torso's pitch and roll (0 in the plan), v_m the torso's measured
horizontal velocity (the body's velocimeter, turned out of the torso's tilt into
the heading frame), v_n the planned hip velocity there; e is turned into the
engine's frame by the planned heading. (z_c is the gait's hip height: a Nao's
CoM stands ~3 cm higher, so the estimate is ~13 % low.) On ``nao`` in MuJoCo it
follows the true capture point's deviation within ~2 cm while a 2.5–3 N·s push
drives it to 8–15 cm; walking unpushed it sways by ±1.5 cm forward, ±0.6 cm sideways.

**2. Push detection** (:class:`PushDetector`): a push is on while the error leaves
the ellipse of semi-axes ``threshold`` (heading frame: forward, sideways), and
over when it is back inside ``release`` times it (hysteresis), so an unpushed
walk's sway never fires it.

**3. The landing** (:func:`capture_landing`): with the centre of pressure held at
the stance foot the error grows as e(t) = e·e^{ωt} (Englsberger 2015), so a swing
foot that lands ``t_left`` from now keeps the plan's DCM offset from the new
capture point when it lands at the plan's landing moved by::

    Δ = e·e^{ω·t_left}

(the :class:`~gaitforge.stability.capture.StepAdjuster`'s rule, Khadiv et al. 2016); the stepper clamps it
to the step limits (reach, never crossing the legs) in the support foot's frame.
"""

from __future__ import annotations

import math

import numpy as np

from gaitforge.stability.capture import G, lipm_omega

__all__ = ["CaptureError", "PushDetector", "capture_landing"]


def _rotate(v: np.ndarray, yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


class CaptureError:
    """The capture point's deviation from the plan's, from the attitude and the velocity (module docstring, 1)."""

    def __init__(self, z_c: float, g: float = G) -> None:
        self.omega = lipm_omega(z_c, g)  # checks z_c (a one-line error)
        self.z_c = float(z_c)

    def heading_frame(self, pitch: float, roll: float, velocity, planned_velocity, planned_yaw: float) -> np.ndarray:
        """e (forward, sideways) in the heading frame; ``velocity`` (3,) in the torso frame, ``planned_velocity``
        (2,) in the engine's frame; without a velocity the tilt term alone."""
        sp, cp, sr, cr = math.sin(pitch), math.cos(pitch), math.sin(roll), math.cos(roll)
        e = self.z_c * np.array([sp, -sr])
        if velocity is not None:
            vx, vy, vz = (float(v) for v in velocity)
            # the torso frame's velocity in the heading frame: R_y(θ)·R_x(φ)·v, horizontal rows
            measured = np.array([cp * vx + sp * sr * vy + sp * cr * vz, cr * vy - sr * vz])
            e = e + (measured - _rotate(np.asarray(planned_velocity, dtype=float), -planned_yaw)) / self.omega
        return e

    def world(self, e_heading: np.ndarray, planned_yaw: float) -> np.ndarray:
        """``e`` turned from the heading frame into the engine's frame."""
        return _rotate(e_heading, planned_yaw)


class PushDetector:
    """On while the error leaves the ``threshold`` ellipse, off once back inside ``release`` of it (module
    docstring, 2)."""

    def __init__(self, threshold: tuple[float, float], release: float) -> None:
        self.threshold = (float(threshold[0]), float(threshold[1]))
        self.release = float(release)
        self.active = False
        self.pushes = 0

    def level(self, e_heading: np.ndarray) -> float:
        """|e| in units of the threshold (1 on the ellipse)."""
        return math.hypot(e_heading[0] / self.threshold[0], e_heading[1] / self.threshold[1])

    def update(self, e_heading: np.ndarray) -> bool:
        """Whether a push is on after this cycle's error."""
        level = self.level(e_heading)
        if not self.active and level > 1.0:
            self.active = True
            self.pushes += 1
        elif self.active and level < self.release:
            self.active = False
        return self.active


def capture_landing(error: np.ndarray, t_left: float, omega: float, gain: float = 1.0) -> np.ndarray:
    """Δ = gain·e·e^{ω·t_left}: how far the landing moves (module docstring, 3)."""
    return gain * np.asarray(error, dtype=float) * math.exp(omega * max(0.0, t_left))
