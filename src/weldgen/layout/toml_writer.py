"""A small TOML writer for cell documents (the values the cell schema has).

A cell document is what :func:`tomllib.loads` returns for a cell file: sections
(tables) of keys whose values are strings, booleans, integers, floats, arrays of
those (nested arrays for DH rows and joint limits) and inline tables (poses,
``process.weave``, ``table.fixed``). :func:`dumps_cell` writes it back so that
``tomllib.loads(dumps_cell(doc)) == doc`` exactly: floats use the shortest
round-trip ``repr``, strings are basic strings with every control character escaped.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from typing import Any

__all__ = ["dumps_cell", "toml_value"]

_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")
_ESCAPES = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f",
            "\r": "\\r"}  # fmt: skip


def _key(name: object) -> str:
    text = str(name)
    return text if _BARE_KEY.fullmatch(text) else _string(text)


def _string(text: str) -> str:
    out = []
    for ch in text:
        if ch in _ESCAPES:
            out.append(_ESCAPES[ch])
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04x}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def toml_value(value: Any) -> str:
    """One TOML value (inline form).

    Raises
    ------
    ValueError
        A non-finite float (never part of a valid cell).
    TypeError
        A type the cell schema does not have.
    """
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"non-finite number {value!r} in a cell document")
        return repr(value)
    if isinstance(value, str):
        return _string(value)
    if isinstance(value, Mapping):
        items = ", ".join(f"{_key(k)} = {toml_value(v)}" for k, v in value.items())
        return "{ " + items + " }" if items else "{}"
    if isinstance(value, Sequence):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {type(value).__name__} as a cell-file value")


def dumps_cell(doc: Mapping[str, Mapping[str, Any]], header: Sequence[str] = ()) -> str:
    """The TOML text of a cell document: ``header`` lines as ``#`` comments, then one
    ``[section]`` per section with one ``key = value`` line per key, in the document's order.
    """
    lines = [f"# {line}".rstrip() for line in header]
    for name, section in doc.items():
        if not isinstance(section, Mapping):
            raise TypeError(f"cell section {name!r} is not a table")
        if lines:
            lines.append("")
        lines.append(f"[{_key(name)}]")
        lines.extend(f"{_key(k)} = {toml_value(v)}" for k, v in section.items())
    return "\n".join(lines) + "\n"
