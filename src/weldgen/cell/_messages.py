"""The catalogue of every error message the cell loader can produce.

Each message has a stable code; ``docs/cell-file.md`` documents every code with
its cause and fix, and a test keeps the two in step.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import Final

from ..errors import CellError, ExpressionError, one_line

__all__ = ["MESSAGES", "cell_error", "describe", "expression_error", "show"]

MESSAGES: Final[Mapping[str, str]] = {
    # reading the file
    "file-unreadable": "cannot read the cell file ({reason})",
    "file-encoding": "the cell file is not valid UTF-8 ({reason})",
    "toml-syntax": "TOML syntax error: {message}",
    # structure and types
    "not-a-table": "expected a table, got {got}",
    "unknown-section": "unknown section{hint}; valid sections are {allowed}",
    "unknown-key": "unknown key{hint}; valid keys here are {allowed}",
    "missing-key": "missing required key ({what})",
    "wrong-type": "expected {expected}, got {got}",
    "wrong-length": "expected {expected}, got {count} element(s)",
    "not-finite": "must be a finite number, got {value}",
    # physical validity
    "out-of-range": "must be {rule}, got {value}",
    "bad-interval": "needs lower < upper, got {value}",
    "bad-track-limits": "needs d_min <= d_max, got {value}",
    "not-unit-vector": "must be a unit vector, got {value} (length {length})",
    "model-and-dh": "give either model or dh, not both",
    "arm-given-twice": (
        "the arm is given twice, by robot.{first} and by robot.{second}; keep one of "
        "model, dh and urdf"
    ),
    "joint-sign-without-dh": (
        "joint_sign goes with robot.dh only: a model's or a URDF's joint signs are its own"
    ),
    "bad-joint-sign": "each joint sign must be 1 or -1, got {value}",
    "arm-not-in-class": (
        "the arm is not in the ortho-parallel spherical-wrist class (docs/opw.md): {reason}"
    ),
    "urdf-unreadable": "cannot read the URDF file {path} ({reason})",
    "urdf-syntax": "the URDF file {path} is not well-formed XML ({reason})",
    "urdf-invalid": "the URDF file {path} is not a plain URDF: {reason}",
    "urdf-no-link": "link {name} is not in {path}{hint}; its links are {known}",
    "urdf-not-chain": "link {tip} is not below link {base} in {path} ({reason})",
    "urdf-joint-type": (
        "joint {name} is {kind}: the arm's chain may hold revolute, continuous and fixed "
        "joints only"
    ),
    "urdf-joint-count": (
        "the chain from {base} to {tip} has {count} moving joint(s) ({names}); the class "
        "needs 6 revolute joints"
    ),
    "unknown-model": "unknown arm model {name}{hint}; built-in models are {known}",
    "no-table-joints": "the table needs at least one joint row, got none",
    "bad-joint-number": "table joints are numbered 1, 2, ...; got {name}",
    "no-such-joint": "joint {joint} does not exist: the table has {count} joint(s)",
    "duplicate-joint": "joint {joint} is given more than once",
    "bad-branch": 'must be "auto" or {form}, got {value}',
    "home-outside-limits": (
        "joint {joint} at {value} deg is outside its limits [{lo}, {hi}] deg ({limits}); a home "
        "configuration must be one the joints can take"
    ),
    "surface-constant": (
        "the surface must depend on r, alpha, z or on x, y, z, got the constant {value}"
    ),
    "surface-mixed-coordinates": (
        "the surface mixes cylindrical variables ({cylindrical}) with Cartesian ones "
        "({cartesian}); write it in one form: r, alpha, z or x, y, z"
    ),
    "seam-mixed-coordinates": (
        "the seam mixes cylindrical keys ({cylindrical}) with Cartesian keys ({cartesian}); "
        "give r, alpha, z (cylindrical) or x, y, z (Cartesian)"
    ),
    # the bodies of the clearance check
    "mesh-unreadable": "cannot read the part mesh {path} ({reason})",
    "mesh-empty": "the part mesh {path} holds no triangles",
    "mesh-not-watertight": (
        "the part mesh {path} is not closed (watertight), so it bounds no solid; close its "
        "holes, or leave [part] mesh out to use the surface within [part] extent"
    ),
    "extent-and-mesh": (
        "give [part] extent or [part] mesh, not both: the extent of a mesh is its bounding box"
    ),
    "extent-not-derived": (
        "the default extent is the seam's bounding box, and no point of the seam over lam is "
        "a finite number; give [part] extent = [[xmin, xmax], [ymin, ymax], [zmin, zmax]] (mm)"
    ),
    # expressions
    "expr-type": "expected an expression string, got {got}",
    "expr-empty": "the expression is empty",
    "expr-too-long": "the expression has {length} characters; at most {limit} are allowed",
    "expr-non-ascii": (
        "non-ASCII character {char} (U+{codepoint}) at {where}; write expressions in plain ASCII"
    ),
    "expr-control-char": "control character U+{codepoint} at {where}",
    "expr-too-nested": "brackets nested more than {limit} deep at {where}",
    "expr-syntax": "syntax error at {where}: {message}",
    "expr-too-deep": "the expression tree is more than {limit} levels deep at {where}",
    "expr-construct": "{what} is not allowed: `{piece}` at {where}",
    "expr-operator": "operator {op} is not allowed at {where}; use + - * / **{hint}",
    "expr-dunder": "dunder name `{name}` is not allowed at {where}",
    "expr-unknown-name": "unknown name `{name}` at {where}{hint}; allowed names are {allowed}",
    "expr-uncalled-function": "function `{name}` at {where} must be called, e.g. {name}(x)",
    "expr-unknown-function": (
        "unknown function `{name}` at {where}{hint}; allowed functions are {allowed}"
    ),
    "expr-call-form": "only a function called by its plain name is allowed: `{piece}` at {where}",
    "expr-arity": "function {name} takes {expected} argument(s), got {count} at {where}",
    "expr-big-exponent": (
        "the constant exponent in `{piece}` at {where} is {value}; "
        "its magnitude must be at most {limit}"
    ),
    "expr-big-constant": (
        "the constant `{piece}` at {where} needs more than {limit} bits to store exactly"
    ),
    "expr-not-real": "`{piece}` at {where} is not a finite real number ({reason})",
    "expr-big-value": (
        "`{piece}` at {where} holds the constant {value}; a constant's magnitude must be "
        "at most {limit} (the kernels square constants in double precision)"
    ),
}


def cell_error(key: str, code: str, **fields: object) -> CellError:
    """Build the :class:`CellError` of catalogue entry ``code`` for ``key``."""
    return CellError(key, MESSAGES[code].format(**fields), code=code)


def expression_error(key: str, text: object, code: str, **fields: object) -> ExpressionError:
    """Build the :class:`ExpressionError` of catalogue entry ``code``.

    ``text`` is the refused expression (kept, truncated, on the error).
    """
    expression = text[:200] if isinstance(text, str) else None
    return ExpressionError(key, MESSAGES[code].format(**fields), code=code, expression=expression)


def show(value: object, limit: int = 60) -> str:
    """Render a TOML value compactly for a message (ints as ints, ``2.0`` as ``2``).

    Examples
    --------
    >>> show([0, 2.0, float("nan"), True, "a"])
    '[0, 2, nan, true, "a"]'
    """
    text = _show(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _show(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return _show_float(value)
    if isinstance(value, str):
        return '"' + one_line(value.replace("\\", "\\\\").replace('"', '\\"')) + '"'
    if isinstance(value, Mapping):
        items = ", ".join(f"{key} = {_show(item)}" for key, item in value.items())
        return "{ " + items + " }" if items else "{}"
    if isinstance(value, Iterable):
        return "[" + ", ".join(_show(item) for item in value) + "]"
    return str(value)


def _show_float(value: float) -> str:
    if math.isnan(value):
        return "nan"
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return f"{value:.12g}"


def describe(value: object) -> str:
    """Name a value's TOML type and show it, e.g. ``'string "abc"'``, ``'boolean true'``."""
    kind = _toml_type(value)
    if kind in ("table", "datetime", "date", "time"):
        return kind
    return f"{kind} {show(value, limit=40)}"


def _toml_type(value: object) -> str:
    if isinstance(value, bool):
        return "boolean"
    if isinstance(value, int):
        return "integer"
    if isinstance(value, float):
        return "float"
    if isinstance(value, str):
        return "string"
    if isinstance(value, Mapping):
        return "table"
    if isinstance(value, list | tuple):
        return "array"
    name = type(value).__name__
    return name if name in ("datetime", "date", "time") else f"Python {name}"
