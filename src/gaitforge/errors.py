"""User-facing errors.

Every problem a user can cause (a bad option, a malformed file, a gait the legs
cannot reach) raises :class:`GaitforgeError`. The CLI turns it into one line on
stderr and exit status 2; the Python API lets it propagate with the same text.
"""

from __future__ import annotations


class GaitforgeError(ValueError):
    """A problem with the user's input, described in one line that names the value."""


class RobotDescriptionError(GaitforgeError):
    """A robot description is missing a field or holds an impossible value."""


class GaitParamsError(GaitforgeError):
    """Gait parameters are malformed, out of range, or unreachable for the robot."""


class UnknownChoiceError(GaitforgeError):
    """A name that is not one of the valid choices; the message lists them all.

    ``UnknownChoiceError("optimizer", "cmaes", ("apso", "cma"))`` reads
    ``unknown optimizer 'cmaes' (choose from apso, cma)``; ``what``, ``value`` and
    ``choices`` stay on the exception for callers that offer a correction."""

    def __init__(self, what: str, value: object, choices, where: str = "") -> None:
        self.what = what
        self.value = value
        self.choices = tuple(str(c) for c in choices)
        prefix = f"{where}: " if where else ""
        super().__init__(f"{prefix}unknown {what} {value!r} (choose from {', '.join(self.choices)})")


def check_choice(what: str, value, choices, where: str = ""):
    """``value`` if it is one of ``choices``, else :class:`UnknownChoiceError` naming them."""
    if value not in tuple(choices):
        raise UnknownChoiceError(what, value, choices, where)
    return value
