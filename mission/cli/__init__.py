"""The command lines: each parses its arguments and calls one function; what they all share is here.

A ``main(argv) -> int`` wrapped in :func:`guarded` prints a :class:`~mission.errors.MissionError`
as one line and exits 2, and Ctrl-C exits 130 (finished outputs are kept: every file is
written atomically). One module per command: :mod:`.benchmark`, :mod:`.train`, ...
"""

from __future__ import annotations

import argparse
import functools
import sys
from collections.abc import Callable
from typing import TYPE_CHECKING

from ..errors import MissionError
from ..reporting.provenance import write_provenance

if TYPE_CHECKING:
    from ..scenario import Scenario

__all__ = ["guarded", "write_provenance", "EXIT_USAGE", "EXIT_INTERRUPTED", "add_set_option", "scenario_with_sets", "Formatter"]

EXIT_USAGE = 2
EXIT_INTERRUPTED = 130


def guarded(main: Callable[..., int]) -> Callable[..., int]:
    """Wrap a ``main(argv, prog=None) -> int``: a MissionError prints one line and exits 2, Ctrl-C exits 130."""

    @functools.wraps(main)
    def wrapper(argv: list[str] | None = None, prog: str | None = None) -> int:
        try:
            return main(argv, prog)
        except MissionError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return EXIT_USAGE
        except KeyboardInterrupt:
            print("interrupted: finished outputs are kept, nothing half-written was left", file=sys.stderr)
            return EXIT_INTERRUPTED

    return wrapper


class Formatter(argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    """Help as written (plain text, the example kept on its own lines), with each option's default."""


def add_set_option(parser: argparse.ArgumentParser) -> None:
    """``--set PATH=VALUE`` (repeatable): change one scenario field for this run, validated like the file."""
    parser.add_argument("--set", action="append", default=[], metavar="PATH=VALUE", dest="set",
                        help="change a scenario field for this run, e.g. --set thermal.oven.setpoint_C=30 "
                             "(repeatable; the value is read as YAML)")


def scenario_with_sets(path: str, sets: list[str]) -> Scenario:
    """Load the scenario file and apply the ``--set`` changes (one-line errors for both)."""
    from ..scenario import load_scenario, parse_assignments

    scenario = load_scenario(path)
    changes = parse_assignments(sets)
    return scenario.replace("--set", **changes) if changes else scenario
