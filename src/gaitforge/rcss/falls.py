"""Whether the robot is down: from the torso's ground-truth orientation, else from the accelerometer.

rcssservermj sends the torso's orientation and position, rcssserver3d only an
accelerometer; :meth:`FallDetector.fallen` says which rule applies and how.
"""

from __future__ import annotations

import numpy as np

from gaitforge.rcss.config import AgentConfig
from gaitforge.rcss.perception import Perception


class FallDetector:
    """The fall rule of :class:`~gaitforge.rcss.agent.Agent`, with its state (filter, counters, standing height)."""

    def __init__(self, config: AgentConfig) -> None:
        self.config = config
        self.since_beam = 0
        self.stand_z: float | None = None
        self._acc: np.ndarray | None = None
        self._low_up = 0

    def beamed(self) -> None:
        """A beam: the grace period starts again and the accelerometer filter forgets."""
        self.since_beam = 0
        self._acc = None
        self._low_up = 0

    def standing_height(self, z: float) -> None:
        """The torso's height when a walk starts (the reference of the height rule)."""
        self.stand_z = z

    def fallen(self, p: Perception) -> bool:
        """One cycle after the beam (call it once a cycle): whether the robot is down.

        With ground truth (``torso_quat`` = (w, x, y, z)): down when the torso's
        up vector tilts too far,

            up_z = 1 − 2 (q_x² + q_y²) < ``up_min``   (0.6: 53° of tilt),

        (the z component of the torso's z axis in the world), or when the torso
        sinks below ``height_ratio`` (0.6) of its :meth:`standing_height`.
        Else from the accelerometer, low-pass filtered,

            a ← a + ``acc_alpha`` · (a_measured − a),

        down after ``fall_confirm`` cycles in a row with a_z / |a| < ``up_min``
        (|a| ≤ 1 m/s², free fall or no reading, counts as upright). Never in
        the first ``beam_grace`` cycles after a beam, while the robot lands.
        """
        cfg = self.config
        self.since_beam += 1
        if self.since_beam <= cfg.beam_grace:
            return False
        if p.torso_quat is not None:
            _, qx, qy, _ = p.torso_quat
            if 1.0 - 2.0 * (qx * qx + qy * qy) < cfg.up_min:
                return True
            if self.stand_z is not None and p.torso_pos is not None:
                return p.torso_pos[2] < cfg.height_ratio * self.stand_z
            return False
        if p.accel is None:
            return False
        a = np.asarray(p.accel)
        self._acc = a if self._acc is None else self._acc + cfg.acc_alpha * (a - self._acc)
        norm = float(np.linalg.norm(self._acc))
        up = self._acc[2] / norm if norm > 1.0 else 1.0
        self._low_up = self._low_up + 1 if up < cfg.up_min else 0
        return self._low_up >= cfg.fall_confirm
