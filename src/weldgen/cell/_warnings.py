"""Likely mistakes in a cell file: the checks of meaning that the schema cannot make.

Public names: :data:`WARNINGS` (code -> message template, documented in
``docs/errors.md``, *Warnings*), :func:`cell_warning`, :func:`load_warnings` and the
thresholds they use. Each check returns :class:`~weldgen.errors.CellWarning` records;
nothing is printed here. The checks that need a plan (weld points inside the arm's
base or below the floor, the welded side) are in :mod:`weldgen.planning.plan_warnings`.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from copy import copy
from dataclasses import replace
from functools import lru_cache
from typing import Any, Final

import numpy as np
import sympy

from ..errors import CellWarning
from ._model import Cell, seam_point_exprs
from ._sampling import sample_seam

__all__ = [
    "BASE_RADIUS",
    "CELL_SIZE_FRACTION",
    "MIN_ARM_REACH",
    "SAMPLES_PER_WAVELENGTH",
    "TURNS_LIMIT",
    "WARNINGS",
    "cell_warning",
    "load_warnings",
    "looks_like_radians",
]

WARNINGS: Final[Mapping[str, str]] = {
    "seam-angle-turns": (
        "the seam angle alpha turns {turns} times over lam = {lam} ({span} rad); alpha is "
        'in radians: if degrees were meant, convert them (e.g. alpha = "lam*pi/180") or '
        "correct [seam] lam"
    ),
    "seam-angle-constant": (
        "the constant part of alpha is {value} rad ({turns} turns); alpha is in radians: if "
        "{value} degrees was meant, write {value}*pi/180"
    ),
    "looks-like-radians": (
        "{values} look(s) like radians ({as_deg}); keys ending in _deg are in degrees: write {fix}"
    ),
    "weave-aliasing": (
        "the weave's wavelength {wavelength} mm is shorter than {per} samples at [process] "
        "spacing {spacing} mm, so the weave would alias (at a wavelength of two samples "
        "every sample is a zero crossing); the spacing is refined to wavelength/{per} = "
        "{refined} mm. Set spacing <= {refined} to silence this, or weave.amplitude = 0"
    ),
    "seam-too-short": (
        "the seam is {length} mm long, shorter than two samples at [process] spacing "
        "{spacing} mm: lengths are in mm; if the part was written in metres, multiply its "
        "lengths by 1000, otherwise make the spacing smaller"
    ),
    "arm-too-small": (
        "the arm reaches only {reach} mm (L2 + L3): DH lengths are in mm; if the table was "
        "written in metres, multiply a and d by 1000"
    ),
    "cell-too-small": (
        "the whole cell (arm base, table base and seam) lies within {size} mm while the arm "
        "reaches {reach} mm: lengths are in mm; if the cell was written in metres, multiply "
        "every length by 1000"
    ),
    "weld-inside-base": (
        "{what} lie(s) inside the arm's base, within {radius} mm of joint 1's axis below "
        "joint 2 (closest {closest} mm): check [table] base and the part's position "
        "(lengths are in mm)"
    ),
    "weld-below-floor": (
        "{what} lie(s) below the floor z = {floor} mm (lowest {lowest} mm{where}): check "
        "[table] base and the part's position (world z is up, lengths in mm)"
    ),
    "weld-inside": (
        "the torch works on the inside of the surface: surf > 0 (the torch side) faces "
        "the part's z axis at {share} of the samples; if the weld is on the outside, "
        "negate [part] surface"
    ),
}
"""Every warning code and its message template."""

TURNS_LIMIT: Final = 10.0
"""A seam angle turning more than this many times suggests degrees (``seam-angle-turns``)."""

DEGREE_LIKE_TURNS: Final = 2.0
"""Above this many turns, a span that is a whole multiple of 15 (rad) also suggests degrees."""

SAMPLES_PER_WAVELENGTH: Final = 4
"""A weave needs at least this many samples per wavelength (``weave-aliasing``)."""

MIN_ARM_REACH: Final = 50.0
"""mm: a DH arm that reaches less than this was written in metres (``arm-too-small``)."""

CELL_SIZE_FRACTION: Final = 0.02
"""A cell smaller than this fraction of the arm's reach was written in metres."""

BASE_RADIUS: Final = 150.0
"""mm: the radius of the arm's base column around joint 1's axis (``weld-inside-base``)."""

_RADIAN_STEP = math.pi / 12  # 15 degrees: the angles people type, in radians
_RADIAN_TOLERANCE = 0.005  # rad: 3.14, 1.57, 0.785 and 0.52 are caught, 0.5 is not


def cell_warning(key: str, code: str, source: str | None = None, **fields: object) -> CellWarning:
    """The :class:`CellWarning` of catalogue entry ``code`` for ``key``."""
    return CellWarning(key, WARNINGS[code].format(**fields), code=code, source=source)


def _num(value: float, digits: int = 4) -> str:
    """A number for a message: ``g`` format, no ``-0``."""
    return f"{value + 0.0:.{digits}g}"


# -- radians in degree keys -----------------------------------------------------------


def looks_like_radians(value: float) -> bool:
    """True for a non-integer of at most one turn within 0.005 of a multiple of pi/12
    (``3.14``, ``1.5708``, ``0.785``): an angle typed in radians."""
    v = abs(float(value))
    if not math.isfinite(v) or v == round(v) or v > 2 * math.pi + _RADIAN_TOLERANCE:
        return False
    k = round(v / _RADIAN_STEP)
    return k >= 1 and abs(v - k * _RADIAN_STEP) <= _RADIAN_TOLERANCE


def _numbers(value: object) -> Iterator[float]:
    if isinstance(value, bool):
        return
    if isinstance(value, int | float):
        yield float(value)
    elif isinstance(value, Sequence) and not isinstance(value, str):
        for item in value:
            yield from _numbers(item)


def _degree_values(data: Mapping[str, Any]) -> Iterator[tuple[str, list[float], str]]:
    """``(key, numbers, kind)`` of every value in degrees: ``_deg`` keys anywhere (kind
    ``angle``, ``range`` for joint limits, ``rate`` for ``_deg_s``/``_deg_s2``), the
    angle columns of DH rows and the fixed table joints."""

    def walk(node: Mapping[str, Any], path: str) -> Iterator[tuple[str, list[float], str]]:
        for name, value in node.items():
            key = f"{path}.{name}" if path else str(name)
            if isinstance(value, Mapping):
                if key == "table.fixed":
                    yield key, list(_numbers(list(value.values()))), "angle"
                else:
                    yield from walk(value, key)
            elif str(name).endswith(("_deg_s", "_deg_s2")):
                yield key, list(_numbers(value)), "rate"
            elif str(name).endswith("_deg"):
                yield key, list(_numbers(value)), "range" if "limits" in str(name) else "angle"
            elif name == "dh" and key in ("robot.dh", "table.dh") and isinstance(value, list):
                for i, row in enumerate(value):
                    if isinstance(row, list) and len(row) == 4:
                        cols = [row[0], row[3]]
                        yield f"{key}[{i}]", list(_numbers(cols)), "angle"

    return walk(data, "")


def _radian_warning(key: str, numbers: list[float], kind: str) -> CellWarning | None:
    if kind == "angle":
        suspects = [v for v in numbers if looks_like_radians(v)]
    else:  # a whole table of limits or rates within one turn (per second) is in radians
        bound = 2 * math.pi + _RADIAN_TOLERANCE if kind == "range" else 4 * math.pi
        in_turn = numbers and max(abs(v) for v in numbers) <= bound
        suspects = numbers if in_turn and any(v != round(v) for v in numbers) else []
    if not suspects:
        return None
    shown = suspects[:3]
    as_deg = ", ".join(f"{_num(v)} rad = {_num(math.degrees(v), 3)} deg" for v in shown)
    fix = ", ".join(_num(math.degrees(v), 3) for v in shown)
    more = f" and {len(suspects) - len(shown)} more" if len(suspects) > len(shown) else ""
    values = ", ".join(_num(v) for v in shown) + more
    return cell_warning(key, "looks-like-radians", values=values, as_deg=as_deg, fix=fix + more)


# -- the seam ---------------------------------------------------------------------------


@lru_cache(maxsize=256)
def _seam_extent(
    point: tuple[sympy.Expr, sympy.Expr, sympy.Expr], lam: tuple[float, float]
) -> tuple[float, float] | None:
    """``(polyline length, bounding-box diagonal)`` of the seam in mm, or None."""
    _, points = sample_seam(point, lam)
    if len(points) < 2:
        return None
    length = float(np.linalg.norm(np.diff(points, axis=0), axis=-1).sum())
    return length, float(np.linalg.norm(np.ptp(points, axis=0)))


@lru_cache(maxsize=256)
def _alpha_warnings(alpha: sympy.Expr, lam: tuple[float, float]) -> tuple[CellWarning, ...]:
    out = []
    constant, _ = alpha.as_coeff_Add()
    if constant.is_number and abs(float(constant)) > 2 * math.pi:
        value = float(constant)
        out.append(
            cell_warning(
                "seam.alpha", "seam-angle-constant", value=_num(value),
                turns=_num(abs(value) / (2 * math.pi), 3),
            )
        )  # fmt: skip
    _, values = sample_seam((alpha,), lam) if alpha.free_symbols else (None, np.empty((0, 1)))
    if len(values) >= 2:
        span = float(np.abs(np.diff(values[:, 0])).sum())
        turns = span / (2 * math.pi)
        degree_like = turns > DEGREE_LIKE_TURNS and abs(span / 15 - round(span / 15)) < 1e-6
        if turns > TURNS_LIMIT or degree_like:
            shown = f"[{_num(lam[0])}, {_num(lam[1])}]"
            out.append(
                cell_warning(
                    "seam.alpha", "seam-angle-turns", turns=_num(turns, 3), lam=shown,
                    span=_num(span),
                )
            )  # fmt: skip
    return tuple(out)


# -- the whole cell ---------------------------------------------------------------------


def _scale_warnings(data: Mapping[str, Any], cell: Cell) -> list[CellWarning]:
    out = []
    reach = cell.robot.reach
    robot = data.get("robot")
    if isinstance(robot, Mapping) and "dh" in robot and reach < MIN_ARM_REACH:
        out.append(cell_warning("robot.dh", "arm-too-small", reach=_num(reach)))
    seam = _seam_extent(seam_point_exprs(cell.seam.coords, cell.seam.exprs), cell.seam.lam)
    if seam is not None:
        length, extent = seam
        if length < 2 * cell.process.spacing:
            out.append(
                cell_warning(
                    "seam.lam", "seam-too-short", length=_num(length),
                    spacing=_num(cell.process.spacing),
                )
            )  # fmt: skip
        base = np.asarray(cell.track.origin)[:3, 3]
        table = np.asarray(cell.table.base)[:3, 3]
        size = max(float(np.linalg.norm(table - base)), extent)
        if reach >= MIN_ARM_REACH and size < CELL_SIZE_FRACTION * reach:
            out.append(
                cell_warning("table.base", "cell-too-small", size=_num(size), reach=_num(reach))
            )
    return out


def _refine_weave(cell: Cell) -> tuple[Cell, list[CellWarning]]:
    process = cell.process
    weave = process.weave
    per = SAMPLES_PER_WAVELENGTH
    if weave.amplitude <= 0 or weave.wavelength >= per * process.spacing:
        return cell, []
    refined = weave.wavelength / per
    warning = cell_warning(
        "process.spacing", "weave-aliasing", wavelength=_num(weave.wavelength), per=per,
        spacing=_num(process.spacing), refined=_num(refined, 6),
    )  # fmt: skip
    return replace(cell, process=replace(process, spacing=refined)), [warning]


def load_warnings(data: Mapping[str, Any], cell: Cell) -> Cell:
    """``cell`` with :attr:`Cell.warnings` set from the checks on ``data`` (the file's
    values as parsed TOML) and on the resolved cell; a weave that would alias gets the
    refined spacing (``weave-aliasing``)."""
    found: list[CellWarning] = []
    for key, numbers, kind in _degree_values(data):
        warning = _radian_warning(key, numbers, kind)
        if warning is not None:
            found.append(warning)
    if cell.seam.coords == "cylindrical":  # a Cartesian seam has no angle of its own
        found += [copy(w) for w in _alpha_warnings(cell.seam.alpha, cell.seam.lam)]
    found += _scale_warnings(data, cell)
    cell, weave = _refine_weave(cell)
    found += weave
    for warning in found:
        warning.source = cell.source
    return replace(cell, warnings=tuple(found))
