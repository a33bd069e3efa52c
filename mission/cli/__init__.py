"""The command lines: each parses its arguments and calls one function; what they all share is here.

A ``main(argv) -> int`` wrapped in :func:`guarded` prints a :class:`~mission.errors.MissionError`
as one line and exits 2, and Ctrl-C exits 130 (finished outputs are kept: every file is
written atomically). One module per command: :mod:`.benchmark`, :mod:`.train`, ...

Interrupts (:class:`Interrupts`): the first Ctrl-C or SIGTERM raises ``KeyboardInterrupt``, so
the command cancels its queued work, stops its workers and says so in one line; if that
clean-up has not ended the command within :data:`STOP_WITHIN_S`, or a second signal arrives,
the process exits at once (status 130). Every output is written to a temporary name and
renamed, so an exit at any moment leaves no half-written file.
"""

from __future__ import annotations

import argparse
import functools
import os
import signal
import sys
import threading
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, NoReturn

from ..errors import MissionError

if TYPE_CHECKING:
    from ..scenario import Scenario

__all__ = [
    "guarded",
    "EXIT_USAGE",
    "EXIT_INTERRUPTED",
    "add_set_option",
    "scenario_with_sets",
    "Formatter",
    "Parser",
    "apply_flags",
    "check_workers",
    "add_force_option",
    "stamp",
    "claim_out",
    "add_limits_option",
    "Interrupts",
    "out_dir",
    "interrupted_by_signal",
]

EXIT_USAGE = 2
EXIT_INTERRUPTED = 130
#: After the first Ctrl-C/SIGTERM the clean-up (cancel the queue, stop the workers) has this long [s].
STOP_WITHIN_S = 2.0
INTERRUPTED = "interrupted: finished outputs are kept, nothing half-written was left"


def _exit_now(why: str, after_a_bar: bool = True) -> NoReturn:
    """Leave at once (no clean-up can hang): remove half-written temporary files, one line, status 130.

    ``after_a_bar``: start on a fresh line (a progress bar may hold the cursor mid-line).
    """
    hint = ""
    try:
        # Only a loaded module can have files in flight (and an import here, from a signal handler that
        # may have landed inside the import system, could find it half-initialised).
        files = sys.modules.get("mission.files")
        if files is not None:
            files.discard_partial_files()
            hint = "".join(f"; {h}" for h in files.RESUME_HINT[-1:])
        tqdm = sys.modules.get("tqdm")
        after_a_bar = after_a_bar or bool(tqdm is not None and getattr(getattr(tqdm, "tqdm", None), "_instances", None))
    finally:
        try:
            lead = "\n" if after_a_bar else ""
            os.write(2, f"{lead}interrupted: {why}; finished outputs are kept, nothing half-written was left{hint}\n".encode())
        finally:
            os._exit(EXIT_INTERRUPTED)


def _in_import(frame) -> bool:
    """Whether ``frame`` (where a signal landed) runs inside the import system (a module loading)."""
    while frame is not None:
        if frame.f_code.co_filename.startswith("<frozen importlib"):
            return True
        frame = frame.f_back
    return False


def interrupted_by_signal(exc: BaseException) -> bool:
    """Whether ``exc`` is, or was caused by, the KeyboardInterrupt of :class:`Interrupts`.

    CPython re-raises an exception from ``__set_name__`` (or a codec, ...) as another type whose
    ``__cause__`` is the original: a Ctrl-C in a class body at start-up came out as ``RuntimeError``.
    """
    seen = 0
    while exc is not None and seen < 32:
        if isinstance(exc, KeyboardInterrupt):
            return True
        exc = exc.__cause__ or exc.__context__  # type: ignore[assignment]
        seen += 1
    return False


class Interrupts:
    """SIGINT and SIGTERM for a command: the first raises KeyboardInterrupt, a second (or a stuck clean-up) exits.

    Entered by :func:`guarded` (and by ``mission``'s dispatcher, so a Ctrl-C while a command's
    modules load is one line too) in the main thread; nested entries share one process-wide
    state. The first signal raises ``KeyboardInterrupt`` where the command is, and arms a
    watchdog: if the command has not returned :data:`STOP_WITHIN_S` later, the process exits
    (status 130). A second signal exits at once. Once a signal has arrived the handler stays
    until the process ends (a Ctrl-C during the interpreter's own exit must not print a
    traceback either).
    """

    SIGNALS = (signal.SIGINT, signal.SIGTERM)
    count = 0  # signals received by this process
    _depth = 0
    _saved: dict[int, object] = {}
    _watchdog: threading.Timer | None = None

    @classmethod
    def _handler(cls, signum, frame) -> None:
        cls.count += 1
        if cls.count > 1:
            _exit_now("stopped at once (second signal)")
        if _in_import(frame):
            # A module is loading: nothing is half-done that a clean-up would finish, and an exception raised
            # here can be wrapped (__set_name__) or swallowed (the module locks' weakref callbacks).
            _exit_now("stopped while loading", after_a_bar=False)
        cls._watchdog = threading.Timer(STOP_WITHIN_S, _exit_now, args=(f"clean-up took over {STOP_WITHIN_S:g} s",))
        cls._watchdog.daemon = True
        cls._watchdog.start()
        raise KeyboardInterrupt

    @staticmethod
    def _unraisable(hook, args) -> None:
        """``sys.unraisablehook``: our KeyboardInterrupt raised in a ``__del__`` or a weakref callback,
        where Python can only print it and drop it, stops the command at once; anything else as before."""
        if isinstance(args.exc_value, KeyboardInterrupt) and Interrupts.count:
            _exit_now("stopped at once")
        hook(args)

    def __enter__(self) -> Interrupts:
        cls = type(self)
        if threading.current_thread() is threading.main_thread():
            if cls._depth == 0:
                cls._saved = {sig: signal.signal(sig, cls._handler) for sig in cls.SIGNALS}
                if not isinstance(sys.unraisablehook, functools.partial):
                    sys.unraisablehook = functools.partial(cls._unraisable, sys.unraisablehook)
            cls._depth += 1
        return self

    def __exit__(self, *exc: object) -> None:
        cls = type(self)
        if threading.current_thread() is not threading.main_thread() or cls._depth == 0:
            return
        cls._depth -= 1
        if cls._depth == 0:
            if cls._watchdog is not None:
                cls._watchdog.cancel()
                cls._watchdog = None
            if cls.count == 0:
                for sig, old in cls._saved.items():
                    signal.signal(sig, old)  # type: ignore[arg-type]


def _printable(text: str) -> str:
    return text.encode("utf-8", "backslashreplace").decode("utf-8")


def headless() -> None:
    """What every command needs of its process: output any terminal can show, figures without a display.

    A path or a unit (°C) printed to an ASCII terminal (``PYTHONIOENCODING=ascii``, ``LANG=C``) is
    written with backslash escapes instead of raising ``UnicodeEncodeError``; the figures are
    files, so matplotlib draws them with Agg whatever ``MPLBACKEND`` says (a bad value used to be a
    traceback at the first plot).
    """
    for stream in (sys.stdout, sys.stderr):
        reconfigure = getattr(stream, "reconfigure", None)
        if reconfigure is not None:
            try:
                reconfigure(errors="backslashreplace")
            except (ValueError, OSError):  # a closed or detached stream: nothing to print to anyway
                pass
    os.environ["MPLBACKEND"] = "Agg"
    mpl = sys.modules.get("matplotlib")
    if mpl is not None:
        try:
            mpl.use("Agg")
        except Exception:  # noqa: BLE001 - a backend already in use for figures the caller made: keep it
            pass


def guarded(main: Callable[..., int]) -> Callable[..., int]:
    """Wrap a ``main(argv, prog=None) -> int``: a MissionError prints one line and exits 2, Ctrl-C exits 130."""

    @functools.wraps(main)
    def wrapper(argv: list[str] | None = None, prog: str | None = None) -> int:
        headless()
        try:
            with Interrupts():
                return main(argv, prog)
        except MissionError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return EXIT_USAGE
        except KeyboardInterrupt as exc:  # a job may say what it kept (a sweep: its tasks stored, how to resume)
            print(str(exc) if str(exc).startswith("interrupted") else INTERRUPTED, file=sys.stderr)
            return EXIT_INTERRUPTED
        except OSError as exc:  # a full disk, a read-only folder, a path that is a file: one line with the path
            from ..files import os_error_fix

            where = exc.filename or "a file"
            what = exc.strerror or type(exc).__name__
            if isinstance(exc, (FileNotFoundError, IsADirectoryError, NotADirectoryError)):
                fix = "check the path"
            else:
                fix = os_error_fix(exc) + " (finished outputs are kept)"
            print(f"error: {_printable(where)}: {what}; {fix}", file=sys.stderr)
            return EXIT_USAGE
        except UnicodeError as exc:  # a path this system's file-name encoding cannot hold (PYTHONUTF8=0, LANG=C)
            enc = sys.getfilesystemencoding()
            print(
                f"error: a path with characters the file-name encoding ({enc}) cannot hold "
                f"({type(exc).__name__}: {_printable(str(exc))[:80]}); use ASCII names or a UTF-8 locale (LANG=C.UTF-8)",
                file=sys.stderr,
            )
            return EXIT_USAGE
        except Exception as exc:
            if not interrupted_by_signal(exc):
                raise
            print(INTERRUPTED, file=sys.stderr)  # the Ctrl-C, re-raised by CPython as another type
            return EXIT_INTERRUPTED

    return wrapper


class Formatter(argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    """Help as written (plain text, the example kept on its own lines), with each option's default.

    The default is added only where it says something: not for a flag (``store_true``), not for
    ``None`` (the option falls back to the scenario's value, which its help names), not for an
    empty list, and not where the help already says ``default``.
    """

    def _get_help_string(self, action: argparse.Action) -> str | None:
        text = action.help or ""
        if "%(default)" in text or "default" in text.lower():
            return text
        if action.default in (None, False, True, [], argparse.SUPPRESS) or action.nargs == 0:
            return text
        return super()._get_help_string(action)


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line (``error: ...; see PROG --help``) with exit status 2."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", Formatter)
        super().__init__(*args, **kwargs)

    def parse_known_args(self, args=None, namespace=None):
        """As argparse's, but an unknown ``--option`` close to a known one says which (``--trails``: ``--trials``)."""
        parsed, extras = super().parse_known_args(args, namespace)
        if extras and self._caller_wants_all:
            self.error(self._unknown(extras))
        return parsed, extras

    def parse_args(self, args=None, namespace=None):
        self._caller_wants_all = True
        try:
            parsed, _ = self.parse_known_args(args, namespace)
        finally:
            self._caller_wants_all = False
        return parsed

    _caller_wants_all = False

    def _unknown(self, extras: list[str]) -> str:
        import difflib

        known = [o for o in self._option_string_actions if o.startswith("--")]
        for arg in extras:
            flag = arg.split("=", 1)[0]
            if flag.startswith("--"):
                near = difflib.get_close_matches(flag, known, n=1, cutoff=0.75)
                if near:
                    return f"unrecognized option {flag} (did you mean {near[0]}?)"
                return f"unrecognized option {flag}"
        return f"unrecognized arguments: {' '.join(extras)}"

    def error(self, message: str) -> NoReturn:
        from ..errors import short_repr

        text = " ".join(message.split())
        if len(text) > 200:
            text = short_repr(text, 200)
        print(f"error: {text}; see {self.prog} --help", file=sys.stderr)
        raise SystemExit(EXIT_USAGE)


def add_set_option(parser: argparse.ArgumentParser) -> None:
    """``--set PATH=VALUE`` (repeatable): change one scenario field for this run, validated like the file."""
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="PATH=VALUE",
        dest="set",
        help="change a scenario field for this run, e.g. --set thermal.oven.setpoint_C=30 (repeatable; the value is read as YAML)",
    )


def scenario_with_sets(path: str, sets: list[str]) -> Scenario:
    """Load the scenario file and apply the ``--set`` changes (one-line errors for both)."""
    from ..scenario import load_scenario, parse_assignments

    scenario = load_scenario(path)
    changes = parse_assignments(sets)
    return scenario.replace("--set", **changes) if changes else scenario


def apply_flags(scenario: Scenario, flags: dict[str, tuple[str, object]]) -> Scenario:
    """Apply ``{"--orbits": ("mission.orbits", 45.0), ...}`` (None values skipped) through the schema.

    A number typed on the command line meets the same limits as one in the YAML file (one
    size/limit policy): ``--orbits inf`` or ``--seed -5`` is a one-line error naming the flag.
    """
    from ..errors import ScenarioError

    changes = {path: value for path, value in flags.values() if value is not None}
    if not changes:
        return scenario
    try:
        return scenario.replace("command line", **changes)
    except ScenarioError as exc:
        flag = next((f for f, (path, v) in flags.items() if path == exc.path and v is not None), None)
        if flag is None:
            raise
        raise MissionError(f"{flag}={flags[flag][1]!r} ({exc.path}): {exc.expected}") from None


#: More local worker processes than this is a typo, not a plan (each holds a whole mission).
MAX_WORKERS = 256


def check_workers(workers: int | None, flag: str = "--workers") -> None:
    """Reject a negative or absurd worker count with one line."""
    if workers is not None and not 0 <= workers <= MAX_WORKERS:
        raise MissionError(f"{flag}={workers}: must be between 0 (in this process) and {MAX_WORKERS}")


def add_limits_option(parser: argparse.ArgumentParser) -> None:
    """``--no-limits``: run work larger than :mod:`mission.limits` allows (tasks, steps, memory, trials)."""
    parser.add_argument("--no-limits", action="store_true", help="run even if the work exceeds mission's size limits (see mission.limits)")


def add_force_option(parser: argparse.ArgumentParser) -> None:
    """``--force``: replace the outputs of an earlier run in ``--out`` (a folder mission wrote only)."""
    parser.add_argument("--force", action="store_true", help="replace an earlier run's outputs in --out")


def out_dir(arg: str | None, default: Path) -> Path:
    """The output folder: ``--out`` if given (an empty one is refused: it used to mean reports/ silently), else ``default``."""
    if arg is None:
        return default
    if not arg.strip():
        raise MissionError(f"--out {arg!r}: an empty folder name; give a folder, e.g. --out reports/mine (or leave --out out for {default.parent}/...)")
    return Path(arg)


def stamp() -> str:
    """The UTC time stamp that names default output folders (``20261215T114500Z``)."""
    from datetime import datetime, timezone

    return datetime.now(timezone.utc).strftime("%Y%m%dT%H%M%SZ")


def _fresh(out: Path) -> Path:
    """``out``, or ``out-2``, ``out-3``, ... : the first that did not exist, created now (atomically, so two commands
    started in the same second never get the same default folder)."""
    for i in range(1, 1000):
        candidate = out if i == 1 else out.with_name(f"{out.name}-{i}")
        try:
            candidate.mkdir(parents=True, exist_ok=False)
            return candidate
        except FileExistsError:
            continue
    raise MissionError(f"{out}: 999 folders of that name exist already; give --out")


def claim_out(out: Path, kind: str, force: bool, argv: list[str], prog: str, resume: bool = False, auto: bool = False):
    """Claim the output folder for this command (see :mod:`mission.reporting.outdir`).

    ``auto``: ``out`` is a default name mission chose (a time stamp); if that folder exists already
    (another command started in the same second), the next free ``out-2``, ``out-3``, ... is used:
    the claim's ``path`` is the folder to write.
    """
    from ..reporting.outdir import claim

    if auto and not resume:
        out = _fresh(out)
    got = claim(out, kind, force=force, resume=resume, command=" ".join([prog, *argv]))
    if got.kept:
        print(f"note: --force kept {len(got.kept)} entries mission did not write in {out} (e.g. {got.kept[0]})", file=sys.stderr)
    return got
