"""A content-keyed disk cache of the tables a run computes the same way every time.

A mission recomputes, before its first step, tables that depend only on its configuration: the
orbit on the engine's grid (SGP4, the Sun, eclipses and passes; ~0.4 s for five days), the
crystal's focused phase-matching table and brightness grid (~0.5 s) and the coupling lens's
aberration table (~0.1 s). They are kept here as ``.npz`` files (numpy arrays, no pickle), so
the next run of the same configuration reads them in milliseconds, to the bit.

The key of an entry is the SHA-256 of its name, the ``repr`` of every input (frozen dataclasses:
every field, floats to the last digit), the source code of the modules that compute it and the
versions of numpy, scipy, sgp4 and skyfield: a change to any of them is a new key, so an entry is
never stale. Entries are written atomically (a temporary file renamed into place); one that
cannot be read is recomputed and rewritten.

Where: ``$MISSION_CACHE_DIR``, else ``$XDG_CACHE_HOME/mission``, else ``~/.cache/mission``.
``MISSION_CACHE_DIR=off`` (or ``0``, or empty) turns the cache off; a folder that cannot be
written is no error (the tables are computed each time). ``mission`` never reads an entry it did
not key itself, and deleting the folder is always safe.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import importlib.util
import os
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

__all__ = ["cache_dir", "cached_arrays", "code_digest", "lookup", "store"]

#: ``MISSION_CACHE_DIR`` values that turn the cache off.
OFF = ("", "0", "off", "none", "false", "no")


def cache_dir() -> Path | None:
    """The cache folder (``None``: the cache is off)."""
    env = os.environ.get("MISSION_CACHE_DIR")
    if env is not None:
        return None if env.strip().lower() in OFF else Path(env).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "mission"


@functools.lru_cache(maxsize=64)
def code_digest(modules: tuple[str, ...]) -> str:
    """SHA-256 of the source files of ``modules`` and of the numerical libraries' versions."""
    h = hashlib.sha256()
    for name in (*modules, "numpy", "scipy", "sgp4", "skyfield"):
        spec = importlib.util.find_spec(name)
        origin = spec.origin if spec is not None else None
        if name in modules and origin:
            h.update(Path(origin).read_bytes())
        else:  # a library: its version (its files are many)
            with contextlib.suppress(Exception):
                from importlib.metadata import version

                h.update(version(name).encode())
        h.update(b"\0")
    return h.hexdigest()


def cached_arrays(name: str, inputs: str, modules: Sequence[str], compute: Callable[[], dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """``compute()`` (a dict of numpy arrays), or the arrays a run with the same key stored.

    Args:
        name: what the entry holds (a file-name prefix, e.g. ``"orbit"``).
        inputs: every input the value depends on, as text (``repr`` of the configs).
        modules: the modules whose code computes it (their source is part of the key).
        compute: computes the arrays (numeric or string dtypes; object arrays are refused).
    """
    stored = lookup(name, inputs, modules)
    if stored is not None:
        return stored
    value = compute()
    store(name, inputs, modules, value)
    return value


def lookup(name: str, inputs: str, modules: Sequence[str]) -> dict[str, np.ndarray] | None:
    """The arrays stored under this key (see :func:`cached_arrays`), or None (absent, unreadable, or the cache off)."""
    folder = cache_dir()
    return None if folder is None else _load(_entry(folder, name, inputs, modules))


def store(name: str, inputs: str, modules: Sequence[str], value: dict[str, np.ndarray]) -> None:
    """Keep ``value`` under this key (written atomically; a folder that cannot be written is no error)."""
    folder = cache_dir()
    if folder is not None:
        _store(folder, _entry(folder, name, inputs, modules), value)


def _entry(folder: Path, name: str, inputs: str, modules: Sequence[str]) -> Path:
    key = hashlib.sha256("\0".join((name, inputs, code_digest(tuple(modules)))).encode()).hexdigest()[:40]
    return folder / f"{name}-{key}.npz"


def _load(path: Path) -> dict[str, np.ndarray] | None:
    try:
        with np.load(path, allow_pickle=False) as stored:
            return {k: stored[k] for k in stored.files}
    except Exception:  # noqa: BLE001 - absent, torn or unreadable: compute it again
        return None


def _store(folder: Path, path: Path, value: dict[str, np.ndarray]) -> None:
    with contextlib.suppress(OSError):
        folder.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".npz", dir=folder)
        try:
            with os.fdopen(fd, "wb") as f:
                np.savez(f, **value)  # type: ignore[arg-type]
            os.replace(tmp, path)
        finally:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
