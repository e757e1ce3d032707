"""What an output folder holds: its runs, their summaries, gait files, tables, pictures and videos.

A *run* is a folder with a ``summary.json`` (every command writes one). A
run may hold runs of its own (``experiment`` writes one folder per variant);
a folder without a ``summary.json`` (``out/demo``) is a collection of the
runs found beneath it. :func:`collect` reads the tree once; the HTML writer
(:mod:`gaitforge.report.html`) only formats what it finds here.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gaitforge.errors import GaitforgeError

#: Deepest folder level searched for runs below the report's folder.
MAX_DEPTH = 4
#: Picture and video types embedded, by suffix → MIME type.
IMAGE_TYPES = {".png": "image/png", ".jpg": "image/jpeg", ".jpeg": "image/jpeg", ".gif": "image/gif",
               ".svg": "image/svg+xml", ".webp": "image/webp"}
VIDEO_TYPES = {".mp4": "video/mp4", ".webm": "video/webm"}
#: Files larger than this are listed but not embedded (bytes).
MAX_EMBED_BYTES = 60 * 1024 * 1024
#: Tables with more rows than this are shown as per-column statistics and their first and last rows.
MAX_TABLE_ROWS = 60
#: Gait files, in the order a run's gait parameters are taken from.
GAIT_FILES = ("gait.json", "best_gait.json")
#: Files a report leaves out of the run's file list (its own output, resume state).
HIDDEN_FILES = {"report.html"}


class ReportError(GaitforgeError):
    """The folder cannot be reported (missing, not a gaitforge output folder, unreadable summary)."""


@dataclass(frozen=True)
class Table:
    """A CSV file: header and rows (strings), ``numeric[j]`` whether column j parses as numbers."""

    name: str
    header: list[str]
    rows: list[list[str]]
    numeric: list[bool]

    def column(self, j: int) -> list[float]:
        """Column ``j`` as floats (NaN where a cell is empty or not a number)."""
        out = []
        for row in self.rows:
            try:
                out.append(float(row[j]))
            except (ValueError, IndexError):
                out.append(math.nan)
        return out


@dataclass(frozen=True)
class Media:
    """A picture or video file: its name (relative to the run), MIME type and size."""

    name: str
    path: Path
    mime: str
    size: int

    @property
    def embeddable(self) -> bool:
        return self.size <= MAX_EMBED_BYTES


@dataclass
class Run:
    """One output folder with a ``summary.json`` (or the collection folder at the top, ``summary`` None)."""

    path: Path
    label: str
    summary: dict[str, Any] | None
    gait: dict[str, Any] | None = None
    gait_file: str | None = None
    tables: list[Table] = field(default_factory=list)
    images: list[Media] = field(default_factory=list)
    videos: list[Media] = field(default_factory=list)
    notes: list[tuple[str, str]] = field(default_factory=list)  # (markdown file name, text)
    files: list[tuple[str, int]] = field(default_factory=list)  # every file: (name, bytes)
    children: list[Run] = field(default_factory=list)

    @property
    def command(self) -> str:
        return str((self.summary or {}).get("command", "")) or "—"

    @property
    def robot(self) -> str:
        return str((self.summary or {}).get("robot", "")) or str((self.gait or {}).get("robot", "")) or "—"

    @property
    def version(self) -> str:
        return str((self.summary or {}).get("gaitforge", "")) or "—"

    @property
    def params(self) -> dict[str, Any]:
        """The gait parameters of the run's gait file ({} when it has none)."""
        params = (self.gait or {}).get("params")
        return params if isinstance(params, dict) else {}

    def all_runs(self) -> list[Run]:
        """This run and every run below it, depth first."""
        out = [self] if self.summary is not None else []
        for child in self.children:
            out += child.all_runs()
        return out


def _read_json(path: Path) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError) as exc:
        raise ReportError(f"cannot read {path}: {exc}") from None
    except json.JSONDecodeError as exc:
        raise ReportError(f"{path} is not valid JSON (line {exc.lineno}: {exc.msg})") from None
    if not isinstance(data, dict):
        raise ReportError(f"{path} holds a {type(data).__name__}, expected a JSON object")
    return data


def read_table(path: Path, name: str) -> Table | None:
    """A CSV file as a :class:`Table`; None when it is empty or not a CSV."""
    try:
        with path.open(newline="") as handle:
            rows = list(csv.reader(handle))
    except (OSError, UnicodeDecodeError, csv.Error):
        return None
    rows = [r for r in rows if r]
    if not rows:
        return None
    header, body = rows[0], rows[1:]
    numeric = []
    for j in range(len(header)):
        cells = [r[j] for r in body if j < len(r) and r[j] != ""]
        try:
            [float(c) for c in cells]
            numeric.append(bool(cells))
        except ValueError:
            numeric.append(False)
    return Table(name, header, body, numeric)


def _read_run(path: Path, label: str, summary: dict[str, Any] | None, depth: int) -> Run:
    run = Run(path=path, label=label, summary=summary)
    for gait_name in GAIT_FILES:
        gait_path = path / gait_name
        if gait_path.is_file():
            try:
                run.gait = _read_json(gait_path)
                run.gait_file = gait_name
            except ReportError:
                pass  # a broken gait file is still listed; the summary is what a report must have
            break
    for item in sorted(path.iterdir(), key=lambda p: p.name):
        if item.is_dir():
            continue
        if item.name in HIDDEN_FILES:
            continue
        size = item.stat().st_size
        run.files.append((item.name, size))
        suffix = item.suffix.lower()
        if suffix in IMAGE_TYPES:
            run.images.append(Media(item.name, item, IMAGE_TYPES[suffix], size))
        elif suffix in VIDEO_TYPES:
            run.videos.append(Media(item.name, item, VIDEO_TYPES[suffix], size))
        elif suffix == ".csv" and size <= MAX_EMBED_BYTES:
            table = read_table(item, item.name)
            if table is not None:
                run.tables.append(table)
        elif suffix == ".md" and size <= 1024 * 1024:
            run.notes.append((item.name, item.read_text(errors="replace")))
    run.children = _discover(path, path, depth + 1)
    return run


def _discover(root: Path, folder: Path, depth: int) -> list[Run]:
    """The runs below ``folder`` (a folder without summary.json is looked through)."""
    if depth > MAX_DEPTH:
        return []
    runs: list[Run] = []
    for sub in sorted((p for p in folder.iterdir() if p.is_dir() and not p.name.startswith(".")), key=lambda p: p.name):
        summary_path = sub / "summary.json"
        label = str(sub.relative_to(root))
        if summary_path.is_file():
            runs.append(_read_run(sub, label, _read_json(summary_path), depth))
        else:
            for run in _discover(root, sub, depth + 1):
                run.label = str(run.path.relative_to(root))
                runs.append(run)
    return runs


def collect(folder: str | Path) -> Run:
    """The run tree of an output folder.

    Raises :class:`ReportError` when the folder is missing, or holds no
    ``summary.json`` at any depth (not the output of a gaitforge command).
    """
    path = Path(folder)
    if not path.exists():
        raise ReportError(f"no folder {str(path)!r}")
    if not path.is_dir():
        raise ReportError(f"{str(path)!r} is a file; give the output folder of a gaitforge command")
    summary_path = path / "summary.json"
    summary = _read_json(summary_path) if summary_path.is_file() else None
    run = _read_run(path, path.name or str(path), summary, 0)
    if summary is None and not run.children:
        raise ReportError(
            f"{str(path)!r} holds no summary.json, here or below: not the output folder of a gaitforge command"
        )
    return run
