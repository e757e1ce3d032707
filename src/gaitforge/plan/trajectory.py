"""Cartesian trajectories: the planner's output, and its CSV form.

Frame (the thesis'): origin midway between the heels before the first step,
x forward, y left, z up; SI units. Points are the hip centre, the hip joints
(centre ± W_hip/2 in y), knees and ankles; foot pitch is positive toe down (a
rotation about +y). ``contact_l``/``contact_r`` hold F (flat), T (on the
toe), S (swinging), H (on the heel); ``support`` is L, R or D (both feet touch).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gaitforge.csvfiles import read_time_series
from gaitforge.errors import GaitforgeError

POINTS = ("hip", "lhip", "rhip", "lknee", "rknee", "lankle", "rankle")
CSV_COLUMNS = (
    ("t",)
    + tuple(f"{p}_{a}" for p in POINTS for a in "xyz")
    + ("lfoot_pitch", "rfoot_pitch", "support", "lcontact", "rcontact")
)


@dataclass(frozen=True)
class CartesianTrajectory:
    """Sampled Cartesian tracks of a walk: arrays of n samples."""

    t: np.ndarray
    hip: np.ndarray
    lhip: np.ndarray
    rhip: np.ndarray
    lknee: np.ndarray
    rknee: np.ndarray
    lankle: np.ndarray
    rankle: np.ndarray
    lfoot_pitch: np.ndarray
    rfoot_pitch: np.ndarray
    lcontact: np.ndarray
    rcontact: np.ndarray

    @property
    def support(self) -> np.ndarray:
        """L, R or D per sample, from the feet's contacts."""
        left = self.lcontact != "S"
        right = self.rcontact != "S"
        return np.where(left & right, "D", np.where(left, "L", "R"))

    def __len__(self) -> int:
        return int(self.t.size)

    def point(self, name: str) -> np.ndarray:
        """The (n, 3) track of ``name`` (one of :data:`POINTS`)."""
        return getattr(self, name)

    def write_csv(self, path: str | Path) -> Path:
        """Write ``cartesian.csv`` (columns :data:`CSV_COLUMNS`)."""
        path = Path(path)
        numeric = np.column_stack(
            [self.t] + [self.point(p) for p in POINTS] + [self.lfoot_pitch, self.rfoot_pitch]
        )
        text_cols = np.column_stack([self.support, self.lcontact, self.rcontact])
        with path.open("w", newline="") as handle:
            handle.write(",".join(CSV_COLUMNS) + "\n")
            rows = [",".join(f"{v:.9g}" for v in row) for row in numeric]
            handle.write("\n".join(f"{r},{','.join(s)}" for r, s in zip(rows, text_cols)) + "\n")
        return path


def read_cartesian_csv(path: str | Path) -> CartesianTrajectory:
    """Read a ``cartesian.csv``; bad files raise :class:`GaitforgeError` naming row and column."""
    numeric = CSV_COLUMNS[:-3]
    _, data, text = read_time_series(path, "trajectory", lambda header: numeric, CSV_COLUMNS[-3:])
    name = Path(path).name
    t = data[:, 0]
    for col_i, col in enumerate(("lcontact", "rcontact")):
        bad_codes = {str(c) for c in text[:, col_i + 1]} - {"F", "T", "S", "H"}
        if bad_codes:
            raise GaitforgeError(f"{name}: column {col}: unknown contact codes {sorted(bad_codes)}")
    points = {p: data[:, 1 + 3 * i : 4 + 3 * i] for i, p in enumerate(POINTS)}
    return CartesianTrajectory(
        t=t,
        **points,
        lfoot_pitch=data[:, 1 + 3 * len(POINTS)],
        rfoot_pitch=data[:, 2 + 3 * len(POINTS)],
        lcontact=text[:, 1],
        rcontact=text[:, 2],
    )
