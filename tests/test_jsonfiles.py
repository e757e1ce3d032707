"""The shared JSON reader: contents, and one-line errors naming the file."""

from __future__ import annotations

import pytest

from gaitforge.errors import GaitforgeError, GaitParamsError
from gaitforge.jsonfiles import read_json


def test_reads_the_contents(tmp_path) -> None:
    path = tmp_path / "a.json"
    path.write_text('{"period": [0.4, 0.6]}')
    assert read_json(path, "bounds file") == {"period": [0.4, 0.6]}


@pytest.mark.parametrize(
    ("content", "message"),
    [(None, "cannot read my file: No such file or directory"),
     ('{"a": 1,', "my file is not valid JSON: Expecting property name enclosed in double quotes at line 1"),
     (b"\xff\xfe\x00", "my file is not a text file (not UTF-8)")],
)  # fmt: skip
def test_errors_name_the_file_and_the_problem(tmp_path, content, message) -> None:
    path = tmp_path / "a.json"
    if isinstance(content, bytes):
        path.write_bytes(content)
    elif content is not None:
        path.write_text(content)
    with pytest.raises(GaitParamsError) as info:
        read_json(path, "my file", GaitParamsError)
    assert str(info.value) == message and isinstance(info.value, GaitforgeError)
