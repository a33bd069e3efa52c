"""``mission runs [ROOT]``: an index of the run folders under ROOT (default reports/)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import Formatter, Parser, guarded

__all__ = ["main"]

DESCRIPTION = """List the run folders under ROOT (mission runs, sweeps, benchmarks, source reports): their
scenario, controllers, time stamp and headline figures, newest first; --html also writes an
index page linking each report.

example:
  mission runs
  mission runs reports/leo --html"""


def _parser(prog: str | None = None) -> argparse.ArgumentParser:
    parser = Parser(prog=prog or "mission runs", description=DESCRIPTION, formatter_class=Formatter)
    parser.add_argument("root", nargs="?", default="reports", help="folder to search")
    parser.add_argument("--html", action="store_true", help="also write ROOT/index.html")
    return parser


@guarded
def main(argv: list[str] | None = None, prog: str | None = None) -> int:
    """Print the index (and write the HTML page when asked)."""
    import pandas as pd

    args = _parser(prog).parse_args(sys.argv[1:] if argv is None else argv)
    from ..errors import MissionError
    from ..reporting.runs import index_runs, write_index_html

    root = Path(args.root)
    if not root.is_dir():
        raise MissionError(f"{root}: no such folder; run folders are written under reports/ by mission run")
    table = index_runs(root)
    if table.empty:
        print(f"no run folders under {root}")
        return 0
    with pd.option_context("display.width", 200, "display.max_columns", 20, "display.max_colwidth", 60):
        print(table.to_string(index=False))
    if args.html:
        print(f"index: {write_index_html(root, table)}")
    return 0
