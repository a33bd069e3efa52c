"""A cluster that is wrong, silent or lost: one line naming the address, within the deadline, and a folder that resumes (issue 24).

Only loopback listeners this file starts itself: a closed port, a socket that accepts and never
answers, a server that answers like a web server, and a real Dask scheduler that is stopped
(SIGSTOP) in the middle of a sweep.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from mission.cli.run import main as run_main
from mission.sweep.executor import ClusterError, check_address

ROOT = Path(__file__).resolve().parents[2]
SWEEP = ["scenarios/smoke.yaml", "--orbits", "0.2", "--seeds", "2", "--controllers", "oracle", "--quiet"]


@pytest.mark.parametrize(
    "address, fragment",
    [
        ("tcp://127.0.0.1:notaport", "the port 'notaport' is not a number"),
        ("tcp://127.0.0.1:99999", "the port '99999' is not a number between 1 and 65535"),
        ("http://127.0.0.1:8787", "a web address"),
        ("https://cluster.example:8786", "a web address"),
        ("tls://127.0.0.1:8786", "TLS needs certificates"),
        ("ws://127.0.0.1:8786", "not a Dask scheduler address"),
        ("tcp://127.0.0.1", "no port"),
        ("tcp://", "not a Dask scheduler address"),
    ],
)
def test_a_malformed_address_is_one_line(address, fragment):
    with pytest.raises(ClusterError, match=fragment):
        check_address(address)


def _one_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


def test_a_malformed_address_through_the_command_and_the_environment(tmp_path, capsys, monkeypatch):
    assert run_main([*SWEEP, "--scheduler", "tcp://127.0.0.1:notaport", "--out", str(tmp_path / "a")]) == 2
    assert "--scheduler tcp://127.0.0.1:notaport: the port" in _one_line(capsys)
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", "http://127.0.0.1:8787")
    assert run_main([*SWEEP, "--out", str(tmp_path / "b")]) == 2
    assert "DASK_SCHEDULER_ADDRESS=http://127.0.0.1:8787: a web address" in _one_line(capsys)
    assert not (tmp_path / "b").exists()  # refused before the folder was claimed


class _Listener:
    """A loopback TCP listener: ``reply`` None accepts and never answers; bytes answer once and close."""

    def __init__(self, reply: bytes | None = None):
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(8)
        self.port = self.sock.getsockname()[1]
        self.reply = reply
        self.held: list[socket.socket] = []
        threading.Thread(target=self._serve, daemon=True).start()

    def _serve(self) -> None:
        while True:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                return
            if self.reply is None:
                self.held.append(conn)  # never answer
            else:
                try:
                    conn.recv(1024)
                    conn.sendall(self.reply)
                finally:
                    conn.close()

    def close(self) -> None:
        self.sock.close()
        for c in self.held:
            c.close()


def test_a_closed_port_is_one_line_at_once(tmp_path, capsys):
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()  # nothing listens there now
    t0 = time.monotonic()
    assert run_main([*SWEEP, "--scheduler", f"tcp://127.0.0.1:{port}", "--out", str(tmp_path / "s")]) == 2
    line = _one_line(capsys)
    assert f"nothing listens on port {port}" in line and "--resume" in line
    assert time.monotonic() - t0 < 10


@pytest.mark.parametrize("reply", [None, b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n"], ids=["silent", "not-dask"])
def test_a_server_that_never_answers_or_is_not_dask_is_one_line_within_the_deadline(tmp_path, capsys, reply):
    server = _Listener(reply)
    out = tmp_path / "s"
    try:
        t0 = time.monotonic()
        code = run_main([*SWEEP, "--scheduler", f"tcp://127.0.0.1:{server.port}", "--cluster-timeout-s", "1.5", "--out", str(out)])
        took = time.monotonic() - t0
    finally:
        server.close()
    assert code == 2
    line = _one_line(capsys)
    assert f"--scheduler tcp://127.0.0.1:{server.port}" in line and f"--resume {out}" in line
    assert took < 15, f"{took:.1f} s"
    # The folder is a sweep that --resume continues, here on the local pool.
    assert run_main(["--resume", str(out), "--scheduler", "local", "--workers", "0", "--quiet"]) == 0, capsys.readouterr().err
    assert (out / "comparison.csv").is_file()


def test_a_scheduler_stopped_mid_sweep_is_one_line_and_the_sweep_resumes(tmp_path):
    pytest.importorskip("distributed")
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    sched = subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=env,
    )
    worker = subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_worker", f"tcp://127.0.0.1:{port}", "--nthreads", "1", "--nworkers", "1", "--no-dashboard"],
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=env,
    )
    out = tmp_path / "s"
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            try:
                socket.create_connection(("127.0.0.1", port), timeout=1).close()
                break
            except OSError:
                time.sleep(0.2)
        cmd = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "mission",
                "run",
                "scenarios/smoke.yaml",
                "--orbits",
                "0.5",
                "--seeds",
                "8",
                "--controllers",
                "oracle",
                "--quiet",
                "--scheduler",
                f"tcp://127.0.0.1:{port}",
                "--cluster-timeout-s",
                "2",
                "--out",
                str(out),
            ],
            cwd=ROOT,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=env,
        )
        deadline = time.monotonic() + 120
        while not list((out / "parts").glob("**/*")) and cmd.poll() is None and time.monotonic() < deadline:
            time.sleep(0.1)
        if cmd.poll() is not None:
            pytest.skip(f"the sweep ended before the scheduler could be stopped: {cmd.communicate()[1][-300:]}")
        os.kill(sched.pid, signal.SIGSTOP)
        t0 = time.monotonic()
        _, err = cmd.communicate(timeout=60)
        took = time.monotonic() - t0
    finally:
        for p in (sched, worker):
            with_cont = p is sched
            try:
                if with_cont:
                    os.kill(p.pid, signal.SIGCONT)
                p.kill()
                p.wait(timeout=10)
            except (ProcessLookupError, subprocess.TimeoutExpired):
                pass
        if "cmd" in locals() and cmd.poll() is None:
            cmd.kill()
    assert cmd.returncode == 2 and "Traceback" not in err, err
    line = err.strip().splitlines()[-1]
    assert f"tcp://127.0.0.1:{port}" in line and f"--resume {out}" in line, err
    assert took < 30, f"{took:.1f} s after the scheduler stopped"
    resumed = subprocess.run(
        [sys.executable, "-m", "mission", "run", "--resume", str(out), "--scheduler", "local", "--workers", "0", "--quiet"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
    )
    assert resumed.returncode == 0, resumed.stderr
    assert (out / "comparison.csv").is_file()
