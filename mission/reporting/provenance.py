"""Every run leaves its provenance beside its outputs: the resolved scenario, the command, versions, seed."""

from __future__ import annotations

import json
import platform
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from .files import write_text

__all__ = ["write_provenance", "command_line", "library_versions"]

#: The libraries whose floating point a run's numbers depend on, to the bit (a mission is chaotic: one
#: ulp anywhere moves a later recalibration; a training run follows every one of them).
NUMERIC_LIBRARIES = ("numpy", "scipy", "simpy", "skyfield", "sgp4", "pandas", "torch", "stable_baselines3", "gymnasium")


def library_versions(names: tuple[str, ...] = NUMERIC_LIBRARIES) -> dict[str, str]:
    """The installed version of each of ``names`` that is installed: an imported module's own ``__version__``,
    else its package metadata (nothing is imported; the metadata search costs ~5 ms a package, at every start)."""
    import sys
    from importlib import metadata

    out = {"python": platform.python_version()}
    for name in names:
        loaded = getattr(sys.modules.get(name), "__version__", None)
        if isinstance(loaded, str):
            out[name] = loaded
            continue
        try:
            out[name] = metadata.version(name.replace("_", "-"))
        except metadata.PackageNotFoundError:
            continue
    return out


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
    from .._version import __version__

    out_dir = Path(out_dir)
    write_text(out_dir / "scenario.resolved.yaml", scenario_yaml)
    info = {
        "command": command_line(argv),
        "seed": seed,
        "started_utc": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "mission": __version__,
        **library_versions(),
        "machine": platform.platform(),
        **extra,
    }
    write_text(out_dir / "provenance.json", json.dumps(info, indent=2) + "\n")
