"""``gaitforge report``: one self-contained page per folder; runs side by side; ``--report`` on commands."""

import base64
import csv
import json
import re
from html.parser import HTMLParser

import pytest

from gaitforge.report import collect, write_report


class Page(HTMLParser):
    """The page's images, videos, links and table cells, as a browser would see them."""

    def __init__(self, text):
        super().__init__()
        self.images, self.videos, self.links, self.scripts, self.cells, self.headings = [], [], [], 0, [], []
        self._in, self._text = None, []
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "img":
            self.images.append(attrs)
        elif tag == "video":
            self.videos.append(attrs)
        elif tag == "script":
            self.scripts += 1
        elif tag in ("a", "link"):
            self.links.append(attrs.get("href", ""))
        if tag in ("td", "th", "h2", "h3", "h4"):
            self._in, self._text = tag, []

    def handle_data(self, data):
        if self._in:
            self._text.append(data)

    def handle_endtag(self, tag):
        if tag == self._in:
            text = "".join(self._text).strip()
            (self.headings if tag.startswith("h") else self.cells).append(text)
            self._in = None


@pytest.mark.slow
def test_a_run_page_is_self_contained_with_every_picture_embedded(runs, tmp_path):
    path = write_report(runs / "plan", tmp_path / "plan.html", command_line="gaitforge plan --steps 4")
    text = path.read_text()
    page = Page(text)
    pictures = sorted(p.name for p in (runs / "plan").iterdir() if p.suffix in (".png", ".gif"))
    assert len(pictures) >= 8
    assert sorted(i["alt"] for i in page.images) == pictures
    for image, name in zip(sorted(page.images, key=lambda i: i["alt"]), pictures):
        mime, data = re.fullmatch(r"data:(image/\w+);base64,(.+)", image["src"]).groups()
        assert base64.b64decode(data) == (runs / "plan" / name).read_bytes()
        assert mime == ("image/gif" if name.endswith(".gif") else "image/png")
    # nothing outside the file: no script, no external source or style sheet, only in-page links
    assert page.scripts == 0
    assert not re.search(r"""(src|href)=["'](?!data:|#)""", text)
    assert all(link.startswith("#") for link in page.links)


@pytest.mark.slow
def test_a_run_page_says_what_was_run_and_shows_its_figures_and_tables(runs, tmp_path):
    path = write_report(runs / "plan", tmp_path / "plan.html", command_line="gaitforge plan --steps 4")
    page = Page(path.read_text())
    summary = json.loads((runs / "plan" / "summary.json").read_text())
    cells = page.cells
    for label, value in [("command", "plan"), ("robot", "nao-thesis"), ("gaitforge", summary["gaitforge"]),
                         ("command line", "gaitforge plan --steps 4"), ("steps", "4"), ("period", "1.2")]:
        assert value in cells[cells.index(label) + 1 :][:2], label
    # a figure of the summary, to 6 digits
    assert f"{summary['speed_mps']:.6g}" in cells
    # per-joint blocks are one table: a row per joint with the block's fields as columns
    assert "max_joint_speed" in page.headings and "LKneePitch" in cells and "fraction_of_limit" in cells
    # the long CSVs: per-column statistics (min, mean, max), named with their size
    with (runs / "plan" / "joints.csv").open() as handle:
        rows = list(csv.reader(handle))
    knee = [float(r[rows[0].index("LKneePitch")]) for r in rows[1:]]
    assert f"joints.csv {len(rows) - 1} rows × 13 columns" in page.headings
    assert f"{max(knee):.6g}" in cells and f"{min(knee):.6g}" in cells


@pytest.mark.slow
def test_a_folder_of_runs_gets_them_side_by_side(runs, tmp_path):
    page = Page(write_report(runs, tmp_path / "all.html").read_text())
    assert "the runs side by side" in page.headings
    cells = page.cells
    # the comparison's header row names the runs, then one row per item with a cell per run
    assert cells[:3] == ["", "plan", "zmp"]
    i = cells.index("command")
    assert cells[i : i + 3] == ["command", "plan", "zmp"]
    i = cells.index("gait: period")
    assert cells[i : i + 3] == ["gait: period", "1.2", "1"]
    i = cells.index("min_margin")
    assert cells[i + 1] == "—" and float(cells[i + 2]) == pytest.approx(
        json.loads((runs / "zmp" / "summary.json").read_text())["min_margin"], rel=1e-5)
    assert "the runs" in page.headings
    assert "plan plan · nao-thesis" in page.headings and "zmp zmp · nao-thesis" in page.headings


def test_nested_runs_and_markdown_tables(tmp_path):
    # an experiment-like folder: a summary, a results table (CSV and Markdown) and a run per variant
    root = tmp_path / "exp"
    for name, steps in (("splines", 554), ("closed-loop", 540)):
        (root / name).mkdir(parents=True)
        (root / name / "summary.json").write_text(json.dumps({"command": "experiment.variant", "robot": "nao",
                                                               "gaitforge": "0.1.0", "steps": steps, "falls": 0}))
    (root / "summary.json").write_text(json.dumps({"command": "experiment", "robot": "nao", "gaitforge": "0.1.0",
                                                   "variants": {"splines": {"steps": 554, "falls": 0},
                                                                "closed-loop": {"steps": 540, "falls": 0}}}))
    (root / "results.csv").write_text("variant,steps,falls\nsplines,554,0\nclosed-loop,540,0\n")
    (root / "results.md").write_text("# Table 5-2\n\n| variant | steps |\n|---|---|\n| splines | 554 |\n")
    run = collect(root)
    assert [c.label for c in run.children] == ["closed-loop", "splines"]
    page = Page(write_report(root).read_text())
    assert (root / "report.html").is_file()
    assert "the 2 runs inside, side by side" in page.headings
    assert "results.md" in page.headings and "Table 5-2" not in page.cells
    i = page.cells.index("splines")
    assert page.cells[i + 1] == "554"
    assert "results.csv 2 rows × 3 columns" in page.headings
    # a report of the folder again does not list the previous report
    assert "report.html" not in [n for n, _ in collect(root).files]


def test_videos_are_embedded_as_video_elements(tmp_path):
    run = tmp_path / "sim"
    run.mkdir()
    (run / "summary.json").write_text(json.dumps({"command": "simulate", "robot": "nao", "gaitforge": "0.1.0"}))
    video = bytes(range(256)) * 4  # the page embeds the bytes; the browser test decodes real pictures
    (run / "walk.mp4").write_bytes(video)
    page = Page(write_report(run).read_text())
    assert len(page.videos) == 1
    mime, data = re.fullmatch(r"data:(video/\w+);base64,(.+)", page.videos[0]["src"]).groups()
    assert mime == "video/mp4" and base64.b64decode(data) == video
