"""``gaitforge export --format json``: the gait as piecewise cubics, for any language.

Every track of the walk — the hip centre, both ankles (x, y, z, m), both
foot pitches (rad) and the 12 leg joint angles (rad) — is written as one
piecewise cubic in scipy's :class:`~scipy.interpolate.PPoly` form: knots
``x[0] < … < x[m]`` and coefficients ``c`` (4 × m), so that on
``x[i] ≤ t < x[i+1]``::

    y(t) = c[0][i]·s³ + c[1][i]·s² + c[2][i]·s + c[3][i],   s = t − x[i]

Outside ``[x[0], x[m]]`` a track holds its end value (velocity and
acceleration 0): the robot stands before the walk and after it.

How the cubics are made: each track is the cubic Hermite interpolant of its
values *and* exact velocities at the knots (C¹, :class:`~scipy.interpolate.CubicHermiteSpline`).

* Cartesian tracks: the knots are the export rate's grid plus every break
  point of the planner's own splines (the hip's start, periodic and stop
  splines; each swing's pitch and air splines, shifted to its heel-off),
  values and velocities from ``plan.evaluate(t, nu=0/1)``. A track that *is*
  a cubic between two knots (the hip, the pitch, the ankle in the air) is
  reproduced exactly; the ankle's rotation about toe and heel (a cosine of
  the pitch) to about 5e-8 m at 100 Hz; joints to about 2e-6 rad (the default
  ``nao`` gait).
* Joint tracks: the same knots; values are the IK of the plan there
  (:func:`gaitforge.kinematics.joint_trajectory` of ``plan.sample(knots)``),
  velocities the central difference of that IK along the plan (±1 µs).

The file records, per track, the largest deviation from the planner (or the
IK) at the midpoints of its intervals (``fit_max_error``), where a Hermite
cubic's error peaks.

``gaitforge_gait.hpp`` (:func:`cpp_header`) reads the file and evaluates
these tracks in C++17; it agrees with :func:`evaluate` to rounding.
"""

from __future__ import annotations

import json
import shutil
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from scipy.interpolate import CubicHermiteSpline, PPoly

from gaitforge.export.common import Exported, ExportError
from gaitforge.kinematics import joint_trajectory
from gaitforge.version import __version__

FORMAT = "gaitforge.splines"
VERSION = 1
HEADER_NAME = "gaitforge_gait.hpp"
#: Knots closer than this (s) are merged (a break point on the grid).
KNOT_MERGE_S = 1e-9
#: Step of the central difference for joint velocities at the knots (s).
JOINT_STEP_S = 1e-6
#: Cartesian tracks: (name, unit, PlanState attribute, column or None).
CARTESIAN_TRACKS = (
    ("hip_x", "m", "hip", 0), ("hip_y", "m", "hip", 1), ("hip_z", "m", "hip", 2),
    ("lankle_x", "m", "lankle", 0), ("lankle_y", "m", "lankle", 1), ("lankle_z", "m", "lankle", 2),
    ("rankle_x", "m", "rankle", 0), ("rankle_y", "m", "rankle", 1), ("rankle_z", "m", "rankle", 2),
    ("lfoot_pitch", "rad", "lfoot_pitch", None), ("rfoot_pitch", "rad", "rfoot_pitch", None),
)


@dataclass(frozen=True)
class SplineTrack:
    """One track as a piecewise cubic: knots ``x`` (m+1,), coefficients ``c`` (4, m), scipy's convention."""

    name: str
    kind: str  # "cartesian" or "joint"
    unit: str
    x: np.ndarray
    c: np.ndarray
    fit_max_error: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "kind": self.kind, "unit": self.unit, "fit_max_error": self.fit_max_error,
                "x": self.x.tolist(), "c": self.c.tolist()}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> SplineTrack:
        return cls(data["name"], data["kind"], data["unit"], np.asarray(data["x"], dtype=float),
                   np.asarray(data["c"], dtype=float), float(data.get("fit_max_error", 0.0)))


def evaluate(track: SplineTrack, t: np.ndarray | float, nu: int = 0) -> np.ndarray:
    """The track (or its ``nu``-th derivative, 0–3) at ``t``, ends held (what the C++ reader computes)."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    poly = PPoly(track.c, track.x, extrapolate=False)
    inside = np.clip(t, track.x[0], track.x[-1])
    out = poly(inside, nu) if nu else poly(inside)
    if nu:
        out = np.where((t < track.x[0]) | (t > track.x[-1]), 0.0, out)
    return out


def _hermite(x: np.ndarray, y: np.ndarray, dy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    spline = CubicHermiteSpline(x, y, dy)
    return np.asarray(spline.x, dtype=float), np.asarray(spline.c, dtype=float)


def _ppoly_breaks(obj: Any, shift: float = 0.0) -> list[float]:
    """The knots of every scipy PPoly held by ``obj`` (a hip track, a swing profile), shifted by ``shift``."""
    found: list[float] = []
    for value in vars(obj).values():
        if isinstance(value, PPoly):
            found += [float(k) + shift for k in value.x]
    return found


def break_times(plan) -> np.ndarray:
    """Where the planner's tracks change piece: its splines' knots, phase boundaries, each swing's key times.

    Read from ``plan.hip_track``, ``plan.footsteps`` and ``plan.profile(travel)``
    where they hold scipy splines; what a future planner does not expose is
    simply not added (the cubics then fit the grid alone, and
    ``fit_max_error`` says how well).
    """
    found: list[float] = []
    hip = getattr(plan, "hip_track", None)
    if hip is not None:
        found += _ppoly_breaks(hip)
        phases = getattr(hip, "phases", None)
        if phases is not None and hasattr(phases, "__dict__"):
            found += [float(v) for v in vars(phases).values() if isinstance(v, (int, float))]
    timing = getattr(plan, "timing", None)
    keys = [0.0] + [float(getattr(timing, k)) for k in ("toe_off", "apex", "heel_strike", "flat")
                    if hasattr(timing, k)]
    steps = tuple(getattr(plan, "footsteps", ()))
    for step in steps:
        found += [step.heel_off + k for k in keys]
        profile = plan.profile(step.travel) if hasattr(plan, "profile") else None
        if profile is not None:
            found += _ppoly_breaks(profile, step.heel_off)
    # the periodic hip splines repeat every (half) period from the first heel-off
    first = steps[0].heel_off if steps else 0.0
    for name in ("x_periodic", "y_periodic"):
        spline = getattr(hip, name, None)
        if isinstance(spline, PPoly):
            span = float(spline.x[-1] - spline.x[0])
            for k in range(int(np.ceil(plan.duration / span)) + 1):
                found += [first + k * span + float(v) for v in spline.x]
    return np.asarray(found, dtype=float)


def _knots(grid: np.ndarray, extra: np.ndarray) -> np.ndarray:
    end = grid[-1]
    extra = extra[(extra > grid[0] + KNOT_MERGE_S) & (extra < end - KNOT_MERGE_S)]
    merged = np.sort(np.concatenate([grid, extra]))
    keep = np.concatenate([[True], np.diff(merged) > KNOT_MERGE_S])
    return merged[keep]


def _joints_at(walk: Exported, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Joint angles and velocities at any times: the IK of the plan there, and a ±h central difference along it.

    The difference of the IK along the plan's exact tracks (h = 1 µs) has an
    error of about 1e-9 rad/s, like the planner's own joint velocities.
    """
    mode = walk.joints.hip_yaw_pitch

    def ik(times: np.ndarray) -> np.ndarray:
        return joint_trajectory(walk.plan.sample(times), walk.robot, hip_yaw_pitch=mode).angles

    # sample a hair inside the walk so t ± h stays within it (its ends are at rest)
    inner = np.clip(t, t[0] + JOINT_STEP_S, t[-1] - JOINT_STEP_S)
    diff = ik(inner + JOINT_STEP_S) - ik(inner - JOINT_STEP_S)
    diff = (diff + np.pi) % (2 * np.pi) - np.pi
    return ik(t), diff / (2 * JOINT_STEP_S)


def gait_splines(walk: Exported) -> list[SplineTrack]:
    """Every track of the walk as a piecewise cubic, with its measured deviation from the planner."""
    plan, joints = walk.plan, walk.joints
    grid = joints.t
    knots = _knots(grid, break_times(plan))
    state, rate = plan.evaluate(knots, nu=0), plan.evaluate(knots, nu=1)
    mid = 0.5 * (knots[:-1] + knots[1:])
    truth = plan.evaluate(mid, nu=0)
    tracks: list[SplineTrack] = []
    for name, unit, attr, column in CARTESIAN_TRACKS:
        def pick(s, attr=attr, column=column):
            value = getattr(s, attr)
            return value if column is None else value[:, column]

        x, c = _hermite(knots, pick(state), pick(rate))
        track = SplineTrack(name, "cartesian", unit, x, c)
        error = float(np.max(np.abs(evaluate(track, mid) - pick(truth))))
        tracks.append(SplineTrack(name, "cartesian", unit, x, c, error))
    angles, velocities = _joints_at(walk, knots)
    ik_mid = _joints_at(walk, mid)[0]
    for j, name in enumerate(joints.names):
        x, c = _hermite(knots, angles[:, j], velocities[:, j])
        track = SplineTrack(name, "joint", "rad", x, c)
        error = float(np.max(np.abs(evaluate(track, mid) - ik_mid[:, j])))
        tracks.append(SplineTrack(name, "joint", "rad", x, c, error))
    return tracks


def spline_document(walk: Exported, tracks: list[SplineTrack]) -> dict[str, Any]:
    """The JSON document: header (format, robot, gait, how to evaluate) and the tracks."""
    return {
        "format": FORMAT,
        "version": VERSION,
        "gaitforge": __version__,
        "robot": walk.robot.name,
        "params": walk.params.to_dict(),
        "hip_yaw_pitch": walk.joints.hip_yaw_pitch,
        "duration_s": float(walk.plan.duration),
        "frame": "origin between the heels at the start, x forward, y left, z up (m); angles in rad",
        "evaluation": "on x[i] <= t < x[i+1]: y = c[0][i] s^3 + c[1][i] s^2 + c[2][i] s + c[3][i], s = t - x[i]; "
                      "outside [x[0], x[m]] the end value is held",
        "joints": list(walk.joints.names),
        "tracks": [t.to_dict() for t in tracks],
    }


def write_splines(path: str | Path, document: dict[str, Any]) -> Path:
    """Write the document; floats as Python's shortest round-trip repr, so C++'s parse is exact."""
    path = Path(path)
    path.write_text(json.dumps(document, indent=None, separators=(",", ":")) + "\n")
    return path


def read_splines(path: str | Path) -> tuple[dict[str, Any], list[SplineTrack]]:
    """The header and tracks of a spline file written by :func:`write_splines`."""
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ExportError(f"cannot read spline file {str(path)!r}: {exc}") from None
    if data.get("format") != FORMAT:
        raise ExportError(f"{str(path)!r} is not a gaitforge spline file (format {data.get('format')!r})")
    return data, [SplineTrack.from_dict(t) for t in data["tracks"]]


def cpp_header() -> Path:
    """The shipped header-only C++17 reader and evaluator (package data)."""
    return Path(str(resources.files("gaitforge.export") / "cpp" / HEADER_NAME))


def copy_cpp_header(folder: str | Path) -> Path:
    """Copy :func:`cpp_header` into ``folder``."""
    return Path(shutil.copyfile(cpp_header(), Path(folder) / HEADER_NAME))
