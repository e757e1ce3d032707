"""The planned walk's state at given times: a plain record, apart from the planner so that the
judges can build and read it without loading SciPy's splines."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PlanState:
    """Hip centre, ankles (n, 3) and foot pitches (n,) at given times, or their derivatives."""

    hip: np.ndarray
    lankle: np.ndarray
    rankle: np.ndarray
    lfoot_pitch: np.ndarray
    rfoot_pitch: np.ndarray
