"""Reading a user's JSON file with one-line errors: the file named, and what is wrong with it.

Gait files, bounds files and the like are read here, so that "cannot read …" and
"… is not valid JSON: … at line N" read the same everywhere and never become a traceback.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from gaitforge.errors import GaitforgeError


def read_json(path: str | Path, what: str, error: type[GaitforgeError] = GaitforgeError) -> Any:
    """The parsed contents of ``path``; ``what`` names the file in the errors ("gait file 'x.json'"),
    raised as ``error`` (a :class:`~gaitforge.errors.GaitforgeError` subclass)."""
    path = Path(path)
    try:
        return json.loads(path.read_text())
    except OSError as exc:
        raise error(f"cannot read {what}: {exc.strerror}") from None
    except json.JSONDecodeError as exc:
        raise error(f"{what} is not valid JSON: {exc.msg} at line {exc.lineno}") from None
    except UnicodeDecodeError:
        raise error(f"{what} is not a text file (not UTF-8)") from None
