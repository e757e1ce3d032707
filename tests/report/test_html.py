"""The page's pieces: values as text, tables, Markdown notes, embedded media, the whole page."""

from __future__ import annotations

import base64
import json
import math

from gaitforge.report.collect import Media, collect
from gaitforge.report.html import data_uri, esc, fmt, html_table, markdown_html, media_html, page_html


def test_values_read_as_a_person_reads_them():
    assert [fmt(None), fmt(True), fmt(0.123456789), fmt(math.inf), fmt([1.0, "a"]), fmt({"a": 1})] == \
        ["—", "yes", "0.123457", "inf", "1, a", "{'a': 1}"]
    assert esc('<a href="x">') == "&lt;a href=&quot;x&quot;&gt;"


def test_tables_right_align_numbers_and_escape_text():
    table = html_table(["name", "value"], [["<b>", 1.5], ["ok", True]], row_classes=["warn", ""])
    assert table.startswith("<table><thead><tr><th>name</th><th>value</th></tr></thead>")
    assert '<tr class="warn"><td>&lt;b&gt;</td><td class="num">1.5</td></tr>' in table
    assert "<tr><td>ok</td><td>yes</td></tr>" in table  # a boolean is not a number here
    assert "<thead>" not in html_table(None, [[1]])


def test_markdown_pipe_tables_become_tables_and_the_rest_paragraphs():
    text = "# Table 5-2\n\n| variant | falls |\n|---|---|\n| splines | 17 |\nConditions: flat.\n"
    out = markdown_html("results.md", text)
    assert out.startswith("<h4>results.md</h4><p>Table 5-2</p><table>")
    assert "<td>splines</td><td>17</td>" in out and "---" not in out and out.endswith("<p>Conditions: flat.</p>")


def test_media_are_embedded_unless_too_large(tmp_path):
    path = tmp_path / "a.png"
    path.write_bytes(b"picture")
    small = Media("a.png", path, "image/png", 7)
    assert data_uri(small) == "data:image/png;base64," + base64.b64encode(b"picture").decode()
    assert '<img alt="a.png" src="data:image/png;base64,' in media_html(small)
    huge = Media("big.mp4", path, "video/mp4", 200 * 2**20)
    assert "too large to embed" in media_html(huge) and "<video" not in media_html(huge)


def test_the_page_is_self_contained_and_names_the_version(tmp_path):
    run = tmp_path / "r"
    run.mkdir()
    (run / "summary.json").write_text(json.dumps({"command": "zmp", "robot": "nao", "gaitforge": "0.1.0", "J": 0.5}))
    page = page_html(collect(run), "9.9.9", "gaitforge zmp --out r")
    assert page.lstrip().lower().startswith("<!doctype html>") and "9.9.9" in page
    assert "gaitforge zmp --out r" in page and "http://" not in page and "https://" not in page
