"""Shared helpers of the Step 1 tests: a per-session cell cache and the tests' own geometry.

Everything that judges the runtime here is plain NumPy (plus SymPy ``lambdify`` of the
cell's own expressions) and never calls weldgen's kinematics.
"""

from __future__ import annotations

import atexit
import shutil
import tempfile
from collections.abc import Callable
from functools import cache
from pathlib import Path

import numpy as np
import sympy as sp

from tests.support.dh_reference import chain
from weldgen.cell import Cell, loads_cell

#: The paper's skewed pipe and spiral seam (eqs. 51-53).
SPIRAL = {
    "surface": "r - (z - 1000)**2/100**2 - 100",
    "r": "(lam - 1000)**2/100**2 + 100",
    "alpha": "2*pi/2000*lam",
    "z": "lam",
    "lam": "[0, 2000]",
}

#: Layout for the spiral: the Section V table (default base at x = 1500), the pipe
#: mounted with its axis horizontal in the table top (``rpy_deg = [0, -90, 0]``:
#: part x -> Tbl z) and 200 mm above it.  The normal at lam = 1000 (alpha = pi,
#: z = 1000) is part -x = Tbl -z, the table's -roll axis, so the pitch theta2 passes
#: 180 deg = -180 deg there.
SPIRAL_LAYOUT = "part = { xyz = [0, 0, 200], rpy_deg = [0, -90, 0] }"


def cell_toml(seam: dict[str, str], table: str = SPIRAL_LAYOUT, extra: str = "") -> str:
    return (
        f'[table]\n{table}\n[part]\nsurface = "{seam["surface"]}"\n'
        f'[seam]\nr = "{seam["r"]}"\nalpha = "{seam["alpha"]}"\nz = "{seam["z"]}"\n'
        f"lam = {seam['lam']}\n{extra}"
    )


def make_cell(seam: dict[str, str] = SPIRAL, table: str = SPIRAL_LAYOUT, extra: str = "") -> Cell:
    return loads_cell(cell_toml(seam, table, extra))


@cache
def cell_cache() -> Path:
    """One temporary WELDGEN_CACHE_DIR for the whole test session (removed at exit)."""
    path = Path(tempfile.mkdtemp(prefix="weldgen-test-cells-"))
    atexit.register(shutil.rmtree, path, ignore_errors=True)
    return path


# ------------------------------------------------------------ the tests' own geometry


def O_T_part(cell: Cell, q: np.ndarray) -> np.ndarray:
    """``O_T_Torg prod(table DH) Tbl_T_Part`` from the cell's numbers, (N, 4, 4)."""
    return cell.table.base @ chain(q, np.asarray(cell.table.dh, dtype=float)) @ cell.table.part


def surface_fn(cell: Cell) -> Callable[[np.ndarray], np.ndarray]:
    """``surf`` at Cartesian part-frame points (N, 3), azimuth from ``arctan2``."""
    r, alpha, z = sp.symbols("r alpha z", real=True)
    f = sp.lambdify((r, alpha, z), cell.part.surface, modules="numpy")

    def value(p: np.ndarray, alpha_ref: np.ndarray | None = None) -> np.ndarray:
        a = np.arctan2(p[:, 1], p[:, 0])
        if alpha_ref is not None:
            a = alpha_ref + np.angle(np.exp(1j * (a - alpha_ref)))
        return np.broadcast_to(f(np.hypot(p[:, 0], p[:, 1]), a, p[:, 2]), p.shape[:1])

    return value


def seam_fn(cell: Cell) -> Callable[[np.ndarray], np.ndarray]:
    """Eq. 6 from the cell's expressions: points (N, 3) at ``lam`` (N,)."""
    lam = sp.Symbol("lam", real=True)
    f = sp.lambdify(lam, [cell.seam.r, cell.seam.alpha, cell.seam.z], modules="numpy")

    def point(x: np.ndarray) -> np.ndarray:
        r, a, z = (np.broadcast_to(v, x.shape) for v in f(x))
        return np.stack([r * np.cos(a), r * np.sin(a), z], -1)

    return point


def fd_gradient(value: Callable, p: np.ndarray, h: float = 1e-4) -> np.ndarray:
    """Fourth-order central-difference gradient of ``value`` at points (N, 3)."""
    cols = []
    for e in np.eye(3):
        s = h * e
        cols.append((-value(p + 2 * s) + 8 * value(p + s) - 8 * value(p - s) + value(p - 2 * s))
                    / (12 * h))  # fmt: skip
    return np.stack(cols, -1)


def angle_to_up(v: np.ndarray) -> np.ndarray:
    """Angle (rad) between vectors (N, 3) and +z, well conditioned near 0."""
    return np.arctan2(np.hypot(v[:, 0], v[:, 1]), v[:, 2])
