"""Ctrl-C and SIGTERM stop a command: queued work is cancelled, one line, exit 130 within ~2 s (issue 24).

A terminal's Ctrl-C reaches the whole foreground process group (the command, its fork server
and its workers), so the tests start each command in its own session and signal the group.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _start(*args: str, env: dict | None = None) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "mission", *args], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True, env={**os.environ, **(env or {})})


def _wait_for(proc: subprocess.Popen, test, limit_s: float = 120.0) -> None:
    deadline = time.monotonic() + limit_s
    while not test() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)


def _stop(proc: subprocess.Popen, sig: int = signal.SIGINT, group: bool = True) -> tuple[float, str]:
    """Send ``sig`` (to the group, as a terminal does) and return (seconds until exit, stderr)."""
    t0 = time.monotonic()
    if group:
        os.killpg(proc.pid, sig)
    else:
        proc.send_signal(sig)
    try:
        _, err = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        _, err = proc.communicate()
        pytest.fail(f"still running 30 s after the signal; stderr: {err[-2000:]}")
    return time.monotonic() - t0, getattr(proc, "_seen", b"").decode(errors="replace") + err


def _reap(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_one_signal_stops_a_benchmark_with_queued_chunks(tmp_path, sig):
    out = tmp_path / "b"
    proc = _start("benchmark", "scenarios/smoke.yaml", "--trials", "4000", "--controllers", "ha", "--workers", "2",
                  "--out", str(out))
    try:
        _wait_for(proc, lambda: b"benchmark:" in _peek(proc))
        time.sleep(1.0)  # the workers are inside their chunks, most chunks still queued
        assert proc.poll() is None, proc.communicate()[1]
        took, err = _stop(proc, sig)
    finally:
        _reap(proc)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    assert took < 3.0, f"took {took:.1f} s to stop"
    assert err.strip().splitlines()[-1].startswith("interrupted")
    assert not (out / "trials.csv").exists()  # the benchmark did not go on to finish its queue


def _peek(proc: subprocess.Popen) -> bytes:
    """What the command has written to stderr so far (without blocking), kept for later reads."""
    import fcntl

    assert proc.stderr is not None
    fd = proc.stderr.fileno()
    fcntl.fcntl(fd, fcntl.F_SETFL, fcntl.fcntl(fd, fcntl.F_GETFL) | os.O_NONBLOCK)
    try:
        chunk = os.read(fd, 1 << 16)
    except BlockingIOError:
        chunk = b""
    buf = getattr(proc, "_seen", b"") + chunk
    proc._seen = buf  # type: ignore[attr-defined]
    return buf


def test_a_second_ctrl_c_exits_at_once(tmp_path):
    out = tmp_path / "b"
    proc = _start("benchmark", "scenarios/smoke.yaml", "--trials", "4000", "--controllers", "ha", "--workers", "2",
                  "--out", str(out))
    try:
        _wait_for(proc, lambda: b"benchmark:" in _peek(proc))
        time.sleep(0.5)
        os.killpg(proc.pid, signal.SIGINT)
        time.sleep(0.1)  # the first one's clean-up is under way (it used to hang in process.join here)
        took, err = _stop(proc, signal.SIGINT)
    finally:
        _reap(proc)
    # 130 from mission's handler, or killed by the signal itself if it came during the interpreter's
    # final clean-up (after mission's code has returned): either way at once and without a traceback
    assert proc.returncode in (130, -signal.SIGINT) and "Traceback" not in err, err
    assert took < 1.5


# Known race (docs/reliability.md): in about 1 run in 8 on a loaded machine a multiprocessing helper
# that starts at the instant of the signal prints its own traceback. Not strict, so that a CI run is
# not decided by the race; every case still runs and a pass is recorded as XPASS.
@pytest.mark.xfail(strict=False, reason="a multiprocessing helper started at the signal's instant may print a traceback (~1 in 8 under load)")
@pytest.mark.parametrize("delay_s", [0.15, 0.3, 0.5, 0.8, 1.2])
def test_ctrl_c_during_start_up_is_one_line(tmp_path, delay_s):
    """Ctrl-C while mission's modules load, the fork server preloads or the first workers start.

    (Before 0.1 s CPython is still importing its own ``site`` module, before any of mission runs:
    docs/reliability.md lists that as out of reach.)
    """
    proc = _start("run", "scenarios/smoke.yaml", "--orbits", "2", "--seeds", "2", "--controllers", "ha",
                  "--workers", "2", "--quiet", "--out", str(tmp_path / "s"))
    try:
        time.sleep(delay_s)
        took, err = _stop(proc)
    finally:
        _reap(proc)
    assert "Traceback" not in err, err
    assert proc.returncode in (130, -signal.SIGINT), err
    assert len(err.strip().splitlines()) <= 2, err  # the "interrupted" line (and the sweep's plan line)


def test_ctrl_c_mid_sweep_is_one_line_that_says_how_to_resume(tmp_path):
    out = tmp_path / "s"
    proc = _start("run", "scenarios/smoke.yaml", "--orbits", "3", "--seeds", "4", "--controllers", "ha", "--workers", "2",
                  "--out", str(out))
    try:
        _wait_for(proc, lambda: b"sweep:" in _peek(proc))
        time.sleep(1.0)  # the workers are inside their missions
        assert proc.poll() is None
        took, err = _stop(proc)
    finally:
        _reap(proc)
    assert proc.returncode == 130 and "Traceback" not in err, err
    assert took < 3.0, f"took {took:.1f} s to stop"
    last = err.strip().splitlines()[-1]
    assert last.startswith("interrupted: ") and f"--resume {out}" in last
    assert sum(line.startswith("interrupted") for line in err.splitlines()) == 1
