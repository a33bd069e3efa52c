"""``python -m mission.source SCENARIO.yaml [--out DIR] [--step-K K]``.

Characterise a source design. Writes ``source_vs_temperature.csv`` (0-100 C in 0.5 K steps),
``coupling_map.csv`` (0-150 um lateral x 0-4000 um axial) and PNG figures, and prints the
numbers a designer checks first: the degeneracy temperature, the peak-brightness temperature
and the temperature acceptance, the coupling optimum and its lateral and axial tolerances.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import MissionError
from . import Formatter, Parser, add_force_option, add_set_option, claim_out, guarded, out_dir, scenario_with_sets, stamp

__all__ = ["main"]


DESCRIPTION = """Characterise a source design: the crystal versus temperature and the coupling map.

Writes source_vs_temperature.csv, coupling_map.csv, the figures and report.html, and
prints the degeneracy and peak-brightness temperatures, the temperature acceptance, the
coupling optimum Z0 and its tolerances.

example:
  mission source scenarios/leo.yaml
  mission source scenarios/leo.yaml --set source.crystal.poling_period_um=19.33"""


def _parser(prog: str | None = None) -> argparse.ArgumentParser:
    parser = Parser(prog=prog or "python -m mission.source", description=DESCRIPTION, formatter_class=Formatter)
    parser.add_argument("scenario", help="scenario YAML file, e.g. scenarios/leo.yaml")
    parser.add_argument("--out", default=None, help="output folder (default reports/<scenario>/source-<UTC stamp>)")
    parser.add_argument("--step-K", type=float, default=0.5, help="temperature step of the table [K]")
    add_set_option(parser)
    add_force_option(parser)
    return parser


@guarded
def main(argv: list[str] | None = None, prog: str | None = None) -> int:
    """Run the source characterisation."""
    from ..reporting.source_report import write_source_report

    argv = list(sys.argv[1:] if argv is None else argv)
    args = _parser(prog).parse_args(argv)
    if not 0.01 <= args.step_K <= 50:
        raise MissionError(f"--step-K={args.step_K:g}: must be between 0.01 and 50 K")
    scenario = scenario_with_sets(args.scenario, args.set)
    out = out_dir(args.out, Path("reports") / scenario.folder / f"source-{stamp()}")
    with claim_out(out, "source", args.force, argv, prog or "python -m mission.source", auto=args.out is None) as claim:
        out = claim.path
        print(f"characterising {scenario.name}: crystal 0-100 °C in {args.step_K:g} K steps ...", file=sys.stderr)
        lines, figures = write_source_report(out, scenario, args.step_K, argv)
    print("\n".join(lines))
    print(f"wrote {out}/: source_vs_temperature.csv, coupling_map.csv, " + ", ".join(p.name for p in figures))
    return 0
