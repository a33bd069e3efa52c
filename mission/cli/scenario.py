"""``mission reference [--update-readme FILE]`` (also ``python -m mission.scenario``).

Print the scenario reference (every field, its type, default and meaning, generated from the
schema), or write it into a README between its ``<!-- scenario-reference -->`` markers.
"""

from __future__ import annotations

import argparse
import sys

from . import Parser, guarded

__all__ = ["main"]

DESCRIPTION = """Print the scenario reference: every field a scenario file may set, its type, default and
meaning, generated from the schema (a Markdown table). With --update-readme FILE, write it into
FILE between its <!-- scenario-reference:start --> and :end --> markers instead.

example:
  mission reference
  mission reference | grep oven
  mission reference --update-readme docs/scenario-reference.md"""


def _parser(prog: str | None = None) -> argparse.ArgumentParser:
    parser = Parser(prog=prog or "python -m mission.scenario", description=DESCRIPTION)
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--reference", action="store_true", help="print the reference (what it does without options)")
    group.add_argument("--update-readme", metavar="FILE", help="write the reference into FILE between its markers")
    return parser


@guarded
def main(argv: list[str] | None = None, prog: str | None = None) -> int:
    """Print or write the scenario reference."""
    from ..scenario import reference_markdown, update_readme

    args = _parser(prog).parse_args(sys.argv[1:] if argv is None else argv)
    if args.update_readme:
        update_readme(args.update_readme)
        return 0
    try:
        print(reference_markdown())
        sys.stdout.flush()
    except BrokenPipeError:  # e.g. | head: the reader has what it wanted
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    return 0
