"""Imported only by the multiprocessing forkserver (as a preload): it ends when the command does.

CPython's forkserver leaves when its "alive" pipe closes, but a command killed with SIGKILL can
leave it (and the workers it forked) running; with ``PR_SET_PDEATHSIG`` the kernel ends it with
its parent, and each worker (see :func:`mission.parallel.init_worker`) with the forkserver.
"""

from .parallel import die_with_parent

die_with_parent()
