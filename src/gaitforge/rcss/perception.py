"""Typed perceptions from rcssserver3d (SimSpark, Nao) and rcssservermj (MuJoCo, K1/T1).

:func:`parse_perception` turns one server message into a frozen
:class:`Perception`. Units are converted on the way in, so the rest of
gaitforge sees SI units only:

=================  ==============================  =====================
perceptor          on the wire                     in :class:`Perception`
=================  ==============================  =====================
``HJ`` ax / vx     degrees, degrees/s              rad, rad/s
``JS`` axs / vxs   degrees, degrees/s              rad, rad/s
``GYR`` rt         degrees/s (both servers)        rad/s
``ACC`` a          m/s²                            m/s²
``See`` pol        m, degrees, degrees             m, rad, rad
``See`` mypos      m, field frame                  m (``Vision.my_pos``)
``See`` myorien    degrees                         rad (``Vision.my_orien_rad``)
``quat`` q         w x y z                         (w, x, y, z)
``pos`` p          m, field frame                  m
``FRP`` c / f      m / N                           m / N
=================  ==============================  =====================

The parser is forgiving where a real run needs it to be: a malformed part of
a message (an ``HJ`` whose angle is not a number, a ``GYR`` with two values) is
logged on the ``gaitforge.rcss`` logger, listed in
:attr:`Perception.malformed`, and skipped; perceptors it does not know are kept
verbatim in :attr:`Perception.extra`. Only a message that is not an
S-expression at all, or holds no expression, raises
:class:`~gaitforge.rcss.errors.ProtocolError`.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass, field

from gaitforge.rcss.errors import ProtocolError
from gaitforge.rcss.sexpr import SExpr, parse

log = logging.getLogger("gaitforge.rcss")

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]

_DEG = math.pi / 180.0  # x * _DEG is bit-identical to math.radians(x), and cheaper
_isfinite = math.isfinite


@dataclass(frozen=True, slots=True)
class JointState:
    """One hinge joint: angle (rad) and, where the server reports it, velocity (rad/s)."""

    angle_rad: float
    velocity_rad_s: float | None = None


@dataclass(frozen=True, slots=True)
class FRP:
    """A force resistance perceptor reading (SimSpark foot sensors, only sent while touching).

    ``contact_m`` is the centre of pressure relative to the sensor's body,
    ``force_n`` the total force on it.
    """

    contact_m: Vec3
    force_n: Vec3


@dataclass(frozen=True, slots=True)
class PolarPoint:
    """A seen point in the camera frame: distance (m), azimuth and elevation (rad)."""

    distance_m: float
    azimuth_rad: float
    elevation_rad: float


@dataclass(frozen=True, slots=True)
class SeenPlayer:
    """A robot in view: its team and number where seen, and its body parts (head, feet, arms...)."""

    team: str | None
    player_id: int | None
    parts: dict[str, PolarPoint]


@dataclass(frozen=True, slots=True)
class Vision:
    """The ``See`` perceptor: the raw subtree, plus what could be read from it.

    ``landmarks`` maps each object with one ``pol`` point (flags ``F1L``,
    goal posts ``G1R``, the ball ``B``, the K1 field points ``l_llf``...) to its
    position; ``lines`` holds the two end points of each seen field line ``L``.

    Ground truth, when rcssserver3d's vision perceptor is told to send it
    (``setSenseMyPos`` / ``setSenseMyOrien`` / ``setSenseBallPos`` true, as in
    the training mode of :func:`gaitforge.servers.launch`), is read too:
    ``my_pos`` from ``(mypos x y z)``, the perceptor's (the head's) position in
    the field frame, m; ``my_orien_rad`` from ``(myorien θ)``, θ =
    atan2(up_y, up_x) of the head's local y axis (the Nao's forward) in the
    field frame, degrees on the wire, rad here (0 = facing +x, the opponent
    goal; counter-clockwise positive); ``ball_pos`` from ``(ballpos x y z)``.
    The server flips all three for the right team. None when not sent.
    """

    raw: list[SExpr]
    landmarks: dict[str, PolarPoint]
    lines: tuple[tuple[PolarPoint, PolarPoint], ...]
    players: tuple[SeenPlayer, ...]
    my_pos: Vec3 | None = None
    my_orien_rad: float | None = None
    ball_pos: Vec3 | None = None


@dataclass(frozen=True, slots=True)
class Perception:
    """One cycle's perception, in SI units (see the module docstring for the conversions).

    ``time`` is the server clock (``(time (now t))``), ``game_time`` and
    ``play_mode`` come from ``GS`` (``t``, ``pm``), and every other ``GS``
    field (``sl``, ``sr``, ``unum``, ``team``, ``tl``, ``tr``...) is kept as
    text in ``game_state``. ``gyro``, ``accel``, ``torso_quat`` and
    ``torso_pos`` come from the first ``GYR``, ``ACC``, ``quat`` and ``pos``
    perceptor; any further ones land in ``extra``. ``extra`` maps each
    unknown perceptor name (``hear``, ``MIC``, ``AgentState``, ``syn``...) to
    its raw subtrees in message order, and ``malformed`` holds a one-line
    reason for each part that was skipped.
    """

    time: float | None = None
    game_time: float | None = None
    play_mode: str | None = None
    game_state: dict[str, str] = field(default_factory=dict)
    joints: dict[str, JointState] = field(default_factory=dict)
    gyro: Vec3 | None = None
    accel: Vec3 | None = None
    torso_quat: Quat | None = None
    torso_pos: Vec3 | None = None
    touch: dict[str, bool] = field(default_factory=dict)
    force_resistance: dict[str, FRP] = field(default_factory=dict)
    see: Vision | None = None
    extra: dict[str, list[SExpr]] = field(default_factory=dict)
    malformed: tuple[str, ...] = ()


class _Malformed(Exception):
    """A part of a message that cannot be read; caught per perceptor, never escapes this module."""


class _Builder:
    """The mutable fields of a Perception while a message is being read."""

    __slots__ = (
        "accel",
        "extra",
        "force_resistance",
        "game_state",
        "game_time",
        "gyro",
        "joints",
        "malformed",
        "play_mode",
        "see",
        "time",
        "torso_pos",
        "torso_quat",
        "touch",
    )

    def __init__(self) -> None:
        self.time: float | None = None
        self.game_time: float | None = None
        self.play_mode: str | None = None
        self.game_state: dict[str, str] = {}
        self.joints: dict[str, JointState] = {}
        self.gyro: Vec3 | None = None
        self.accel: Vec3 | None = None
        self.torso_quat: Quat | None = None
        self.torso_pos: Vec3 | None = None
        self.touch: dict[str, bool] = {}
        self.force_resistance: dict[str, FRP] = {}
        self.see: Vision | None = None
        self.extra: dict[str, list[SExpr]] = {}
        self.malformed: list[str] = []

    def skip(self, what: str, reason: object) -> None:
        """Record and log one skipped part."""
        text = f"{what}: {reason}"
        self.malformed.append(text)
        log.warning("skipped malformed %s", text)

    def keep_extra(self, head: str, node: list[SExpr]) -> None:
        """Keep a perceptor this module does not interpret."""
        self.extra.setdefault(head, []).append(node)

    def build(self) -> Perception:
        """The frozen perception."""
        return Perception(
            self.time, self.game_time, self.play_mode, self.game_state, self.joints, self.gyro,
            self.accel, self.torso_quat, self.torso_pos, self.touch, self.force_resistance,
            self.see, self.extra, tuple(self.malformed),
        )  # fmt: skip


def parse_perception(text: str) -> Perception:
    """The perception in one server message (either server).

    Raises :class:`ProtocolError` only when ``text`` is not a well-formed
    S-expression message or holds no parenthesised expression; every other
    defect is skipped and recorded (see the module docstring).
    """
    tree = parse(text)
    builder = _Builder()
    seen_list = False
    for node in tree:
        if type(node) is not list:
            builder.skip("top-level atom", repr(node)[:40])
            continue
        seen_list = True
        if not node or type(node[0]) is not str:
            builder.skip("expression", "has no name")
            continue
        head = node[0]
        handler = _HANDLERS.get(head)
        if handler is None:
            builder.keep_extra(head, node)
            continue
        try:
            handler(node, builder)
        except (_Malformed, LookupError, ValueError, TypeError) as exc:
            builder.skip(head, str(exc) or type(exc).__name__)
    if not seen_list:
        raise ProtocolError(f"not a perception: no (...) expression in {text[:40]!r}")
    return builder.build()


# --- value readers -----------------------------------------------------------------------------


def _num(value: SExpr) -> float:
    """A finite float from an atom."""
    if type(value) is not str:
        raise _Malformed("expected a number, got a list")
    try:
        number = float(value)
    except ValueError:
        raise _Malformed(f"not a number: {value[:20]!r}") from None
    if not _isfinite(number):
        raise _Malformed(f"not a finite number: {value[:20]!r}")
    return number


def _atom(value: SExpr) -> str:
    """An atom, not a list."""
    if type(value) is not str:
        raise _Malformed("expected a name, got a list")
    return value


def _vec3(sub: SExpr, scale: float = 1.0) -> Vec3:
    """``(key x y z)`` as a 3-tuple, each value times ``scale``."""
    if type(sub) is not list or len(sub) != 4:
        raise _Malformed(f"expected ({_key(sub)} x y z)")
    return (_num(sub[1]) * scale, _num(sub[2]) * scale, _num(sub[3]) * scale)


def _key(sub: SExpr) -> str:
    """The name of a sub-expression, for error texts."""
    return sub[0] if type(sub) is list and sub and type(sub[0]) is str else "?"


def _fields(node: list[SExpr]) -> dict[str, list[SExpr]]:
    """The ``(key ...)`` children of ``node``, by key (the last one wins)."""
    out: dict[str, list[SExpr]] = {}
    for sub in node[1:]:
        if type(sub) is list and sub and type(sub[0]) is str:
            out[sub[0]] = sub
    return out


def _required(fields: dict[str, list[SExpr]], key: str, size: int = 2) -> list[SExpr]:
    """The ``(key ...)`` child with exactly ``size`` items."""
    sub = fields.get(key)
    if sub is None:
        raise _Malformed(f"no ({key} ...)")
    if len(sub) != size:
        raise _Malformed(f"({key} ...) has {len(sub) - 1} values, expected {size - 1}")
    return sub


def _name(node: list[SExpr]) -> str:
    """The ``(n <name>)`` of a perceptor."""
    return _atom(_required(_fields(node), "n")[1])


# --- perceptor handlers ------------------------------------------------------------------------


def _time(node: list[SExpr], b: _Builder) -> None:
    """``(time (now 884.69))``."""
    b.time = _num(_required(_fields(node), "now")[1])


def _game_state(node: list[SExpr], b: _Builder) -> None:
    """``(GS (t 0.0)(pm BeforeKickOff)(tl test)(sl 0)(sr 0))``, field by field.

    A bad field is skipped alone, so a garbled clock cannot hide the play mode.
    """
    for sub in node[1:]:
        key = _key(sub)
        try:
            if key == "?" or len(sub) < 2:
                raise _Malformed("field without a value")
            if key == "t":
                b.game_time = _num(sub[1])
            elif key == "pm":
                b.play_mode = _atom(sub[1])
            else:
                b.game_state[key] = " ".join(_atom(value) for value in sub[1:])
        except _Malformed as exc:
            b.skip(f"GS field {key}", exc)


def _gyro(node: list[SExpr], b: _Builder) -> None:
    """``(GYR (n torso) (rt x y z))`` in deg/s (SimSpark and rcssservermj alike)."""
    if b.gyro is None:
        b.gyro = _vec3(_fields(node).get("rt", ["rt"]), _DEG)
    else:
        b.keep_extra("GYR", node)


def _accel(node: list[SExpr], b: _Builder) -> None:
    """``(ACC (n torso) (a x y z))`` in m/s²."""
    if b.accel is None:
        b.accel = _vec3(_fields(node).get("a", ["a"]))
    else:
        b.keep_extra("ACC", node)


def _quat(node: list[SExpr], b: _Builder) -> None:
    """``(quat (n torso_quat) (q w x y z))`` (rcssservermj ground truth)."""
    if b.torso_quat is None:
        sub = _required(_fields(node), "q", 5)
        b.torso_quat = (_num(sub[1]), _num(sub[2]), _num(sub[3]), _num(sub[4]))
    else:
        b.keep_extra("quat", node)


def _pos(node: list[SExpr], b: _Builder) -> None:
    """``(pos (n torso_pos) (p x y z))`` (rcssservermj ground truth, field frame)."""
    if b.torso_pos is None:
        b.torso_pos = _vec3(_fields(node).get("p", ["p"]))
    else:
        b.keep_extra("pos", node)


def _hinge_joint(node: list[SExpr], b: _Builder) -> None:
    """``(HJ (n hj1) (ax -0.00))``, with ``(vx v)`` on rcssservermj; degrees in.

    The hot perceptor (22 per message), hence the hand-rolled loop.
    """
    name = angle = velocity = None
    for sub in node[1:]:
        if type(sub) is list and len(sub) == 2:
            key = sub[0]
            if key == "n":
                name = sub[1]
            elif key == "ax":
                angle = sub[1]
            elif key == "vx":
                velocity = sub[1]
    if type(name) is not str:
        raise _Malformed("no (n <name>)")
    if angle is None:
        raise _Malformed(f"{name} has no (ax <angle>)")
    try:
        state = JointState(_num(angle) * _DEG, None if velocity is None else _num(velocity) * _DEG)
    except _Malformed as exc:
        raise _Malformed(f"{name}: {exc}") from None
    b.joints[name] = state


def _joint_states(node: list[SExpr], b: _Builder) -> None:
    """``(JS (names a b) (axs 1 2) (vxs 3 4))``: rcssservermj's compact alternative to HJ."""
    fields = _fields(node)
    names = fields.get("names")
    angles = fields.get("axs")
    if names is None or angles is None or len(names) != len(angles):
        raise _Malformed("expected (names ...) and (axs ...) of equal length")
    velocities = fields.get("vxs")
    if velocities is not None and len(velocities) != len(names):
        raise _Malformed("(vxs ...) and (names ...) differ in length")
    for i in range(1, len(names)):
        velocity = None if velocities is None else _num(velocities[i]) * _DEG
        b.joints[_atom(names[i])] = JointState(_num(angles[i]) * _DEG, velocity)


def _touch(node: list[SExpr], b: _Builder) -> None:
    """``(TCH (n bumper) (val 0))`` on SimSpark, ``(TCH n bumper val 0)`` (flat) on rcssservermj."""
    flat: list[SExpr] = []
    for item in node[1:]:
        flat.extend(item if type(item) is list else (item,))
    pairs = dict(zip(flat[0::2], flat[1::2], strict=False))  # an odd count is rejected below
    if len(flat) % 2 or "n" not in pairs or "val" not in pairs:
        raise _Malformed("expected n <name> val <0|1>")
    b.touch[_atom(pairs["n"])] = _num(pairs["val"]) != 0


def _force_resistance(node: list[SExpr], b: _Builder) -> None:
    """``(FRP (n lf) (c x y z) (f x y z))``."""
    fields = _fields(node)
    name = _atom(_required(fields, "n")[1])
    contact = _vec3(fields.get("c", ["c"]))
    force = _vec3(fields.get("f", ["f"]))
    b.force_resistance[name] = FRP(contact, force)


def _see(node: list[SExpr], b: _Builder) -> None:
    """``(See (F1L (pol d a e)) (L (pol ...) (pol ...)) (P (team T) (id 1) (head (pol ...))) ...)``.

    A bad object is skipped alone; ``raw`` keeps the whole subtree either way.
    """
    landmarks: dict[str, PolarPoint] = {}
    lines: list[tuple[PolarPoint, PolarPoint]] = []
    players: list[SeenPlayer] = []
    my_pos: Vec3 | None = None
    my_orien: float | None = None
    ball_pos: Vec3 | None = None
    for sub in node[1:]:
        key = _key(sub)
        try:
            if type(sub) is not list or key == "?":
                raise _Malformed("object without a name")
            if key == "L":
                lines.append(_line(sub))
            elif key == "P":
                players.append(_player(sub))
            elif key == "mypos":
                my_pos = _vec3(sub)
            elif key == "myorien":
                if len(sub) != 2:
                    raise _Malformed(f"expected (myorien θ), got {len(sub) - 1} values")
                my_orien = _num(sub[1]) * _DEG
            elif key == "ballpos":
                ball_pos = _vec3(sub)
            else:
                point = _pol_of(sub)
                if point is not None:
                    landmarks[key] = point
        except _Malformed as exc:
            b.skip(f"See object {key}", exc)
    b.see = Vision(node, landmarks, tuple(lines), tuple(players), my_pos, my_orien, ball_pos)


def _polar(sub: SExpr) -> PolarPoint:
    """``(pol distance azimuth elevation)``, degrees in."""
    if type(sub) is not list or len(sub) != 4 or sub[0] != "pol":
        raise _Malformed("expected (pol d a e)")
    return PolarPoint(_num(sub[1]), _num(sub[2]) * _DEG, _num(sub[3]) * _DEG)


def _pol_of(sub: list[SExpr]) -> PolarPoint | None:
    """The ``(pol ...)`` child of an object, or None for objects without one (``mypos`` etc.)."""
    for item in sub[1:]:
        if type(item) is list and item and item[0] == "pol":
            return _polar(item)
    return None


def _line(sub: list[SExpr]) -> tuple[PolarPoint, PolarPoint]:
    """``(L (pol ...) (pol ...))``."""
    if len(sub) != 3:
        raise _Malformed(f"a line needs 2 end points, got {len(sub) - 1}")
    return (_polar(sub[1]), _polar(sub[2]))


def _player(sub: list[SExpr]) -> SeenPlayer:
    """``(P (team T) (id 3) (head (pol ...)) (lfoot (pol ...)) ...)``."""
    team: str | None = None
    player_id: int | None = None
    parts: dict[str, PolarPoint] = {}
    for item in sub[1:]:
        key = _key(item)
        if key == "team" and len(item) == 2:
            team = _atom(item[1])
        elif key == "id" and len(item) == 2:
            number = _num(item[1])
            if number != int(number):
                raise _Malformed(f"player id {item[1]!r} is not an integer")
            player_id = int(number)
        elif key != "?":
            point = _pol_of(item)  # type: ignore[arg-type]  # _key() checked it is a list
            if point is not None:
                parts[key] = point
    return SeenPlayer(team, player_id, parts)


_HANDLERS: dict[str, Callable[[list[SExpr], _Builder], None]] = {
    "time": _time,
    "GS": _game_state,
    "GYR": _gyro,
    "ACC": _accel,
    "quat": _quat,
    "pos": _pos,
    "HJ": _hinge_joint,
    "JS": _joint_states,
    "TCH": _touch,
    "FRP": _force_resistance,
    "See": _see,
}
