"""Every run leaves its provenance beside its outputs: the resolved scenario, the command, versions, seed."""

from __future__ import annotations

import json
import platform
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from .files import write_text

__all__ = ["write_provenance"]


def write_provenance(out_dir: Path, scenario_yaml: str, argv: list[str], seed: int | None = None, **extra: Any) -> None:
    """Write ``scenario.resolved.yaml`` and ``provenance.json`` (each atomically) into ``out_dir``."""
    import numpy
    import scipy

    from .._version import __version__

    out_dir = Path(out_dir)
    write_text(out_dir / "scenario.resolved.yaml", scenario_yaml)
    info = {
        "command": " ".join(["python", "-m"] + argv),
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
