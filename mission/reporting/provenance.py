"""Every run leaves its provenance beside its outputs: the resolved scenario, the command, versions, seed."""

from __future__ import annotations

import json
import platform
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from .files import write_text

__all__ = ["write_provenance", "command_line"]


def command_line(argv: list[str]) -> str:
    """``["mission.run", "x.yaml"]`` as the user typed it: ``mission run x.yaml`` (see :mod:`mission.invocation`)."""
    from ..invocation import MODULES, command

    if argv and argv[0].startswith("mission."):
        module = argv[0].split(".", 1)[1]
        sub = next((s for s, m in MODULES.items() if m == module), module)
        return " ".join([command(sub), *argv[1:]])
    return " ".join(argv)


def write_provenance(out_dir: Path, scenario_yaml: str, argv: list[str], seed: int | None = None, **extra: Any) -> None:
    """Write ``scenario.resolved.yaml`` and ``provenance.json`` (each atomically) into ``out_dir``.

    ``argv`` is the module and its arguments (``["mission.run", "scenarios/leo.yaml", ...]``);
    ``provenance.json``'s ``command`` names it the way the user typed it (``mission run ...``).
    """
    import numpy
    import scipy

    from .._version import __version__

    out_dir = Path(out_dir)
    write_text(out_dir / "scenario.resolved.yaml", scenario_yaml)
    info = {
        "command": command_line(argv),
        "seed": seed,
        "started_utc": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "mission": __version__,
        "python": platform.python_version(),
        "numpy": numpy.__version__,
        "scipy": scipy.__version__,
        "machine": platform.platform(),
        **extra,
    }
    write_text(out_dir / "provenance.json", json.dumps(info, indent=2) + "\n")
