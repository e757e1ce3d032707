"""``gaitforge export --format naoqi``: a Python script and a JSON file that walk the gait on a real Nao.

The script (``walk_naoqi.py``, Python 2.7 or 3, NAOqi's ``naoqi`` SDK or
``qi``) makes one call::

    ALMotion.angleInterpolation(names, angleLists, timeLists, True)

with the real Nao's leg joint names (``LHipYawPitch`` … ``RAnkleRoll``; not
``RHipYawPitch``: the Nao drives both HipYawPitch joints with one motor,
commanded through ``LHipYawPitch``), one angle list and one time list per
joint, absolute angles (rad) and times (s) from the call, strictly increasing.

The keyframes (``gait_naoqi.json``) are three parts:

1. **stand up to start**: from NAOqi's ``StandInit`` posture (the script
   goes there first with ``ALRobotPosture.goToPosture``), one key at the
   gait's first posture (crouched at the gait's hip height, both soles flat,
   the hip over the ankles) after ``ramp_in_s``, long enough that no joint
   averages more than :data:`RAMP_SPEED_FRACTION` of its speed limit (at
   least :data:`MIN_RAMP_S`). The script reads the joints' actual angles
   before the call and, if the robot stands further away than ``StandInit``,
   delays every key so the first move keeps that bound;
2. **the walk**: the planned joint angles every ``1 / rate`` s;
3. **stop to stand**: one key back at the gait's first posture (both soles
   flat, hip centred over them) after ``ramp_out_s``, by the same rule.

Checks (:func:`naoqi_keyframes`), against the ``nao`` preset's ranges and
speed limits (Aldebaran's H25 V5 figures): every planned sample and its exact
velocity; the average speed between consecutive keys; and that both
HipYawPitch joints are equal (``--hip-yaw-pitch shared`` or ``zero``; the
default for this format is ``shared``). A gait that fails any check is
refused with one line naming the joint, the time and the value.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from gaitforge.export.common import Exported, ExportError
from gaitforge.kinematics import check_joint_limits
from gaitforge.robot import load_robot
from gaitforge.robot.schema import Robot
from gaitforge.version import __version__

FORMAT = "gaitforge.naoqi"
VERSION = 1
#: The robot whose limits the keyframes are checked against.
NAO_PRESET = "nao"
#: The joint NAOqi moves for both HipYawPitch joints, and the one it slaves.
COMMANDED_HIP_YAW_PITCH, SLAVED_HIP_YAW_PITCH = "LHipYawPitch", "RHipYawPitch"
#: NAOqi's ``StandInit`` leg posture, approximately (rad, per side; rolls 0): where the script starts from.
STAND_INIT = {"HipYawPitch": 0.0, "HipRoll": 0.0, "HipPitch": -0.45, "KneePitch": 0.70, "AnklePitch": -0.35,
              "AnkleRoll": 0.0}
#: The stand-up and stop-to-stand moves average at most this fraction of each joint's speed limit.
RAMP_SPEED_FRACTION = 0.2
#: … and last at least this long (s).
MIN_RAMP_S = 1.5
#: |LHipYawPitch − RHipYawPitch| above this (rad) cannot be played by the one motor.
HIP_YAW_PITCH_TOL = 1e-6
#: Relative slack on the limits for rounding (as :mod:`gaitforge.kinematics.joints`).
LIMIT_TOL = 1e-9
SCRIPT_NAME = "walk_naoqi.py"
KEYFRAMES_NAME = "gait_naoqi.json"


@dataclass(frozen=True)
class Keyframes:
    """The call's arguments: ``names``, ``times`` (shared by every joint) and ``angles`` (joints × keys)."""

    names: tuple[str, ...]
    times: np.ndarray
    angles: np.ndarray
    ramp_in_s: float
    ramp_out_s: float
    walk_start_s: float
    walk_end_s: float
    stand_init: dict[str, float]


def stand_init_angles(names: tuple[str, ...]) -> np.ndarray:
    """:data:`STAND_INIT` for joints ``names`` (``LHipPitch`` → ``HipPitch``)."""
    return np.array([STAND_INIT[n[1:]] for n in names])


def ramp_time(robot: Robot, names: tuple[str, ...], start: np.ndarray, end: np.ndarray) -> float:
    """How long a move from ``start`` to ``end`` takes at :data:`RAMP_SPEED_FRACTION` of the limits.

    At least :data:`MIN_RAMP_S`.
    """
    limits = np.array([robot.joint(n).max_speed for n in names])
    return float(max(MIN_RAMP_S, np.max(np.abs(end - start) / (RAMP_SPEED_FRACTION * limits))))


def _refuse(message: str) -> ExportError:
    return ExportError(f"the real Nao cannot follow this gait: {message}")


def check_nao_legs(robot: Robot, nao: Robot | None = None) -> None:
    """Raise :class:`ExportError` unless ``robot``'s leg joints are the Nao's (by name)."""
    nao = nao or load_robot(NAO_PRESET)
    known = {j.name for j in nao.joints}
    unknown = [n for n in robot.leg_joint_names if n not in known]
    if unknown:
        raise ExportError(f"robot {robot.name!r} has leg joints {unknown[:3]} the Nao does not; "
                          f"the NAOqi export needs a Nao (robot {NAO_PRESET!r})")


def naoqi_keyframes(walk: Exported, nao: Robot | None = None) -> Keyframes:
    """The checked keyframes of the walk (see the module docstring); raises :class:`ExportError` if refused."""
    nao = nao or load_robot(NAO_PRESET)
    check_nao_legs(walk.robot, nao)
    joints = walk.joints
    names = tuple(joints.names)
    left, right = names.index(COMMANDED_HIP_YAW_PITCH), names.index(SLAVED_HIP_YAW_PITCH)
    gap = np.abs(joints.angles[:, left] - joints.angles[:, right])
    if gap.max() > HIP_YAW_PITCH_TOL:
        k = int(np.argmax(gap))
        raise _refuse(
            f"LHipYawPitch {joints.angles[k, left]:.4f} and RHipYawPitch {joints.angles[k, right]:.4f} rad differ at "
            f"t = {joints.t[k]:.3f} s, and one motor drives both (hip_yaw_pitch 'shared' or 'zero')")
    violations = check_joint_limits(nao, joints.t, joints.angles, joints.velocities, names)
    if violations:
        more = f" (and {len(violations) - 1} more)" if len(violations) > 1 else ""
        raise _refuse(f"{violations[0].message()}{more}, against the {NAO_PRESET} preset's limits")
    sent = tuple(n for n in names if n != SLAVED_HIP_YAW_PITCH)
    columns = [names.index(n) for n in sent]
    walk_angles = joints.angles[:, columns]
    first, last = walk_angles[0], walk_angles[-1]
    ramp_in = ramp_time(nao, sent, stand_init_angles(sent), first)
    ramp_out = ramp_time(nao, sent, last, first)
    walk_t = joints.t - joints.t[0] + ramp_in
    times = np.concatenate([walk_t, [walk_t[-1] + ramp_out]])
    angles = np.column_stack([walk_angles.T, first])
    frames = Keyframes(sent, times, angles, ramp_in, ramp_out, float(walk_t[0]), float(walk_t[-1]),
                       dict(STAND_INIT))
    check_keyframes(frames, nao)
    return frames


def check_keyframes(frames: Keyframes, nao: Robot, start: np.ndarray | None = None) -> None:
    """Raise :class:`ExportError` unless the keys keep within the ranges and average within the speed limits.

    ``start`` (default :data:`STAND_INIT`) is the posture before the first key.
    """
    if not np.all(np.diff(frames.times) > 0) or frames.times[0] <= 0:
        raise ExportError("keyframe times must be positive and strictly increasing")
    start = stand_init_angles(frames.names) if start is None else start
    previous_t = 0.0
    previous = start
    for k, t in enumerate(frames.times):
        for j, name in enumerate(frames.names):
            joint = nao.joint(name)
            q = frames.angles[j, k]
            low, high = joint.range
            if q < low - LIMIT_TOL or q > high + LIMIT_TOL:
                raise _refuse(f"{name} key {q:.4f} rad at t = {t:.3f} s is outside its range {low:.4f}..{high:.4f} rad")
            speed = abs(q - previous[j]) / (t - previous_t)
            if speed > joint.max_speed * (1 + LIMIT_TOL):
                raise _refuse(f"{name} moves at {speed:.3f} rad/s before t = {t:.3f} s, above its speed limit "
                              f"{joint.max_speed:.3f} rad/s")
        previous_t, previous = t, frames.angles[:, k]


def keyframes_document(walk: Exported, frames: Keyframes, nao: Robot) -> dict[str, Any]:
    """The JSON file the script reads: the call's arguments and what the script needs to start safely."""
    times = [float(t) for t in frames.times]
    return {
        "format": FORMAT,
        "version": VERSION,
        "gaitforge": __version__,
        "robot": walk.robot.name,
        "limits_from": nao.name,
        "params": walk.params.to_dict(),
        "rate_hz": 1.0 / walk.params.dt,
        "names": list(frames.names),
        "angleLists": [[float(a) for a in row] for row in frames.angles],
        "timeLists": [list(times) for _ in frames.names],
        "isAbsolute": True,
        "stand_init": {n: float(q) for n, q in zip(frames.names, stand_init_angles(frames.names))},
        "max_speed": {n: nao.joint(n).max_speed for n in frames.names},
        "range": {n: list(nao.joint(n).range) for n in frames.names},
        "ramp_speed_fraction": RAMP_SPEED_FRACTION,
        "ramp_in_s": frames.ramp_in_s,
        "ramp_out_s": frames.ramp_out_s,
        "walk_start_s": frames.walk_start_s,
        "walk_end_s": frames.walk_end_s,
        "duration_s": times[-1],
    }


SCRIPT = r'''#!/usr/bin/env python
# -*- coding: utf-8 -*-
"""Walk a gaitforge gait on a real Nao: ALMotion.angleInterpolation(names, angleLists, timeLists, True).

Written by gaitforge __VERSION__ (gaitforge export --format naoqi) with __KEYFRAMES__ beside it.

    python __SCRIPT__ --ip NAO_IP [--port 9559] [--rest] [--dry-run]

1. ALMotion.wakeUp(), then ALRobotPosture.goToPosture("StandInit", 0.5);
2. reads the leg joints' angles; if the robot is further from the gait's first posture than the
   file's stand-up move allows (ramp_speed_fraction of each joint's speed limit), every key is
   delayed so the first move keeps that bound;
3. one blocking angleInterpolation: stand-up, the walk, stop-to-stand;
4. --rest: ALMotion.rest() at the end (sits down, stiffness off).

Keep a hand near the robot. --dry-run checks the file and prints the call without a robot.
Runs with Python 2.7 (NAOqi 2.1/2.8 SDK, "naoqi") or Python 3 ("qi").
"""
from __future__ import print_function

import argparse
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def load(path):
    with open(path) as handle:
        gait = json.load(handle)
    if gait.get("format") != "gaitforge.naoqi":
        raise SystemExit("%s: not a gaitforge NAOqi keyframe file" % path)
    return gait


def start_delay(gait, current):
    """Seconds to delay every key so the move from ``current`` to the first key stays slow enough."""
    needed = 0.0
    for name, now, lists in zip(gait["names"], current, gait["angleLists"]):
        limit = gait["ramp_speed_fraction"] * gait["max_speed"][name]
        needed = max(needed, abs(lists[0] - now) / limit)
    return max(0.0, needed - gait["ramp_in_s"])


def proxies(ip, port):
    """ALMotion and ALRobotPosture, through the naoqi SDK (Python 2) or qi (Python 3)."""
    try:
        from naoqi import ALProxy
        return ALProxy("ALMotion", ip, port), ALProxy("ALRobotPosture", ip, port)
    except ImportError:
        import qi
        session = qi.Session()
        session.connect("tcp://%s:%d" % (ip, port))
        return session.service("ALMotion"), session.service("ALRobotPosture")


def main(argv=None):
    parser = argparse.ArgumentParser(description="walk a gaitforge gait on a Nao")
    parser.add_argument("--ip", help="the Nao's address")
    parser.add_argument("--port", type=int, default=9559)
    parser.add_argument("--gait", default=os.path.join(HERE, "__KEYFRAMES__"), help="keyframe file")
    parser.add_argument("--rest", action="store_true", help="ALMotion.rest() at the end")
    parser.add_argument("--dry-run", action="store_true", help="print the call, move nothing")
    args = parser.parse_args(argv)
    gait = load(args.gait)
    names, angles, times = gait["names"], gait["angleLists"], gait["timeLists"]
    print("%s gait for %s: %d joints, %d keys, %.1f s (stand-up %.1f s, walk, stop-to-stand %.1f s)" % (
        gait["gaitforge"], gait["robot"], len(names), len(times[0]), times[0][-1], gait["ramp_in_s"],
        gait["ramp_out_s"]))
    if args.dry_run:
        print("ALMotion.angleInterpolation(%r, <%d lists>, <%d lists>, True)" % (names, len(angles), len(times)))
        return 0
    if not args.ip:
        parser.error("--ip is required (or --dry-run)")
    motion, posture = proxies(args.ip, args.port)
    motion.wakeUp()
    posture.goToPosture("StandInit", 0.5)
    delay = start_delay(gait, motion.getAngles(names, True))
    if delay > 0:
        print("the legs are further from the first posture than StandInit: starting %.2f s later" % delay)
        times = [[t + delay for t in row] for row in times]
    motion.angleInterpolation(names, angles, times, True)
    if args.rest:
        motion.rest()
    return 0


if __name__ == "__main__":
    sys.exit(main())
'''


def write_naoqi(folder: str | Path, walk: Exported) -> list[str]:
    """Write the script and the keyframe file into ``folder``; returns their names."""
    nao = load_robot(NAO_PRESET)
    frames = naoqi_keyframes(walk, nao)
    document = keyframes_document(walk, frames, nao)
    folder = Path(folder)
    (folder / KEYFRAMES_NAME).write_text(json.dumps(document, indent=1) + "\n")
    script = (SCRIPT.replace("__VERSION__", __version__).replace("__KEYFRAMES__", KEYFRAMES_NAME)
              .replace("__SCRIPT__", SCRIPT_NAME))
    path = folder / SCRIPT_NAME
    path.write_text(script)
    path.chmod(0o755)
    return [SCRIPT_NAME, KEYFRAMES_NAME]
