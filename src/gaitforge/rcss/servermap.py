"""How a robot's joints appear to each RoboCup 3D server: names, signs, offsets and PD gains.

The mapping comes from the robot description, never from tables in code:

* **rcssservermj** (MuJoCo; Booster K1 and T1): :func:`rcssservermj_map`
  reads it from the robot's MJCF, the file the server itself loads. The
  server's naming rule (``rcsssmj.sim.simulation.Simulation.ctrl_motor`` and
  ``generate_perceptions``, version 0.2.1) is:

  - an *effector* ``<e>`` is a joint driven by three actuators named
    ``<e>_tau`` (motor), ``<e>_pos`` (position) and ``<e>_vel`` (velocity);
    the action ``(<e> q° dq°/s kp kd tau)`` sets their controls and the
    position/velocity gains, so the joint gets
    ``kp·(q - q_now) + kd·(dq - dq_now) + tau``;
  - a *perceptor* is the name of the joint's ``jointpos`` sensor
    (``q_llj4``), reported as ``(HJ (n q_llj4) (ax °) (vx °/s))``.

  Both are read from the compiled model (actuator → joint, sensor → joint),
  so the rule ``q_<p>j<n>`` ↔ ``<p>e<n>`` (:func:`~gaitforge.rcss.commands.effector_for`)
  is checked, not assumed. Server angles are the MJCF joint angles: sign 1,
  offset 0 (the robot description from the same MJCF uses the same zero).

  **PD gains.** The MJCF leaves the position and velocity actuators' gains at
  MuJoCo's defaults (the server overwrites them with every action), so they
  are derived from what the MJCF does say about each joint: its actuator
  torque limit ``actuatorfrcrange`` (τ_max) and, from the compiled model at
  q = 0, the joint-space inertia M_ii it moves (armature included):

  - ``kp = τ_max / SATURATION_ERROR_RAD``: the servo reaches its torque limit
    at an error of 0.08 rad (4.6°), stiff enough to play a planned gait
    open loop (with 0.25 rad, or Booster's own kp 80 / kd 2 for K1, the
    stance leg sags and K1 falls within seconds);
  - ``kd = kp · DAMPING_TIME_S`` (0.02 s);
  - both capped for the server's explicit integration of the actuator
    forces (physics step h = :data:`SERVER_TIMESTEP_S`): ``kp ≤ M_ii / h²``
    and ``kd ≤ M_ii / h``. Only light joints hit the caps (K1's elbow yaw
    and head); without them a light link's servo oscillates and explodes.

  For K1 this gives legs kp 250-500 N·m/rad (knee 500, hip roll 437, hip
  pitch 375, hip yaw and ankles 250) with kd = 0.02·kp.

* **rcssserver3d** (SimSpark; the Nao): the robot preset states its own map
  (``robot.servers["rcssserver3d"]``, in ``nao-simspark.json``):
  :func:`rcssserver3d_map` returns it, checked.

:class:`JointMap` compiles a :class:`~gaitforge.robot.schema.ServerMap` into
arrays for the agent's hot loop: perceptions → robot angles, robot targets →
server angles, in one fixed joint order.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from gaitforge.errors import RobotDescriptionError
from gaitforge.rcss.commands import effector_for
from gaitforge.rcss.errors import ProtocolError
from gaitforge.rcss.perception import JointState
from gaitforge.robot.schema import Robot, ServerJoint, ServerMap

RCSSSERVERMJ = "rcssservermj"
RCSSSERVER3D = "rcssserver3d"
SERVERS = (RCSSSERVERMJ, RCSSSERVER3D)

SATURATION_ERROR_RAD = 0.08
"""Position error (rad) at which a derived rcssservermj servo reaches its joint's torque limit (4.6°)."""
DAMPING_TIME_S = 0.02
"""kd / kp of the derived rcssservermj gains (s)."""
SERVER_TIMESTEP_S = 0.005
"""rcssservermj's physics step (``<option timestep>`` of rcsssmj's soccer world.xml; 4 per 20 ms cycle)."""
FALLBACK_TORQUE_NM = 20.0
"""τ_max for a joint whose MJCF states no actuator force range (none in K1 or T1)."""

_ACTUATOR_SUFFIXES = ("_tau", "_pos", "_vel")


# --- rcssservermj: from the MJCF ---------------------------------------------------------------


def rcsssmj_robot_file(model: str) -> Path:
    """The MJCF that rcssservermj loads for ``(init <model> ...)`` (``K1``, ``T1``).

    Raises :class:`RobotDescriptionError` when rcsssmj is not installed or
    ships no such robot.
    """
    try:
        import rcsssmj  # noqa: PLC0415 - optional dependency (extra "rcss")
    except ImportError:
        raise RobotDescriptionError(
            f"robot {model!r} for rcssservermj needs the rcsssmj package (pip install 'gaitforge[rcss]')"
        ) from None
    folder = Path(rcsssmj.__file__).parent / "resources" / "robots"
    path = folder / model / "robot.xml"
    if not path.is_file():
        known = sorted(p.name for p in folder.iterdir() if (p / "robot.xml").is_file()) if folder.is_dir() else []
        raise RobotDescriptionError(
            f"rcssservermj has no robot {model!r} (rcsssmj ships {', '.join(known) or 'none'})"
        )
    return path


def rcssservermj_map(source: Robot | str | Path, robot_type: str | None = None) -> ServerMap:
    """The rcssservermj joint map of an MJCF robot (see the module docstring for the rules).

    ``source`` is the MJCF file, a robot model name the server knows
    (``"K1"``, ``"T1"``), or a :class:`Robot`: its own
    ``servers["rcssservermj"]`` if it has one, else the map of the server's
    MJCF of the same name (a robot read from that MJCF has its joint names).
    ``robot_type`` is the name for ``(init <robot_type> ...)``; by default
    the MJCF's model name. Joints without a complete effector (all three of
    ``_tau``/``_pos``/``_vel``) or without a ``jointpos`` sensor are left out.
    """
    if isinstance(source, Robot):
        if RCSSSERVERMJ in source.servers:
            return source.servers[RCSSSERVERMJ]
        mapped = _mjcf_map(str(rcsssmj_robot_file(source.name)), robot_type or source.name)
        unknown = sorted(set(mapped.joints) - {j.name for j in source.joints})
        if unknown:
            raise RobotDescriptionError(
                f"robot {source.name!r} has no joints {unknown[:3]} of the rcssservermj {source.name} model"
            )
        return mapped
    path = Path(source)
    if not path.suffix and not path.exists():
        path = rcsssmj_robot_file(str(source))
    return _mjcf_map(str(path.resolve()), robot_type)


def servermap_to_dict(server_map: ServerMap) -> dict[str, Any]:
    """The JSON form of a map, as a robot description's ``servers.<name>`` entry holds it."""
    return {
        "robot_type": server_map.robot_type,
        "notes": server_map.notes,
        "joints": {
            name: {
                "effector": j.effector,
                "perceptor": j.perceptor,
                "sign": j.sign,
                "offset": j.offset,
                "kp": j.kp,
                "kd": j.kd,
            }
            for name, j in server_map.joints.items()
        },
    }


@lru_cache(maxsize=16)
def _mjcf_map(path: str, robot_type: str | None) -> ServerMap:
    """The map of one MJCF file (compiled once per path)."""
    import mujoco  # noqa: PLC0415

    label = Path(path).name
    try:
        model = mujoco.MjModel.from_xml_path(path)
    except ValueError as exc:
        raise RobotDescriptionError(f"{label}: MuJoCo cannot read it: {' '.join(str(exc).split())}") from None
    hinge = int(mujoco.mjtJoint.mjJNT_HINGE)
    joint_trn = int(mujoco.mjtTrn.mjTRN_JOINT)
    # actuators by joint: {joint id: {suffix: base name}}
    actuators: dict[int, dict[str, str]] = {}
    for a in range(model.nu):
        name = model.actuator(a).name
        if int(model.actuator_trntype[a]) != joint_trn:
            continue
        for suffix in _ACTUATOR_SUFFIXES:
            if name.endswith(suffix) and len(name) > len(suffix):
                actuators.setdefault(int(model.actuator_trnid[a, 0]), {})[suffix] = name[: -len(suffix)]
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    inertia = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, inertia, data.qM)
    step = SERVER_TIMESTEP_S
    perceptors: dict[int, str] = {}
    for s in range(model.nsensor):
        if int(model.sensor_type[s]) == int(mujoco.mjtSensor.mjSENS_JOINTPOS):
            perceptors[int(model.sensor_objid[s])] = model.sensor(s).name
    joints: dict[str, ServerJoint] = {}
    for j in range(model.njnt):
        if int(model.jnt_type[j]) != hinge:
            continue
        bases = actuators.get(j, {})
        effectors = set(bases.values())
        if len(bases) != len(_ACTUATOR_SUFFIXES) or len(effectors) != 1 or j not in perceptors:
            continue
        effector = effectors.pop()
        perceptor = perceptors[j]
        try:
            rule = effector_for(perceptor)
        except ProtocolError:
            rule = None
        if rule != effector:
            raise RobotDescriptionError(
                f"{label}: joint {model.joint(j).name!r} has perceptor {perceptor!r} but effector {effector!r}; "
                f"rcssservermj agents expect {rule!r}"
            )
        low, high = model.jnt_actfrcrange[j]
        limited = bool(model.jnt_actfrclimited[j]) and high > low
        torque = float(max(abs(low), abs(high))) if limited else FALLBACK_TORQUE_NM
        m_ii = float(inertia[model.jnt_dofadr[j], model.jnt_dofadr[j]])
        kp = min(torque / SATURATION_ERROR_RAD, m_ii / step**2)
        kd = min(kp * DAMPING_TIME_S, m_ii / step)
        joints[model.joint(j).name] = ServerJoint(
            effector=effector,
            perceptor=perceptor,
            sign=1.0,
            offset=0.0,
            kp=round(kp, 3),
            kd=round(kd, 4),
        )
    if not joints:
        raise RobotDescriptionError(
            f"{label}: no joint has rcssservermj actuators (<e>_tau, <e>_pos, <e>_vel) and a jointpos sensor"
        )
    name = robot_type or model.names[: model.names.index(b"\0")].decode() or Path(path).parent.name
    notes = (
        f"derived from {label} by gaitforge.rcss.servermap: effectors from the <e>_tau/_pos/_vel actuators, "
        f"perceptors from the jointpos sensors; kp = actuatorfrcrange / {SATURATION_ERROR_RAD} rad, "
        f"kd = kp * {DAMPING_TIME_S} s, capped at M_ii / h^2 and M_ii / h (h = {SERVER_TIMESTEP_S} s)"
    )
    return ServerMap(server=RCSSSERVERMJ, robot_type=name, joints=joints, notes=notes)


# --- rcssserver3d: from the robot preset -------------------------------------------------------


def rcssserver3d_map(robot: Robot) -> ServerMap:
    """The SimSpark map the robot description states (``servers["rcssserver3d"]``)."""
    server_map = robot.servers.get(RCSSSERVER3D)
    if server_map is None:
        raise RobotDescriptionError(
            f"robot {robot.name!r} has no rcssserver3d joint map; rcssserver3d drives the Nao (preset nao-simspark)"
        )
    return server_map


def server_map(robot: Robot, server: str) -> ServerMap:
    """The robot's joint map for ``server`` (``rcssservermj`` or ``rcssserver3d``)."""
    if server == RCSSSERVERMJ:
        return rcssservermj_map(robot)
    if server == RCSSSERVER3D:
        return rcssserver3d_map(robot)
    raise RobotDescriptionError(f"unknown server {server!r} (known: {', '.join(SERVERS)})")


# --- the compiled map --------------------------------------------------------------------------


@dataclass(frozen=True)
class JointMap:
    """A server map in a fixed joint order, as arrays (the agent's per-cycle conversions).

    ``names`` are robot joint names, ``effectors`` and ``perceptors`` the
    server's, ``sign``/``offset`` arrays with ``server = sign * q + offset``;
    ``kp``/``kd`` arrays (NaN where the map states no gain).
    """

    server: str
    robot_type: str
    names: tuple[str, ...]
    effectors: tuple[str, ...]
    perceptors: tuple[str, ...]
    sign: np.ndarray
    offset: np.ndarray
    kp: np.ndarray
    kd: np.ndarray

    @classmethod
    def from_server_map(cls, server_map: ServerMap, order: tuple[str, ...] | list[str] | None = None) -> JointMap:
        """Compile ``server_map``; ``order`` (robot joint names) first, then the map's remaining joints."""
        order = list(order or ())
        missing = [n for n in order if n not in server_map.joints]
        if missing:
            raise RobotDescriptionError(
                f"the {server_map.server} map of {server_map.robot_type!r} has no joints {missing[:4]}"
            )
        names = order + [n for n in server_map.joints if n not in order]
        js = [server_map.joints[n] for n in names]

        def gains(values: list[float | None]) -> np.ndarray:
            return np.array([math.nan if v is None else float(v) for v in values])

        return cls(
            server=server_map.server,
            robot_type=server_map.robot_type,
            names=tuple(names),
            effectors=tuple(j.effector for j in js),
            perceptors=tuple(j.perceptor for j in js),
            sign=np.array([j.sign for j in js], dtype=float),
            offset=np.array([j.offset for j in js], dtype=float),
            kp=gains([j.kp for j in js]),
            kd=gains([j.kd for j in js]),
        )

    def __len__(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        """Position of robot joint ``name``."""
        try:
            return self.names.index(name)
        except ValueError:
            raise RobotDescriptionError(f"joint {name!r} is not in the {self.server} map") from None

    def to_server(self, q: np.ndarray) -> np.ndarray:
        """Server angles (rad) for robot angles ``q`` (this map's order)."""
        return self.sign * q + self.offset

    def from_server(self, server_angles: np.ndarray) -> np.ndarray:
        """Robot angles for server angles (``sign`` is ±1, so its own inverse)."""
        return (server_angles - self.offset) * self.sign

    def read(self, joints: Mapping[str, JointState], previous: np.ndarray | None = None) -> tuple[np.ndarray, int]:
        """Robot angles from a perception's joints, and how many perceptors were missing.

        A missing perceptor keeps its ``previous`` angle (or NaN).
        """
        out = np.full(len(self.names), np.nan) if previous is None else previous.copy()
        missing = 0
        get = joints.get
        for i, perceptor in enumerate(self.perceptors):
            state = get(perceptor)
            if state is None:
                missing += 1
            else:
                out[i] = (state.angle_rad - self.offset[i]) * self.sign[i]
        return out, missing
