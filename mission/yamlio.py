"""Reading YAML as a scenario needs it: safe, strict and bounded.

``yaml.safe_load`` builds no Python objects from tags (no code runs), but it accepts a later
duplicate key silently (hiding an invalid earlier value), expands aliases without limit (a
600-byte "billion laughs" file becomes gigabytes once walked) and recurses without limit on
deep nesting. :func:`load_yaml_text` refuses all three with one line naming the place, and
:func:`read_yaml_file` adds the file checks (missing, too large, not UTF-8, unreadable).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from .errors import MissionError

__all__ = ["load_yaml_text", "read_yaml_file", "MAX_YAML_BYTES", "MAX_ALIASES", "MAX_DEPTH"]

#: Scenario files are a few kB; anything past this is not a scenario.
MAX_YAML_BYTES = 1_000_000
#: Anchors and aliases are allowed (``&defaults`` / ``*defaults``), a few dozen of them.
MAX_ALIASES = 100
#: Nesting deeper than this is no scenario (the schema is 4 levels deep).
MAX_DEPTH = 40


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader that rejects duplicate keys, alias floods and deep nesting."""

    def __init__(self, stream: str, source: str):
        super().__init__(stream)
        self._source = source
        self._aliases = 0
        self._depth = 0

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > MAX_ALIASES:
                mark = self.peek_event().start_mark
                raise MissionError(
                    f"{self._source}: more than {MAX_ALIASES} YAML aliases (line {mark.line + 1}); a scenario needs a few at most: write the values out"
                )
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                mark = self.peek_event().start_mark
                raise MissionError(f"{self._source}: YAML nested deeper than {MAX_DEPTH} levels (line {mark.line + 1}); a scenario is a few levels of sections")
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_mapping(self, node, deep=False):
        seen: dict[Any, int] = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            try:
                hash(key)
            except TypeError:
                continue  # the base class reports unhashable keys itself
            if key in seen:
                raise MissionError(
                    f"{self._source}: key {key!r} appears twice in one mapping (lines {seen[key] + 1} and {key_node.start_mark.line + 1}); give it once"
                )
            seen[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep)


def load_yaml_text(text: str, source: str = "<yaml>") -> Any:
    """Parse YAML text strictly (see the module docstring); every problem is one :class:`MissionError` line."""
    if len(text) > MAX_YAML_BYTES:
        raise MissionError(f"{source}: {len(text)} characters; a scenario is at most {MAX_YAML_BYTES} (a few kB is usual)")
    loader = None
    try:
        loader = _StrictLoader(text, source)  # the reader rejects unprintable characters here already
        return loader.get_single_data()
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise MissionError(f"{source}: not valid YAML{where}: {problem}") from None
    except RecursionError:
        raise MissionError(f"{source}: YAML nested too deeply; a scenario is a few levels of sections") from None
    except ValueError as exc:  # a constructor's own limit, e.g. an integer of over 4300 digits (CPython's int limit)
        text = " ".join(str(exc).split())
        what = "an integer of over 4300 digits" if "integer string conversion" in text else text[:100]
        raise MissionError(f"{source}: a value cannot be read ({what}); write numbers with at most a few dozen digits (1e300, not its digits)") from None
    finally:
        if loader is not None:
            loader.dispose()


def read_yaml_file(path: str | Path, what: str = "scenario") -> Any:
    """Read and parse a YAML file strictly; a missing, huge, binary or unreadable file is one line too."""
    p = Path(path)
    try:
        if not p.is_file():
            hint = ", e.g. scenarios/leo.yaml" if what == "scenario" else ""
            if p.is_dir():
                raise MissionError(f"{what} file {str(p)!r} is a folder, not a file: give the path of a YAML {what}{hint}")
            if p.exists():
                raise MissionError(f"{what} file {str(p)!r} is not a regular file (a pipe, socket or device): give the path of a YAML {what}{hint}")
            raise MissionError(f"{what} file {str(p)!r} not found: give the path of a YAML {what}{hint}")
        size = p.stat().st_size
        if size > MAX_YAML_BYTES:
            raise MissionError(f"{p}: {size} bytes; a {what} file is at most {MAX_YAML_BYTES} bytes (a few kB is usual)")
        raw = p.read_bytes()
    except OSError as exc:
        raise MissionError(f"{p}: cannot read it ({exc.strerror or type(exc).__name__}); check the path and its permissions") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise MissionError(f"{p}: not a text file; a {what} is a UTF-8 YAML file") from None
    return load_yaml_text(text, str(p))
