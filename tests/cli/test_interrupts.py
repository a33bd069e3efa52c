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


def _as_from_a_terminal() -> None:
    """SIGINT at its default, as in a terminal's foreground command (a shell's background job, e.g. a CI
    step or ``nohup pytest &``, starts its children with SIGINT ignored: a Ctrl-C test would test nothing)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start(*args: str, env: dict | None = None) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "mission", *args],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        env={**os.environ, **(env or {})},
        preexec_fn=_as_from_a_terminal,
    )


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
    proc = _start("benchmark", "scenarios/smoke.yaml", "--trials", "4000", "--controllers", "ha", "--workers", "2", "--out", str(out))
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
    proc = _start("benchmark", "scenarios/smoke.yaml", "--trials", "4000", "--controllers", "ha", "--workers", "2", "--out", str(out))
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


#: Where an asynchronous KeyboardInterrupt cannot simply unwind (the start-up race's three ways out, issue 24):
#: CPython wraps one raised in ``__set_name__`` in a RuntimeError, and one raised in a ``__del__`` or a
#: weakref callback (the import system's module-lock callbacks) is printed as "Exception ignored" and lost.
_ODD_PLACES = {
    "set_name": "class D:\n    def __set_name__(self, owner, name):\n        os.kill(os.getpid(), signal.SIGINT)\nclass C:\n    d = D()\n",
    "del": "class A:\n    def __del__(self):\n        os.kill(os.getpid(), signal.SIGINT)\na = A()\ndel a\n",
    "import": "sys.path.insert(0, sys.argv[1])\nimport selfkill\n",
}


@pytest.mark.parametrize("where", sorted(_ODD_PLACES))
def test_a_signal_where_python_cannot_raise_is_still_one_line_at_once(tmp_path, where):
    (tmp_path / "selfkill.py").write_text(
        "import os, signal\nclass D:\n    def __set_name__(self, o, n):\n        os.kill(os.getpid(), signal.SIGINT)\nclass C:\n    d = D()\n"
    )
    body = "".join("        " + line + "\n" for line in _ODD_PLACES[where].splitlines())
    code = (
        "import os, signal, sys, time\nfrom mission.cli import guarded\n@guarded\ndef main(argv, prog=None):\n"
        "    if True:\n" + body + "        time.sleep(10)\n    return 0\nsys.exit(main([]))\n"
    )
    t0 = time.monotonic()
    proc = subprocess.run([sys.executable, "-c", code, str(tmp_path)], cwd=ROOT, capture_output=True, text=True, timeout=60, preexec_fn=_as_from_a_terminal)
    took = time.monotonic() - t0
    assert proc.returncode == 130, proc.stderr
    assert "Traceback" not in proc.stderr and "Exception ignored" not in proc.stderr, proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and proc.stderr.strip().startswith("interrupted"), proc.stderr
    assert took < 1.9, f"{took:.1f} s: the interrupt was lost and only the {2.0:g} s watchdog stopped it"


@pytest.mark.parametrize("delay_s", [0.15, 0.3, 0.5, 0.8, 1.2])
def test_ctrl_c_during_start_up_is_one_line(tmp_path, delay_s):
    """Ctrl-C while mission's modules load, the fork server preloads or the first workers start.

    (Before 0.1 s CPython is still importing its own ``site`` module, before any of mission runs:
    docs/reliability.md lists that as out of reach.)
    """
    proc = _start(
        "run", "scenarios/smoke.yaml", "--orbits", "2", "--seeds", "2", "--controllers", "ha", "--workers", "2", "--quiet", "--out", str(tmp_path / "s")
    )
    try:
        time.sleep(delay_s)
        took, err = _stop(proc)
    finally:
        _reap(proc)
    assert "Traceback" not in err, err
    assert proc.returncode in (130, -signal.SIGINT), err
    lines = [line for line in err.splitlines() if line.strip()]  # (a stop at once starts on a fresh line, after a bar)
    assert len(lines) <= 2, err  # the "interrupted" line (and the sweep's plan line)


def test_ctrl_c_mid_sweep_is_one_line_that_says_how_to_resume(tmp_path):
    out = tmp_path / "s"
    # 15-orbit tasks (~2 s each): a second after the bar, the workers are inside their missions
    proc = _start("run", "scenarios/smoke.yaml", "--orbits", "15", "--seeds", "4", "--controllers", "ha", "--workers", "2", "--out", str(out))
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
