"""What the report reads from a folder: runs by their summary.json, tables, pictures, notes, gait files."""

from __future__ import annotations

import json

import pytest

from gaitforge.report.collect import ReportError, collect, read_table


def _run(folder, command="plan", **files):
    folder.mkdir(parents=True)
    (folder / "summary.json").write_text(json.dumps({"command": command, "robot": "nao", "gaitforge": "0.1.0"}))
    for name, text in files.items():
        (folder / name.replace("_", ".", 1) if "_" in name else folder / name).write_text(text)
    return folder


def test_one_run_with_its_table_picture_note_and_gait(tmp_path):
    run_dir = _run(tmp_path / "r", zmp_csv="t,x,support\n0,1.5,L\n0.1,,D\n", notes_md="# Notes\n| a |\n")
    (run_dir / "zmp.png").write_bytes(b"\x89PNG....")
    (run_dir / "gait.json").write_text(json.dumps({"robot": "nao", "params": {"steps": 4}}))
    (run_dir / "report.html").write_text("<html>")  # the page itself is never part of the page
    run = collect(run_dir)
    assert run.command == "plan" and run.robot == "nao" and run.version == "0.1.0" and run.params == {"steps": 4}
    assert [t.name for t in run.tables] == ["zmp.csv"] and run.tables[0].numeric == [True, True, False]
    assert [m.name for m in run.images] == ["zmp.png"] and run.images[0].mime == "image/png"
    assert run.notes[0][0] == "notes.md" and "report.html" not in dict(run.files)
    assert run.all_runs() == [run]


def test_a_folder_of_runs_is_looked_through_to_every_summary(tmp_path):
    _run(tmp_path / "a")
    _run(tmp_path / "deep" / "er" / "b", command="zmp")
    (tmp_path / ".hidden").mkdir()
    root = collect(tmp_path)
    assert root.summary is None and root.command == "—"
    assert [r.label for r in root.all_runs()] == ["a", "deep/er/b"]
    assert [r.command for r in root.all_runs()] == ["plan", "zmp"]


def test_a_csv_table_reads_columns_as_numbers_where_they_are(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("t,label\n0,a\n0.5,b\n\n")
    table = read_table(path, "t.csv")
    assert table.header == ["t", "label"] and table.numeric == [True, False] and table.column(0) == [0.0, 0.5]
    assert table.column(1)[0] != table.column(1)[0]  # NaN where a cell is not a number
    (tmp_path / "empty.csv").write_text("")
    assert read_table(tmp_path / "empty.csv", "empty.csv") is None


@pytest.mark.parametrize("setup, message", [
    (lambda p: None, "no folder"),
    (lambda p: p.write_text("x"), "is a file; give the output folder"),
    (lambda p: p.mkdir(), "holds no summary.json, here or below"),
])
def test_what_is_not_an_output_folder_is_a_report_error(tmp_path, setup, message):
    target = tmp_path / "target"
    setup(target)
    with pytest.raises(ReportError, match=message):
        collect(target)
