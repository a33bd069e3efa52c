"""Imported only by the multiprocessing forkserver (as a preload): it ends when the command does.

CPython's forkserver leaves when its "alive" pipe closes, but a command killed with SIGKILL can
leave it (and the workers it forked) running; with ``PR_SET_PDEATHSIG`` the kernel ends it with
its parent, and each worker (see :func:`mission.parallel.init_worker`) with the forkserver.
"""

import sys

from .parallel import die_with_parent, ignore_interrupts

_default_hook = sys.excepthook


def _quiet_when_orphaned(kind, value, tb):
    """A worker forked while the command stops finds the pool's semaphores and pipes gone: no traceback for that.

    The fork server reports a child that fails before it runs anything through ``sys.excepthook``;
    these errors mean the command no longer wants the worker (it was interrupted or shut its pool
    down). Anything else is reported as usual.
    """
    if issubclass(kind, (FileNotFoundError, EOFError, BrokenPipeError, ConnectionError)):
        return
    _default_hook(kind, value, tb)


sys.excepthook = _quiet_when_orphaned
ignore_interrupts()
die_with_parent()
