"""The down-hand positioner table at run time (Section II eqs. 14-15, Section V).

For every sample the table turns the part so that the outward surface normal at the
weld point points up (world ``+z``, down-hand welding).  The closed forms are the
generated kernels of group ``table`` (``derive/table.py``): ``table_downhand`` gives
both branches, ``table_free_qb`` the free-angle variant, ``table_psi`` the remaining
rotation ``psi`` of the sur frame about world z.

Branch and continuity rule (docs/conventions.md, "Table branch and continuity")
------------------------------------------------------------------------------
The reference before the first sample is the zero position ``q_a = q_b = 0``.  At each
sample, in order:

1. if the reference ``q_b`` (the previous sample's; 0 at the start) still solves
   eq. 15 to ``FREE_TOL`` it is kept, and ``q_a`` follows from ``table_free_qb``.  This
   is how the table's own singularity (normal along the ``q_b`` (roll) axis,
   ``A^2 + B^2 = 0``, ``q_b`` free) is crossed: the free angle keeps its value;
2. otherwise the branch whose joints are nearest the reference (least sum of squared
   wrapped differences) is taken, each angle moved from the reference by its wrapped
   difference, so the joints are continuous: a crossing of 180 = -180 deg is no jump;
3. where ``v_x^2 + v_y^2 <= AXIS_TOL`` (the ``q_a`` axis carries the normal) ``q_a`` is
   free as well and keeps the reference value.

Outputs are given wrapped to ``(-pi, pi]`` and unwrapped (continuous).  The table
forward kinematics is then recomputed numerically from the DH rows; a sample whose
normal misses world ``+z`` by more than ``DOWNHAND_TOL`` (the normal cannot be made
vertical) is an error naming the samples and the angle.  NumPy only (the table
constants come from the NumPy helpers of ``weldgen_derive.table``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Final

import numpy as np
from numpy.typing import NDArray
from weldgen_derive.table import TableConstants
from weldgen_derive.table import full_joint_vector as _full_joint_vector
from weldgen_derive.table import table_constants as _derived_constants

from .cell import Table
from .geometry_errors import TableError, TableUnreachableError
from .kernels import KernelLibrary

__all__ = [
    "AXIS_TOL",
    "DOWNHAND_TOL",
    "FREE_TOL",
    "TableConstants",
    "TableMotion",
    "downhand_error",
    "q_fixed_of",
    "solve_table",
    "table_constants",
    "table_fk",
    "wrap_angle",
]

FloatArray = NDArray[np.float64]

#: A kept ``q_b`` is used while ``|A cos q_b + B sin q_b + D|`` (eq. 15) is at most this.
FREE_TOL: Final = 1e-13
#: ``q_a`` is free where ``v_x^2 + v_y^2`` (the normal off the ``q_a`` axis) is at most this.
AXIS_TOL: Final = 1e-24
#: Largest accepted angle between the normal and world +z, rad.
DOWNHAND_TOL: Final = 1e-9


def wrap_angle(x: FloatArray) -> FloatArray:
    """Angles to ``(-pi, pi]``, rad."""
    return -((-np.asarray(x, dtype=float) + np.pi) % (2 * np.pi) - np.pi)


def _wrap1(x: float) -> float:
    return -((-x + math.pi) % (2 * math.pi) - math.pi)


def q_fixed_of(table: Table) -> tuple[float | None, ...]:
    """Per table joint: its fixed value (rad), or None for a free joint."""
    return tuple(table.fixed.get(j) for j in range(1, table.n_joints + 1))


def table_constants(table: Table) -> TableConstants:
    """``C0, C1, C2`` of ``Torg_R_Tbl(q) = C0 Rz(q_a) C1 Rz(q_b) C2`` (3x3 each).

    NumPy, from :func:`weldgen_derive.table.table_constants` (``a < b`` are the 0-based
    indices of the two free joints).

    Raises
    ------
    TableError
        The table does not have exactly two free joints.
    """
    q_fixed = q_fixed_of(table)
    free = [i + 1 for i, q in enumerate(q_fixed) if q is None]
    if len(free) != 2:
        raise TableError(
            f"[table] dh, fixed: the down-hand table needs exactly two free joints, this one "
            f"has {len(free)} (joints {free} of {table.n_joints} are free); hold the others "
            "fixed with [table] fixed"
        )
    return _derived_constants(table.dh.tolist(), q_fixed)


def table_fk(table: Table, q: FloatArray) -> FloatArray:
    """``O_T_Tbl = O_T_Torg prod_i A_i(q_i)`` (standard DH), shape ``(..., 4, 4)``, mm.

    Parameters
    ----------
    q : (..., K)
        Every table joint (fixed ones included), rad.
    """
    q = np.asarray(q, dtype=float)
    T = np.broadcast_to(np.asarray(table.base, dtype=float), (*q.shape[:-1], 4, 4))
    for i, (alpha, a, d, offset) in enumerate(table.dh):
        th = q[..., i] + offset
        ct, st, ca, sa = np.cos(th), np.sin(th), math.cos(alpha), math.sin(alpha)
        A = np.zeros((*th.shape, 4, 4))
        A[..., 0, 0], A[..., 0, 1], A[..., 0, 2], A[..., 0, 3] = ct, -st * ca, st * sa, a * ct
        A[..., 1, 0], A[..., 1, 1], A[..., 1, 2], A[..., 1, 3] = st, ct * ca, -ct * sa, a * st
        A[..., 2, 1], A[..., 2, 2], A[..., 2, 3] = sa, ca, d
        A[..., 3, 3] = 1.0
        T = T @ A
    return T


@dataclass(frozen=True, eq=False)
class TableMotion:
    """Table joints along a seam (arrays read-only; N samples, K joints).

    Attributes
    ----------
    q : (N, K)
        Every table joint (fixed ones included), rad, wrapped to ``(-pi, pi]``.
    q_unwrapped : (N, K)
        The same, continuous along the seam (no 2 pi jumps), rad.
    psi : (N,)
        Rotation of the sur frame about world z (eq. 14), rad, in ``(-pi, pi]``.
    branch : (N,) int8
        ``0``: branch ``sigma = +1`` of ``table_downhand``; ``1``: ``sigma = -1``;
        ``-1``: the previous ``q_b`` was kept (free angle, or no roll needed).
    O_T_Tbl : (N, 4, 4)
        Table-top frame in the world, ``O_T_Torg prod A_i(q_i)``, mm.
    """

    q: FloatArray
    q_unwrapped: FloatArray
    psi: FloatArray
    branch: NDArray[np.int8]
    O_T_Tbl: FloatArray


def _cell_inputs(table: Table, consts: TableConstants) -> list[FloatArray]:
    """The shared kernel inputs ``O_R_Torg, C0, C1, C2, Tbl_R_Part``."""
    return [
        np.ascontiguousarray(table.base[:3, :3], dtype=float),
        consts.C0, consts.C1, consts.C2,
        np.ascontiguousarray(table.part[:3, :3], dtype=float),
    ]  # fmt: skip


def _continuous_joints(
    lib: KernelLibrary, shared: list[FloatArray], R_part_sur: FloatArray
) -> tuple[FloatArray, FloatArray, NDArray[np.int8]]:
    """``(q_a, q_b, branch)`` along the seam by the continuity rule of the module docstring."""
    qa2, qb2, _psi2, abd, _ab2, _disc, axis2 = lib.table_downhand(*shared, R_part_sur)
    n = R_part_sur.shape[0]
    qa, qb = np.zeros(n), np.zeros(n)
    branch = np.full(n, -1, dtype=np.int8)
    ref = [0.0, 0.0]  # (q_a, q_b) of the previous sample, unwrapped
    pending: list[int] = []  # kept q_b, q_a not yet computed

    def flush() -> None:
        if not pending:
            return
        idx = np.array(pending)
        f_qa, _f_psi, f_axis, _f_res = lib.table_free_qb(*shared, R_part_sur[idx], qb[idx])
        for j, a, axis in zip(idx, f_qa.tolist(), f_axis.tolist(), strict=True):
            if axis > AXIS_TOL:
                ref[0] += _wrap1(a - ref[0])
            qa[j] = ref[0]
        pending.clear()

    for i, ((A, B, D), a_k, b_k, ax_k) in enumerate(
        zip(abd.tolist(), qa2.tolist(), qb2.tolist(), axis2.tolist(), strict=True)
    ):
        if abs(A * math.cos(ref[1]) + B * math.sin(ref[1]) + D) <= FREE_TOL:
            qb[i] = ref[1]
            pending.append(i)
            continue
        flush()
        best: tuple[float, int, float, float] | None = None
        for k in (0, 1):
            if not (math.isfinite(a_k[k]) and math.isfinite(b_k[k])):
                continue
            da = 0.0 if ax_k[k] <= AXIS_TOL else _wrap1(a_k[k] - ref[0])
            db = _wrap1(b_k[k] - ref[1])
            cost = da * da + db * db
            if best is None or cost < best[0]:
                best = (cost, k, da, db)
        if best is None:  # nothing finite: hold the table (flagged by the down-hand check)
            qb[i] = ref[1]
            pending.append(i)
            continue
        _, k, da, db = best
        ref[0] += da
        ref[1] += db
        qa[i], qb[i], branch[i] = ref[0], ref[1], k
    flush()
    return qa, qb, branch


def _ranges(idx: NDArray[np.intp], limit: int = 3) -> str:
    """``"3..7, 12, 20..25"`` for sorted sample indices (at most ``limit`` runs)."""
    runs: list[tuple[int, int]] = []
    for i in idx.tolist():
        if runs and i == runs[-1][1] + 1:
            runs[-1] = (runs[-1][0], i)
        else:
            runs.append((i, i))
    text = ", ".join(f"{a}" if a == b else f"{a}..{b}" for a, b in runs[:limit])
    return text + (", ..." if len(runs) > limit else "")


def downhand_error(O_R_Part: FloatArray, normal_part: FloatArray) -> FloatArray:
    """Angle (rad) between the world normal ``O_R_Part a`` and world +z, shape (N,)."""
    a = np.einsum("nij,nj->ni", O_R_Part, normal_part)
    return np.arctan2(np.hypot(a[:, 0], a[:, 1]), a[:, 2])


def solve_table(
    table: Table, R_part_sur: FloatArray, lib: KernelLibrary, *, lam: FloatArray | None = None
) -> TableMotion:
    """Table joints that make every sample down-hand, continuous along the seam.

    Parameters
    ----------
    table
        The cell's table: base ``O_T_Torg``, DH rows, fixed joints, ``Tbl_T_Part``.
    R_part_sur : (N, 3, 3)
        Sur frames ``[n_sur o_sur a_sur]`` in the part frame, in seam order.
    lib
        The built-in kernels (group ``table``).
    lam : (N,), optional
        Seam parameters, only to name the samples in error messages.

    Returns
    -------
    TableMotion

    Raises
    ------
    TableError
        Not exactly two free joints.
    TableUnreachableError
        At some samples no joint values make the normal vertical (eq. 14).
    """
    consts = table_constants(table)
    shared = _cell_inputs(table, consts)
    R_part_sur = np.ascontiguousarray(R_part_sur, dtype=float)
    qa, qb, branch = _continuous_joints(lib, shared, R_part_sur)
    n = R_part_sur.shape[0]
    q = _full_joint_vector(q_fixed_of(table), qa, qb)
    (psi,) = lib.table_psi(*shared, R_part_sur, qa, qb)
    O_T_Tbl = table_fk(table, q)
    miss = downhand_error(O_T_Tbl[:, :3, :3] @ table.part[:3, :3], R_part_sur[..., 2])
    bad = np.flatnonzero(~(miss <= DOWNHAND_TOL))
    if bad.size:
        where = "" if lam is None else f", lam {lam[bad[0]]:.6g}..{lam[bad[-1]]:.6g}"
        raise TableUnreachableError(
            f"[table]: the table cannot make the surface normal vertical (down-hand) at "
            f"{bad.size} of {n} samples (i = {_ranges(bad)}{where}): the normal misses world "
            f"+z by up to {np.degrees(np.nanmax(miss[bad])):.6g} deg; change [table] base, "
            "[table] part or the table's DH rows",
            samples=tuple(bad.tolist()),
            miss=float(np.nanmax(miss[bad])),
        )
    return TableMotion(
        q=_frozen(wrap_angle(q)),
        q_unwrapped=_frozen(q),
        psi=_frozen(wrap_angle(psi)),
        branch=_frozen_int(branch),
        O_T_Tbl=_frozen(O_T_Tbl),
    )


def _frozen(a: FloatArray) -> FloatArray:
    a = np.ascontiguousarray(a, dtype=float)
    a.setflags(write=False)
    return a


def _frozen_int(a: NDArray[np.int8]) -> NDArray[np.int8]:
    a = np.ascontiguousarray(a)
    a.setflags(write=False)
    return a
