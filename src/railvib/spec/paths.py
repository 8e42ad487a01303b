"""Key paths into a vehicle spec: reading and changing one value by its path.

A path is what the TOML file shows, with equipment addressed by name or index:
``carbody.bending_stiffness``, ``equipment.transformer.mount_stiffness``, ``equipment[1].frame.mass``.
Changing a value makes a new, fully validated spec; the original is untouched.
"""

from __future__ import annotations

import re
from typing import Any

from railvib.errors import SpecError, nearest
from railvib.spec.schema import from_mapping, to_mapping

_INDEX = re.compile(r"^(\w+)\[(\d+)\]$")


def _split(path: str) -> list[str | int]:
    parts: list[str | int] = []
    for token in path.split("."):
        m = _INDEX.match(token)
        if m:
            parts.extend([m.group(1), int(m.group(2))])
        elif token:
            parts.append(token)
        else:
            raise SpecError(f"key path {path!r}: empty component; expected e.g. 'equipment.transformer.mass'")
    return parts


def _locate(data: dict, path: str) -> tuple[Any, str | int]:
    """The container holding the leaf of ``path`` and the leaf's key."""
    parts = _split(path)
    node: Any = data
    walked = ""
    for i, part in enumerate(parts):
        last = i == len(parts) - 1
        if isinstance(node, list):
            if isinstance(part, str):  # equipment addressed by name
                names = [item.get("name") for item in node]
                if part not in names:
                    raise SpecError(f"key path {path!r}: no item {part!r} under {walked}; {nearest(part, names)}")
                part = names.index(part)
            if not 0 <= part < len(node):
                raise SpecError(f"key path {path!r}: index {part} out of range under {walked} ({len(node)} items)")
        elif isinstance(node, dict):
            if isinstance(part, int) or (part not in node and last is False):
                raise SpecError(f"key path {path!r}: {part!r} not found under {walked or 'the top level'}; "
                                f"{nearest(str(part), node)}")
        else:
            raise SpecError(f"key path {path!r}: {walked} is a value, not a table")
        if last:
            return node, part
        walked = f"{walked}.{part}" if walked else str(part)
        node = node[part]
    raise SpecError(f"key path {path!r}: empty")


def get_value(spec, path: str) -> Any:
    """The value at ``path`` in ``spec``."""
    container, leaf = _locate(to_mapping(spec), path)
    if isinstance(container, dict) and leaf not in container:
        raise SpecError(f"key path {path!r}: not set; {nearest(str(leaf), container)}")
    return container[leaf]


def with_values(spec, changes: dict[str, Any]):
    """A new spec with each ``path: value`` of ``changes`` applied, validated as a whole."""
    data = to_mapping(spec)
    for path, value in changes.items():
        container, leaf = _locate(data, path)
        container[leaf] = value
    return from_mapping(type(spec), data)


def with_value(spec, path: str, value: Any):
    """A new spec with one value changed (see :func:`with_values`)."""
    return with_values(spec, {path: value})


def revalidate(spec):
    """Validate a spec made with ``dataclasses.replace`` by reading it again."""
    return from_mapping(type(spec), to_mapping(spec))
