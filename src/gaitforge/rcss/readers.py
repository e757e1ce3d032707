"""Reading values out of parsed perceptors: numbers, names, 3-vectors, keyed fields.

Each reader takes a piece of a parsed S-expression (:mod:`gaitforge.rcss.sexpr`)
and returns the value, or raises :class:`Malformed` with a one-line reason;
:func:`~gaitforge.rcss.perception.parse_perception` catches it per perceptor
and skips that part alone. :data:`DEG` converts the wire's degrees to radians.
"""

from __future__ import annotations

import math

from gaitforge.rcss.sexpr import SExpr

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]

DEG = math.pi / 180.0
"""Degrees to radians: ``x * DEG`` is bit-identical to ``math.radians(x)``, and cheaper."""
_isfinite = math.isfinite  # a module global: one lookup less per number on the hot path


class Malformed(Exception):
    """A part of a message that cannot be read; caught per perceptor, never escapes the perception parser."""


def num(value: SExpr) -> float:
    """A finite float from an atom."""
    if type(value) is not str:
        raise Malformed("expected a number, got a list")
    try:
        number = float(value)
    except ValueError:
        raise Malformed(f"not a number: {value[:20]!r}") from None
    if not _isfinite(number):
        raise Malformed(f"not a finite number: {value[:20]!r}")
    return number


def atom(value: SExpr) -> str:
    """An atom, not a list."""
    if type(value) is not str:
        raise Malformed("expected a name, got a list")
    return value


def vec3(sub: SExpr, scale: float = 1.0) -> Vec3:
    """``(key x y z)`` as a 3-tuple, each value times ``scale``."""
    if type(sub) is not list or len(sub) != 4:
        raise Malformed(f"expected ({key_of(sub)} x y z)")
    return (num(sub[1]) * scale, num(sub[2]) * scale, num(sub[3]) * scale)


def key_of(sub: SExpr) -> str:
    """The name of a sub-expression, for error texts."""
    return sub[0] if type(sub) is list and sub and type(sub[0]) is str else "?"


def fields_of(node: list[SExpr]) -> dict[str, list[SExpr]]:
    """The ``(key ...)`` children of ``node``, by key (the last one wins)."""
    out: dict[str, list[SExpr]] = {}
    for sub in node[1:]:
        if type(sub) is list and sub and type(sub[0]) is str:
            out[sub[0]] = sub
    return out


def required(fields: dict[str, list[SExpr]], key: str, size: int = 2) -> list[SExpr]:
    """The ``(key ...)`` child with exactly ``size`` items."""
    sub = fields.get(key)
    if sub is None:
        raise Malformed(f"no ({key} ...)")
    if len(sub) != size:
        raise Malformed(f"({key} ...) has {len(sub) - 1} values, expected {size - 1}")
    return sub

