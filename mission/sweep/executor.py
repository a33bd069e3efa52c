"""Where the tasks run: in-process, a local process pool, or a Dask cluster; lost tasks are retried.

Each backend is a :class:`concurrent.futures.Executor` (DESIGN.md, "Scale"):

* ``workers=0``: in this process, one task after another (debugging, profiling);
* ``workers=W``: W :class:`~concurrent.futures.ProcessPoolExecutor` of one process each (the
  default, W = the CPU count). A worker that dies (killed, out of memory) breaks its pool:
  that pool is rebuilt and the tasks that were in flight on it are submitted again;
* a Dask scheduler address (``--scheduler tcp://host:8786`` or ``DASK_SCHEDULER_ADDRESS``):
  ``distributed.Client(address).get_executor(retries=...)``. Dask itself reschedules the
  tasks of a worker that dies (up to ``distributed.scheduler.allowed-failures`` times).

:func:`run_tasks` keeps a bounded number of tasks in flight (memory stays flat however many
there are) and hands each result to a callback as soon as it arrives, in completion order;
nothing downstream depends on that order.
"""

from __future__ import annotations

import concurrent.futures as cf
import functools
import os
from collections import OrderedDict, deque
from collections.abc import Callable, Iterable

from ..errors import MissionError
from ..parallel import InProcessExecutor, process_context
from .tasks import CRASH_ENV, Task, init_worker, run_task

__all__ = ["Lane", "Backend", "SerialBackend", "PoolBackend", "DaskBackend", "make_backend", "run_tasks", "scheduler_address"]


def scheduler_address(arg: str | None) -> str | None:
    """The Dask scheduler to use: ``--scheduler``, else ``DASK_SCHEDULER_ADDRESS``; ``local`` = none."""
    address = arg if arg is not None else os.environ.get("DASK_SCHEDULER_ADDRESS") or None
    if address in (None, "", "local"):
        return None
    return address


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

    def lost(self, exc: BaseException) -> bool:
        """Whether a task's exception means its worker was lost (retry) rather than a failure of the task."""
        return False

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
    """A Dask distributed cluster, reached at ``address`` (one lane: Dask places the tasks)."""

    name = "Dask cluster"

    def __init__(self, address: str, retries: int = 1, timeout_s: float = 5.0):
        try:
            from distributed import Client
        except ImportError:  # pragma: no cover - the 'cluster' extra
            raise MissionError("--scheduler needs dask.distributed: pip install 'mission[cluster]'") from None
        try:
            self.client = Client(address, timeout=timeout_s, set_as_default=False)
        except OSError as exc:
            raise MissionError(f"--scheduler {address}: cannot reach the Dask scheduler ({exc}); is it running?") from None
        self.address = address
        self.lanes = [Lane(lambda: self.client.get_executor(retries=retries, pure=False))]
        self.workers = sum(self.client.nthreads().values())
        self.capacity = max(8, 4 * self.workers)

    def lost(self, exc: BaseException) -> bool:
        return type(exc).__name__ == "KilledWorker"

    def recover(self, lane: Lane) -> None:
        pass  # the cluster goes on; the task is simply submitted again

    def close(self, interrupted: bool = False) -> None:
        self.lanes[0].executor.shutdown(wait=False)
        self.client.close()


def make_backend(workers: int | None, scheduler: str | None) -> Backend:
    """The backend for ``--workers`` and ``--scheduler`` (see the module docstring)."""
    if scheduler:
        return DaskBackend(scheduler)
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
    queue = _Queue(tasks)
    inflight: dict[cf.Future, tuple[Task, Lane]] = {}
    attempts: dict[str, int] = {}
    resubmitted = 0

    def lose(task: Task) -> None:
        nonlocal resubmitted
        attempts[task.id] = attempts.get(task.id, 0) + 1
        if attempts[task.id] > retries:
            raise MissionError(f"task {task.id}: its worker was lost {attempts[task.id]} times; giving up "
                               "(rerun with --resume to try again)")
        queue.push_front(task)
        resubmitted += 1

    try:
        while queue or inflight:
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
                    inflight[future] = (task, lane)
            done, _ = cf.wait(list(inflight), return_when=cf.FIRST_COMPLETED) if inflight else (set(), set())
            for future in done:
                task, lane = inflight.pop(future)
                lane.inflight -= 1
                error = future.exception()
                if error is None:
                    on_result(future.result())
                elif backend.lost(error):
                    lose(task)
                    if lane not in broken:
                        broken.append(lane)
                else:
                    raise MissionError(f"task {task.id} failed: {type(error).__name__}: {error}") from error
            for lane in broken:
                # The other futures of a broken lane fail too: take them back before rebuilding it.
                for future, (task, owner) in list(inflight.items()):
                    if owner is not lane:
                        continue
                    del inflight[future]
                    if future.done() and future.exception() is None:
                        on_result(future.result())
                    else:
                        lose(task)
                backend.recover(lane)
    except BaseException:
        for future in inflight:
            future.cancel()
        raise
    return resubmitted
