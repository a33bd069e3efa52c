"""``mission compare RUN_A RUN_B [--out DIR]``: two mission run folders side by side."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import Formatter, Parser, guarded

__all__ = ["main"]

DESCRIPTION = """Compare two mission run folders (written by mission run): their summary tables side by
side, the differences, and plots of both on shared axes, as an HTML page.

example:
  mission compare reports/leo/20261215T100000Z reports/leo/20261215T110000Z"""


def _parser(prog: str | None = None) -> argparse.ArgumentParser:
    parser = Parser(prog=prog or "mission compare", description=DESCRIPTION, formatter_class=Formatter)
    parser.add_argument("run_a", help="the first run folder")
    parser.add_argument("run_b", help="the second run folder")
    parser.add_argument("--out", default=None, help="where to write the comparison (default: reports/compare/<A>_vs_<B>)")
    return parser


@guarded
def main(argv: list[str] | None = None, prog: str | None = None) -> int:
    """Write the comparison page and print where it is."""
    args = _parser(prog).parse_args(sys.argv[1:] if argv is None else argv)
    from ..reporting.compare import compare_runs
    from ..reporting.outdir import run_state

    a, b = Path(args.run_a), Path(args.run_b)
    for folder in (a, b):
        state = run_state(folder)
        if state in ("unfinished", "running"):  # the mark issue 24 asks for: a killed run is not a result
            print(
                f"note: {folder} is {'unfinished (its command was killed or failed)' if state == 'unfinished' else 'still being written'}"
                "; its tables cover only what it finished",
                file=sys.stderr,
            )
    out = Path(args.out) if args.out else Path("reports") / "compare" / f"{a.name}_vs_{b.name}"
    page = compare_runs(a, b, out)
    print(f"comparison of {a} and {b}: {page}")
    return 0
