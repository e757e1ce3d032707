"""Reading the project's time-series CSV files with errors that name the row and the column.

``cartesian.csv`` and ``joints.csv`` share one reader: a header row, a time
column ``t`` that must increase, numeric columns that must be finite, and
optional text columns (contact codes).
"""

from __future__ import annotations

import csv
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from gaitforge.errors import GaitforgeError

ColumnChooser = Callable[[list[str]], Sequence[str]]


def read_time_series(
    path: str | Path, what: str, numeric: ColumnChooser, text: Sequence[str] = ()
) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    """(numeric column names, values (n, k), text values (n, m)) of a CSV time series.

    ``numeric(header)`` names the numeric columns to read, ``t`` first; it
    may raise :class:`GaitforgeError` for a header it rejects. Raises
    :class:`GaitforgeError` for an unreadable file, missing or duplicate
    columns, a short row, a value that is not a finite number (naming row and
    column), fewer than 3 samples, or time that does not increase.
    """
    path = Path(path)
    try:
        handle = path.open(newline="")
    except OSError as exc:
        raise GaitforgeError(f"cannot read {what} {str(path)!r}: {exc.strerror}") from None
    with handle:
        reader = csv.reader(handle)
        header = next(reader, None)
        if header is None:
            raise GaitforgeError(f"{path.name}: file is empty")
        header = [h.strip() for h in header]
        columns = tuple(numeric(header))
        missing = [c for c in (*columns, *text) if c not in header]
        if missing:
            raise GaitforgeError(f"{path.name}: missing columns {', '.join(missing)}")
        dupes = sorted({h for h in header if header.count(h) > 1})
        if dupes:
            raise GaitforgeError(f"{path.name}: duplicate columns {', '.join(dupes)}")
        num_index = [header.index(c) for c in columns]
        text_index = [header.index(c) for c in text]
        values: list[list[float]] = []
        texts: list[list[str]] = []
        for row_no, row in enumerate(reader, start=2):
            if not row:
                continue
            if len(row) < len(header):
                raise GaitforgeError(f"{path.name}: row {row_no} has {len(row)} fields, expected {len(header)}")
            values.append([_finite(row[i], path.name, row_no, col) for col, i in zip(columns, num_index)])
            texts.append([row[i] for i in text_index])
    if len(values) < 3:
        raise GaitforgeError(f"{path.name}: needs at least 3 samples, got {len(values)}")
    data = np.asarray(values)
    _check_time(data[:, 0], path.name)
    return columns, data, np.asarray(texts, dtype=str).reshape(len(texts), len(text))


def _finite(raw: str, name: str, row_no: int, column: str) -> float:
    try:
        number = float(raw)
    except ValueError:
        raise GaitforgeError(f"{name}: row {row_no}, column {column}: not a number: {raw!r}") from None
    if not np.isfinite(number):
        raise GaitforgeError(f"{name}: row {row_no}, column {column}: value is {raw}")
    return number


def _check_time(t: np.ndarray, name: str) -> None:
    step = np.diff(t)
    if (step <= 0).any():
        bad = int(np.argmax(step <= 0))
        raise GaitforgeError(
            f"{name}: row {bad + 3}, column t: time must increase ({t[bad]:.6g} then {t[bad + 1]:.6g})"
        )
