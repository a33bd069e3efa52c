"""Lazy package exports: a package's public names, each imported from its submodule on first use.

The subsystem packages (``mission.controllers``, ``engine``, ``experiment``, ``orbit``,
``thermal``) are imported by the scenario for their ``config`` modules only; their heavy modules
(scipy, simpy, skyfield) load when a name is first used, so that reading a scenario stays cheap.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Any

__all__ = ["lazy_exports"]


def lazy_exports(package: str, exports: dict[str, str]) -> tuple[Callable[[str], Any], list[str]]:
    """``(__getattr__, __all__)`` for ``package``, whose name ``n`` lives in submodule ``exports[n]``."""

    def __getattr__(name: str) -> Any:
        if name in exports:
            return getattr(importlib.import_module(f".{exports[name]}", package), name)
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    return __getattr__, sorted(exports)
