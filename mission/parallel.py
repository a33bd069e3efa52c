"""The one way work is spread over processes: in-process, a local process pool, or (sweeps) Dask.

The benchmark maps trial chunks and the sweep maps mission tasks through the executors made
here, so both start workers the same way: a ``forkserver`` (no fork of a threaded parent;
workers start from a clean, preloaded server) or ``spawn`` where there is none, and each
worker exits when its parent dies (the pool's own pipe closes; see :func:`init_worker`).
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import multiprocessing
import os
import sys
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

__all__ = [
    "InProcessExecutor",
    "process_context",
    "make_executor",
    "map_unordered",
    "die_with_parent",
    "init_worker",
    "stop_executor",
    "ignore_interrupts",
    "fork_map",
    "fork_cores",
]

T = TypeVar("T")
R = TypeVar("R")


_PR_SET_PDEATHSIG = 1  # <linux/prctl.h>


def die_with_parent() -> None:
    """Ask the kernel to end this process when its parent dies (Linux ``PR_SET_PDEATHSIG``).

    A pool worker's parent is the forkserver, which exits when the command does (its "alive" pipe
    closes), so a SIGKILLed command leaves no worker computing a mission nobody will read. Elsewhere
    (no prctl) it does nothing: the pool's pipes still end idle workers.
    """
    import signal

    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0)
        if os.getppid() == 1:  # the parent died before the call: nobody to wait for
            os._exit(1)
    except (OSError, AttributeError):
        pass


def ignore_interrupts() -> None:
    """Leave Ctrl-C to the command: ignore SIGINT here, then let through a SIGINT blocked at start-up.

    The fork server is started with SIGINT blocked (:func:`process_context`), so a Ctrl-C while it
    imports its preloads stays pending instead of printing a traceback from that process; this
    (its first preload) ignores it for good and unblocks it.
    """
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def stop_executor(pool: cf.Executor) -> None:
    """Stop ``pool`` now: cancel the queued tasks and end the running ones (their results are not wanted).

    ``shutdown(wait=False)`` alone lets a process pool's workers finish their tasks, and the
    interpreter's exit then joins them (a Ctrl-C used to wait for the whole queue, or hang in
    ``process.join``); terminating the workers ends the pool's manager thread at once.
    """
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in processes:
        with contextlib.suppress(Exception):
            proc.terminate()
    for proc in processes:
        with contextlib.suppress(Exception):
            proc.join(timeout=1.0)
    # Let the pool's manager thread finish now: at the interpreter's exit CPython 3.11 wakes it through a
    # pipe that thread may be closing at that very moment ("Bad file descriptor" printed from atexit).
    manager = getattr(pool, "_executor_manager_thread", None)
    if manager is not None:
        with contextlib.suppress(Exception):
            manager.join(timeout=1.0)


def init_worker() -> None:
    """Pool initializer for every worker: die with the parent; leave Ctrl-C to the command."""
    import signal

    die_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class InProcessExecutor(cf.Executor):
    """An executor that runs each task at once in this process (``workers=0`` or 1; debugging, profiling)."""

    def submit(self, fn, /, *args, **kwargs):
        f: cf.Future = cf.Future()
        try:
            f.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # noqa: BLE001 - handed to the caller through the future
            if isinstance(exc, KeyboardInterrupt):
                raise
            f.set_exception(exc)
        return f


#: Thread-pool sizes a worker starts with (unless the user set them): one process per core
#: already fills the machine, and a BLAS pool per worker would oversubscribe it.
_WORKER_THREADS = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


@contextlib.contextmanager
def _one_blas_thread():
    """The fork server (hence every worker) is started with one BLAS/OpenMP thread; this process keeps its own."""
    saved = {k: os.environ.get(k) for k in _WORKER_THREADS}
    os.environ.update({k: v for k, v in _WORKER_THREADS.items() if saved[k] is None})
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)


#: Passed to the resource tracker (``-W``): after a stop at once (``os._exit``: a second Ctrl-C, a stop while
#: loading) it unlinks the pool's semaphores, as it must, without the two-line "leaked semaphore objects" warning.
_TRACKER_WARNINGS = "ignore::UserWarning:multiprocessing.resource_tracker"


def _start_resource_tracker_quiet(resource_tracker) -> None:
    """Start CPython's resource tracker (if it is not running) with its leak warning off; it still cleans up."""
    sys.warnoptions.append(_TRACKER_WARNINGS)  # the tracker's command line copies sys.warnoptions as -W flags
    try:
        resource_tracker.ensure_running()
    finally:
        sys.warnoptions.remove(_TRACKER_WARNINGS)


def process_context(preload: Sequence[str] = ()) -> Any:
    """The multiprocessing context for workers: forkserver (preloading ``preload``) or spawn.

    The fork server is started now: it imports ``preload`` (~0.6 s for a sweep's) in its
    own process while this one goes on (writing the run folder, planning), instead of when the
    first worker is asked for, when this process could only wait. The server and its workers
    get one BLAS/OpenMP thread each (unless the environment sets them): the pool already runs
    one process per core.
    """
    methods = multiprocessing.get_all_start_methods()
    if "forkserver" in methods:
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(["mission._forkserver", *preload])  # the server dies with this process
        import signal
        from multiprocessing import forkserver, resource_tracker

        # SIGINT stays blocked in the server until its first preload ignores it (ignore_interrupts). The resource
        # tracker goes first: starting it (forkserver.ensure_running does, if it is not running) ends with
        # pthread_sigmask(SIG_UNBLOCK, {SIGINT, SIGTERM}), which would undo the block before the server is spawned.
        _start_resource_tracker_quiet(resource_tracker)
        blocked = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        try:
            with _one_blas_thread():
                forkserver.ensure_running()
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, blocked)
        return ctx
    return multiprocessing.get_context("spawn")


def _quiet_exit_wakeups() -> None:
    """A process pool's wake-up at the interpreter's exit tolerates a pipe already closed.

    CPython 3.11's exit hook (``concurrent.futures.process._python_exit``) wakes every pool's manager
    thread through a pipe, and after a Ctrl-C the pool being stopped may have closed it a moment before:
    the write fails with EBADF and the exit prints a traceback ("Exception ignored in threading"). A
    closed pipe means the thread is ending anyway, so the failed wake-up is dropped (nothing else changes).
    """
    import concurrent.futures.process as cfp

    wakeup_cls = getattr(cfp, "_ThreadWakeup", None)
    if wakeup_cls is None or getattr(wakeup_cls, "_mission_quiet", False):
        return
    wake = wakeup_cls.wakeup

    def wakeup(self) -> None:
        with contextlib.suppress(OSError):
            wake(self)

    wakeup_cls.wakeup = wakeup
    wakeup_cls._mission_quiet = True


def make_executor(workers: int, preload: Sequence[str] = ()) -> cf.Executor:
    """``workers`` <= 1: in this process; else a process pool of that many workers."""
    if workers <= 1:
        return InProcessExecutor()
    _quiet_exit_wakeups()
    return cf.ProcessPoolExecutor(max_workers=workers, mp_context=process_context(preload), initializer=init_worker)


def map_unordered(
    fn: Callable[[T], R],
    items: Sequence[T],
    workers: int = 1,
    progress: bool | Callable[[int], object] = False,
    desc: str = "",
    unit: str = "task",
    preload: Sequence[str] = (),
) -> Iterator[tuple[int, R]]:
    """Yield ``(index, fn(item))`` as each finishes (any order); a progress bar or callback follows.

    The results do not depend on ``workers``: each item carries everything its result depends on.
    """
    bar = None
    update: Callable[[int], object] | None = None
    if progress is True:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(items), desc=desc, unit=unit, file=sys.stderr)
        update = bar.update
    elif callable(progress):
        update = progress
    pool = make_executor(workers, preload)
    try:
        futures = {pool.submit(fn, item): i for i, item in enumerate(items)}
        for future in cf.as_completed(futures):
            yield futures[future], future.result()
            if update is not None:
                update(1)
    except BaseException:  # Ctrl-C, a failed task, a consumer that stopped early: the queue is not wanted
        stop_executor(pool)
        raise
    else:
        pool.shutdown(wait=True)
    finally:
        if bar is not None:
            bar.close()


def _forked_worker_setup() -> None:
    """A forked worker: die with the command; Ctrl-C is the command's; SIGTERM ends it at once."""
    import signal

    die_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # SIGTERM (the command stopping its workers, or its death): exit now, through the file writers' clean-up
    # (a figure half-written is removed), not through the command's own handler, inherited by the fork.
    signal.signal(signal.SIGTERM, lambda signum, frame: sys.exit(128 + signum))


def _portable(exc: BaseException) -> BaseException:
    """``exc`` if it survives pickling (the parent re-raises it as it was), else a RuntimeError with its text."""
    import pickle

    try:
        pickle.loads(pickle.dumps(exc))
        return exc
    except Exception:  # noqa: BLE001 - an exception whose arguments do not pickle
        return RuntimeError(f"{type(exc).__name__}: {exc}")


def fork_cores() -> int:
    """How many forked workers a command may use: ``$MISSION_WORKERS`` if set (1: none), else the cores
    this process may run on (its CPU affinity); 1 where processes are not forked (only Linux forks here:
    macOS's system libraries are not fork-safe, Windows cannot)."""
    if not sys.platform.startswith("linux"):
        return 1
    env = os.environ.get("MISSION_WORKERS", "").strip()
    if env.isdigit():
        return max(1, int(env))
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def fork_map(
    fn: Callable[[T, Callable[[Any], None]], R],
    items: Sequence[T],
    workers: int,
    on_message: Callable[[int, Any], object] | None = None,
    meanwhile: Callable[[], object] | None = None,
) -> Iterator[tuple[int, R]]:
    """Yield ``(index, fn(item, send))`` as each finishes, from ``workers`` processes forked from this one.

    For work inside one command that should start from this process's state: a forked worker
    has every module, table and cache this process built (a mission's orbit, the crystal's
    tables), which a fork server's or spawned worker would build again. Each worker takes the
    next item as it becomes free; ``send(message)`` in ``fn`` reaches ``on_message(index,
    message)`` here (a progress bar). ``fn`` and ``items`` are not pickled (the fork inherits
    them); the results and any exception are. A task's result does not depend on which worker
    ran it or in which order, so ``workers`` changes no number. ``meanwhile()`` runs here once the
    workers have started (work this process needs later, e.g. imports).

    Fork only from a process whose other threads hold no lock a worker needs (the command's
    main thread: numpy's BLAS pool re-initialises at fork). Ctrl-C stays with this process: it
    ends the workers and raises here; a worker dies with it.
    """
    ctx = multiprocessing.get_context("fork")
    tasks, results = ctx.SimpleQueue(), ctx.SimpleQueue()
    for i in range(len(items)):
        tasks.put(i)
    for _ in range(workers):
        tasks.put(None)
    procs = [ctx.Process(target=_fork_worker, args=(fn, items, tasks, results), daemon=True) for _ in range(min(workers, len(items)))]
    import gc

    gc.freeze()  # the workers' collector leaves the inherited objects alone: fewer copied pages, no rescans
    try:
        for p in procs:
            p.start()
    finally:
        gc.unfreeze()
    if meanwhile is not None:
        meanwhile()
    try:
        yield from _collect(procs, results, len(items), on_message)
    finally:  # done, an error, Ctrl-C or a consumer that stopped: no worker outlives the call
        _stop(procs)


def _fork_worker(fn: Callable[[Any, Callable[[Any], None]], Any], items: Sequence[Any], tasks: Any, results: Any) -> None:
    """A :func:`fork_map` worker: take the next index, run its item, hand back the result (or the error)."""
    _forked_worker_setup()
    while (i := tasks.get()) is not None:

        def send(message: Any, i: int = i) -> None:
            results.put(("message", i, message))

        try:
            value = fn(items[i], send)
        except SystemExit:  # stopped by the command (SIGTERM): nobody waits for a result
            raise
        except BaseException as exc:  # noqa: BLE001 - handed to the parent
            results.put(("error", i, _portable(exc)))
            return
        results.put(("done", i, value))


def _collect(procs: list[Any], results: Any, left: int, on_message: Callable[[int, Any], object] | None) -> Iterator[tuple[int, Any]]:
    """The workers' results as they arrive; their messages to ``on_message``; a worker's error raised here."""
    import multiprocessing.connection as mpc

    running = {p.sentinel: p for p in procs}
    reader = results._reader
    while left:
        ready = mpc.wait([reader, *running])
        for sentinel in [s for s in ready if s in running]:  # a worker ended (its last messages may follow)
            del running[sentinel]
        if reader not in ready:
            if not running and results.empty():
                codes = ", ".join(str(p.exitcode) for p in procs)
                raise RuntimeError(f"a worker process ended before its task (exit codes {codes})")
            continue
        kind, i, payload = results.get()
        if kind == "message":
            if on_message is not None:
                on_message(i, payload)
        elif kind == "error":
            raise payload
        else:
            left -= 1
            yield i, payload


def _stop(procs: list[Any]) -> None:
    """End the workers still running (SIGTERM: each exits through its writers' clean-up) and reap them all."""
    for p in procs:
        if p.is_alive():
            with contextlib.suppress(Exception):
                p.terminate()
    for p in procs:
        with contextlib.suppress(Exception):
            p.join(timeout=2.0)
