"""The ``sweep:`` section of a scenario: which fields to vary, over how many seeds, continuous or in chunks.

A sweep is a grid: each entry of ``grid`` names one scenario field by its dotted YAML path
(``power.capacity_Wh``, ``disturbances.events[0].rate_per_day``) and the values to try; the
variants are the Cartesian product of the entries, in file order. Paths are checked against
the scenario schema when the file is loaded (an unknown path is a one-line
:class:`~mission.errors.ScenarioError` naming it); the values are checked by re-parsing each
variant as a whole scenario (:func:`mission.sweep.tasks.build_variants`).

Example::

    sweep:
      seeds: 4                # chunk_orbits: 15 would cut each mission into independent one-day segments
      grid:
        - {path: power.capacity_Wh, values: [100, 200, 400]}
        - {path: disturbances.relaxation_time_h, values: [6, 24]}
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass
from typing import Any, get_args, get_origin, get_type_hints

from ..config import spec
from ..errors import ScenarioError

__all__ = ["SweepAxis", "SweepConfig", "resolve_path", "split_path", "FORBIDDEN"]

_TOKEN = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+)\])?$")

#: Fields a sweep may not vary, and what to use instead.
FORBIDDEN = {
    "sweep": "a sweep cannot vary its own settings",
    "seed": "use --seeds (replicates) or --seed (the base seed)",
    "name": "variants share the scenario's name; their values are columns of the tables",
    "mission.orbits": "use --orbits: every variant covers the same orbits",
    "mission.controllers": "use --controllers: every variant runs every controller",
}

@dataclass(frozen=True)
class SweepAxis:
    """One axis of the grid: a scenario field and the values it takes."""

    path: str = spec(doc="dotted YAML path of the field to vary, e.g. power.capacity_Wh or disturbances.events[0].rate_per_day")
    values: tuple[float | bool | str | None, ...] = spec(
        doc="the values to try, all numbers, all strings or all booleans (null allowed)")

    def validate(self, path: str) -> None:
        resolve_path(self.path, f"{path}.path")
        if not self.values:
            raise ScenarioError(f"{path}.values", [], "give at least one value to try")
        kinds = {_kind(v) for v in self.values if v is not None}
        if len(kinds) > 1:
            raise ScenarioError(f"{path}.values", list(self.values),
                                "mixes numbers, strings and booleans; one axis takes one kind of value (null allowed)")
        for i, v in enumerate(self.values):
            if self.values.index(v) != i:
                raise ScenarioError(f"{path}.values[{i}]", v, "appears twice; each value is tried once")


@dataclass(frozen=True)
class SweepConfig:
    """A sweep over scenario variants, seeds and chunks of orbits (``python -m mission.run`` with sweep options)."""

    grid: tuple[SweepAxis, ...] = spec(doc="the fields to vary and their values; the variants are every combination",
                                       factory=tuple)
    seeds: int = spec(1, doc="replicates: independent seeds per variant and controller (--seeds overrides)", ge=1, le=100_000)
    chunk_orbits: float | None = spec(None, doc="null: each task is one continuous mission of the requested length; a "
                                                "number cuts it into independent segments this long, each from the "
                                                "initial state (--chunk-orbits overrides)", gt=0, le=100_000)

    def validate(self, path: str) -> None:
        paths = [a.path for a in self.grid]
        for i, p in enumerate(paths):
            if paths.index(p) != i:
                raise ScenarioError(f"{path}.grid[{i}].path", p, "is swept twice; give each field once with all its values")

    @property
    def active(self) -> bool:
        """Whether the section asks for a sweep (a grid, or more than one seed)."""
        return bool(self.grid) or self.seeds > 1

    def variants(self) -> list[tuple[tuple[str, Any], ...]]:
        """Every combination of the grid's values, first axis slowest: ``((path, value), ...)`` each."""
        out: list[tuple[tuple[str, Any], ...]] = [()]
        for axis in self.grid:
            out = [combo + ((axis.path, v),) for combo in out for v in axis.values]
        return out


def _kind(v: Any) -> str:
    if isinstance(v, bool):
        return "bool"
    return "str" if isinstance(v, str) else "number"


def split_path(path: str, where: str) -> list[tuple[str, int | None]]:
    """``"a.b[2].c"`` -> ``[("a", None), ("b", 2), ("c", None)]`` (a ScenarioError at ``where`` if malformed)."""
    tokens = []
    for part in path.split("."):
        m = _TOKEN.match(part.strip()) if part.strip() == part else None
        if m is None:
            raise ScenarioError(where, path, "expected a dotted path of field names, e.g. power.capacity_Wh or "
                                             "disturbances.events[0].rate_per_day")
        tokens.append((m.group(1), int(m.group(2)) if m.group(2) is not None else None))
    return tokens


def _is_section(tp: Any) -> bool:
    return dataclasses.is_dataclass(tp)


def _tuple_elem(tp: Any) -> Any | None:
    if get_origin(tp) is tuple:
        args = get_args(tp)
        if len(args) == 2 and args[1] is Ellipsis:
            return args[0]
        if args and all(a == args[0] for a in args):
            return args[0]
    return None


def resolve_path(path: str, where: str, root: type | None = None) -> Any:
    """Check ``path`` against the scenario schema and return the type of the field it names.

    Raises:
        ScenarioError: at ``where``, naming the path: unknown field, a section rather than a
            field, a list field without an index, or a field a sweep may not vary.
    """
    if root is None:
        from ..scenario import Scenario  # the schema; imported late (the scenario imports this module)

        root = Scenario
    tokens = split_path(path, where)
    plain = ".".join(name for name, _ in tokens)
    for bad, why in FORBIDDEN.items():
        if plain == bad or plain.startswith(bad + "."):
            raise ScenarioError(where, path, f"cannot be swept: {why}")
    tp: Any = root
    done: list[str] = []
    for name, index in tokens:
        if not _is_section(tp):
            raise ScenarioError(where, path, f"{'.'.join(done)} is a value, not a section: nothing below it to sweep")
        fields = {f.name: f for f in dataclasses.fields(tp) if f.init}
        if name not in fields:
            import difflib

            near = difflib.get_close_matches(name, list(fields), n=1, cutoff=0.7)
            hint = f"did you mean {near[0]!r}? " if near else ""
            section = ".".join(done) or "the scenario"
            raise ScenarioError(where, path, f"unknown field {name!r} in {section}; {hint}accepted: {', '.join(fields)}")
        tp = get_type_hints(tp)[name]
        done.append(name if index is None else f"{name}[{index}]")
        if index is not None:
            elem = _tuple_elem(tp)
            if elem is None:
                raise ScenarioError(where, path, f"{name} is not a list: drop the [{index}]")
            tp = elem
    if _is_section(tp):
        raise ScenarioError(where, path, "names a section, not a field: sweep one of its fields, e.g. "
                                         f"{path}.{dataclasses.fields(tp)[0].name}")
    if _tuple_elem(tp) is not None and _is_section(_tuple_elem(tp)):
        raise ScenarioError(where, path, "names a list of sections: pick one entry and field, e.g. "
                                         f"{path}[0].{dataclasses.fields(_tuple_elem(tp))[0].name}")
    if get_origin(tp) is tuple:
        raise ScenarioError(where, path, "is a list field: sweep one element with an index, e.g. " f"{path}[0]")
    return tp
