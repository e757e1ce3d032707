"""The Cartesian pattern at n instants: what the pattern generators give and the leg IK solves."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PatternFrame:
    """The Cartesian pattern at n instants, in the world (the engine's odometry frame)."""

    t: np.ndarray
    hip: np.ndarray  # (n, 3) hip centre
    hip_yaw: np.ndarray  # (n,)
    lankle: np.ndarray  # (n, 3)
    rankle: np.ndarray
    lyaw: np.ndarray  # (n,) foot headings
    ryaw: np.ndarray
    lpitch: np.ndarray  # (n,) foot pitch, + toe down
    rpitch: np.ndarray
    lcontact: np.ndarray  # (n,) F, T, S or H
    rcontact: np.ndarray

    def __len__(self) -> int:
        return int(self.t.size)

    def row(self, i: int) -> PatternFrame:
        """Sample ``i`` as a one-sample frame."""
        j = i + 1
        return PatternFrame(self.t[i:j], self.hip[i:j], self.hip_yaw[i:j], self.lankle[i:j], self.rankle[i:j],
                            self.lyaw[i:j], self.ryaw[i:j], self.lpitch[i:j], self.rpitch[i:j], self.lcontact[i:j],
                            self.rcontact[i:j])  # fmt: skip

    @staticmethod
    def concat(frames: list[PatternFrame]) -> PatternFrame:
        """Frames one after the other."""
        names = PatternFrame.__dataclass_fields__
        return PatternFrame(*(np.concatenate([getattr(f, n) for f in frames]) for n in names))
