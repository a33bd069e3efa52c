"""Writing outputs so that an interrupted run never leaves a half-written file.

A bottom module (it imports only :mod:`mission.errors`), so that every layer that writes a file
(the reports, the sweep's store, the trainer, the controllers' policy files) shares one writer.

Each writer writes to a temporary file in the same folder and renames it into place
(``os.replace`` is atomic on POSIX and Windows), so a reader sees the old file or the new
one, never a torn one.

Every file written inside a claimed output folder (:mod:`mission.reporting.outdir`) is also appended to that
folder's outputs log (:data:`OUTPUTS_LOG`, one relative path a line, appended as it is
written so that a killed run's log is complete too): ``--force`` removes what the log lists and
nothing else.
"""

from __future__ import annotations

import errno
import os
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path

from .errors import MissionError

__all__ = [
    "atomic_write",
    "cached_file",
    "write_text",
    "write_csv",
    "save_figure",
    "discard_partial_files",
    "OUTPUTS_LOG",
    "log_outputs_in",
    "stop_logging",
    "record_output",
    "logged_outputs",
    "os_error_fix",
]

#: The log of the files mission wrote in a claimed folder (relative paths, one a line).
OUTPUTS_LOG = ".mission-outputs"
#: Claimed folders (resolved) whose writes are logged.
_LOGGED: set[Path] = set()


def log_outputs_in(folder: Path) -> None:
    """Log every file written under ``folder`` from now on (called when the folder is claimed)."""
    _LOGGED.add(Path(folder).resolve())


def stop_logging(folder: Path) -> None:
    """Stop logging writes under ``folder`` (its claim was released)."""
    _LOGGED.discard(Path(folder).resolve())


def record_output(path: Path) -> None:
    """Append ``path`` (a file, or a folder mission made whole, e.g. renamed into place) to its claimed folder's log."""
    if not _LOGGED:
        return
    target = Path(path).resolve()
    owners = [f for f in _LOGGED if f == target.parent or f in target.parents]
    if not owners:
        return
    folder = max(owners, key=lambda f: len(f.parts))  # the innermost claim owns it
    line = (target.relative_to(folder).as_posix() + "\n").encode("utf-8", "surrogateescape")
    fd = os.open(folder / OUTPUTS_LOG, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        os.write(fd, line)
    finally:
        os.close(fd)


def logged_outputs(folder: Path) -> list[str]:
    """The relative paths the folder's outputs log lists (empty when it has none), each once."""
    try:
        text = (Path(folder) / OUTPUTS_LOG).read_bytes().decode("utf-8", "surrogateescape")
    except OSError:
        return []
    return list(dict.fromkeys(line for line in text.splitlines() if line))


#: Temporary files being written right now (removed by :func:`discard_partial_files` on a forced exit).
_IN_FLIGHT: set[str] = set()

#: How to go on after an interruption, when a job can say (a sweep: ``--resume DIR``); the CLI's exit at once
#: (a second Ctrl-C, or one that lands while a module loads) prints it, as the job's own handler would.
RESUME_HINT: list[str] = []


def discard_partial_files() -> None:
    """Remove every temporary file still being written (a command about to ``os._exit`` on a second Ctrl-C)."""
    for tmp in list(_IN_FLIGHT):
        try:
            os.unlink(tmp)
        except OSError:
            pass


def atomic_write(path: Path, writer: Callable[[Path], object]) -> Path:
    """Call ``writer(tmp_path)`` and move the result to ``path`` atomically."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    _IN_FLIGHT.add(tmp)
    try:
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; outputs are ordinary files
        writer(Path(tmp))
        os.replace(tmp, path)
        record_output(path)
    except OSError as exc:  # a full disk, a file-size limit, a folder gone read-only: name the file
        Path(tmp).unlink(missing_ok=True)
        why = exc.strerror or " ".join(str(exc).split())[-80:] or type(exc).__name__
        raise MissionError(f"{path}: cannot write it ({why}); {os_error_fix(exc)} (finished outputs are kept, nothing half-written)") from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    finally:
        _IN_FLIGHT.discard(tmp)
    return path


#: Errors that more space would cure; any other write error is about the path or its permissions.
_SPACE_ERRNOS = {errno.ENOSPC, errno.EFBIG, getattr(errno, "EDQUOT", errno.ENOSPC)}


def os_error_fix(exc: OSError) -> str:
    """What to do about a failed write, by its cause: free space for a full disk, permissions for a read-only path."""
    if exc.errno in _SPACE_ERRNOS:
        return "free some space or choose another folder with --out"
    if exc.errno in (errno.EROFS, errno.EACCES, errno.EPERM):
        return "the folder is read-only or not yours: choose another folder with --out or change its permissions"
    return "check the path (a folder where a file should be, or the other way round) or choose another --out"


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_text(path: Path, text: str) -> Path:
    """Write a text file atomically."""
    return atomic_write(path, lambda p: p.write_text(text, encoding="utf-8"))


def write_csv(path: Path, frame) -> Path:
    """Write a pandas DataFrame as CSV (no index) atomically."""
    return atomic_write(path, lambda p: frame.to_csv(p, index=False))


def save_figure(path: Path, fig, tight: bool = True) -> Path:
    """Save a matplotlib figure as PNG atomically and close it.

    ``tight``: crop to what is drawn (``bbox_inches="tight"``, which draws the figure twice); a
    figure laid out with fixed margins passes ``False`` and is drawn once.
    """
    import matplotlib.pyplot as plt

    try:
        # zlib level 1: a third of the default's encoding time for a file ~1.3x as large (figures are flat colours)
        return atomic_write(path, lambda p: fig.savefig(p, dpi=120, bbox_inches="tight" if tight else None, format="png", pil_kwargs={"compress_level": 1}))
    finally:
        plt.close(fig)


def cached_file(name: str, inputs: str, modules: Sequence[str], path: Path, produce: Callable[[], str]) -> str:
    """Make the file ``path`` with ``produce()`` (which writes it and returns a short text, e.g. its caption), or
    write the bytes and the text that a run with the same key kept in the disk cache (:mod:`mission.cache`): an
    output that depends on the orbit alone, the same file to the byte.

    Args: ``name``, ``inputs``, ``modules``: the key, as :func:`mission.cache.cached_arrays` takes it; ``path``: the
    file to make (written whole, atomically, either way).
    """
    import numpy as np

    from .cache import lookup, store

    stored = lookup(name, inputs, modules)
    if stored is not None and {"data", "text"} <= set(stored):
        data = stored["data"].tobytes()
        atomic_write(Path(path), lambda p: Path(p).write_bytes(data))
        return str(stored["text"])
    text = produce()
    if Path(path).is_file():  # (a producer may make nothing: the CZML without czml3)
        store(name, inputs, modules, {"data": np.frombuffer(Path(path).read_bytes(), dtype=np.uint8), "text": np.array(text)})
    return text
