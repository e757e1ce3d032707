"""One self-contained HTML page for a run tree (:mod:`gaitforge.report.collect`).

Everything the page shows is inside the file: pictures and videos as
``data:`` URIs (base64), the style sheet inline, no script and no link to
anything outside, so it opens offline, by e-mail or from a CI artefact.

Layout:

* a header — the folder, and which gaitforge wrote the page;
* where the folder holds several runs, a side-by-side comparison: one column
  per run (command, robot, gaitforge version, the gait parameters — those
  that differ between runs marked — and every top-level figure of the
  summaries), then each picture that more than one run drew, side by side;
* one section per run: what was run (command, robot, version, gait file and
  parameters), its summary as tables (scalars; per-joint and per-variant
  blocks as one table each; lists of records as tables), its pictures and
  videos, its Markdown notes (pipe tables as tables), its CSV tables (in
  full up to :data:`~gaitforge.report.collect.MAX_TABLE_ROWS` rows, else
  per-column min / mean / max and the first and last rows), and the list of
  its files; runs inside it (an experiment's variants) follow it, compared
  the same way.
"""

from __future__ import annotations

import base64
import html
import json
import math
from collections.abc import Iterable
from typing import Any

from gaitforge.report.collect import MAX_TABLE_ROWS, Media, Run, Table

STYLE = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;margin:0;color:#1d2733;background:#fff}
header{background:#1d3557;color:#fff;padding:18px 28px}
header h1{margin:0 0 4px;font-size:22px}
header p{margin:0;opacity:.85;font-size:13px}
main{padding:8px 28px 40px}
h2{border-bottom:2px solid #1d3557;padding-bottom:4px;margin-top:34px}
h3{margin:22px 0 8px;color:#1d3557}
h4{margin:14px 0 6px}
table{border-collapse:collapse;margin:6px 0 14px;font-size:13px}
th,td{border:1px solid #c9d2dc;padding:3px 8px;text-align:left;vertical-align:top}
th{background:#eef2f6}
td.num{text-align:right;font-variant-numeric:tabular-nums}
tr.differs td,tr.differs th{background:#fff4d6}
.figs{display:flex;flex-wrap:wrap;gap:14px}
figure{margin:0;max-width:100%}
figure img,figure video{max-width:640px;width:100%;border:1px solid #c9d2dc;background:#fff}
figcaption{font-size:12px;color:#52606d}
.side{display:grid;gap:12px}
.side img{width:100%;border:1px solid #c9d2dc}
.muted{color:#6b7785;font-size:12px}
details{margin:6px 0}
summary{cursor:pointer;color:#1d3557}
pre{background:#f5f7f9;padding:8px;overflow:auto;font-size:12px}
.run{border-left:4px solid #a8dadc;padding-left:14px;margin-top:18px}
"""


def esc(value: Any) -> str:
    return html.escape(str(value), quote=True)


def fmt(value: Any) -> str:
    """A summary value as text: floats to 6 significant digits, None as —, booleans as yes/no."""
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.6g}" if math.isfinite(value) else str(value)
    if isinstance(value, (list, tuple)) and all(not isinstance(v, (dict, list)) for v in value):
        return ", ".join(fmt(v) for v in value)
    return str(value)


def _cell(value: Any) -> str:
    css = ' class="num"' if isinstance(value, (int, float)) and not isinstance(value, bool) else ""
    return f"<td{css}>{esc(fmt(value))}</td>"


def _scalar(value: Any) -> bool:
    return value is None or isinstance(value, (str, int, float, bool)) or (
        isinstance(value, (list, tuple)) and all(not isinstance(v, (dict, list)) for v in value) and len(value) <= 12
    )


def html_table(
    header: Iterable[Any] | None, rows: Iterable[Iterable[Any]], row_classes: Iterable[str] | None = None
) -> str:
    """A table of ``rows`` (cells by :func:`fmt`, numbers right-aligned); no head row if ``header`` is None."""
    head = "" if header is None else "<thead><tr>" + "".join(f"<th>{esc(h)}</th>" for h in header) + "</tr></thead>"
    classes = list(row_classes) if row_classes is not None else None
    body = []
    for i, row in enumerate(rows):
        css = f' class="{classes[i]}"' if classes and classes[i] else ""
        body.append(f"<tr{css}>" + "".join(_cell(v) for v in row) + "</tr>")
    return f"<table>{head}<tbody>{''.join(body)}</tbody></table>"


def data_uri(media: Media) -> str:
    return f"data:{media.mime};base64,{base64.b64encode(media.path.read_bytes()).decode('ascii')}"


# --- a summary as tables -------------------------------------------------------------------------


def summary_html(summary: dict[str, Any]) -> str:
    """The summary's figures: one table of the scalars, then one table per block."""
    scalars = [(k, v) for k, v in summary.items() if k != "files" and _scalar(v)]
    parts = [html_table(("figure", "value"), scalars)] if scalars else []
    for key, value in summary.items():
        if key == "files" or _scalar(value):
            continue
        parts.append(f"<h4>{esc(key)}</h4>" + block_html(value))
    return "".join(parts)


def block_html(value: Any) -> str:
    """A nested summary value: a dict of records → one table; a list of records → one table; else JSON."""
    if isinstance(value, dict) and value:
        records = list(value.values())
        if all(isinstance(r, dict) for r in records):
            columns = _columns(records)
            if columns and all(_scalar(r.get(c)) for r in records for c in columns):
                return html_table(("", *columns), ([name, *(r.get(c) for c in columns)] for name, r in value.items()))
        if all(_scalar(v) for v in records):
            return html_table(("key", "value"), value.items())
        parts = []
        for k, v in value.items():
            parts.append(f"<tr><th>{esc(k)}</th><td>{esc(fmt(v)) if _scalar(v) else block_html(v)}</td></tr>")
        return f"<table><tbody>{''.join(parts)}</tbody></table>"
    if isinstance(value, list):
        if not value:
            return '<p class="muted">none</p>'
        if all(isinstance(r, dict) for r in value):
            columns = _columns(value)
            if all(_scalar(r.get(c)) for r in value for c in columns):
                return html_table(columns, ([r.get(c) for c in columns] for r in value))
    text = json.dumps(value, indent=1, default=str)
    return f"<details><summary>{esc(len(text))} characters of JSON</summary><pre>{esc(text)}</pre></details>"


def _columns(records: list[dict[str, Any]]) -> list[str]:
    columns: list[str] = []
    for record in records:
        columns += [k for k in record if k not in columns]
    return columns


# --- tables, notes, pictures ---------------------------------------------------------------------


def table_html(table: Table) -> str:
    """A CSV table in full, or (long ones) per-column statistics and the first and last rows."""
    n = len(table.rows)
    title = f"<h4>{esc(table.name)} <span class='muted'>{n} rows × {len(table.header)} columns</span></h4>"
    if n <= MAX_TABLE_ROWS:
        return title + html_table(table.header, (_typed(table, r) for r in table.rows))
    stats = []
    for j, name in enumerate(table.header):
        if table.numeric[j]:
            values = [v for v in table.column(j) if math.isfinite(v)]
            stats.append([name, min(values), sum(values) / len(values), max(values)])
        else:
            distinct = sorted({r[j] for r in table.rows if j < len(r)})
            listed = ", ".join(distinct[:8]) + (" …" if len(distinct) > 8 else "")
            stats.append([name, f"{len(distinct)} distinct: {listed}", "", ""])
    ends = table.rows[:5] + table.rows[-5:]
    return (
        title
        + html_table(("column", "min", "mean", "max"), stats)
        + "<details><summary>first and last 5 rows</summary>"
        + html_table(table.header, (_typed(table, r) for r in ends))
        + "</details>"
    )


def _typed(table: Table, row: list[str]) -> list[Any]:
    out: list[Any] = []
    for j, cell in enumerate(row):
        if j < len(table.numeric) and table.numeric[j] and cell != "":
            try:
                number = float(cell)
                out.append(int(number) if cell.lstrip("-").isdigit() else number)
                continue
            except ValueError:
                pass
        out.append(cell)
    return out


def markdown_html(name: str, text: str) -> str:
    """A Markdown note: pipe tables as tables, other lines as paragraphs (no other markup)."""
    out = [f"<h4>{esc(name)}</h4>"]
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i].strip()
        if line.startswith("|"):
            block = []
            while i < len(lines) and lines[i].strip().startswith("|"):
                block.append([c.strip() for c in lines[i].strip().strip("|").split("|")])
                i += 1
            rows = [r for r in block[1:] if not all(set(c) <= set(":- ") for c in r)]
            out.append(html_table(block[0], rows))
            continue
        if line:
            out.append(f"<p>{esc(line.lstrip('#').strip())}</p>")
        i += 1
    return "".join(out)


def media_html(media: Media, width: str | None = None) -> str:
    if not media.embeddable:
        return f"<p class='muted'>{esc(media.name)}: {media.size / 2**20:.0f} MiB, too large to embed</p>"
    if media.mime.startswith("video/"):
        body = f'<video controls muted loop src="{data_uri(media)}"></video>'
    else:
        body = f'<img alt="{esc(media.name)}" src="{data_uri(media)}">'
    return f"<figure>{body}<figcaption>{esc(media.name)}</figcaption></figure>"


# --- runs ----------------------------------------------------------------------------------------


def what_was_run(run: Run, command_line: str | None = None) -> str:
    rows: list[tuple[str, Any]] = [("command", run.command), ("robot", run.robot), ("gaitforge", run.version)]
    if command_line:
        rows.insert(1, ("command line", command_line))
    if run.gait_file:
        rows.append(("gait file", run.gait_file))
    out = html_table(None, rows)
    if run.params:
        params = [(k, v) for k, v in run.params.items() if not (k == "extra" and not v)]
        out += "<h4>gait parameters</h4>" + html_table(("parameter", "value"), params)
    return out


def run_html(run: Run, level: int = 2, command_line: str | None = None) -> str:
    h = f"h{min(level, 4)}"
    anchor = _anchor(run)
    title = f"{esc(run.label)} <span class='muted'>{esc(run.command)} · {esc(run.robot)}</span>"
    parts = [f'<section class="run" id="{anchor}"><{h}>{title}</{h}>']
    if run.summary is not None:
        parts.append("<h4>what was run</h4>" + what_was_run(run, command_line))
        parts.append("<h4>summary</h4>" + summary_html(run.summary))
    media = run.images + run.videos
    if media:
        parts.append("<h4>pictures</h4><div class='figs'>" + "".join(media_html(m) for m in media) + "</div>")
    for name, text in run.notes:
        parts.append(markdown_html(name, text))
    for table in run.tables:
        parts.append(table_html(table))
    if run.files:
        listing = ", ".join(f"{esc(n)} <span class='muted'>({_size(s)})</span>" for n, s in run.files)
        parts.append(f"<p class='muted'>files: {listing}</p>")
    if len(run.children) > 1:
        parts.append(f"<h4>the {len(run.children)} runs inside, side by side</h4>" + compare_html(run.children))
    for child in run.children:
        parts.append(run_html(child, level + 1))
    parts.append("</section>")
    return "".join(parts)


def compare_html(runs: list[Run]) -> str:
    """One column per run: what was run, the gait parameters (differences marked), the summaries' figures."""
    header = ["", *(r.label for r in runs)]
    rows: list[list[Any]] = [["command", *(r.command for r in runs)], ["robot", *(r.robot for r in runs)],
                             ["gaitforge", *(r.version for r in runs)]]
    params = _union(r.params for r in runs)
    for key in params:
        if key == "extra":
            continue
        rows.append([f"gait: {key}", *(r.params.get(key) for r in runs)])
    figures = _union({k: v for k, v in (r.summary or {}).items() if _scalar(v)} for r in runs)
    for key in figures:
        if key in ("command", "robot", "gaitforge", "files"):
            continue
        rows.append([key, *((r.summary or {}).get(key) for r in runs)])
    def differs(row: list[Any]) -> bool:
        return len({json.dumps(v, sort_keys=True, default=str) for v in row[1:]}) > 1

    classes = ["differs" if differs(row) else "" for row in rows]
    out = html_table(header, rows, classes) + "<p class='muted'>highlighted rows differ between the runs</p>"
    shared = _union({m.name: None for m in r.images} for r in runs)
    for name in shared:
        having = [(r, next((m for m in r.images if m.name == name), None)) for r in runs]
        if sum(m is not None for _, m in having) < 2:
            continue
        cells = "".join(
            f"<figure>{media_html(m) if m else '<p class=muted>—</p>'}<figcaption>{esc(r.label)}</figcaption></figure>"
            for r, m in having
        )
        grid = f"grid-template-columns:repeat({len(runs)},1fr)"
        out += f"<h4>{esc(name)}</h4><div class='side' style='{grid}'>{cells}</div>"
    return out


def _union(dicts: Iterable[dict[str, Any]]) -> dict[str, None]:
    keys: dict[str, None] = {}
    for d in dicts:
        for k in d:
            keys.setdefault(k, None)
    return keys


def _anchor(run: Run) -> str:
    return "run-" + "".join(c if c.isalnum() else "-" for c in run.label)


def _size(size: int) -> str:
    for unit in ("B", "KiB", "MiB"):
        if size < 1024 or unit == "MiB":
            return f"{size:.0f} {unit}" if unit == "B" else f"{size:.1f} {unit}"
        size /= 1024
    return f"{size} B"


def page_html(root: Run, version: str, command_line: str | None = None) -> str:
    """The whole page for the run tree ``root``."""
    runs = root.all_runs()
    title = f"gaitforge report: {root.label}"
    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        "<meta name='viewport' content='width=device-width, initial-scale=1'>",
        f"<title>{esc(title)}</title><style>{STYLE}</style></head><body>",
        f"<header><h1>{esc(title)}</h1><p>{esc(str(root.path))} · {len(runs)} run{'s' if len(runs) != 1 else ''}"
        f" · written by gaitforge {esc(version)}</p></header><main>",
    ]
    if len(runs) > 1:
        parts.append("<h2>contents</h2><ul>" + "".join(
            f"<li><a href='#{_anchor(r)}'>{esc(r.label)}</a> "
            f"<span class='muted'>{esc(r.command)} · {esc(r.robot)}</span></li>"
            for r in runs) + "</ul>")
    if root.summary is None and len(root.children) > 1:
        parts.append("<h2>the runs side by side</h2>" + compare_html(root.children))
    if root.summary is not None:
        parts.append("<h2>the run</h2>" + run_html(root, 3, command_line))
    else:
        parts.append("<h2>the runs</h2>" + "".join(run_html(child, 3) for child in root.children))
    parts.append("</main></body></html>\n")
    return "".join(parts)
