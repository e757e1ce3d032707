"""S-expressions as the RoboCup 3D servers speak them.

A server message is a run of parenthesised expressions such as
``(time (now 12.3))(GYR (n torso) (rt 0.1 0 0))``. :func:`parse` turns it into
nested Python lists of ``str`` atoms; :func:`format` and :func:`dumps` go the
other way for building commands.

The parser is the hot path of an agent (one call per 20 ms cycle, and the
fuzz bench calls it 100,000 times), so it trades elegance for speed: the
tokenizer is ``str.replace`` + ``str.split``, which runs in C and is about
twice as fast in CPython as ``re.findall`` with the equivalent pattern
``[()]|[^()\\s]+`` (it yields the same tokens: both split on
``str.isspace`` characters). The tree is built with an explicit stack, so no
input can hit Python's recursion limit, and nesting deeper than
:data:`MAX_DEPTH` is rejected. Every malformed input raises
:class:`~gaitforge.rcss.errors.ProtocolError` and nothing else.
"""

from __future__ import annotations

import builtins
import math
import numbers
from collections.abc import Sequence
from typing import TypeAlias

from gaitforge.rcss.errors import ProtocolError

SExpr: TypeAlias = "str | list[SExpr]"
"""An atom (a non-empty ``str`` without whitespace or parentheses) or a list of expressions."""

MAX_DEPTH = 64
"""Deepest nesting accepted; real perceptions nest at most 4 levels (See > P > part > pol)."""

_SHOW = 40  # characters of context an error message quotes


def parse(text: str) -> list[SExpr]:
    """The top-level expressions of ``text``, as nested lists of ``str`` atoms.

    ``parse("(a (b 1))(c)")`` is ``[["a", ["b", "1"]], ["c"]]``. Atoms are
    kept as text (numbers are not converted) and top-level atoms are kept too.
    Raises :class:`ProtocolError` for a non-``str`` argument, an empty or
    blank message, unbalanced parentheses, or nesting deeper than
    :data:`MAX_DEPTH`.
    """
    if not isinstance(text, str):
        raise ProtocolError(f"expected a str message, got {type(text).__name__}")
    # Padding the parentheses turns them into their own tokens; split() then
    # drops every run of whitespace, all in C.
    tokens = text.replace("(", " ( ").replace(")", " ) ").split()
    if not tokens:
        raise ProtocolError("empty message")
    root: list[SExpr] = []
    stack: list[list[SExpr]] = []  # the open lists above ``current``
    current = root
    append = root.append  # bound once per list: the loop's cheapest call
    for tok in tokens:
        if tok == "(":
            if len(stack) >= MAX_DEPTH:
                raise _located(text, f"nesting deeper than {MAX_DEPTH} levels")
            node: list[SExpr] = []
            append(node)
            stack.append(current)
            current = node
            append = node.append
        elif tok == ")":
            if not stack:
                raise _located(text, "unbalanced ')'")
            current = stack.pop()
            append = current.append
        else:
            append(tok)
    if stack:
        raise ProtocolError(f"unbalanced '(': {len(stack)} left open at the end of {_preview(text)}")
    return root


def _located(text: str, what: str) -> ProtocolError:
    """The error for ``what``, with the character offset where it happens (slow path, errors only)."""
    depth = 0
    where = len(text)
    for offset, char in enumerate(text):
        depth += (char == "(") - (char == ")")
        if depth > MAX_DEPTH or depth < 0:
            where = offset
            break
    return ProtocolError(f"{what} at offset {where} of {_preview(text)}")


def _preview(text: str) -> str:
    """A short, one-line, printable quote of a message for error texts."""
    shown = text[:_SHOW].encode("unicode_escape").decode("ascii")
    more = f"... ({len(text)} chars)" if len(text) > _SHOW else ""
    return f"'{shown}'{more}"


def is_atom(value: object) -> bool:
    """Whether ``value`` can be written as one atom: a non-empty ``str`` without whitespace or parentheses."""
    if not isinstance(value, str) or not value or "(" in value or ")" in value:
        return False
    # split() is the parser's own definition of whitespace, so the two cannot disagree.
    pieces = value.split()
    return len(pieces) == 1 and pieces[0] == value


def dumps(expr: SExpr) -> str:
    """One expression as text: an atom as itself, a list as ``(a b (c d))``.

    Raises :class:`ProtocolError` for anything :func:`parse` would not give
    back unchanged: an empty or non-``str`` atom, an atom with whitespace or
    parentheses, or nesting deeper than :data:`MAX_DEPTH`.
    """
    parts: list[str] = []
    _write(expr, parts, 0)
    return "".join(parts)


def format(
    exprs: Sequence[SExpr],
) -> str:  # the module's natural verb; builtins.format stays reachable as builtins.format
    """A whole message from top-level expressions; ``parse(format(tree)) == tree`` for any valid tree.

    Written ``(init (unum 1)(teamname T))`` style, as the servers' manuals
    show commands: a space follows every atom that has a successor, while
    lists follow each other without one.
    """
    if isinstance(exprs, str):
        raise ProtocolError("format() takes a sequence of expressions; use dumps() for one atom")
    parts: list[str] = []
    _write_items(exprs, parts, 0)
    if not parts:
        raise ProtocolError("cannot format an empty message")
    return "".join(parts)


def _write(expr: SExpr, parts: list[str], depth: int) -> None:
    """Append the text of ``expr`` to ``parts`` (recursion is bounded by MAX_DEPTH)."""
    if isinstance(expr, list):
        if depth >= MAX_DEPTH:
            raise ProtocolError(f"expression nests deeper than {MAX_DEPTH} levels")
        parts.append("(")
        _write_items(expr, parts, depth + 1)
        parts.append(")")
    elif is_atom(expr):
        parts.append(expr)
    else:
        raise ProtocolError(f"not a valid atom: {builtins.repr(expr)[:_SHOW]}")


def _write_items(items: Sequence[SExpr], parts: list[str], depth: int) -> None:
    """Append ``items`` side by side, with a space after each atom that has a successor."""
    previous_atom = False
    for item in items:
        if previous_atom:
            parts.append(" ")
        _write(item, parts, depth)
        previous_atom = not isinstance(item, list)


def number(value: float) -> str:
    """A finite number as a compact, deterministic atom: 4 decimals, trailing zeros dropped.

    ``number(1.0) == "1"``, ``number(-30.25) == "-30.25"``, ``number(1e-7) == "0"``
    (never ``"-0"``). Raises :class:`ProtocolError` for NaN, infinities and
    non-numbers, which no server would accept.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ProtocolError(f"not a number: {builtins.repr(value)[:_SHOW]}")
    try:
        real = float(value)
    except OverflowError:
        raise ProtocolError(f"number too large: {builtins.repr(value)[:_SHOW]}") from None
    if not math.isfinite(real):
        raise ProtocolError(f"not a finite number: {real!r}")
    text = f"{real:.4f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def number_atoms(values) -> list[str]:
    """:func:`number` of each of ``values`` (a float array or sequence), checked in one pass: the agent's 22 or
    44 joint numbers a cycle, where one call each (its type checks and all) cost a tenth of the cycle. Raises
    :class:`ProtocolError` naming the first NaN or infinity."""
    row = [float(value) for value in values] if not hasattr(values, "tolist") else values.tolist()
    if not all(map(math.isfinite, row)):
        bad = next(value for value in row if not math.isfinite(value))
        raise ProtocolError(f"not a finite number: {bad!r}")
    out = [f"{value:.4f}".rstrip("0").rstrip(".") for value in row]
    return ["0" if text in ("-0", "") else text for text in out]
