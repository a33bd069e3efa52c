"""Typed, validated configuration: YAML mappings into frozen dataclasses.

A scenario section is a frozen dataclass whose fields carry their unit in their name and
their constraints in :func:`spec`. :func:`parse` turns a plain mapping (from
``yaml.safe_load``) into that dataclass, rejecting unknown keys, wrong types and
out-of-range values with a :class:`~mission.errors.ScenarioError` that names the dotted
YAML path, the value and what is accepted. Numbers are coerced where YAML is surprising:
PyYAML reads ``1e6`` (no dot) as a string, so numeric strings are accepted for numeric
fields; booleans are never accepted as numbers.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import re
import types
from collections.abc import Iterator, Mapping
from typing import TYPE_CHECKING, Any, Literal, TypeVar, Union, cast, get_args, get_origin, get_type_hints

from .errors import ScenarioError

if TYPE_CHECKING:
    from _typeshed import DataclassInstance

__all__ = ["spec", "parse", "to_plain", "describe", "FieldDoc", "split_path", "resolve_path", "accepted"]

T = TypeVar("T", bound="DataclassInstance")

_NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")
#: The longest list any scenario field accepts (stations, events, sweep values).
MAX_LIST_ITEMS = 1000
#: The longest string any scenario field accepts.
MAX_STRING_CHARS = 10_000
_TOKEN = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+)\])?$")


def spec(
    default: Any = dataclasses.MISSING,
    *,
    doc: str,
    gt: float | None = None,
    ge: float | None = None,
    lt: float | None = None,
    le: float | None = None,
    factory: Any = None,
) -> Any:
    """A dataclass field with its documentation and numeric bounds.

    Args:
        default: the default value; omit for a required field.
        doc: one line for the scenario reference (say the unit if the name does not).
        gt, ge, lt, le: strict and inclusive bounds for numbers (each element of a tuple).
        factory: a default factory (for nested sections and tuples of sections).
    """
    meta = {"doc": doc, "gt": gt, "ge": ge, "lt": lt, "le": le}
    if factory is not None:
        return dataclasses.field(default_factory=factory, metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


def _type_name(tp: Any) -> str:
    origin = get_origin(tp)
    if origin is Literal:
        return " | ".join(repr(a) for a in get_args(tp))
    if origin in (Union, types.UnionType):
        return " or ".join(_type_name(a) for a in get_args(tp))
    if origin is tuple:
        args = get_args(tp)
        if len(args) == 2 and args[1] is Ellipsis:
            return f"list of {_type_name(args[0])}"
        return f"list of {len(args)} " + "/".join(_type_name(a) for a in args)
    if tp is type(None):
        return "null"
    if dataclasses.is_dataclass(tp):
        return "mapping"
    return getattr(tp, "__name__", str(tp))


def _bounds_text(meta: Mapping[str, Any]) -> str:
    parts = []
    for key, sym in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")):
        if meta.get(key) is not None:
            parts.append(f"{sym} {meta[key]:g}")
    return " and ".join(parts)


def _check_bounds(value: float, meta: Mapping[str, Any], path: str) -> None:
    ok = True
    if meta.get("gt") is not None and not value > meta["gt"]:
        ok = False
    if meta.get("ge") is not None and not value >= meta["ge"]:
        ok = False
    if meta.get("lt") is not None and not value < meta["lt"]:
        ok = False
    if meta.get("le") is not None and not value <= meta["le"]:
        ok = False
    if not ok:
        raise ScenarioError(path, value, f"must be {_bounds_text(meta)} ({meta['doc']})")


def _coerce(tp: Any, value: Any, path: str, meta: Mapping[str, Any]) -> Any:
    """``value`` as the field type ``tp`` (checked against ``meta``'s bounds), or one ScenarioError line."""
    origin = get_origin(tp)
    if origin in (Union, types.UnionType):
        return _coerce_union(tp, value, path, meta)
    if origin is Literal:
        return _coerce_literal(tp, value, path, meta)
    if origin is tuple:
        return _coerce_tuple(tp, value, path, meta)
    if dataclasses.is_dataclass(tp):
        # a field's type hint: a dataclass here is a class, never an instance
        return parse(cast("type[DataclassInstance]", tp), value, path)
    if tp is bool:
        if not isinstance(value, bool):
            raise ScenarioError(path, value, f"expected true or false ({meta.get('doc', '')})")
        return value
    if tp is str:
        return _coerce_str(value, path, meta)
    if tp in (float, int):
        return _coerce_number(tp, value, path, meta)
    raise TypeError(f"config: unsupported field type {tp!r} at {path}")  # a programming error


def _coerce_union(tp: Any, value: Any, path: str, meta: Mapping[str, Any]) -> Any:
    """The first of the union's types that takes ``value`` (``None`` for an optional field)."""
    args = get_args(tp)
    if value is None and type(None) in args:
        return None
    errors = []
    for arg in args:
        if arg is type(None):
            continue
        try:
            return _coerce(arg, value, path, meta)
        except ScenarioError as exc:
            errors.append(exc)
    if len(errors) == 1:
        raise errors[0]
    raise ScenarioError(path, value, f"expected {_type_name(tp)} ({meta.get('doc', '')})")


def _coerce_literal(tp: Any, value: Any, path: str, meta: Mapping[str, Any]) -> Any:
    """One of the literal's choices (a bool is never taken for a number, nor a number for a bool)."""
    choices = get_args(tp)
    if value not in choices or isinstance(value, bool) != isinstance(choices[0], bool):
        raise ScenarioError(path, value, f"must be one of {', '.join(map(repr, choices))} ({meta.get('doc', '')})")
    return value


def _coerce_tuple(tp: Any, value: Any, path: str, meta: Mapping[str, Any]) -> tuple:
    """A YAML list as a tuple, each element coerced (``tuple[X, ...]``: any length up to MAX_LIST_ITEMS)."""
    args = get_args(tp)
    doc = meta.get("doc", "")
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, (list, tuple)):
        raise ScenarioError(path, value, f"expected a {_type_name(tp)} ({doc})")
    if len(value) > MAX_LIST_ITEMS:
        raise ScenarioError(path, f"<list of {len(value)}>", f"at most {MAX_LIST_ITEMS} entries ({doc})")
    if len(args) == 2 and args[1] is Ellipsis:
        elem_types = [args[0]] * len(value)
    else:
        if len(value) != len(args):
            raise ScenarioError(path, value, f"expected a {_type_name(tp)} ({doc})")
        elem_types = list(args)
    return tuple(_coerce(et, v, f"{path}[{i}]", meta) for i, (et, v) in enumerate(zip(elem_types, value)))


def _coerce_str(value: Any, path: str, meta: Mapping[str, Any]) -> str:
    """A string of at most MAX_STRING_CHARS characters with no NUL."""
    doc = meta.get("doc", "")
    if not isinstance(value, str):
        raise ScenarioError(path, value, f"expected a string ({doc})")
    if "\x00" in value or len(value) > MAX_STRING_CHARS:
        raise ScenarioError(path, value, f"a string of at most {MAX_STRING_CHARS} characters and no NUL ({doc})")
    return value


def _coerce_number(tp: Any, value: Any, path: str, meta: Mapping[str, Any]) -> int | float:
    """A finite float, or a whole int, from a number or a numeric string; within ``meta``'s bounds."""
    doc = meta.get("doc", "")
    num: Any = value
    if isinstance(value, bool) or value is None:
        raise ScenarioError(path, value, f"expected a number ({doc})")
    if isinstance(value, str):
        if not _NUMBER.match(value.strip()):
            raise ScenarioError(path, value, f"expected a number ({doc})")
        num = float(value)
    if not isinstance(num, (int, float)):
        raise ScenarioError(path, value, f"expected a number ({doc})")
    if tp is int:
        if isinstance(num, float):
            if not (math.isfinite(num) and num.is_integer()):
                raise ScenarioError(path, value, f"expected a whole number ({doc})")
            num = int(num)
    else:
        num = float(num)
        if not math.isfinite(num):
            raise ScenarioError(path, value, f"expected a finite number ({doc})")
    _check_bounds(num, meta, path)
    return num


def parse(cls: type[T], data: Any, path: str = "") -> T:
    """Build the frozen dataclass ``cls`` from a mapping, validating every field.

    Args:
        cls: a dataclass whose fields were declared with :func:`spec`.
        data: the mapping (``None`` stands for an empty one: every field takes its default).
        path: the dotted YAML path of ``data``, used in error messages.

    Raises:
        ScenarioError: on unknown keys, missing required fields, wrong types or bad values.
    """
    where = path or "scenario"
    if data is None:
        data = {}
    if not isinstance(data, Mapping):
        raise ScenarioError(where, data, f"expected a mapping of {cls.__name__} fields")
    hints = get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    for key in data:
        if key not in fields:
            near = _close(str(key), fields)
            hint = f"did you mean {near!r}? " if near else ""
            raise ScenarioError(
                f"{path}.{key}" if path else str(key),
                data[key],
                f"unknown key; {hint}accepted keys: {accepted(fields)}",
            )
    kwargs = {}
    for name, f in fields.items():
        sub = f"{path}.{name}" if path else name
        if name in data:
            kwargs[name] = _coerce(hints[name], data[name], sub, f.metadata)
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            raise ScenarioError(sub, ..., f"required ({f.metadata.get('doc', '')})")
    obj = cls(**kwargs)
    check = getattr(obj, "validate", None)
    if check is not None:
        check(path)
    return obj


def accepted(names: Mapping[str, Any] | list[str], limit: int = 110) -> str:
    """The accepted names for a message, cut after ``limit`` characters (``mission reference`` lists them all)."""
    out: list[str] = []
    for name in names:
        if len(", ".join([*out, name])) > limit:
            return ", ".join(out) + f", ... ({len(names)} in all: see mission reference)"
        out.append(name)
    return ", ".join(out)


def _close(key: str, options: Mapping[str, Any]) -> str | None:
    match = difflib.get_close_matches(key, list(options), n=1, cutoff=0.7)
    return match[0] if match else None


def to_plain(obj: Any) -> Any:
    """A dataclass tree as plain dicts, lists and scalars (for YAML/JSON provenance)."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_plain(getattr(obj, f.name)) for f in dataclasses.fields(obj) if f.init}
    if isinstance(obj, (list, tuple)):
        return [to_plain(v) for v in obj]
    return obj


@dataclasses.dataclass(frozen=True)
class FieldDoc:
    """One row of the scenario reference."""

    path: str
    type: str
    default: str
    doc: str


def describe(cls: type, path: str = "") -> Iterator[FieldDoc]:
    """Every field of a section tree, depth first, for the scenario reference."""
    hints = get_type_hints(cls)
    for f in dataclasses.fields(cls):
        if not f.init:
            continue
        sub = f"{path}.{f.name}" if path else f.name
        tp = hints[f.name]
        inner = _section_type(tp)
        if inner is not None:
            many = get_origin(tp) is tuple
            yield FieldDoc(sub, "list of mappings" if many else "mapping", "", f.metadata.get("doc", ""))
            yield from describe(inner, sub + ("[]" if many else ""))
            continue
        if f.default is not dataclasses.MISSING:
            default = repr(f.default)
        elif f.default_factory is not dataclasses.MISSING:
            default = repr(to_plain(f.default_factory()))
        else:
            default = "required"
        doc = f.metadata.get("doc", "")
        bounds = _bounds_text(f.metadata)
        yield FieldDoc(sub, _type_name(tp), default, f"{doc}" + (f" ({bounds})" if bounds else ""))


def _section_type(tp: Any) -> type | None:
    # tp is a field's type hint: a dataclass here is a class, never an instance
    if dataclasses.is_dataclass(tp):
        return cast(type, tp)
    if get_origin(tp) is tuple:
        args = get_args(tp)
        if len(args) == 2 and args[1] is Ellipsis and dataclasses.is_dataclass(args[0]):
            return cast(type, args[0])
    return None


def split_path(path: str, where: str) -> list[tuple[str, int | None]]:
    """``"a.b[2].c"`` -> ``[("a", None), ("b", 2), ("c", None)]`` (a ScenarioError at ``where`` if malformed)."""
    tokens = []
    for part in path.split("."):
        m = _TOKEN.match(part.strip()) if part.strip() == part else None
        if m is None:
            raise ScenarioError(where, path, "expected a dotted path of field names, e.g. power.capacity_Wh or disturbances.events[0].rate_per_day")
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


def resolve_path(root: type, path: str, where: str, containers: bool = False) -> Any:
    """Check the dotted ``path`` against the schema of the section ``root``; return the field's type.

    Raises:
        ScenarioError: at ``where``, naming the path: unknown field, or (unless ``containers``)
            a section rather than a field, or a list field without an index.
    """
    tokens = split_path(path, where)
    tp: Any = root
    done: list[str] = []
    for name, index in tokens:
        if not _is_section(tp):
            raise ScenarioError(where, path, f"{'.'.join(done)} is a value, not a section: nothing below it to sweep")
        fields = {f.name: f for f in dataclasses.fields(tp) if f.init}
        if name not in fields:
            near = _close(name, fields)
            hint = f"did you mean {near!r}? " if near else ""
            section = ".".join(done) or "the scenario"
            raise ScenarioError(where, path, f"unknown field {name!r} in {section}; {hint}accepted: {accepted(fields)}")
        tp = get_type_hints(tp)[name]
        done.append(name if index is None else f"{name}[{index}]")
        if index is not None:
            elem = _tuple_elem(tp)
            if elem is None:
                raise ScenarioError(where, path, f"{name} is not a list: drop the [{index}]")
            tp = elem
    if containers:
        return tp
    if _is_section(tp):
        raise ScenarioError(where, path, f"names a section, not a field: sweep one of its fields, e.g. {path}.{dataclasses.fields(tp)[0].name}")
    elem = _tuple_elem(tp)
    if elem is not None and _is_section(elem):
        raise ScenarioError(where, path, f"names a list of sections: pick one entry and field, e.g. {path}[0].{dataclasses.fields(elem)[0].name}")
    if get_origin(tp) is tuple:
        raise ScenarioError(where, path, f"is a list field: sweep one element with an index, e.g. {path}[0]")
    return tp
