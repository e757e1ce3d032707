"""``gaitforge report DIR``: the page of a folder, and one-line errors for a folder that is not one."""

from __future__ import annotations

import json

import pytest

from gaitforge.cli import main


@pytest.mark.parametrize(
    "setup, message",
    [
        (lambda p: None, "no folder"),
        (lambda p: p.mkdir(), "holds no summary.json, here or below"),
        (lambda p: p.write_text("x"), "is a file"),
        (lambda p: (p.mkdir(), (p / "summary.json").write_text("{bad")), "is not valid JSON (line 1"),
    ],
)
def test_bad_folders_are_one_line_errors(tmp_path, capsys, setup, message):
    target = tmp_path / "target"
    setup(target)
    assert main(["report", str(target)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_the_page_is_written_where_out_says_and_its_size_printed(tmp_path, capsys):
    run = tmp_path / "run"
    run.mkdir()
    (run / "summary.json").write_text(json.dumps({"command": "plan", "robot": "nao-thesis", "gaitforge": "0.1.0"}))
    target = tmp_path / "pages" / "run.html"
    assert main(["report", str(run), "--out", str(target)]) == 0
    assert target.read_text().lstrip().lower().startswith("<!doctype html>")
    assert f"report → {target} (" in capsys.readouterr().out and not (run / "report.html").exists()
    assert main(["report", str(run), "--out", str(tmp_path)]) == 2  # a folder is not a page
