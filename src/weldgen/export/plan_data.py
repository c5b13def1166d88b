"""A plan folder read back for export: ``cell.json`` + ``trajectory.csv`` (CONTRACT.md).

Only these two files are needed. Columns are checked by name, so extra columns
(``reachable`` and any later extension) are harmless; the optional ``clearance.csv``
(the smallest distance between the bodies per sample, mm) is read when present.
:func:`read_clearance` reads ``report.json``'s optional ``clearance`` section for the
view. Units as in the files: mm, rad, s.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ExportError
from .cell_geometry import CellGeometry, read_cell_json

__all__ = ["PlanData", "read_clearance", "read_plan"]

_NEEDED = (
    "i",
    "t",
    "s",
    "lam",
    "track_d",
    "q1",
    "q2",
    "q3",
    "q4",
    "q5",
    "q6",
    "part_x",
    "part_y",
    "part_z",
    "part_nx",
    "part_ny",
    "part_nz",
    "world_x",
    "world_y",
    "world_z",
)


@dataclass(frozen=True, eq=False)
class PlanData:
    """A plan, N samples.

    Attributes
    ----------
    geometry : CellGeometry
        From ``cell.json``.
    t, s, lam : (N,)
        Time (s), arc length (mm), seam parameter.
    table_q : (N, K)
        Every table joint, fixed ones included, rad (continuous).
    track_d : (N,)
        Track position, mm.
    q : (N, 6)
        Arm joints, rad (continuous).
    part_point, part_normal : (N, 3)
        Weld point (mm) and unit surface normal, part frame.
    world_point : (N, 3)
        Weld point in O, mm.
    reachable : (N,) bool
        False for rows planned with ``--allow-unreachable`` out of reach.
    source : str
        The plan folder.
    clearance : (N,) or None
        The smallest distance between the bodies that must not touch, per sample, mm
        (``clearance.csv``'s ``clearance`` column); None for a plan without it.
    """

    geometry: CellGeometry
    t: np.ndarray
    s: np.ndarray
    lam: np.ndarray
    table_q: np.ndarray
    track_d: np.ndarray
    q: np.ndarray
    part_point: np.ndarray
    part_normal: np.ndarray
    world_point: np.ndarray
    reachable: np.ndarray
    source: str
    clearance: np.ndarray | None = None

    @property
    def n(self) -> int:
        """Number of samples N."""
        return int(self.t.shape[0])

    @property
    def table_free_q(self) -> np.ndarray:
        """The moving table joints (``geometry.table_free`` order), (N, F), rad."""
        return self.table_q[:, [j - 1 for j in self.geometry.table_free]]


def _read_csv(path: Path) -> tuple[list[str], list[list[str]]]:
    """The header row and the sample rows (text) of a CSV file."""
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except (OSError, UnicodeDecodeError) as exc:
        reason = getattr(exc, "strerror", None) or str(exc)
        raise ExportError(f"cannot read {path} ({reason})") from None
    if not rows:
        raise ExportError(f"{path}: empty file; expected a header row and samples")
    return rows[0], rows[1:]


def _columns(
    path: Path, header: list[str], body: list[list[str]], names: tuple[str, ...]
) -> dict[str, np.ndarray]:
    """The columns ``names`` of the rows read from ``path`` as finite floats (N,) each."""
    missing = [n for n in names if n not in header]
    if missing:
        raise ExportError(f"{path}: missing column(s) {', '.join(missing)}")
    if not body:
        raise ExportError(f"{path}: no samples")
    out: dict[str, np.ndarray] = {}
    for name in names:
        k = header.index(name)
        values = np.empty(len(body))
        for r, row in enumerate(body):
            try:
                values[r] = float(row[k])
            except (IndexError, ValueError):
                cell = row[k] if k < len(row) else "nothing"
                raise ExportError(
                    f"{path}: row {r + 1}, column {name}: expected a number, got {cell[:40]!r}"
                ) from None
            if not math.isfinite(values[r]):
                raise ExportError(f"{path}: row {r + 1}, column {name}: not a finite number")
        out[name] = values
    return out


def read_plan(folder: Path) -> PlanData:
    """Read a plan folder written by ``weldgen plan``.

    Raises
    ------
    ExportError
        The folder, ``cell.json`` or ``trajectory.csv`` is missing or unreadable, a column
        is missing or not numeric, the table joint columns do not match ``cell.json``, or
        ``t`` does not increase.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise ExportError(f"{folder}: not a plan folder (give the -o folder of weldgen plan)")
    geometry = read_cell_json(folder / "cell.json")
    K = geometry.n_table
    table_names = tuple(f"tbl_q{k + 1}" for k in range(K))
    csv_path = folder / "trajectory.csv"
    header, body = _read_csv(csv_path)
    cols = _columns(csv_path, header, body, _NEEDED + table_names)
    extra_tbl = [h for h in header if h.startswith("tbl_q") and h not in table_names]
    if extra_tbl:
        raise ExportError(
            f"{csv_path}: columns {', '.join(extra_tbl)} but cell.json has {K} table joint(s)"
        )
    reachable = np.ones(len(cols["t"]), dtype=bool)
    if "reachable" in header:
        reachable = _columns(csv_path, header, body, ("reachable",))["reachable"] != 0
    clearance = None
    clearance_path = folder / "clearance.csv"
    if clearance_path.is_file():
        c_header, c_body = _read_csv(clearance_path)
        clearance = _columns(clearance_path, c_header, c_body, ("clearance",))["clearance"]
        if len(clearance) != len(cols["t"]):
            raise ExportError(
                f"{clearance_path}: {len(clearance)} rows but trajectory.csv has {len(cols['t'])}"
            )
    t = cols["t"]
    if len(t) > 1 and not (np.diff(t) > 0).all():
        raise ExportError(f"{csv_path}: column t must increase from row to row")

    def stack(*names: str) -> np.ndarray:
        return np.stack([cols[n] for n in names], axis=-1)

    return PlanData(
        geometry=geometry,
        t=t,
        s=cols["s"],
        lam=cols["lam"],
        table_q=stack(*table_names),
        track_d=cols["track_d"],
        q=stack("q1", "q2", "q3", "q4", "q5", "q6"),
        part_point=stack("part_x", "part_y", "part_z"),
        part_normal=stack("part_nx", "part_ny", "part_nz"),
        world_point=stack("world_x", "world_y", "world_z"),
        reachable=reachable,
        source=str(folder),
        clearance=clearance,
    )


def _pair(value: Any, where: str) -> list[str]:
    ok = isinstance(value, list) and len(value) == 2
    if not (ok and all(isinstance(v, str) for v in value)):
        raise ExportError(f"{where}: expected two body names, got {str(value)[:60]}")
    return list(value)


def _finite(value: Any, where: str) -> float:
    number = isinstance(value, int | float) and not isinstance(value, bool)
    if not (number and math.isfinite(value)):
        raise ExportError(f"{where}: expected a finite number, got {str(value)[:60]}")
    return float(value)


def _too_close(run: Any, where: str) -> dict[str, Any]:
    """One stretch of ``too_close``, checked."""
    try:
        s0, s1 = (_finite(v, f"{where}.s") for v in run["s"])
        return {
            "pair": _pair(run["pair"], f"{where}.pair"),
            "first": int(run["first"]),
            "last": int(run["last"]),
            "s": [s0, s1],
            "min_distance": _finite(run["min_distance"], f"{where}.min_distance"),
            "sample": int(run["sample"]),
        }
    except (KeyError, TypeError, ValueError) as exc:
        raise ExportError(f"{where}: malformed ({type(exc).__name__}: {exc})") from None


def read_clearance(folder: Path) -> dict[str, Any] | None:
    """The ``clearance`` section of a plan folder's ``report.json``, checked, as the view
    uses it: ``margin`` (mm), ``minimum`` (``distance``, ``pair``, ``sample``, ``s``, or
    None) and ``too_close``, a list of ``{pair, first, last, s: [s0, s1], min_distance,
    sample}``. None when ``report.json`` or its section is missing (an older plan).

    Raises
    ------
    ExportError
        ``report.json`` is not JSON, or the section lacks a key or has a wrong value.
    """
    path = Path(folder) / "report.json"
    if not path.is_file():
        return None
    try:
        report = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ExportError(f"cannot read {path} ({exc})") from None
    section = report.get("clearance") if isinstance(report, dict) else None
    if section is None:
        return None
    where = f"{path}: clearance"
    try:
        margin = _finite(section["margin"], f"{where}.margin")
        minimum = section.get("minimum")
        if minimum is not None:
            minimum = {
                "distance": _finite(minimum["distance"], f"{where}.minimum.distance"),
                "pair": _pair(minimum["pair"], f"{where}.minimum.pair"),
                "sample": int(minimum["sample"]),
                "s": _finite(minimum["s"], f"{where}.minimum.s"),
            }
        runs = section.get("too_close", [])
        if not isinstance(runs, list):
            raise ExportError(f"{where}.too_close: expected a list")
        too_close = [_too_close(run, f"{where}.too_close[{k}]") for k, run in enumerate(runs)]
    except (KeyError, TypeError, ValueError) as exc:
        raise ExportError(f"{where}: malformed ({type(exc).__name__}: {exc})") from None
    return {"margin": margin, "minimum": minimum, "too_close": too_close}
