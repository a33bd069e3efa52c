"""Small real report folders, made once per test session with the commands a user runs.

Each is written by ``python -m mission.X`` run in this process (``runpy``, as ``-m`` does) on
``scenarios/smoke.yaml``, kept small: a 2-orbit mission (its one ground pass, over Xinglong,
rises near T+3 h), a 1-orbit single-seed sweep, a 4-trial benchmark, a source characterisation.
"""

from __future__ import annotations

import runpy
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SMOKE = str(ROOT / "scenarios" / "smoke.yaml")


def run_module(module: str, *args: str) -> int:
    """``python -m module args...`` in this process; the exit status."""
    saved = sys.argv
    sys.argv = [module, *args]
    try:
        runpy.run_module(module, run_name="__main__", alter_sys=False)
    except SystemExit as exc:
        return int(exc.code or 0)
    finally:
        sys.argv = saved
    return 0


@pytest.fixture(scope="session")
def report_folders(tmp_path_factory) -> dict[str, Path]:
    """``{"run", "sweep", "benchmark", "source"}`` -> a folder holding that command's report."""
    root = tmp_path_factory.mktemp("reports")
    folders = {k: root / k for k in ("run", "sweep", "benchmark", "source")}
    commands = {
        "run": ("mission.run", SMOKE, "--orbits", "2", "--controllers", "ha,oracle", "--quiet"),
        "sweep": ("mission.run", SMOKE, "--orbits", "1", "--seeds", "1", "--workers", "0", "--controllers", "oracle", "--quiet"),
        "benchmark": ("mission.benchmark", SMOKE, "--trials", "4", "--controllers", "oracle,ha", "--quiet"),
        "source": ("mission.source", SMOKE, "--step-K", "2"),
    }
    for kind, (module, *args) in commands.items():
        status = run_module(module, *args, "--out", str(folders[kind]))
        assert status == 0, f"{module} {' '.join(args)} exited {status}"
    return folders
