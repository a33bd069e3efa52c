"""Output folders: one run per folder, claimed and locked, never mixed with another run's files.

:func:`claim` is called before a command writes anything:

* a path that exists and is not a folder is refused;
* a folder that another live process is writing to (an exclusive ``flock`` on ``.mission.lock``)
  is refused;
* a folder that holds another run's outputs (its ``.mission-run.json``) or any other files is
  refused, unless ``force``: then the files mission wrote there, as its outputs log lists them
  (:data:`~.files.OUTPUTS_LOG`), are removed, and nothing else: a user's file or a run nested in
  the folder stays (and is named in :attr:`Claim.kept`); a folder without our marker is never
  touched: it may be the user's;
* a sweep resumed in its own folder (``resume=True``, same kind) is allowed.

The claim writes the marker and holds the lock until :meth:`Claim.release` (or process exit).
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import IO, Any

from ..errors import MissionError
from .files import OUTPUTS_LOG, log_outputs_in, logged_outputs, stop_logging, write_text

__all__ = ["Claim", "claim", "MARKER", "LOCK", "remove_outputs", "run_state"]

MARKER = ".mission-run.json"
LOCK = ".mission.lock"
#: Bookkeeping mission keeps in a run folder besides its outputs (the sweep store's lock included).
_BOOKKEEPING = (MARKER, LOCK, OUTPUTS_LOG, ".lock")


@dataclass
class Claim:
    """A claimed output folder; the lock is held while this object lives."""

    path: Path
    kind: str
    _lock: IO[Any] | None = None
    #: What ``--force`` left in place because mission did not write it (relative paths).
    kept: tuple[str, ...] = ()

    def finish(self) -> None:
        """Mark the run finished in its marker (``finished_utc``): ``runs`` and ``compare`` mark any other as unfinished."""
        stop_logging(self.path)  # the marker is bookkeeping, not an output
        marker = _ours(self.path)
        if marker is not None and self._lock is not None:
            marker["finished_utc"] = datetime.now(timezone.utc).isoformat(timespec="seconds")
            write_text(self.path / MARKER, json.dumps(marker, indent=2) + "\n")

    def release(self) -> None:
        """Let other runs claim the folder (its outputs stay; the lock file goes, so a finished folder holds none)."""
        stop_logging(self.path)
        if self._lock is not None:
            _unlock(self._lock, self.path)
            self._lock = None

    def __enter__(self) -> Claim:
        return self

    def __exit__(self, exc_type: object, *exc: object) -> None:
        if exc_type is None:
            self.finish()
        self.release()


#: The descriptors of the folder locks this process holds (a forked worker lets go of them: _drop_locks_in_child).
_HELD: set[int] = set()


def _drop_locks_in_child() -> None:
    """In a process forked from a command (its workers, :func:`mission.parallel.fork_map`): hold none of its folder
    locks, so that a folder whose command was killed reads as unfinished at once, not while a worker lives on.

    The descriptor is pointed at /dev/null (not closed: the inherited file object may close it later)."""
    if not _HELD:
        return
    null = os.open(os.devnull, os.O_RDONLY)
    try:
        for fd in _HELD:
            with contextlib.suppress(OSError):
                os.dup2(null, fd)
    finally:
        os.close(null)
    _HELD.clear()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_drop_locks_in_child)


def _lock(path: Path) -> IO[Any] | None:
    try:
        import fcntl
    except ImportError:  # pragma: no cover - no flock (Windows): the marker check still applies
        return None
    handle = open(path / LOCK, "a+")  # noqa: SIM115 - held for the run's life
    try:
        fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        handle.close()
        raise MissionError(f"{path}: another mission command is writing there right now; wait for it or choose another --out") from None
    _HELD.add(handle.fileno())
    return handle


def _unlock(handle: IO[Any], path: Path) -> None:
    """Remove ``path``'s lock file while still holding it, then drop the lock (closing the descriptor drops the flock).

    Removed first, so that nobody can lock the old file in between; a command that claims the
    folder later creates a new one.
    """
    try:
        (path / LOCK).unlink(missing_ok=True)
    except OSError:
        pass  # a folder gone read-only: the empty lock file stays, harmless
    _HELD.discard(handle.fileno())
    handle.close()


def run_state(path: Path) -> str | None:
    """``finished``, ``running`` (its command holds the lock), ``unfinished`` (killed or failed), or None (no marker,
    or one written before markers recorded the end)."""
    marker = _ours(Path(path))
    if marker is None or "finished_utc" not in marker:
        return None
    if marker["finished_utc"]:
        return "finished"
    lock = Path(path) / LOCK
    if not lock.exists():  # a released (or killed) claim's lock file is gone or unheld: nobody writes there
        return "unfinished"
    try:
        import fcntl

        with open(lock) as handle:  # never created here: reading a folder leaves no file behind
            try:
                fcntl.flock(handle.fileno(), fcntl.LOCK_SH | fcntl.LOCK_NB)
            except OSError:
                return "running"
    except (ImportError, OSError):
        pass
    return "unfinished"


def _ours(path: Path) -> dict[str, Any] | None:
    try:
        return json.loads((path / MARKER).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def remove_outputs(out: Path) -> tuple[str, ...]:
    """Remove the files mission wrote in ``out`` (its outputs log) and the folders they leave empty.

    Nothing the log does not list is touched: a user's file, a run nested in the folder (its
    files are in its own log), a path that climbs out of ``out``. Returns what is left besides
    mission's bookkeeping, for the command to name.
    """
    root = out.resolve()
    emptied: set[Path] = set()
    for rel in logged_outputs(out):
        p = out / rel
        try:
            inside = p.resolve().is_relative_to(root) and p.resolve() != root
        except OSError:
            continue
        if not inside or ".." in Path(rel).parts:
            continue
        if p.is_symlink() or p.is_file():
            p.unlink(missing_ok=True)
        elif p.is_dir() and not (p / MARKER).exists():
            shutil.rmtree(p)  # a folder mission made whole (renamed into place) and no run of its own
        emptied.update(a for a in p.parents if a.resolve().is_relative_to(root) and a.resolve() != root)
    for d in sorted(emptied, key=lambda d: len(d.parts), reverse=True):
        try:
            d.rmdir()  # only if empty: a folder that still holds something not ours stays
        except OSError:
            pass
    for name in (OUTPUTS_LOG, ".lock"):
        (out / name).unlink(missing_ok=True)
    return tuple(sorted(str(p.relative_to(out)) for p in out.iterdir() if p.name not in _BOOKKEEPING))


def claim(path: str | Path, kind: str, force: bool = False, resume: bool = False, command: str = "") -> Claim:
    """Claim ``path`` for a run of ``kind`` (``run``, ``sweep``, ``benchmark``, ``source``, ``train``, ...).

    Raises:
        MissionError: one line naming the folder and the way out (``--force``, another ``--out``).
    """
    out = Path(path)
    kept: tuple[str, ...] = ()
    if resume and not out.is_dir():
        raise MissionError(f"--resume {out}: no such folder; start a {kind} with --out {out} first")
    if out.exists() and not out.is_dir():
        raise MissionError(f"--out {out}: is a file, not a folder; give a folder for the outputs")
    out.mkdir(parents=True, exist_ok=True)
    handle = _lock(out)
    try:
        previous = _ours(out)
        others = [p for p in out.iterdir() if p.name not in (MARKER, LOCK, OUTPUTS_LOG)]
        if resume:
            # A folder without the marker (written by the Python API) is checked by the job itself
            # (a sweep's manifest, a training checkpoint); one with another kind's marker is refused here.
            if previous is not None and previous.get("kind") != kind:
                raise MissionError(f"--resume {out}: not a {kind} folder written by mission; start a {kind} with --out in a new folder")
        elif others or previous is not None:
            was = previous.get("kind") if previous is not None else ("sweep" if (out / "manifest.json").is_file() else None)
            if was == "sweep" and kind == "sweep" and not force:
                raise MissionError(f"--out {out}: already holds a sweep; continue it with --resume {out}, choose another --out, or add --force to replace it")
            if not force:
                what = f"the outputs of another {was} ({(previous or {}).get('command', '')!s:.80})" if was is not None else f"{len(others)} other files"
                raise MissionError(f"--out {out}: already holds {what}; choose another --out, or add --force to replace it")
            if was is None:
                raise MissionError(
                    f"--out {out}: holds files that mission did not write; --force only replaces a mission output folder, so choose another --out"
                )
            kept = remove_outputs(out)
        if not resume:
            write_text(
                out / MARKER,
                json.dumps(
                    {
                        "kind": kind,
                        "command": command,
                        "pid": os.getpid(),
                        "started_utc": datetime.now(timezone.utc).isoformat(timespec="seconds"),
                        "finished_utc": None,
                    },
                    indent=2,
                )
                + "\n",
            )
    except BaseException:
        if handle is not None:
            _unlock(handle, out)
        raise
    log_outputs_in(out)
    return Claim(out, kind, handle, kept)
