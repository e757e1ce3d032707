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
import re
from collections.abc import Callable
from dataclasses import dataclass, field

from gaitforge.rcss.errors import ProtocolError
from gaitforge.rcss.readers import DEG, Malformed, Quat, Vec3, atom, fields_of, key_of, num, required, vec3
from gaitforge.rcss.sexpr import SExpr, parse
from gaitforge.rcss.vision import Vision, read_see

log = logging.getLogger("gaitforge.rcss")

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
        """Record one skipped part (logged at debug level: the agent warns once per kind)."""
        text = f"{what}: {reason}"
        self.malformed.append(text)
        log.debug("skipped malformed %s", text)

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


def parse_perception(text: str, *, vision: bool = True) -> Perception:
    """The perception in one server message (either server).

    Raises :class:`ProtocolError` only when ``text`` is not a well-formed
    S-expression message or holds no parenthesised expression; every other
    defect is skipped and recorded (see the module docstring).

    ``vision=False`` is for a reader that looks at no ``See`` (the rcssservermj agent, whose ground truth is
    ``torso_pos``): the ``See`` perceptor is cut out unread and kept as its text (``extra`` maps "See" to
    ``[text]``), so ``see`` is None and nothing in it is checked. rcssservermj sends one every other cycle,
    and reading it was over two fifths of such a message's parse (156 → 88 µs, docs/benchmarks.md).
    """
    builder = _Builder()
    if not vision:
        text = _without_vision(text, builder)
    rest = _hinge_joints_at_once(text, builder)
    try:
        tree = parse(rest) if rest.strip() else []
    except ProtocolError:
        tree = parse(text)  # raises, with the offsets of the message as it came
    seen_list = bool(builder.joints)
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
        except (Malformed, LookupError, ValueError, TypeError) as exc:
            builder.skip(head, str(exc) or type(exc).__name__)
    if not seen_list:
        raise ProtocolError(f"not a perception: no (...) expression in {text[:40]!r}")
    return builder.build()


def _without_vision(text: str, b: _Builder) -> str:
    """``text`` without its ``(See ...)`` subtrees, each kept as text in ``b.extra`` under "See"; ``text`` as it is
    where one does not close (the tree parse then reports it). The servers' See nests four deep at most, so one
    regular expression finds it; a deeper one is matched by counting its parentheses."""
    if "(See" not in text:
        return text
    seen = b.extra.setdefault("See", [])
    kept, last = [], 0
    for match in _SEE.finditer(text):
        kept.append(text[last:match.start()])
        seen.append(match.group())
        last = match.end()
    rest = "".join(kept) + text[last:]
    start = rest.find("(See")
    while start >= 0:  # deeper than _SEE reads
        depth, end = 0, -1
        for paren in _PAREN.finditer(rest, start):
            depth += 1 if paren.group() == "(" else -1
            if depth == 0:
                end = paren.end()
                break
        if end < 0:
            b.extra.pop("See")
            return text
        seen.append(rest[start:end])
        rest = rest[:start] + rest[end:]
        start = rest.find("(See", start)
    return rest


_SEE = re.compile(r"\(See(?:[^()]++|\((?:[^()]++|\((?:[^()]++|\([^()]*+\))*+\))*+\))*+\)")  # possessive
_PAREN = re.compile(r"[()]")

# The servers' own spelling of a hinge joint, (HJ (n hj1) (ax -0.00)) or (HJ (n q_hj1)(ax -0.0)(vx -0.0)).
_HJ = re.compile(r"\(HJ \(n ([^\s()]+)\) ?\(ax ([^\s()]+)\)(?: ?\(vx ([^\s()]+)\))?\)")


def _hinge_joints_at_once(text: str, b: _Builder) -> str:
    """The message without its hinge joints, which are read into ``b`` by one regular expression: they are most
    of a perception (22 of its ~30 perceptors), and reading them as a tree cost two thirds of the parse. Only when
    every ``HJ`` is in the servers' own spelling and every value a finite number; else ``text`` as it is, for
    :func:`_hinge_joint` to read (and report) them one by one as before."""
    if "(HJ " not in text:
        return text
    joints = {}
    try:
        for name, angle, velocity in _HJ.findall(text):
            joints[name] = JointState(num(angle) * DEG, num(velocity) * DEG if velocity else None)
    except Malformed:
        return text
    rest = _HJ.sub("", text)
    if "(HJ" in rest:
        return text
    b.joints.update(joints)
    return rest


# --- perceptor handlers ------------------------------------------------------------------------


def _time(node: list[SExpr], b: _Builder) -> None:
    """``(time (now 884.69))``."""
    b.time = num(required(fields_of(node), "now")[1])


def _game_state(node: list[SExpr], b: _Builder) -> None:
    """``(GS (t 0.0)(pm BeforeKickOff)(tl test)(sl 0)(sr 0))``, field by field.

    A bad field is skipped alone, so a garbled clock cannot hide the play mode.
    """
    for sub in node[1:]:
        key = key_of(sub)
        try:
            if key == "?" or len(sub) < 2:
                raise Malformed("field without a value")
            if key == "t":
                b.game_time = num(sub[1])
            elif key == "pm":
                b.play_mode = atom(sub[1])
            else:
                b.game_state[key] = " ".join(atom(value) for value in sub[1:])
        except Malformed as exc:
            b.skip(f"GS field {key}", exc)


def _gyro(node: list[SExpr], b: _Builder) -> None:
    """``(GYR (n torso) (rt x y z))`` in deg/s (SimSpark and rcssservermj alike)."""
    if b.gyro is None:
        b.gyro = vec3(fields_of(node).get("rt", ["rt"]), DEG)
    else:
        b.keep_extra("GYR", node)


def _accel(node: list[SExpr], b: _Builder) -> None:
    """``(ACC (n torso) (a x y z))`` in m/s²."""
    if b.accel is None:
        b.accel = vec3(fields_of(node).get("a", ["a"]))
    else:
        b.keep_extra("ACC", node)


def _quat(node: list[SExpr], b: _Builder) -> None:
    """``(quat (n torso_quat) (q w x y z))`` (rcssservermj ground truth)."""
    if b.torso_quat is None:
        sub = required(fields_of(node), "q", 5)
        b.torso_quat = (num(sub[1]), num(sub[2]), num(sub[3]), num(sub[4]))
    else:
        b.keep_extra("quat", node)


def _pos(node: list[SExpr], b: _Builder) -> None:
    """``(pos (n torso_pos) (p x y z))`` (rcssservermj ground truth, field frame)."""
    if b.torso_pos is None:
        b.torso_pos = vec3(fields_of(node).get("p", ["p"]))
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
        raise Malformed("no (n <name>)")
    if angle is None:
        raise Malformed(f"{name} has no (ax <angle>)")
    try:
        state = JointState(num(angle) * DEG, None if velocity is None else num(velocity) * DEG)
    except Malformed as exc:
        raise Malformed(f"{name}: {exc}") from None
    b.joints[name] = state


def _joint_states(node: list[SExpr], b: _Builder) -> None:
    """``(JS (names a b) (axs 1 2) (vxs 3 4))``: rcssservermj's compact alternative to HJ."""
    fields = fields_of(node)
    names = fields.get("names")
    angles = fields.get("axs")
    if names is None or angles is None or len(names) != len(angles):
        raise Malformed("expected (names ...) and (axs ...) of equal length")
    velocities = fields.get("vxs")
    if velocities is not None and len(velocities) != len(names):
        raise Malformed("(vxs ...) and (names ...) differ in length")
    for i in range(1, len(names)):
        velocity = None if velocities is None else num(velocities[i]) * DEG
        b.joints[atom(names[i])] = JointState(num(angles[i]) * DEG, velocity)


def _touch(node: list[SExpr], b: _Builder) -> None:
    """``(TCH (n bumper) (val 0))`` on SimSpark, ``(TCH n bumper val 0)`` (flat) on rcssservermj."""
    flat: list[SExpr] = []
    for item in node[1:]:
        flat.extend(item if type(item) is list else (item,))
    pairs = dict(zip(flat[0::2], flat[1::2], strict=False))  # an odd count is rejected below
    if len(flat) % 2 or "n" not in pairs or "val" not in pairs:
        raise Malformed("expected n <name> val <0|1>")
    b.touch[atom(pairs["n"])] = num(pairs["val"]) != 0


def _force_resistance(node: list[SExpr], b: _Builder) -> None:
    """``(FRP (n lf) (c x y z) (f x y z))``."""
    fields = fields_of(node)
    name = atom(required(fields, "n")[1])
    contact = vec3(fields.get("c", ["c"]))
    force = vec3(fields.get("f", ["f"]))
    b.force_resistance[name] = FRP(contact, force)


def _see(node: list[SExpr], b: _Builder) -> None:
    """``(See ...)``: :func:`~gaitforge.rcss.vision.read_see`, its bad objects skipped alone."""
    b.see = read_see(node, b.skip)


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
