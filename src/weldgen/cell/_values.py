"""Typed readers of cell-file values: each checks one value and names its key.

Every reader raises the catalogued :class:`~weldgen.errors.CellError` of its problem
(``docs/cell-file.md``), naming the dotted key it was given; the schema
(:mod:`._schema`) says which key is read with which.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from typing import Any, Final

from ..errors import did_you_mean
from ._messages import cell_error, describe, show

__all__ = [
    "UNIT_AXIS_TOLERANCE",
    "array",
    "boolean",
    "check_keys",
    "fixed_joints",
    "interval",
    "intervals",
    "joint_number",
    "key_hint",
    "mapping",
    "number",
    "numbers",
    "require",
    "rows",
    "string",
    "unit_vector",
]

UNIT_AXIS_TOLERANCE: Final = 1e-9
"""Largest accepted ``| |track.axis| - 1 |``."""


def unit_vector(value: object, key: str) -> tuple[float, float, float]:
    """Three numbers of length 1 (within :data:`UNIT_AXIS_TOLERANCE`), renormalised."""
    x, y, z = numbers(value, key, count=3)
    length = math.sqrt(x * x + y * y + z * z)
    if abs(length - 1.0) > UNIT_AXIS_TOLERANCE:
        raise cell_error(key, "not-unit-vector", value=show(value), length=f"{length:.12g}")
    return x / length, y / length, z / length


def interval(value: object, key: str) -> tuple[float, float]:
    """Two numbers ``[lo, hi]`` with ``lo < hi`` (code ``bad-interval`` otherwise)."""
    lo, hi = numbers(value, key, count=2)
    if not lo < hi:
        raise cell_error(key, "bad-interval", value=show(value))
    return lo, hi


def intervals(value: object, key: str, count: int) -> list[tuple[float, float]]:
    """``count`` pairs ``[lo, hi]``, each with lo < hi."""
    pairs = rows(value, key, columns=2, count=count)
    return [interval(row, f"{key}[{index}]") for index, row in enumerate(pairs)]


def fixed_joints(value: object, key: str, n_joints: int) -> dict[int, float]:
    """``{joint: deg}`` (1-based joints, string or int keys) -> sorted ``{joint: rad}``."""
    table = mapping(value, key)
    fixed: dict[int, float] = {}
    for name, angle in table.items():
        joint = joint_number(name, f"{key}.{name}", n_joints)
        if joint in fixed:
            raise cell_error(f"{key}.{name}", "duplicate-joint", joint=joint)
        fixed[joint] = math.radians(number(angle, f"{key}.{name}"))
    return dict(sorted(fixed.items()))


def joint_number(name: object, key: str, n_joints: int) -> int:
    """A 1-based joint number (an int, or a string of digits) of at most ``n_joints``."""
    if isinstance(name, str) and re.fullmatch(r"[1-9][0-9]{0,5}", name):
        joint = int(name)
    elif isinstance(name, int) and not isinstance(name, bool) and name >= 1:
        joint = name
    else:
        raise cell_error(key, "bad-joint-number", name=show(name))
    if joint > n_joints:
        raise cell_error(key, "no-such-joint", joint=joint, count=n_joints)
    return joint


# -- scalars, arrays and tables -----------------------------------------------------


def mapping(value: object, key: str) -> Mapping[str, Any]:
    """A TOML table (code ``not-a-table`` otherwise)."""
    if not isinstance(value, Mapping):
        raise cell_error(key, "not-a-table", got=describe(value))
    return value


def check_keys(table: Mapping[str, Any], key: str, allowed: Sequence[str]) -> None:
    """Refuse a key of ``table`` not in ``allowed`` (code ``unknown-key``, with a hint)."""
    for name in table:
        if name not in allowed:
            raise cell_error(
                f"{key}.{name}",
                "unknown-key",
                hint=key_hint(str(name), allowed),
                allowed=", ".join(allowed),
            )


def key_hint(
    name: str, candidates: Sequence[str] | Mapping[str, Any], *, section: bool = False
) -> str:
    """`` (did you mean `x`?)`` for the closest valid name, or ``""``."""
    candidates = list(candidates)
    if f"{name}_deg" in candidates:
        return f" (did you mean `{name}_deg`? angles in the cell file are in degrees)"
    return did_you_mean(name, candidates, brackets=section)


def number(value: object, key: str) -> float:
    """A finite int or float (not a boolean) as float."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise cell_error(key, "wrong-type", expected="a number", got=describe(value))
    try:
        number = float(value)
    except OverflowError:
        number = math.inf
    if not math.isfinite(number):
        raise cell_error(key, "not-finite", value=show(value))
    return number


def array(value: object, key: str, expected: str) -> Sequence[Any]:
    """A TOML array; ``expected`` names what it should hold in the message."""
    if not isinstance(value, list | tuple):
        raise cell_error(key, "wrong-type", expected=expected, got=describe(value))
    return value


def numbers(value: object, key: str, count: int) -> tuple[float, ...]:
    """An array of exactly ``count`` finite numbers."""
    items = array(value, key, f"an array of {count} numbers")
    if len(items) != count:
        raise cell_error(key, "wrong-length", expected=f"{count} numbers", count=len(items))
    return tuple(number(item, f"{key}[{index}]") for index, item in enumerate(items))


def rows(
    value: object, key: str, columns: int, count: int | None = None
) -> list[tuple[float, ...]]:
    """An array of rows of ``columns`` finite numbers (``count`` rows, if given)."""
    shape = f"{count} rows of {columns} numbers" if count else f"rows of {columns} numbers"
    items = array(value, key, f"an array of {shape}")
    if count is not None and len(items) != count:
        raise cell_error(key, "wrong-length", expected=shape, count=len(items))
    return [numbers(row, f"{key}[{index}]", columns) for index, row in enumerate(items)]


def string(value: object, key: str) -> str:
    """A string (code ``wrong-type`` otherwise)."""
    if not isinstance(value, str):
        raise cell_error(key, "wrong-type", expected="a string", got=describe(value))
    return value


def boolean(value: object, key: str) -> bool:
    """``true`` or ``false`` (code ``wrong-type`` otherwise; 0 and 1 are not booleans)."""
    if not isinstance(value, bool):
        raise cell_error(
            key, "wrong-type", expected="a boolean (true or false)", got=describe(value)
        )
    return value


def require(ok: bool, key: str, rule: str, value: float) -> None:
    """Raise code ``out-of-range`` naming ``rule`` (e.g. ``"> 0 mm"``) unless ``ok``."""
    if not ok:
        raise cell_error(key, "out-of-range", rule=rule, value=show(value))
