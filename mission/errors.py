"""Errors that say what went wrong and what to do about it.

Every error a user can cause derives from :class:`MissionError`; the command-line tools
print its message as one line and exit with status 2 instead of showing a traceback.
"""

from __future__ import annotations

import reprlib

__all__ = ["MissionError", "ScenarioError", "ModelFileError", "short_repr"]

#: The longest value an error message shows; longer ones are cut in the middle.
MAX_SHOWN_CHARS = 60


def short_repr(value: object, limit: int = MAX_SHOWN_CHARS) -> str:
    """``repr(value)`` cut to ``limit`` characters (``'abc…xyz'``), never longer, whatever ``value`` holds.

    A YAML alias bomb or a megabyte string must not turn a one-line message into megabytes.
    """
    shower = reprlib.Repr()  # attributes, not keywords: Python 3.10 and 3.11 take none
    shower.maxstring, shower.maxother, shower.maxlist, shower.maxdict, shower.maxlevel = limit, limit, 6, 6, 3
    try:
        text = shower.repr(value)
    except Exception:  # noqa: BLE001 - a value whose repr fails still gets a message
        text = f"<{type(value).__name__}>"
    if len(text) > limit:
        half = (limit - 1) // 2
        text = text[:half] + "…" + text[-half:]
    return text


class MissionError(Exception):
    """Base of every error a user can cause (bad input, missing files, impossible budgets)."""


class ScenarioError(MissionError, ValueError):
    """A scenario field is malformed, unknown, of the wrong type or out of range.

    Args:
        path: the dotted YAML path of the field, e.g. ``source.crystal.length_mm``.
        value: the offending value (``...`` when the field is missing).
        expected: what is accepted, phrased as the fix.
    """

    def __init__(self, path: str, value: object, expected: str):
        self.path = path
        self.value = value
        self.expected = expected
        where = path if len(path) <= MAX_SHOWN_CHARS * 2 else short_repr(path, MAX_SHOWN_CHARS * 2)
        super().__init__(f"{where}={short_repr(value)}: {expected}" if value is not ... else f"{where} is missing: {expected}")


class ModelFileError(MissionError, FileNotFoundError):
    """A model file (a trained policy) is missing or does not match what the scenario needs."""
