"""``gaitforge report``: one self-contained HTML page for any output folder.

::

    from gaitforge.report import write_report
    write_report("out/demo")                     # → out/demo/report.html

:func:`~gaitforge.report.collect.collect` reads the folder's runs (every
folder with a ``summary.json``), :func:`~gaitforge.report.html.page_html`
formats them; pictures and videos are embedded, so the page needs nothing else.
"""

from __future__ import annotations

from pathlib import Path

from gaitforge.report.collect import ReportError, Run, collect
from gaitforge.report.html import page_html
from gaitforge.version import __version__

REPORT_NAME = "report.html"

__all__ = ["REPORT_NAME", "ReportError", "Run", "collect", "page_html", "write_report"]


def write_report(folder: str | Path, out: str | Path | None = None, command_line: str | None = None) -> Path:
    """Write the report of ``folder`` to ``out`` (default ``folder/report.html``); returns its path.

    ``command_line`` (the command that made the folder) is shown with the run
    when given. Raises :class:`ReportError` for a folder that is not a
    gaitforge output folder, or an ``out`` that cannot be written.
    """
    root = collect(folder)
    target = Path(out) if out is not None else Path(folder) / REPORT_NAME
    if target.is_dir():
        raise ReportError(f"report file {str(target)!r} is a folder; give the HTML file to write")
    text = page_html(root, __version__, command_line)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise ReportError(f"cannot write {str(target)!r}: {exc.strerror}") from None
    return target
