"""``mission validate SCENARIO.yaml [--set PATH=VALUE ...] [--resolved]``: check a scenario, say it is valid."""

from __future__ import annotations

import argparse
import sys

from . import Formatter, Parser, add_set_option, guarded, scenario_with_sets

__all__ = ["main"]

DESCRIPTION = """Check a scenario file (every field, type, range and cross-section budget): a valid one
prints a "valid" line and what it flies; a problem is one line naming the field, the value and
the fix, with exit status 2. --resolved prints the whole scenario instead, every default filled
in, as YAML, ready to copy into a new scenario.

example:
  mission validate scenarios/leo.yaml
  mission validate scenarios/leo.yaml --set power.capacity_Wh=80 --quiet
  mission validate scenarios/leo.yaml --resolved > my_scenario.yaml"""


def _parser(prog: str | None = None) -> argparse.ArgumentParser:
    parser = Parser(prog=prog or "mission validate", description=DESCRIPTION, formatter_class=Formatter)
    parser.add_argument("scenario", help="scenario YAML, e.g. scenarios/leo.yaml")
    parser.add_argument("--quiet", action="store_true", help="print only the one-line verdict")
    parser.add_argument("--resolved", action="store_true", help="print the resolved scenario (YAML, every default filled in)")
    add_set_option(parser)
    return parser


def summary_lines(scenario, sets: list[str]) -> list[str]:
    """What a valid scenario flies, in a few lines (the verdict's details)."""
    from ..reporting import fmt

    m = scenario.mission
    lines = [f"  mission: {fmt.plain(m.orbits)} orbits in {fmt.plain(m.step_s)} s steps; controllers {', '.join(m.controllers)}; seed {scenario.seed}"]
    o = scenario.orbit
    where = "TLE " + o.tle_line1[2:7].strip() if o.tle_line1 else f"{fmt.plain(o.altitude_km)} km, i = {fmt.plain(o.inclination_deg)}°"
    stations = ", ".join(s.name for s in scenario.stations) or "none"
    lines.append(f"  orbit: {where}, from {o.start_utc or 'the element epoch'}; ground stations: {stations}")
    if sets:
        lines.append(f"  changed by --set: {', '.join(sets)}")
    return lines


@guarded
def main(argv: list[str] | None = None, prog: str | None = None) -> int:
    """Validate, then print a verdict (and what the scenario flies), or the resolved scenario with --resolved."""
    from ..scenario import dump_scenario

    args = _parser(prog).parse_args(sys.argv[1:] if argv is None else argv)
    scenario = scenario_with_sets(args.scenario, args.set)
    if args.resolved:
        sys.stdout.write(dump_scenario(scenario))
        return 0
    print(f"{args.scenario}: valid scenario {scenario.name!r}")
    if not args.quiet:
        print("\n".join(summary_lines(scenario, args.set)))
        print(f"  every field, defaults filled in: {prog or 'mission validate'} {args.scenario} --resolved")
    return 0
