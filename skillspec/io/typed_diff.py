"""Compare two plain documents (dicts, lists, scalars) by value *and* type.

``5000 == 5000.0`` and ``True == 1`` in Python, so ``==`` on models cannot tell whether a conversion
kept an int an int; :func:`typed_difference` can. Used by the XML writer to check that what it wrote
reads back as the model it was given (see docs/xml-format.md, "Round-trip guarantees").
"""

from __future__ import annotations

from typing import Any

from skillspec.io.errors import PathTuple

__all__ = ["typed_difference", "type_name"]


def type_name(value: Any) -> str:
    """``int``, ``float``, ``str``, ``null``, ... for messages."""
    return "null" if value is None else type(value).__name__


def typed_difference(a: Any, b: Any, path: PathTuple = ()) -> tuple[PathTuple, Any, Any] | None:
    """The first ``(path, a_value, b_value)`` where ``a`` and ``b`` differ in value or scalar type, else None.

    Lists and tuples count as the same container (the models use both for vectors); a key present on one
    side only is a difference at that key (its missing side is reported as None).
    """
    if isinstance(a, dict) and isinstance(b, dict):
        for k in [*a, *(k for k in b if k not in a)]:
            if k not in a or k not in b:
                return (*path, k), a.get(k), b.get(k)
            found = typed_difference(a[k], b[k], (*path, k))
            if found is not None:
                return found
        return None
    if isinstance(a, list | tuple) and isinstance(b, list | tuple):
        if len(a) != len(b):
            return path, a, b
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            found = typed_difference(x, y, (*path, i))
            if found is not None:
                return found
        return None
    if type(a) is not type(b) or a != b:
        return path, a, b
    return None
