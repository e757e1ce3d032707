"""Which options the command line gave, without argparse's private parts.

The convention: an option whose value may also come from elsewhere (a
checkpoint being resumed, a server's own default robot) has ``default=None``
in its parser, so ``None`` on the namespace means "not given". Its value is
then the first that is set of: the command line, each fallback mapping in
turn (a checkpoint's config, its ``settings``…), a last default.
"""

from __future__ import annotations

import argparse
from collections.abc import Iterable, Mapping
from typing import Any

__all__ = ["MISSING", "given", "given_any", "resolve"]


class _Missing:
    """The type of :data:`MISSING`: no value anywhere (distinct from ``None``)."""

    def __repr__(self) -> str:
        return "MISSING"


#: What :func:`resolve` returns when neither the command line nor a fallback sets an option and no default is given.
MISSING: Any = _Missing()


def given(args: argparse.Namespace, name: str) -> bool:
    """Did the command line set option ``name`` (its namespace attribute, ``default=None``)?"""
    return getattr(args, name, None) is not None


def given_any(args: argparse.Namespace, names: Iterable[str]) -> list[str]:
    """The options of ``names`` the command line set, in the order of ``names``."""
    return [name for name in names if given(args, name)]


def resolve(args: argparse.Namespace, name: str, *fallbacks: Mapping[str, Any] | None, default: Any = MISSING) -> Any:
    """The command line's value of ``name`` if given, else the first fallback mapping holding it, else ``default``.

    ``None`` fallbacks are skipped (no checkpoint). A fallback holding ``None``
    for ``name`` counts as holding it: a saved ``None`` is a value.
    """
    value = getattr(args, name, None)
    if value is not None:
        return value
    for source in fallbacks:
        if source is not None and name in source:
            return source[name]
    return default
