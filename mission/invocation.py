"""How to name a command in a message: the form the user typed (``mission run`` unless they typed ``python -m``).

Messages, hints and ``provenance.json`` name commands through :func:`command`, so a user who
typed ``mission run`` is told ``mission train ...``, one who typed ``python -m mission run``
is told ``python -m mission train ...``, and one who typed the module form
``python -m mission.run`` sees that form for the same command (the other commands in the
``mission X`` form, which the package installs). Nothing here imports beyond the standard library.
"""

from __future__ import annotations

import sys
from pathlib import Path

__all__ = ["command", "MODULES"]

#: Each subcommand of ``mission`` and the module that ``python -m mission.MODULE`` runs it from.
MODULES = {"run": "run", "train": "train", "benchmark": "benchmark", "source": "source", "reference": "scenario"}


def command(sub: str, argv0: str | None = None) -> str:
    """``mission SUB`` as the user would type it here (``argv0``: the program, default ``sys.argv[0]``)."""
    program = Path(sys.argv[0] if argv0 is None and sys.argv else (argv0 or ""))
    if program.parent.name == "mission":
        if program.name == "__main__.py":
            return f"python -m mission {sub}"
        if MODULES.get(sub) == program.stem:
            return f"python -m mission.{program.stem}"
    return f"mission {sub}"
