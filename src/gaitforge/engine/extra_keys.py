"""One typed reader for the opt-in settings that walk-engine stages take from a gait file's ``extra``.

``params.extra`` (:class:`~gaitforge.plan.params.GaitParams`) is a flat dict of numbers that every stage reads
its own keys from. A stage whose settings are a frozen dataclass declares its keys as a table of specs, each
naming the key, the field it sets and the values it may take:

* :class:`Number`: a real number (not a bool), stored as float, finite unless ``infinite`` allows +∞ (a bound
  that is "never"), with ``low`` < x (``closed``: ``low`` ≤ x) and x ≤ ``high``; a field that is a tuple takes
  the key as its entry ``index``;
* :class:`Choice`: one of a few whole numbers (0/1 for a switch), stored as bool (``kind`` bool) or int.

:func:`read_settings` builds the dataclass from the keys that are present (absent or None: the field's
default), :func:`check_settings` checks every :class:`Number` field of one however it was built (its
``__post_init__``, so a directly built one is held to the same ranges), and :func:`reject_unknown` names a key
under a stage's prefix that no stage reads (a typo would otherwise leave the setting at its default, silently).
A stage that reads a key or two itself takes each with its spec's ``value`` (checked; absent: the default).
Every error is a :class:`~gaitforge.errors.GaitParamsError` (a bad setting of the gait) of one line that names the
stage, the key and the value.

Which keys exist at all is one table, :data:`~gaitforge.plan.params.EXTRA_KEYS`, where the gait file is loaded
(:func:`~gaitforge.plan.params.check_extra_keys`: a key nothing reads is an error naming the file and the
closest known keys). It lives in ``plan``, below the engine and the searches that read the keys, so that the
loader needs no import from above its layer; tests/engine/test_extra_keys.py holds each of its entries equal
to the reader's own declaration (the spec tables ``KEYS`` of the stages and of the navigator, the walk limits'
fields, the modes' parameters), so neither can change without the other.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any, TypeVar

from gaitforge.errors import GaitParamsError, UnknownChoiceError

__all__ = ["Choice", "Number", "check_settings", "is_number", "number", "read_settings", "reject_unknown"]

T = TypeVar("T")


def is_number(value: Any) -> bool:
    """Whether ``value`` is a real number: an int or float (numpy's too), not a bool (True is no gain)."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def number(extra: Mapping[str, Any], key: str, default: Any, where: str) -> Any:
    """``extra[key]`` as a float, ``default`` where it is absent or None; a value that is not a number is an
    error naming the key and the value (the range is the caller's, :meth:`Number.check`)."""
    value = extra.get(key)
    if value is None:
        return default
    if not is_number(value):
        raise GaitParamsError(f"{where}: {key} must be a number, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class Number:
    """A numeric key: ``key`` of ``extra`` sets ``field`` (its entry ``index`` where the field is a tuple) to a
    float x with ``low`` < x (``closed``: ≤) and x ≤ ``high``, finite unless ``infinite`` allows +∞."""

    key: str
    field: str
    low: float = -math.inf
    closed: bool = True
    high: float = math.inf
    infinite: bool = False
    index: int | None = None
    what: str = ""  # the value in words ("a share of the gait's turn rate"), before its range in the error

    def read(self, extra: Mapping[str, Any], where: str) -> float | None:
        """The key's value as a float, or None where it is absent (or None)."""
        return number(extra, self.key, None, where)

    def value(self, extra: Mapping[str, Any], where: str, default: Any = None) -> Any:
        """The key's value as a float, checked (:meth:`check`), or ``default`` (unchecked) where it is absent."""
        value = self.read(extra, where)
        if value is None:
            return default
        self.check(value, where)
        return value

    def check(self, value: Any, where: str) -> None:
        """An error naming the key and ``value`` unless it is in range (None: the field unset, allowed)."""
        if value is None:
            return
        ok = is_number(value) and not math.isnan(value) and (math.isfinite(value) or self._infinite_ok(value))
        if not (ok and (value >= self.low if self.closed else value > self.low) and value <= self.high):
            raise GaitParamsError(f"{where}: {self.key} must be {self.describe()}, got {value!r}")

    def _infinite_ok(self, value: float) -> bool:
        return self.infinite and value == math.inf

    def describe(self) -> str:
        """The allowed values in words: ``a finite number >= 0``, ``... > 0 and <= 0.5``, ``... (or inf)``."""
        bounds = []
        if self.low > -math.inf:
            bounds.append(f"{'>=' if self.closed else '>'} {self.low:g}")
        if self.high < math.inf:
            bounds.append(f"<= {self.high:g}")
        text = "a finite number" + (" " + " and ".join(bounds) if bounds else "")
        text += " (or inf)" if self.infinite else ""
        return f"{self.what}, {text}" if self.what else text


@dataclass(frozen=True)
class Choice:
    """A key that is one of ``values`` (whole numbers; 0 and 1 for a switch), stored in ``field`` as ``kind``."""

    key: str
    field: str
    values: tuple[int, ...] = (0, 1)
    kind: type = bool

    def read(self, extra: Mapping[str, Any], where: str) -> bool | int | None:
        """The key's value as ``kind``, or None where it is absent (or None); an error naming the key and the
        value where it is not one of :attr:`values` (a bool neither: 0 and 1 are numbers in a gait file)."""
        value = extra.get(self.key)
        if value is None:
            return None
        if not is_number(value) or value not in self.values:
            raise GaitParamsError(f"{where}: {self.key} must be one of {', '.join(map(str, self.values))}, "
                                 f"got {value!r}")  # fmt: skip
        return self.kind(int(value))

    def value(self, extra: Mapping[str, Any], where: str, default: Any = None) -> Any:
        """The key's value as :attr:`kind` (checked by :meth:`read`), or ``default`` where it is absent."""
        value = self.read(extra, where)
        return default if value is None else value


Spec = Number | Choice


def read_settings(cls: type[T], extra: Mapping[str, Any], specs: Iterable[Spec], where: str) -> T:
    """``cls`` (a dataclass) with each field a present key of ``specs`` sets, the others at their defaults."""
    defaults = {f.name: f.default for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    values: dict[str, Any] = {}
    for spec in specs:
        value = spec.read(extra, where)
        if value is None:
            continue
        index = getattr(spec, "index", None)
        if index is None:
            values[spec.field] = value
        else:  # one entry of a tuple field
            entries = list(values.get(spec.field, defaults[spec.field]))
            entries[index] = value
            values[spec.field] = tuple(entries)
    return cls(**values)


def check_settings(settings: Any, specs: Iterable[Spec], where: str) -> None:
    """An error naming the key and the value for the first :class:`Number` field of ``settings`` out of range."""
    for spec in specs:
        if isinstance(spec, Number):
            value = getattr(settings, spec.field)
            spec.check(value if spec.index is None else value[spec.index], where)


def reject_unknown(extra: Mapping[str, Any], prefix: str, known: Iterable[str], where: str) -> None:
    """An error naming a key of ``extra`` that starts with ``prefix`` but is none of ``known`` (a typo), and the
    known ones."""
    known = sorted(set(known))
    for key in extra:
        if str(key).startswith(prefix) and key not in known:
            raise UnknownChoiceError(f"{prefix}* key", key, known, where)
