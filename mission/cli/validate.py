"""``mission validate SCENARIO.yaml [--set PATH=VALUE ...]``: check a scenario and print it resolved."""

from __future__ import annotations

import argparse
import sys

from . import Formatter, Parser, add_set_option, guarded, scenario_with_sets

__all__ = ["main"]

DESCRIPTION = """Check a scenario file (every field, type, range and cross-section budget) and print it
resolved: every default filled in, as YAML, ready to copy into a new scenario. A problem is
one line naming the field, the value and the fix, with exit status 2.

example:
  mission validate scenarios/leo.yaml
  mission validate scenarios/leo.yaml --set power.capacity_Wh=80 --quiet"""


def _parser(prog: str | None = None) -> argparse.ArgumentParser:
    parser = Parser(prog=prog or "mission validate", description=DESCRIPTION, formatter_class=Formatter)
    parser.add_argument("scenario", help="scenario YAML, e.g. scenarios/leo.yaml")
    parser.add_argument("--quiet", action="store_true", help="print only a one-line verdict, not the resolved scenario")
    add_set_option(parser)
    return parser


@guarded
def main(argv: list[str] | None = None, prog: str | None = None) -> int:
    """Validate, then print the resolved scenario (or a one-line verdict)."""
    from ..scenario import dump_scenario

    args = _parser(prog).parse_args(sys.argv[1:] if argv is None else argv)
    scenario = scenario_with_sets(args.scenario, args.set)
    if args.quiet:
        print(f"{args.scenario}: valid scenario {scenario.name!r}")
    else:
        sys.stdout.write(dump_scenario(scenario))
    return 0
