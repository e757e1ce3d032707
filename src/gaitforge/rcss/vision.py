"""The ``See`` perceptor: landmarks, field lines and robots in view, and the training-mode ground truth.

:func:`read_see` reads one ``See`` subtree into a :class:`Vision` (distances in
m, angles in rad; the wire's degrees converted with
:data:`~gaitforge.rcss.readers.DEG`), skipping a bad object alone.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from gaitforge.rcss.readers import DEG, Malformed, Vec3, atom, key_of, num, vec3
from gaitforge.rcss.sexpr import SExpr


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


def read_see(node: list[SExpr], skip: Callable[[str, object], None]) -> Vision:
    """``(See (F1L (pol d a e)) (L (pol ...) (pol ...)) (P (team T) (id 1) (head (pol ...))) ...)``.

    A bad object is skipped alone (``skip(what, reason)`` records it); ``raw``
    keeps the whole subtree either way.
    """
    landmarks: dict[str, PolarPoint] = {}
    lines: list[tuple[PolarPoint, PolarPoint]] = []
    players: list[SeenPlayer] = []
    my_pos: Vec3 | None = None
    my_orien: float | None = None
    ball_pos: Vec3 | None = None
    for sub in node[1:]:
        key = key_of(sub)
        try:
            if type(sub) is not list or key == "?":
                raise Malformed("object without a name")
            if key == "L":
                lines.append(_line(sub))
            elif key == "P":
                players.append(_player(sub))
            elif key == "mypos":
                my_pos = vec3(sub)
            elif key == "myorien":
                if len(sub) != 2:
                    raise Malformed(f"expected (myorien θ), got {len(sub) - 1} values")
                my_orien = num(sub[1]) * DEG
            elif key == "ballpos":
                ball_pos = vec3(sub)
            else:
                point = _pol_of(sub)
                if point is not None:
                    landmarks[key] = point
        except Malformed as exc:
            skip(f"See object {key}", exc)
    return Vision(node, landmarks, tuple(lines), tuple(players), my_pos, my_orien, ball_pos)


def _polar(sub: SExpr) -> PolarPoint:
    """``(pol distance azimuth elevation)``, degrees in."""
    if type(sub) is not list or len(sub) != 4 or sub[0] != "pol":
        raise Malformed("expected (pol d a e)")
    return PolarPoint(num(sub[1]), num(sub[2]) * DEG, num(sub[3]) * DEG)


def _pol_of(sub: list[SExpr]) -> PolarPoint | None:
    """The ``(pol ...)`` child of an object, or None for objects without one (``mypos`` etc.)."""
    for item in sub[1:]:
        if type(item) is list and item and item[0] == "pol":
            return _polar(item)
    return None


def _line(sub: list[SExpr]) -> tuple[PolarPoint, PolarPoint]:
    """``(L (pol ...) (pol ...))``."""
    if len(sub) != 3:
        raise Malformed(f"a line needs 2 end points, got {len(sub) - 1}")
    return (_polar(sub[1]), _polar(sub[2]))


def _player(sub: list[SExpr]) -> SeenPlayer:
    """``(P (team T) (id 3) (head (pol ...)) (lfoot (pol ...)) ...)``."""
    team: str | None = None
    player_id: int | None = None
    parts: dict[str, PolarPoint] = {}
    for item in sub[1:]:
        key = key_of(item)
        if key == "team" and len(item) == 2:
            team = atom(item[1])
        elif key == "id" and len(item) == 2:
            number = num(item[1])
            if number != int(number):
                raise Malformed(f"player id {item[1]!r} is not an integer")
            player_id = int(number)
        elif key != "?":
            point = _pol_of(item)  # type: ignore[arg-type]  # key_of() checked it is a list
            if point is not None:
                parts[key] = point
    return SeenPlayer(team, player_id, parts)
