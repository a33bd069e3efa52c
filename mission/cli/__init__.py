"""The command lines: each parses its arguments and calls one function; what they all share is here.

A ``main(argv) -> int`` wrapped in :func:`guarded` prints a :class:`~mission.errors.MissionError`
as one line and exits 2, and Ctrl-C exits 130 (finished outputs are kept: every file is
written atomically). One module per command: :mod:`.benchmark`, :mod:`.train`, ...
"""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable

from ..errors import MissionError
from ..reporting.provenance import write_provenance

__all__ = ["guarded", "write_provenance", "EXIT_USAGE", "EXIT_INTERRUPTED"]

EXIT_USAGE = 2
EXIT_INTERRUPTED = 130


def guarded(main: Callable[[list[str] | None], int]) -> Callable[[list[str] | None], int]:
    """Wrap a ``main(argv) -> int``: a MissionError prints one line and exits 2, Ctrl-C exits 130."""

    @functools.wraps(main)
    def wrapper(argv: list[str] | None = None) -> int:
        try:
            return main(argv)
        except MissionError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return EXIT_USAGE
        except KeyboardInterrupt:
            print("interrupted: finished outputs are kept, nothing half-written was left", file=sys.stderr)
            return EXIT_INTERRUPTED

    return wrapper
