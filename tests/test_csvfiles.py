"""The time-series CSV reader: columns chosen by the caller, errors naming the row and the column."""

from __future__ import annotations

import numpy as np
import pytest

from gaitforge.csvfiles import read_time_series
from gaitforge.errors import GaitforgeError


def _all_numeric(header):
    return [h for h in header if h != "contact"]


def _write(tmp_path, text, name="series.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_numeric_and_text_columns_are_read_in_the_callers_order(tmp_path):
    path = _write(tmp_path, "t,x,contact\n0,1.5,L\n0.1,2.5,D\n\n0.2,3.5,R\n")
    columns, values, texts = read_time_series(path, "a series", _all_numeric, ("contact",))
    assert columns == ("t", "x")
    assert np.array_equal(values, [[0.0, 1.5], [0.1, 2.5], [0.2, 3.5]])  # the blank line is skipped
    assert texts[:, 0].tolist() == ["L", "D", "R"]


@pytest.mark.parametrize("text, message", [
    ("", "series.csv: file is empty"),
    ("t,y\n0,1\n0.1,1\n0.2,1\n", "series.csv: missing columns x"),
    ("t,x,x\n0,1,1\n0.1,1,1\n0.2,1,1\n", "series.csv: duplicate columns x"),
    ("t,x\n0,1\n0.1\n0.2,1\n", "series.csv: row 3 has 1 fields, expected 2"),
    ("t,x\n0,1\n0.1,one\n0.2,1\n", "series.csv: row 3, column x: not a number: 'one'"),
    ("t,x\n0,1\n0.1,nan\n0.2,1\n", "series.csv: row 3, column x: value is nan"),
    ("t,x\n0,1\n0.1,1\n", "series.csv: needs at least 3 samples, got 2"),
    ("t,x\n0,1\n0.2,1\n0.1,1\n", "series.csv: row 4, column t: time must increase (0.2 then 0.1)"),
])
def test_bad_files_are_one_line_errors_naming_row_and_column(tmp_path, text, message):
    with pytest.raises(GaitforgeError) as info:
        read_time_series(_write(tmp_path, text), "a series", lambda header: ["t", "x"])
    assert str(info.value) == message


def test_a_missing_file_names_what_it_is(tmp_path):
    with pytest.raises(GaitforgeError, match=r"cannot read a joint file '.*nope.csv': No such file"):
        read_time_series(tmp_path / "nope.csv", "a joint file", _all_numeric)
