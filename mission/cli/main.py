"""``mission``: one command with a subcommand per job (``python -m mission`` is the same)."""

from __future__ import annotations

import importlib
import sys

from ..invocation import command

__all__ = ["main", "SUBCOMMANDS"]

#: Each subcommand, its module under :mod:`mission.cli` and what it does.
SUBCOMMANDS = {
    "run": ("run", "fly the mission with each controller (or a sweep) and write the report"),
    "source": ("source", "characterise a source design: crystal vs temperature, coupling map"),
    "benchmark": ("benchmark", "the paper's alignment experiment: every controller from the same start points"),
    "train": ("train", "train the SAC agent (stable-baselines3), evaluating the AUC as it goes"),
    "validate": ("validate", "check a scenario and print it resolved, every default filled in"),
    "compare": ("compare", "two mission run folders side by side"),
    "runs": ("runs", "an index of the run folders under reports/"),
    "reference": ("scenario", "print the scenario reference (every field, its default and meaning)"),
}

USAGE = """usage: mission COMMAND [options]    (mission COMMAND --help for each)

A discrete-event simulator for satellites that keep an entangled-photon source aligned.

commands:
{commands}

options:
  -h, --help   this message
  --version    print the version and exit

example:
  mission run scenarios/leo.yaml
  mission benchmark scenarios/leo.yaml --trials 100 --workers 2
  mission validate scenarios/leo.yaml --set thermal.oven.setpoint_C=30
"""


def _usage() -> str:
    width = max(map(len, SUBCOMMANDS))
    lines = [f"  {name:<{width}}  {text}" for name, (_, text) in SUBCOMMANDS.items()]
    return USAGE.format(commands="\n".join(lines))


def main(argv: list[str] | None = None) -> int:
    """Dispatch to the subcommand's ``main`` with the rest of the arguments (Ctrl-C while loading it: one line)."""
    from . import EXIT_INTERRUPTED, INTERRUPTED, Interrupts, interrupted_by_signal

    try:
        with Interrupts():
            return _dispatch(argv)
    except KeyboardInterrupt:
        print(INTERRUPTED, file=sys.stderr)
        return EXIT_INTERRUPTED
    except Exception as exc:  # the Ctrl-C re-raised by CPython as another type (a class body's __set_name__)
        if not interrupted_by_signal(exc):
            raise
        print(INTERRUPTED, file=sys.stderr)
        return EXIT_INTERRUPTED


def _dispatch(argv: list[str] | None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] in ("-h", "--help", "help"):
        print(_usage())
        return 0
    if args[0] == "--version":
        from .._version import __version__

        print(f"mission {__version__}")
        return 0
    name = args[0]
    if name not in SUBCOMMANDS:
        import difflib

        near = difflib.get_close_matches(name, list(SUBCOMMANDS), n=1)
        hint = f" (did you mean {near[0]!r}?)" if near else ""
        print(f"error: unknown command {name!r}{hint}; choose from {', '.join(SUBCOMMANDS)} (mission --help)", file=sys.stderr)
        return 2
    module = importlib.import_module(f".{SUBCOMMANDS[name][0]}", __package__)
    rest = args[1:]
    return int(module.main(rest, prog=command(name)))
