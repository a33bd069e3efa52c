"""Where the tasks run: in-process, a local process pool, or a Dask cluster; lost tasks are retried.

Each backend is a :class:`concurrent.futures.Executor` (DESIGN.md, "Scale"):

* ``workers=0``: in this process, one task after another (debugging, profiling);
* ``workers=W``: W :class:`~concurrent.futures.ProcessPoolExecutor` of one process each (the
  default, W = the CPU count). A worker that dies (killed, out of memory) breaks its pool:
  that pool is rebuilt and the tasks that were in flight on it are submitted again;
* a Dask scheduler address (``--scheduler tcp://host:8786`` or ``DASK_SCHEDULER_ADDRESS``):
  ``distributed.Client(address).get_executor(retries=...)``. Dask itself reschedules the
  tasks of a worker that dies (up to ``distributed.scheduler.allowed-failures`` times).
  Every network step has a deadline (issue 24): the address is checked first (``tcp://HOST:PORT``),
  then the TCP connection, the Dask handshake and the worker count each get
  ``--cluster-timeout-s``; while tasks run, the scheduler is asked for a heartbeat whenever
  nothing has finished for that long, and a task that has not come back after
  ``--task-timeout-s`` ends the sweep. Each failure is a :class:`ClusterError` line naming the
  address and what to check; the sweep's folder is kept for ``--resume`` (on any cluster or the
  local pool).

:func:`run_tasks` keeps a bounded number of tasks in flight (memory stays flat however many
there are) and hands each result to a callback as soon as it arrives, in completion order;
nothing downstream depends on that order.
"""

from __future__ import annotations

import concurrent.futures as cf
import functools
import os
import re
import socket
import threading
import time
from collections import OrderedDict, deque
from collections.abc import Callable, Iterable

from ..errors import MissionError
from ..parallel import InProcessExecutor, process_context
from .tasks import CRASH_ENV, Task, init_worker, run_task

__all__ = [
    "Lane",
    "Backend",
    "SerialBackend",
    "PoolBackend",
    "DaskBackend",
    "make_backend",
    "run_tasks",
    "scheduler_address",
    "ClusterError",
    "check_address",
    "CLUSTER_TIMEOUT_S",
    "TASK_TIMEOUT_S",
]

#: The deadline of each network step with a Dask cluster [s] (connect, handshake, heartbeat; --cluster-timeout-s).
CLUSTER_TIMEOUT_S = 10.0
#: The longest a task may be out on a cluster before the sweep gives up on it [s] (--task-timeout-s).
TASK_TIMEOUT_S = 3600.0
_ADDRESS = re.compile(r"^(?:(?P<scheme>[A-Za-z][A-Za-z0-9+.-]*)://)?(?P<host>\[[0-9A-Fa-f:.]+\]|[^:/\s\[\]]+)(?::(?P<port>[^/]*))?/?$")


class ClusterError(MissionError):
    """The Dask cluster could not be reached, did not answer in time, or was lost."""


def scheduler_address(arg: str | None) -> str | None:
    """The Dask scheduler to use: ``--scheduler``, else ``DASK_SCHEDULER_ADDRESS``; ``local`` = none."""
    address = arg if arg is not None else os.environ.get("DASK_SCHEDULER_ADDRESS") or None
    if address in (None, "", "local"):
        return None
    return address


def _named(address: str, arg: str | None = None) -> str:
    return f"--scheduler {address}" if arg is not None or os.environ.get("DASK_SCHEDULER_ADDRESS") != address else f"DASK_SCHEDULER_ADDRESS={address}"


def check_address(address: str, where: str | None = None) -> tuple[str, int]:
    """``tcp://HOST:PORT`` (or ``HOST:PORT``) -> ``(host, port)``; anything else is one :class:`ClusterError` line."""
    where = where or _named(address)
    m = _ADDRESS.match(address.strip())
    scheme = (m.group("scheme") or "tcp").lower() if m else None
    if scheme in ("http", "https"):
        raise ClusterError(f"{where}: a web address; a Dask scheduler listens on tcp://HOST:8786 (its dashboard, http://HOST:8787, is not it)")
    if scheme == "tls":
        raise ClusterError(
            f"{where}: TLS needs certificates, which mission does not configure; give the scheduler's "
            "tcp://HOST:PORT address (through an SSH tunnel if the network is not trusted)"
        )
    if m is None or scheme != "tcp":
        raise ClusterError(
            f"{where}: not a Dask scheduler address; write tcp://HOST:PORT, e.g. tcp://10.0.0.5:8786 (or --scheduler local for this machine's processes)"
        )
    port_text = m.group("port")
    if port_text is None:
        raise ClusterError(f"{where}: no port; write tcp://HOST:PORT (the scheduler's default port is 8786)")
    if not port_text.isdigit() or not 1 <= int(port_text) <= 65535:
        raise ClusterError(f"{where}: the port {port_text!r} is not a number between 1 and 65535; write tcp://HOST:PORT, e.g. tcp://10.0.0.5:8786")
    return m.group("host").strip("[]"), int(port_text)


def _within(seconds: float, fn: Callable[[], object], late: str):
    """``fn()`` in a helper thread, or a :class:`ClusterError` ``late`` if it has not returned after ``seconds``.

    The Dask client's own timeouts do not bound every step (a server that accepts and never
    answers holds the handshake forever): the thread is abandoned (a daemon) when it is late.
    """
    box: dict[str, object] = {}

    def call() -> None:
        try:
            box["value"] = fn()
        except BaseException as exc:  # noqa: BLE001 - handed to the caller
            box["error"] = exc

    thread = threading.Thread(target=call, name="mission-cluster-call", daemon=True)
    thread.start()
    thread.join(seconds)
    if thread.is_alive():
        raise ClusterError(late)
    if "error" in box:
        raise box["error"]  # type: ignore[misc]
    return box.get("value")


class Lane:
    """One executor and the tasks in flight on it; ``group``: the segment it worked on last."""

    def __init__(self, make: Callable[[], cf.Executor]):
        self._make = make
        self.executor = make()
        self.inflight = 0
        self.group: int | None = None

    def rebuild(self) -> None:
        self.executor.shutdown(wait=False, cancel_futures=True)
        self.executor = self._make()
        self.inflight = 0


class Backend:
    """Lanes of executors plus what the retry loop needs to know about them."""

    name = "backend"
    workers = 1
    capacity = 1  # tasks in flight per lane
    lanes: list[Lane]

    def recover(self, lane: Lane) -> None:
        """Called after a lost worker broke ``lane``'s executor: make it usable again."""
        raise MissionError(f"the {self.name} cannot recover from a lost worker")

    #: Seconds without a finished task before :meth:`heartbeat` is called (None: wait as long as it takes).
    heartbeat_s: float | None = None
    #: The longest a task may be out before the sweep gives up on it (None: no limit).
    task_timeout_s: float | None = None

    def lost(self, exc: BaseException) -> bool:
        """Whether a task's exception means its worker was lost (retry) rather than a failure of the task."""
        return False

    def broken(self, exc: BaseException) -> ClusterError | None:
        """The error to stop with when ``exc`` means the backend itself was lost (None: a failure of the task)."""
        return None

    def heartbeat(self) -> None:
        """Called while nothing finishes: raise a :class:`ClusterError` if the backend stopped answering."""

    def close(self, interrupted: bool = False) -> None:
        for lane in self.lanes:
            lane.executor.shutdown(wait=not interrupted, cancel_futures=True)

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        self.close(interrupted=exc_type is not None)


class SerialBackend(Backend):
    """Every task in this process, in order."""

    name = "in-process executor"

    def __init__(self):
        self.lanes = [Lane(InProcessExecutor)]


class PoolBackend(Backend):
    """``workers`` local processes, each its own single-process pool (a lane), rebuilt when its worker dies.

    One lane per process lets the queue hand a worker the tasks of the segment it just
    propagated (see :func:`run_tasks`), which one shared pool cannot.
    """

    name = "local process pool"
    capacity = 2

    def __init__(self, workers: int):
        if workers < 1:
            raise MissionError(f"--workers={workers}: a pool needs at least 1 worker (0 runs in this process)")
        self.workers = workers
        ctx = process_context(["mission.sweep.tasks", "mission.engine.run", "mission.engine.warm"])
        env = {CRASH_ENV: os.environ[CRASH_ENV]} if os.environ.get(CRASH_ENV) else {}
        make = functools.partial(cf.ProcessPoolExecutor, 1, mp_context=ctx, initializer=init_worker, initargs=(env,))
        self.lanes = [Lane(make) for _ in range(workers)]
        self.rebuilds = 0

    def lost(self, exc: BaseException) -> bool:
        from concurrent.futures.process import BrokenProcessPool

        return isinstance(exc, BrokenProcessPool)

    def recover(self, lane: Lane) -> None:
        lane.rebuild()
        self.rebuilds += 1

    def close(self, interrupted: bool = False) -> None:
        if interrupted:  # do not wait for the running tasks: their results would be discarded anyway
            for lane in self.lanes:
                for proc in list((getattr(lane.executor, "_processes", None) or {}).values()):
                    proc.terminate()
        super().close(interrupted)


class DaskBackend(Backend):
    """A Dask distributed cluster, reached at ``address`` (one lane: Dask places the tasks).

    Every step has a deadline of ``timeout_s`` (see the module docstring), and a task out for
    longer than ``task_timeout_s`` ends the sweep.
    """

    name = "Dask cluster"

    def __init__(self, address: str, retries: int = 1, timeout_s: float = CLUSTER_TIMEOUT_S, task_timeout_s: float = TASK_TIMEOUT_S):
        try:
            from distributed import Client
        except ImportError:  # pragma: no cover - the 'cluster' extra
            raise MissionError("--scheduler needs dask.distributed: pip install 'mission[cluster]'") from None
        where = _named(address)
        host, port = check_address(address, where)
        self.where, self.heartbeat_s, self.task_timeout_s = where, timeout_s, task_timeout_s
        try:
            socket.create_connection((host, port), timeout=timeout_s).close()
        except socket.gaierror:
            raise ClusterError(f"{where}: unknown host {host!r}; check the scheduler's host name or IP address") from None
        except ConnectionRefusedError:
            raise ClusterError(f"{where}: nothing listens on port {port} of {host}; is the scheduler running (dask scheduler --port {port})?") from None
        except TimeoutError:
            raise ClusterError(
                f"{where}: no TCP connection within {timeout_s:g} s; check the host, the port and any firewall between here and the scheduler"
            ) from None
        except OSError as exc:
            raise ClusterError(f"{where}: cannot connect ({exc.strerror or type(exc).__name__}); check the host and the port") from None
        hang = (
            f"{where}: connected, but no Dask handshake within {timeout_s:g} s; is it a Dask scheduler (not its "
            "dashboard or another server), and is it running (not stopped or overloaded)?"
        )
        try:
            self.client = _within(timeout_s + 1.0, lambda: Client(address, timeout=timeout_s, set_as_default=False), hang)
        except ClusterError:
            raise
        except Exception as exc:  # noqa: BLE001 - whatever the client raises, one line
            raise ClusterError(
                f"{where}: the Dask handshake failed ({type(exc).__name__}: {' '.join(str(exc).split())[:120]}); "
                "is it a Dask scheduler of a compatible version?"
            ) from None
        self.address = address
        self.lanes = [Lane(lambda: self.client.get_executor(retries=retries, pure=False))]
        self.workers = int(
            _within(
                timeout_s, lambda: sum(self.client.nthreads().values()), f"{where}: the scheduler did not say how many workers it has within {timeout_s:g} s"
            )
        )
        self.capacity = max(8, 4 * self.workers)

    def lost(self, exc: BaseException) -> bool:
        return type(exc).__name__ == "KilledWorker"

    def broken(self, exc: BaseException) -> ClusterError | None:
        if isinstance(exc, (cf.CancelledError, OSError, TimeoutError)) or type(exc).__name__ in ("CommClosedError", "CancelledError", "FutureCancelledError"):
            return ClusterError(f"{self.where}: the cluster was lost while the sweep ran ({type(exc).__name__}); check the scheduler and its workers")
        return None

    def heartbeat(self) -> None:
        _within(
            self.heartbeat_s or CLUSTER_TIMEOUT_S,
            lambda: self.client.nthreads(),
            f"{self.where}: the scheduler stopped answering (no heartbeat within {self.heartbeat_s:g} s); check that it is running and reachable",
        )

    def recover(self, lane: Lane) -> None:
        pass  # the cluster goes on; the task is simply submitted again

    def close(self, interrupted: bool = False) -> None:
        def shut() -> None:
            self.lanes[0].executor.shutdown(wait=False)
            self.client.close(timeout=self.heartbeat_s)

        try:
            _within(self.heartbeat_s or CLUSTER_TIMEOUT_S, shut, "")
        except Exception:  # noqa: BLE001 - a lost cluster cannot be closed politely; the process leaves anyway
            pass


def make_backend(workers: int | None, scheduler: str | None, timeout_s: float = CLUSTER_TIMEOUT_S, task_timeout_s: float = TASK_TIMEOUT_S) -> Backend:
    """The backend for ``--workers`` and ``--scheduler`` (see the module docstring)."""
    if scheduler:
        return DaskBackend(scheduler, timeout_s=timeout_s, task_timeout_s=task_timeout_s)
    if workers is None:
        workers = os.cpu_count() or 1
    if workers == 0:
        return SerialBackend()
    return PoolBackend(workers)


class _Queue:
    """Pending tasks grouped by segment (the tasks of a group share an orbit), in plan order."""

    def __init__(self, tasks: Iterable[Task]):
        self.groups: OrderedDict[int, deque] = OrderedDict()
        for t in tasks:
            self.groups.setdefault(t.segment, deque()).append(t)

    def __bool__(self) -> bool:
        return bool(self.groups)

    def push_front(self, task: Task) -> None:
        self.groups.setdefault(task.segment, deque()).appendleft(task)
        self.groups.move_to_end(task.segment, last=False)

    def take(self, prefer: int | None, busy: set) -> Task:
        """The next task of group ``prefer`` if any; else of the first group no other lane works on."""
        key = prefer if prefer is not None and prefer in self.groups else next((k for k in self.groups if k not in busy), next(iter(self.groups)))
        group = self.groups[key]
        task = group.popleft()
        if not group:
            del self.groups[key]
        return task


def run_tasks(tasks: Iterable[Task], backend: Backend, on_result: Callable[[dict], None], retries: int = 2) -> int:
    """Run ``tasks`` on ``backend``, calling ``on_result`` with each result as it finishes.

    Each lane keeps ``backend.capacity`` tasks in flight, preferring the segment it worked on
    last (its worker still holds that orbit). A task whose worker is lost is submitted again,
    up to ``retries`` more times; an exception raised by the task itself is a bug or bad input
    and stops the sweep (finished tasks are kept).

    Returns:
        How many tasks were submitted again after a lost worker.
    """
    run = _Run(_Queue(tasks), backend, on_result, retries)
    try:
        while run.queue or run.inflight:
            broken = run.submit()
            done = run.wait()
            run.collect(done, broken)
            run.rebuild(broken)
    except BaseException:
        for future in run.inflight:
            future.cancel()
        raise
    return run.resubmitted


class _Run:
    """The state of one :func:`run_tasks` call: the queue, the futures in flight and the retries."""

    def __init__(self, queue: _Queue, backend: Backend, on_result: Callable[[dict], None], retries: int):
        self.queue, self.backend, self.on_result, self.retries = queue, backend, on_result, retries
        self.inflight: dict[cf.Future, tuple[Task, Lane]] = {}
        self.sent: dict[cf.Future, float] = {}
        self.attempts: dict[str, int] = {}
        self.resubmitted = 0

    def lose(self, task: Task) -> None:
        """Queue a task whose worker was lost again at the front (up to ``retries`` more times)."""
        self.attempts[task.id] = self.attempts.get(task.id, 0) + 1
        if self.attempts[task.id] > self.retries:
            raise MissionError(f"task {task.id}: its worker was lost {self.attempts[task.id]} times; giving up (rerun with --resume to try again)")
        self.queue.push_front(task)
        self.resubmitted += 1

    def submit(self) -> list[Lane]:
        """Fill every lane to ``backend.capacity``; the lanes found broken while submitting."""
        backend, queue = self.backend, self.queue
        broken: list[Lane] = []
        for lane in backend.lanes:
            while queue and lane.inflight < backend.capacity:
                busy = {other.group for other in backend.lanes if other is not lane and other.inflight}
                task = queue.take(lane.group, busy)
                try:
                    future = lane.executor.submit(run_task, task)
                except Exception as exc:  # a pool found broken while submitting
                    if not backend.lost(exc):
                        raise
                    queue.push_front(task)
                    broken.append(lane)
                    break
                lane.group = task.segment
                lane.inflight += 1
                self.inflight[future] = (task, lane)
                self.sent[future] = time.monotonic()
        return broken

    def wait(self) -> set[cf.Future]:
        """The futures done within a heartbeat; none done: check the backend and the oldest task's deadline."""
        backend, inflight = self.backend, self.inflight
        if not inflight:
            return set()
        done, _ = cf.wait(list(inflight), timeout=backend.heartbeat_s, return_when=cf.FIRST_COMPLETED)
        if not done:
            backend.heartbeat()  # nothing finished for a while: is the backend still there?
            oldest = min(self.sent[f] for f in inflight)
            if backend.task_timeout_s is not None and time.monotonic() - oldest > backend.task_timeout_s:
                late = next(t for f, (t, _) in inflight.items() if self.sent[f] == oldest)
                raise ClusterError(
                    f"task {late.id} has been out for over {backend.task_timeout_s:g} s on the {backend.name} (--task-timeout-s); check its workers"
                )
        return done

    def collect(self, done: set[cf.Future], broken: list[Lane]) -> None:
        """Hand each finished result on; a lost worker's task is queued again and its lane marked broken."""
        backend = self.backend
        for future in done:
            task, lane = self.inflight.pop(future)
            self.sent.pop(future, None)
            lane.inflight -= 1
            try:
                error = future.exception()
            except cf.CancelledError as exc:
                error = exc
            if error is None:
                self.on_result(future.result())
            elif (stop := backend.broken(error)) is not None:
                raise stop from None
            elif backend.lost(error):
                self.lose(task)
                if lane not in broken:
                    broken.append(lane)
            else:
                raise MissionError(f"task {task.id} failed: {type(error).__name__}: {error}") from error

    def rebuild(self, broken: list[Lane]) -> None:
        """Rebuild each broken lane, first taking back its other futures (they fail too)."""
        for lane in broken:
            for future, (task, owner) in list(self.inflight.items()):
                if owner is not lane:
                    continue
                del self.inflight[future]
                if future.done() and future.exception() is None:
                    self.on_result(future.result())
                else:
                    self.lose(task)
            self.backend.recover(lane)
