"""A sweep killed with SIGKILL leaves no worker or forkserver behind (issue 12)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest


def _session_members(sid: int) -> list[int]:
    pids = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[3]) == sid and fields[0] != "Z":  # field 6 of /proc/PID/stat: the session id
            pids.append(int(entry.name))
    return pids


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux /proc to list the session's processes")
def test_sigkill_of_the_command_leaves_no_process_behind(tmp_path, root):
    out = tmp_path / "sweep"
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "mission.run",
            "scenarios/smoke.yaml",
            "--orbits",
            "30",
            "--seeds",
            "2",
            "--controllers",
            "ha,oracle",
            "--workers",
            "2",
            "--quiet",
            "--out",
            str(out),
        ],
        cwd=root,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 120
        while len(_session_members(proc.pid)) < 3 and time.monotonic() < deadline:  # the command, forkserver, workers
            time.sleep(0.2)
        assert len(_session_members(proc.pid)) >= 3, "the sweep never started its workers"
        time.sleep(1.0)  # the workers are inside their missions now
        os.kill(proc.pid, signal.SIGKILL)  # the command alone, as the OOM killer would
        proc.wait(timeout=10)
        deadline = time.monotonic() + 5
        while _session_members(proc.pid) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert _session_members(proc.pid) == []
    finally:
        for pid in _session_members(proc.pid):
            os.kill(pid, signal.SIGKILL)
