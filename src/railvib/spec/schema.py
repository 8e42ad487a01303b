"""Reading plain mappings (parsed TOML) into frozen, validated dataclasses.

Each spec dataclass declares its keys as fields; a field's ``metadata`` says what a value must be
(``check``: ``"positive"``, ``"nonnegative"``, ``"ratio"`` …; ``unit``; ``doc``). One walker reads any
spec: unknown keys (with the nearest valid key), missing keys, wrong types, NaN and infinities, and the
checks, each reported with the key path (``equipment[1].frame.mass``), the value and what is expected.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections.abc import Mapping
from typing import Any, TypeVar

from railvib.errors import SpecError, nearest

T = TypeVar("T")

CHECKS = {
    "positive": (lambda v: v > 0, "must be > 0"),
    "nonnegative": (lambda v: v >= 0, "must be >= 0"),
    "fraction": (lambda v: 0 <= v < 1, "must be in [0, 1)"),
    "ratio_ge1": (lambda v: v >= 1, "must be >= 1"),
}


def key(*, unit: str = "", doc: str = "", check: str | None = None, default: Any = dataclasses.MISSING):
    """A spec field with its unit, documentation and value check."""
    meta = {"unit": unit, "doc": doc, "check": check}
    if default is dataclasses.MISSING:
        return dataclasses.field(metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


def _describe(value: Any) -> str:
    return repr(value)


def _type_name(tp: Any) -> str:
    return {float: "a number", int: "an integer", str: "a string", bool: "true or false"}.get(tp, str(tp))


def _convert_scalar(tp: Any, value: Any, path: str, unit: str) -> Any:
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise SpecError(f"{path}={_describe(value)}: expected a number{' in ' + unit if unit else ''}")
        value = float(value)
        if not math.isfinite(value):
            raise SpecError(f"{path}={value}: expected a finite number{' in ' + unit if unit else ''}")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            if isinstance(value, float) and value.is_integer():
                return int(value)
            raise SpecError(f"{path}={_describe(value)}: expected an integer")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise SpecError(f"{path}={_describe(value)}: expected a string")
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise SpecError(f"{path}={_describe(value)}: expected true or false")
        return value
    raise TypeError(f"unsupported spec type {tp!r}")  # a programming error, not bad input


def _convert(tp: Any, value: Any, path: str, unit: str) -> Any:
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if value is None:
            return None
        return _convert(args[0], value, path, unit)
    if origin is tuple:
        (item_tp, _ellipsis) = typing.get_args(tp)
        if not isinstance(value, (list, tuple)):
            raise SpecError(f"{path}={_describe(value)}: expected a list")
        return tuple(_convert(item_tp, v, f"{path}[{i}]", unit) for i, v in enumerate(value))
    if dataclasses.is_dataclass(tp):
        if not isinstance(value, Mapping):
            raise SpecError(f"{path}={_describe(value)}: expected a table")
        return from_mapping(tp, value, path)
    return _convert_scalar(tp, value, path, unit)


def from_mapping(cls: type[T], data: Mapping[str, Any], path: str = "") -> T:
    """Build the frozen dataclass ``cls`` from ``data``, validating every key on the way."""
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    prefix = f"{path}." if path else ""
    for name in data:
        if name not in fields:
            raise SpecError(f"{prefix}{name}: unknown key; {nearest(name, fields)}")
    values = {}
    for name, f in fields.items():
        unit = f.metadata.get("unit", "")
        if name not in data:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise SpecError(f"{prefix}{name}: required key is missing{' (' + unit + ')' if unit else ''}")
            continue
        value = _convert(hints[name], data[name], prefix + name, unit)
        check = f.metadata.get("check")
        if check is not None and value is not None:
            ok, expected = CHECKS[check]
            if not ok(value):
                raise SpecError(f"{prefix}{name}={value:g}{' ' + unit if unit else ''}: {expected}")
        values[name] = value
    obj = cls(**values)
    validate = getattr(obj, "validate", None)
    if validate is not None:
        validate(path)
    return obj


def to_mapping(obj: Any) -> Any:
    """The plain-data form of a spec (inverse of :func:`from_mapping`), dropping ``None`` values."""
    if dataclasses.is_dataclass(obj):
        out = {}
        for f in dataclasses.fields(obj):
            v = getattr(obj, f.name)
            if v is not None:
                out[f.name] = to_mapping(v)
        return out
    if isinstance(obj, tuple):
        return [to_mapping(v) for v in obj]
    return obj


def describe_keys(cls: type, path: str = "") -> list[tuple[str, str, str, str]]:
    """(key path, type, unit, doc) for every key of a spec class, for the documentation."""
    rows = []
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        tp = hints[f.name]
        p = f"{path}.{f.name}" if path else f.name
        origin = typing.get_origin(tp)
        inner = [a for a in typing.get_args(tp) if a is not type(None)] if origin else [tp]
        target = inner[0] if inner else tp
        if typing.get_origin(target) is tuple:
            target = typing.get_args(target)[0]
            p += "[]"
        if dataclasses.is_dataclass(target):
            rows.extend(describe_keys(target, p))
        else:
            required = f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
            default = "required" if required else f"default {f.default!r}"
            rows.append((p, _type_name(target), f.metadata.get("unit", ""), f"{f.metadata.get('doc', '')} ({default})"))
    return rows
