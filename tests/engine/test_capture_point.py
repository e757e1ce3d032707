"""engine.capture_point: the capture-point error from the tilt and the velocity, the push detector's
hysteresis, the landing's pendulum growth (the stepper using them: test_step_adjust.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitforge.engine.capture_point import CaptureError, PushDetector, capture_landing
from gaitforge.errors import GaitforgeError

Z_C = 0.25


def test_capture_error_from_tilt_and_velocity():
    est = CaptureError(Z_C)
    w = math.sqrt(9.81 / Z_C)
    assert est.omega == pytest.approx(w)
    # pitched forward by 0.1 rad, rolled by 0.05 rad (the body's y toward −z: leaning right)
    e = est.heading_frame(0.1, 0.05, None, (0.0, 0.0), 0.0)
    assert e == pytest.approx([Z_C * math.sin(0.1), -Z_C * math.sin(0.05)])
    # upright, 0.3 m/s faster forwards than planned and 0.1 m/s to the left
    e = est.heading_frame(0.0, 0.0, (0.45, 0.1, 0.0), (0.15, 0.0), 0.0)
    assert e == pytest.approx([0.3 / w, 0.1 / w])
    # the planned velocity is turned into the heading frame, the error back into the engine's
    yaw = math.pi / 2
    e = est.heading_frame(0.0, 0.0, (0.45, 0.0, 0.0), (0.0, 0.15), yaw)
    assert e == pytest.approx([0.3 / w, 0.0], abs=1e-12)
    assert est.world(e, yaw) == pytest.approx([0.0, 0.3 / w], abs=1e-12)
    with pytest.raises(GaitforgeError, match="z_c"):
        CaptureError(0.0)


def test_push_detector_has_hysteresis_and_counts_pushes():
    det = PushDetector((0.04, 0.02), release=0.5)
    assert det.level(np.array([0.04, 0.0])) == pytest.approx(1.0)
    assert det.level(np.array([0.0, 0.02])) == pytest.approx(1.0)
    assert not det.update(np.array([0.03, 0.0]))
    assert det.update(np.array([0.05, 0.0]))
    assert det.update(np.array([0.03, 0.0]))  # still on inside the threshold ...
    assert not det.update(np.array([0.01, 0.0]))  # ... off inside half of it
    assert det.update(np.array([0.0, -0.03])) and det.pushes == 2


def test_capture_landing_is_the_pendulums_growth():
    w = math.sqrt(9.81 / Z_C)
    assert capture_landing(np.array([0.02, -0.01]), 0.2, w) == pytest.approx([0.02 * math.exp(0.2 * w),
                                                                              -0.01 * math.exp(0.2 * w)])  # fmt: skip
    assert capture_landing(np.array([0.02, 0.0]), -1.0, w, gain=0.5) == pytest.approx([0.01, 0.0])
