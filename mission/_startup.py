"""Imported first by ``mission/__init__.py``: in the ``mission`` command, Ctrl-C during start-up is one line (issue 24)."""


def one_line_ctrl_c_while_the_command_loads() -> None:
    """In the ``mission`` command (``python -m mission[.x]`` or the console script): a Ctrl-C before the
    command's own handler (:class:`mission.cli.Interrupts`) is installed exits with one line, status 130.

    Python's default handler raises KeyboardInterrupt wherever the import is (a traceback of the import
    chain); nothing has been written yet, so exiting at once loses nothing. An ``import mission`` in any
    other program leaves its SIGINT handler alone.
    """
    import _signal  # type: ignore[import-not-found]  # the C module: importing signal.py (its enums) alone takes ~10 ms, long enough for a Ctrl-C
    import os  # (already loaded by site)
    import sys

    argv = list(getattr(sys, "orig_argv", ()))
    opts = [a for a in argv[1:] if a.startswith("-m")]
    module = (argv[argv.index("-m") + 1] if "-m" in argv[:-1] else opts[0][2:]) if opts else ""
    ours = module.split(".")[0] == "mission" or (len(argv) > 1 and os.path.basename(argv[1]) == "mission")
    if ours and _signal.getsignal(_signal.SIGINT) is _signal.default_int_handler:

        def _exit(signum, frame):
            os.write(2, b"interrupted\n")
            os._exit(130)

        _signal.signal(_signal.SIGINT, _exit)


one_line_ctrl_c_while_the_command_loads()
