"""Lazy package exports: a package's public names, each imported from its submodule on first use.

The subsystem packages (``mission.controllers``, ``engine``, ``experiment``, ``orbit``,
``thermal``) are imported by the scenario for their ``config`` modules only; their heavy modules
(scipy, simpy, skyfield) load when a name is first used, so that reading a scenario stays cheap.
Each package also imports the same names under ``TYPE_CHECKING``, so that mypy and editors see
them typed, and :func:`lazy_exports` gives it a ``__dir__`` that lists them (``dir(mission)``,
tab completion); ``tests/test_architecture.py`` checks that the two lists agree.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Any

__all__ = ["lazy_exports"]


def lazy_exports(package: str, exports: dict[str, str], namespace: dict[str, Any]) -> tuple[Callable[[str], Any], Callable[[], list[str]], list[str]]:
    """``(__getattr__, __dir__, __all__)`` for ``package``, whose name ``n`` lives in submodule ``exports[n]``.

    Args:
        package: the package's ``__name__``.
        exports: public name -> submodule (relative to the package).
        namespace: the package's ``globals()`` (its eager names, listed by ``__dir__`` too).
    """

    def __getattr__(name: str) -> Any:
        if name in exports:
            value = getattr(importlib.import_module(f".{exports[name]}", package), name)
            namespace[name] = value  # the next look-up is a plain attribute
            return value
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__() -> list[str]:
        return sorted(set(namespace) | set(exports))

    return __getattr__, __dir__, sorted(exports)
