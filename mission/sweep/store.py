"""The run folder of a sweep: its manifest and a Parquet dataset with one file per finished task.

Layout::

    manifest.json                     the resolved scenario, the options and every task (what --resume checks)
    parts/summary/<task>.parquet      a finished task's rows, one per controller (written last: its commit record)
    parts/recalibrations/<task>.parquet   that task's recalibrations (absent when it had none)
    parts/receipts/<task>.json        the commit record: the task id and each part's SHA-256

Each part is written to a temporary file beside it and renamed into place (``os.replace``),
the recalibrations first, then the summary row, then the receipt, so a task counts as done
exactly when its receipt exists **and** every part it names is there with that content: a run
killed at any moment leaves only whole files (and perhaps a temporary ``.*`` file, which is
ignored and cleaned), and a part that was truncated, had a bit flipped or was copied from
another task fails its hash and is simply run again by ``--resume`` (never loaded, never an
error). Parts without a receipt (killed in between) are rewritten with the same content.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

import pandas as pd

from ..errors import MissionError
from ..files import atomic_write, write_text

__all__ = ["RunStore", "manifest_difference"]

KINDS = ("summary", "recalibrations")
RECEIPTS = "receipts"


def manifest_difference(old: Any, new: Any, path: str = "") -> str | None:
    """The first place where two manifests differ, as ``"path: old != new"`` (None when equal)."""
    if isinstance(old, dict) and isinstance(new, dict):
        for key in list(old) + [k for k in new if k not in old]:
            if key not in old or key not in new:
                side = "here only" if key not in old else "there only"
                return f"{path}.{key} ({side})".lstrip(".")
            found = manifest_difference(old[key], new[key], f"{path}.{key}")
            if found:
                return found
        return None
    if isinstance(old, list) and isinstance(new, list):
        if len(old) != len(new):
            return f"{path or 'list'}: {len(old)} entries there, {len(new)} here"
        for i, (a, b) in enumerate(zip(old, new)):
            found = manifest_difference(a, b, f"{path}[{i}]")
            if found:
                return found
        return None
    if old != new or type(old) is not type(new):
        return f"{path.lstrip('.')}: {_short(old)} there, {_short(new)} here"
    return None


def _short(v: Any) -> str:
    text = json.dumps(v)
    return text if len(text) <= 60 else text[:57] + "..."


class RunStore:
    """The run folder ``root`` (see the module docstring)."""

    def __init__(self, root: Path):
        self.root = Path(root)
        self.parts = self.root / "parts"
        self._lock_fd: int | None = None

    # --- opening ------------------------------------------------------------------------

    @property
    def manifest_path(self) -> Path:
        return self.root / "manifest.json"

    def check_new(self) -> None:
        """Raise unless a new sweep may start here (the folder must not hold one already)."""
        if self.manifest_path.exists() or (self.parts / "summary").exists():
            raise MissionError(f"--out {self.root}: already holds a sweep; continue it with --resume {self.root} or choose a new folder")

    def create(self, manifest: dict) -> None:
        """Start a new sweep here."""
        self.check_new()
        self.root.mkdir(parents=True, exist_ok=True)
        self.lock()
        for kind in (*KINDS, RECEIPTS):
            (self.parts / kind).mkdir(parents=True, exist_ok=True)
        write_text(self.manifest_path, json.dumps(manifest, indent=1) + "\n")

    def read_manifest(self) -> dict:
        """The manifest of the sweep in this folder."""
        if not self.manifest_path.is_file():
            raise MissionError(f"--resume {self.root}: no manifest.json there; it is not the folder of a sweep")
        try:
            return json.loads(self.manifest_path.read_text(encoding="utf-8"))
        except (json.JSONDecodeError, UnicodeDecodeError):
            raise MissionError(f"--resume {self.root}: manifest.json is not readable JSON; start a new folder") from None

    def resume(self, manifest: dict) -> None:
        """Continue the sweep here, if it is the same sweep (the same manifest)."""
        old = self.read_manifest()
        diff = manifest_difference(old, manifest)
        if diff:
            raise MissionError(
                f"--resume {self.root}: this command's sweep differs from the one there ({diff}); "
                "repeat its command (see provenance.json), or start a new --out folder"
            )
        self.lock()
        for kind in (*KINDS, RECEIPTS):
            (self.parts / kind).mkdir(parents=True, exist_ok=True)
        self.clean()

    def lock(self) -> None:
        """Hold the folder for this process (two runs writing one folder would race)."""
        import fcntl

        fd = os.open(self.root / ".lock", os.O_CREAT | os.O_RDWR, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            raise MissionError(f"{self.root}: another run is writing to this folder; wait for it or use another") from None
        self._lock_fd = fd

    def close(self) -> None:
        if self._lock_fd is not None:
            os.close(self._lock_fd)
            self._lock_fd = None

    def clean(self) -> int:
        """Remove temporary files left by a run that was killed while writing; returns how many."""
        n = 0
        for kind in (*KINDS, RECEIPTS):
            for p in (self.parts / kind).glob(".*"):
                p.unlink(missing_ok=True)
                n += 1
        return n

    # --- parts --------------------------------------------------------------------------

    def _files(self, kind: str) -> list[Path]:
        folder = self.parts / kind
        return sorted(p for p in folder.glob("*.parquet") if not p.name.startswith(".")) if folder.is_dir() else []

    def _receipt(self, task: str) -> dict | None:
        try:
            receipt = json.loads((self.parts / RECEIPTS / f"{task}.json").read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None
        return receipt if isinstance(receipt, dict) and receipt.get("task") == task else None

    def _intact(self, task: str) -> bool:
        """The task's receipt names it, and each part it lists is there with the recorded SHA-256."""
        receipt = self._receipt(task)
        if receipt is None or not isinstance(receipt.get("sha256"), dict) or "summary" not in receipt["sha256"]:
            return False
        for kind, digest in receipt["sha256"].items():
            if kind not in KINDS:
                return False
            part = self.parts / kind / f"{task}.parquet"
            try:
                if hashlib.sha256(part.read_bytes()).hexdigest() != digest:
                    return False
            except OSError:
                return False
        return True

    def done(self) -> set[str]:
        """The ids of the tasks finished here whose parts are intact (a damaged one is run again)."""
        return {p.stem for p in self._files("summary") if self._intact(p.stem)}

    def write(self, result: dict) -> None:
        """Store one task's result: its recalibrations, its summary row, then the receipt (the commit)."""
        task = result["task"]
        digests = {}
        stale = self.parts / "recalibrations" / f"{task}.parquet"
        if result["recalibrations"]:
            frame = pd.DataFrame(result["recalibrations"])
            atomic_write(stale, lambda p: frame.to_parquet(p, index=False))
            digests["recalibrations"] = hashlib.sha256(stale.read_bytes()).hexdigest()
        else:
            stale.unlink(missing_ok=True)  # a damaged earlier attempt's file must not be loaded with this one
        row = pd.DataFrame(result["summary"])
        summary = self.parts / "summary" / f"{task}.parquet"
        atomic_write(summary, lambda p: row.to_parquet(p, index=False))
        digests["summary"] = hashlib.sha256(summary.read_bytes()).hexdigest()
        write_text(self.parts / RECEIPTS / f"{task}.json", json.dumps({"task": task, "sha256": digests}) + "\n")

    def load(self, kind: str, tasks: set[str] | None = None) -> pd.DataFrame:
        """Every part of ``kind`` (of the finished ``tasks`` only, when given), concatenated."""
        done = self.done() if tasks is None else tasks
        listed = {t for t in done if kind in ((self._receipt(t) or {}).get("sha256") or {})}
        frames = [pd.read_parquet(p) for p in self._files(kind) if p.stem in listed]
        frames = [f for f in frames if len(f)]
        return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()
