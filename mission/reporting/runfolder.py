"""What a folder under ``reports/`` holds: which command wrote it, its scenario, controllers and when.

Every command leaves ``provenance.json`` beside its outputs (:mod:`.provenance`); the kind
is told by the files only that command writes:

========== ==========================================================
kind       marker files
========== ==========================================================
sweep      ``manifest.json`` (:mod:`mission.sweep.store`)
run        ``summary.csv`` and ``timeline.parquet`` (``mission run``)
benchmark  ``trials.csv`` and ``auc.csv`` (``mission benchmark``)
source     ``source_vs_temperature.csv`` (``mission source``)
compare    ``compared.json`` (``mission compare``)
========== ==========================================================
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import MissionError

__all__ = ["KINDS", "COMPARED_FILE", "RunFolder", "folder_kind", "read_folder", "read_mission_run", "set_overrides"]

KINDS = ("run", "sweep", "benchmark", "source", "compare")
#: What ``mission compare`` leaves in its folder: the two runs it compares.
COMPARED_FILE = "compared.json"
_STAMP = re.compile(r"^(\d{4})(\d{2})(\d{2})T(\d{2})(\d{2})(\d{2})Z$")


#: The marker a command leaves in the folder it claims (``mission.reporting.outdir``, when present).
MARKER = ".mission-run.json"


def folder_kind(folder: Path) -> str | None:
    """The kind of output folder (one of :data:`KINDS`), or None when no command wrote it.

    The files decide (a claimed folder whose command stopped before writing them is not a run
    yet); the claim marker, where there is one, only settles which command it was.
    """
    f = Path(folder)
    marked = _read_json(f / MARKER).get("kind")
    by_files = _kind_by_files(f)
    if by_files is not None and marked in KINDS and marked != by_files:
        return None  # the files are another command's: do not guess
    return by_files


def _kind_by_files(f: Path) -> str | None:
    if (f / "manifest.json").is_file():
        return "sweep"
    if (f / "summary.csv").is_file() and (f / "timeline.parquet").is_file():
        return "run"
    if (f / "trials.csv").is_file() and (f / "auc.csv").is_file():
        return "benchmark"
    if (f / "source_vs_temperature.csv").is_file():
        return "source"
    if (f / COMPARED_FILE).is_file():
        return "compare"
    return None


@dataclass
class RunFolder:
    """An output folder's identity: where, what kind, which scenario, controllers and when."""

    path: Path
    kind: str
    scenario: str
    controllers: list[str]
    stamp: str  #: ISO 8601 UTC: the folder's stamp name, else when the command started
    seed: int | None
    provenance: dict[str, Any] = field(default_factory=dict)
    scenario_data: dict[str, Any] = field(default_factory=dict)


def _read_json(path: Path) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def _read_yaml(path: Path) -> dict[str, Any]:
    import yaml

    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError):
        return {}
    return data if isinstance(data, dict) else {}


def _stamp(folder: Path, provenance: dict[str, Any]) -> str:
    m = _STAMP.match(folder.name)
    if m:
        y, mo, d, h, mi, s = m.groups()
        return f"{y}-{mo}-{d}T{h}:{mi}:{s}Z"
    started = str(provenance.get("started_utc", "") or _read_json(folder / MARKER).get("started_utc", ""))
    return started.replace("+00:00", "Z")


def read_folder(folder: Path) -> RunFolder | None:
    """The identity of an output folder, or None when it is not one (see the module notes)."""
    folder = Path(folder)
    kind = folder_kind(folder)
    if kind is None:
        return None
    if kind == "compare":
        info = _read_json(folder / COMPARED_FILE)
        names = [str(n) for n in info.get("scenarios", [])]
        return RunFolder(folder, kind, " vs ".join(dict.fromkeys(names)), [str(c) for c in info.get("controllers", [])], _stamp(folder, info), None, info, {})
    prov = _read_json(folder / "provenance.json")
    scen = _read_yaml(folder / "scenario.resolved.yaml")
    if kind == "sweep":
        manifest = _read_json(folder / "manifest.json")
        scen = scen or manifest.get("scenario", {})
        prov.setdefault("controllers", manifest.get("controllers", []))
    controllers = prov.get("controllers")
    if not controllers and kind == "run":
        import pandas as pd

        controllers = pd.read_csv(folder / "summary.csv", usecols=["controller"]).controller.astype(str).tolist()
    seed = prov.get("seed")
    return RunFolder(
        folder,
        kind,
        str(scen.get("name", "") or folder.parent.name),
        [str(c) for c in controllers or []],
        _stamp(folder, prov),
        int(seed) if isinstance(seed, int) else None,
        prov,
        scen,
    )


def set_overrides(command: str) -> list[str]:
    """The ``--set PATH=VALUE`` changes in a recorded command line (``provenance.json``'s ``command``)."""
    import shlex

    try:
        words = shlex.split(command)
    except ValueError:
        words = command.split()
    out = []
    for i, w in enumerate(words):
        if w == "--set" and i + 1 < len(words):
            out.append(words[i + 1])
        elif w.startswith("--set="):
            out.append(w[len("--set=") :])
    return out


def read_mission_run(folder: Path) -> RunFolder:
    """A mission run folder, or a one-line :class:`MissionError` saying what the folder is instead."""
    folder = Path(folder)
    if not folder.is_dir():
        raise MissionError(f"{folder}: no such folder; give a run folder written by `mission run`, e.g. reports/leo/20260101T000000Z")
    info = read_folder(folder)
    if info is None:
        raise MissionError(f"{folder}: not a mission run folder (no summary.csv and timeline.parquet); give a folder written by `mission run`")
    if info.kind != "run":
        raise MissionError(f"{folder}: is a {info.kind} folder, not a mission run; compare takes two folders written by `mission run`")
    return info
