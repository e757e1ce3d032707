"""The output folder's conventions: prepared or refused, summary.json with the common keys, JSON-safe values."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from gaitforge.errors import GaitforgeError
from gaitforge.results import format_summary, prepare_out_dir, write_summary
from gaitforge.version import __version__


def test_the_folder_is_made_with_its_parents_and_a_file_is_refused(tmp_path):
    out = prepare_out_dir(tmp_path / "a" / "b")
    assert out.is_dir() and out == tmp_path / "a" / "b"
    assert prepare_out_dir(out) == out  # an existing folder is fine
    (tmp_path / "f").write_text("x")
    with pytest.raises(GaitforgeError, match=r"output folder '.*f' is a file, not a folder"):
        prepare_out_dir(tmp_path / "f")


def test_the_summary_has_the_common_keys_and_json_safe_values(tmp_path):
    fields = {"steps": np.int64(4), "distance_m": np.float32(0.5), "margin": math.inf, "track": np.arange(3.0),
              "where": Path("out/x"), "nested": {1: (np.float64(2.5), math.nan)}}
    summary = write_summary(tmp_path, "plan", "nao-thesis", ["b.csv", "a.csv", "b.csv"], **fields)
    on_disk = json.loads((tmp_path / "summary.json").read_text())
    assert on_disk == summary
    assert summary["command"] == "plan" and summary["gaitforge"] == __version__ and summary["robot"] == "nao-thesis"
    assert summary["files"] == ["a.csv", "b.csv", "summary.json"]
    assert summary["steps"] == 4 and summary["distance_m"] == 0.5 and summary["margin"] is None  # inf: no JSON
    assert summary["track"] == [0.0, 1.0, 2.0] and summary["where"] == "out/x"
    assert summary["nested"] == {"1": [2.5, None]}


def test_the_printed_block_shows_the_chosen_keys():
    text = format_summary({"steps": 4, "speed_mps": 0.123456, "robot": "nao"}, ["robot", "speed_mps", "absent"])
    assert text.splitlines() == ["  robot          nao", "  speed_mps      0.1235", "  absent         None"]
