"""Worker processes: one BLAS thread each unless the user says otherwise; the parent keeps its own settings."""

import os
import subprocess
import sys
import textwrap


def test_workers_start_with_one_blas_thread_and_the_parent_is_untouched(tmp_path):
    # A fresh interpreter (the fork server is process-global and must be started by this check),
    # from a file: the workers import the function from the main module.
    code = textwrap.dedent("""
        import concurrent.futures as cf, os
        from mission.parallel import process_context

        def env(_=None):
            return os.environ.get("OPENBLAS_NUM_THREADS"), os.environ.get("OMP_NUM_THREADS")

        if __name__ == "__main__":
            with cf.ProcessPoolExecutor(1, mp_context=process_context([])) as pool:
                print(pool.submit(env).result(), os.environ.get("OPENBLAS_NUM_THREADS"))
    """)
    script = tmp_path / "threads.py"
    script.write_text(code)
    run = lambda extra: subprocess.run(
        [sys.executable, str(script)],
        cwd=os.getcwd(),
        capture_output=True,
        text=True,
        timeout=120,  # noqa: E731
        env={**{k: v for k, v in os.environ.items() if not k.endswith("_NUM_THREADS")}, **extra},
    )
    plain = run({})
    assert plain.returncode == 0, plain.stderr
    assert plain.stdout.strip() == "('1', '1') None"
    chosen = run({"OPENBLAS_NUM_THREADS": "3"})
    assert chosen.stdout.strip() == "('3', '1') 3", chosen.stderr


def test_the_fork_server_starts_with_ctrl_c_blocked_even_when_it_is_the_first_helper():
    """The start-up Ctrl-C race's root (issue 24): CPython's resource tracker, started on the way to the
    fork server, ends its own spawn with ``pthread_sigmask(SIG_UNBLOCK, {SIGINT, SIGTERM})``; that undid
    :func:`mission.parallel.process_context`'s block, so the server imported its preloads (~0.6 s) with
    Ctrl-C live and printed a KeyboardInterrupt traceback. Each helper's mask is recorded as it is spawned."""
    code = textwrap.dedent("""
        import signal
        import multiprocessing.util as util
        seen = []
        real = util.spawnv_passfds
        def spy(path, args, passfds):
            role = "forkserver" if "forkserver" in " ".join(map(str, args)) else "resource_tracker"
            seen.append((role, signal.SIGINT in signal.pthread_sigmask(signal.SIG_BLOCK, [])))
            return real(path, args, passfds)
        util.spawnv_passfds = spy
        from mission.parallel import process_context
        process_context()
        print(seen, signal.SIGINT in signal.pthread_sigmask(signal.SIG_BLOCK, []))
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True).stdout
    assert "('forkserver', True)" in out, out  # the server's preloads cannot be interrupted ...
    assert out.strip().endswith("False"), out  # ... and this process's own Ctrl-C is live again


def test_a_stop_at_once_leaves_the_resource_trackers_clean_up_silent():
    """After ``os._exit`` (a second Ctrl-C, a stop while loading) CPython's resource tracker unlinks the pool's
    semaphores, as it should, and printed "UserWarning: resource_tracker: There appear to be 10 leaked
    semaphore objects" (two more lines after the one "interrupted" line; seen in the start-up test)."""
    code = textwrap.dedent("""
        from mission.parallel import make_executor
        from mission.cli import _exit_now
        pool = make_executor(2)
        pool.submit(abs, -1).result()
        _exit_now("stopped at once", after_a_bar=False)
    """)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 130
    assert proc.stderr.strip().splitlines() == ["interrupted: stopped at once; finished outputs are kept, nothing half-written was left"], proc.stderr


# --- fork_map: the forked workers of one command (mission run's controllers and figures) ---------------------------


def test_fork_map_returns_each_items_result_and_its_messages_whatever_the_workers():
    from mission.parallel import fork_map

    state = {"offset": 1000}  # set before the fork: the workers inherit it, nothing is pickled on the way in

    def square(x, send):
        send(x)
        return x * x + state["offset"] + os.getpid() * 0

    items = list(range(7))
    for workers in (1, 2, 3):
        seen = []
        out = dict(fork_map(square, items, workers, on_message=lambda i, m: seen.append((i, m))))
        assert out == {x: x * x + 1000 for x in items}
        assert sorted(seen) == [(x, x) for x in items]


def test_fork_map_runs_in_other_processes_and_meanwhile_here():
    from mission.parallel import fork_map

    here = os.getpid()
    ran = []
    pids = dict(fork_map(lambda x, send: os.getpid(), [0, 1, 2], 2, meanwhile=lambda: ran.append(os.getpid())))
    assert here not in pids.values() and ran == [here]


def test_fork_map_raises_a_workers_error_here_as_it_was():
    import pytest

    from mission.errors import MissionError
    from mission.parallel import fork_map

    def fail(x, send):
        if x == 2:
            raise MissionError("mission.orbits=2: too few")
        return x

    with pytest.raises(MissionError, match=r"^mission.orbits=2: too few$"):
        list(fork_map(fail, [0, 1, 2, 3], 2))


def test_fork_map_reports_a_worker_that_died():
    import pytest

    from mission.parallel import fork_map

    with pytest.raises(RuntimeError, match="a worker process ended before its task"):
        list(fork_map(lambda x, send: os._exit(3), [0, 1], 2))


def test_fork_cores_follows_mission_workers(monkeypatch):
    from mission.parallel import fork_cores

    monkeypatch.setenv("MISSION_WORKERS", "1")
    assert fork_cores() == 1
    monkeypatch.setenv("MISSION_WORKERS", "3")
    assert fork_cores() == 3
    monkeypatch.delenv("MISSION_WORKERS")
    assert fork_cores() == len(os.sched_getaffinity(0))


def test_a_forked_worker_holds_none_of_the_commands_folder_locks(tmp_path):
    # A killed command's folder must read "unfinished" at once, not "running" while a worker lives on: the
    # worker's copy of the lock's descriptor no longer refers to the lock file (flock belongs to the open file).
    from mission.parallel import fork_map
    from mission.reporting import outdir

    held = outdir.claim(tmp_path / "run", "run")
    try:
        (fd,) = outdir._HELD
        here = os.readlink(f"/proc/self/fd/{fd}")
        there = dict(fork_map(lambda _, send: os.readlink(f"/proc/self/fd/{fd}"), [0], 2))[0]
        assert here == str(tmp_path / "run" / outdir.LOCK) and there == os.devnull
    finally:
        held.release()
    assert not outdir._HELD
