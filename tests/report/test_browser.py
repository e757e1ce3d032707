"""The report in a real browser: headless Chromium renders it, decodes every picture, logs no error.

Chromium is Debian's ``chromium`` (``make test`` installs it as root where apt-get exists). When it
is missing or cannot start, these tests fail and say why: a report nobody checked in a browser is
not a tested report.
"""

import io
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from gaitforge.report import write_report

sys.path.insert(0, str(Path(__file__).parent))
from chromium import BrowserUnavailable, render  # noqa: E402


def open_in_chromium(page: Path):
    try:
        return render(page)
    except BrowserUnavailable as exc:
        pytest.fail(f"headless Chromium cannot run the report's browser test: {exc}", pytrace=False)


def screenshot_is_not_blank(png: bytes) -> dict:
    image = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=float)
    grey = image.mean(axis=2)
    return {"size": image.shape[:2], "std": float(grey.std()), "non_white": float(np.mean(grey < 240)),
            "colours": len(np.unique(image.reshape(-1, 3), axis=0))}


@pytest.mark.slow
def test_a_folder_of_runs_renders_in_chromium(runs, tmp_path):
    page = write_report(runs, tmp_path / "report.html")
    shown = open_in_chromium(page)
    assert shown.errors == []
    assert shown.title == f"gaitforge report: {runs.name}"
    # every picture decoded, at the size of its file
    expected = sorted(p for folder in ("plan", "zmp") for p in (runs / folder).iterdir()
                      if p.suffix in (".png", ".gif"))
    assert len(shown.images) >= len(expected) >= 9
    assert all(i["complete"] and i["naturalWidth"] > 0 and i["naturalHeight"] > 0 for i in shown.images)
    sizes = {i["alt"]: (i["naturalWidth"], i["naturalHeight"]) for i in shown.images}
    for path in expected:
        assert sizes[path.name] == Image.open(path).size
    # the screenshot shows a page: a dark header band, text and tables, far from one flat colour
    stats = screenshot_is_not_blank(shown.screenshot)
    assert stats["size"] == (900, 1280)
    assert stats["std"] > 20 and 0.02 < stats["non_white"] < 0.9 and stats["colours"] > 50, stats
    assert shown.height > 5000 and shown.text > 5000


@pytest.mark.slow
def test_the_check_sees_broken_pictures_and_console_errors(tmp_path):
    # the same check on a page that is broken on purpose: it must notice
    bad = tmp_path / "bad.html"
    bad.write_text('<html><head><title>bad</title></head><body><p>text</p>'
                   '<img alt="x" src="data:image/png;base64,AAAA">'
                   '<img alt="y" src="missing.png"><script>console.error("boom")</script></body></html>')
    shown = open_in_chromium(bad)
    assert [i["naturalWidth"] for i in shown.images] == [0, 0]
    assert any("boom" in e for e in shown.errors)
    assert any("missing.png" in e for e in shown.errors)
    stats = screenshot_is_not_blank(shown.screenshot)
    assert stats["non_white"] < 0.02  # nearly blank: what the report's test would reject
