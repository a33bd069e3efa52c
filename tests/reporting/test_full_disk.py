"""A disk that fills up mid-run: one line naming the file, exit 2, and no partial file (issue 12).

A file-size limit (``RLIMIT_FSIZE``, with SIGXFSZ ignored) makes every write past it fail with
``EFBIG``, exactly where a full disk fails with ``ENOSPC``: in the middle of an output file. It
needs no mount (a small tmpfs needs privileges the test machine may not grant).
"""

from __future__ import annotations

import resource
import signal
import subprocess
import sys

import pytest


def _limited(limit_bytes: int):
    def pre() -> None:
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, limit_bytes))

    return pre


@pytest.mark.skipif(not hasattr(resource, "RLIMIT_FSIZE"), reason="needs POSIX file-size limits")
def test_a_full_disk_is_one_line_and_leaves_no_partial_file(tmp_path, root):
    out = tmp_path / "run"
    proc = subprocess.run(
        [sys.executable, "-m", "mission", "run", "scenarios/smoke.yaml", "--orbits", "1", "--controllers", "oracle", "--quiet", "--out", str(out)],
        cwd=root,
        capture_output=True,
        text=True,
        timeout=300,
        preexec_fn=_limited(20_000),
    )
    assert proc.returncode == 2, proc.stderr[-2000:]
    lines = proc.stderr.strip().splitlines()
    assert lines and "Traceback" not in proc.stderr
    assert "File too large" in lines[-1] and str(out) in lines[-1] and len(lines[-1]) < 300
    # Every output is written to a temporary name and renamed: what is there is whole, nothing half-written.
    leftovers = [p.name for p in out.rglob(".*") if p.name not in (".mission-run.json", ".mission.lock", ".mission-outputs")]
    assert leftovers == []
    for p in out.rglob("*.json"):
        if p.name != ".mission-run.json":
            import json

            json.loads(p.read_text())  # whole JSON, or absent
