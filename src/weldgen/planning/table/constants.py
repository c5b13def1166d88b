"""The table's cell constants (eqs. 14-15): from the cell's DH rows to the kernel inputs.

Public names: :class:`TableConstants` (``C0, C1, C2`` of ``Torg_R_Tbl(q) = C0 Rz(q_a) C1
Rz(q_b) C2``), :class:`TableTransforms` (``T0, T1, T2`` of ``prod_i A_i(q) = T0 Rz(q_a) T1
Rz(q_b) T2``), :func:`table_constants`, :func:`table_transforms`, :func:`kernel_constants`,
:func:`q_fixed_of`, :func:`full_joint_vector`, :func:`table_fk`. The factors are defined
in docs/table.md, "Factoring the table".
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ...cell import Table
from ...errors import TableError
from ...geometry.arrays import FloatArray
from ...geometry.dh import dh_chain, dh_link
from ...geometry.rigid import homogeneous, rot_x, rot_z

__all__ = [
    "TableConstants",
    "TableTransforms",
    "full_joint_vector",
    "kernel_constants",
    "q_fixed_of",
    "table_constants",
    "table_fk",
    "table_transforms",
]


@dataclass(frozen=True)
class TableConstants:
    """Constant factors of ``Torg_R_Tbl = C0 Rz(q_a) C1 Rz(q_b) C2`` (3x3 each).

    ``a < b`` are the 0-based indices of the two free joints.
    """

    C0: FloatArray
    C1: FloatArray
    C2: FloatArray
    a: int
    b: int


@dataclass(frozen=True)
class TableTransforms:
    """Constant factors of ``prod_i A_i(q) = T0 Rz(q_a) T1 Rz(q_b) T2`` (rigid 4x4, mm).

    ``a < b`` are the 0-based indices of the two free joints; the rotation blocks of
    ``T0, T1, T2`` are ``C0, C1, C2`` of :func:`table_constants`.
    """

    T0: FloatArray
    T1: FloatArray
    T2: FloatArray
    a: int
    b: int


def q_fixed_of(table: Table) -> tuple[float | None, ...]:
    """Per table joint: its fixed value (rad, offset excluded), or None for a free joint."""
    return tuple(table.fixed.get(j) for j in range(1, table.n_joints + 1))


def _free_pair(table: Table) -> tuple[tuple[float | None, ...], int, int]:
    """:func:`q_fixed_of` and the indices ``a < b`` of the two free joints.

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
    return q_fixed, free[0] - 1, free[1] - 1


def _fold(
    table: Table,
    size: int,
    at_free: tuple[Callable[[float], FloatArray], Callable[[float, float, float], FloatArray]],
    at_fixed: Callable[[float, float, float, float, float], list[FloatArray]],
) -> tuple[list[FloatArray], int, int]:
    """The three constant factors of the table's chain (docs/table.md), multiplied left
    to right from the identity (``size`` x ``size``): a free joint closes one factor with
    ``at_free[0](offset)`` and opens the next with ``at_free[1](alpha, a, d)``; a fixed joint
    at ``q`` multiplies in the factors ``at_fixed(q, alpha, a, d, offset)``, in order.

    Raises
    ------
    TableError
        The table does not have exactly two free joints.
    """
    q_fixed, a, b = _free_pair(table)
    close, open_next = at_free
    mats = [np.eye(size), np.eye(size), np.eye(size)]
    seg = 0
    for (alpha, a_i, d_i, offset), q in zip(table.dh.tolist(), q_fixed, strict=True):
        if q is None:  # a free joint closes one factor and opens the next
            mats[seg] = mats[seg] @ close(offset)
            seg += 1
            mats[seg] = mats[seg] @ open_next(alpha, a_i, d_i)
        else:
            for factor in at_fixed(float(q), alpha, a_i, d_i, offset):
                mats[seg] = mats[seg] @ factor
    return mats, a, b


def table_constants(table: Table) -> TableConstants:
    """``C0, C1, C2`` of ``Torg_R_Tbl(q) = C0 Rz(q_a) C1 Rz(q_b) C2`` (docs/table.md), 3x3.

    Raises
    ------
    TableError
        The table does not have exactly two free joints.
    """
    (C0, C1, C2), a, b = _fold(
        table,
        3,
        (rot_z, lambda alpha, _a, _d: rot_x(alpha)),
        lambda q, alpha, _a, _d, offset: [rot_z(q + offset), rot_x(alpha)],
    )
    return TableConstants(C0, C1, C2, a, b)


def table_transforms(table: Table) -> TableTransforms:
    """``T0, T1, T2`` of ``prod_i A_i(q) = T0 Rz(q_a) T1 Rz(q_b) T2`` (docs/table.md),
    rigid 4x4, mm: the fixed joints and the DH offsets folded in.

    Raises
    ------
    TableError
        The table does not have exactly two free joints.
    """
    (T0, T1, T2), a, b = _fold(
        table,
        4,
        (
            lambda offset: homogeneous(rot_z(offset)),
            lambda alpha, a_i, d_i: dh_link(0.0, alpha, a_i, d_i, 0.0),
        ),
        lambda q, alpha, a_i, d_i, offset: [dh_link(q, alpha, a_i, d_i, offset)],
    )
    return TableTransforms(T0, T1, T2, a, b)


def full_joint_vector(
    q_fixed: tuple[float | None, ...], qa: FloatArray, qb: FloatArray
) -> FloatArray:
    """All table joints ``(..., K)``, rad: the fixed values, ``qa`` and ``qb`` (broadcast
    together) in the two free joints' places (the ``None`` entries of ``q_fixed``)."""
    qa, qb = np.broadcast_arrays(np.asarray(qa, float), np.asarray(qb, float))
    a, b = (i for i, q in enumerate(q_fixed) if q is None)
    columns = [np.full(qa.shape, 0.0 if q is None else q) for q in q_fixed]
    columns[a], columns[b] = qa, qb
    return np.stack(columns, axis=-1)


def kernel_constants(table: Table, consts: TableConstants) -> list[FloatArray]:
    """The cell-constant inputs ``O_R_Torg, C0, C1, C2, Tbl_R_Part`` (3x3 each) that the
    kernels ``table_branches`` and ``table_free_qb`` take before the sur frames."""
    return [
        np.ascontiguousarray(table.base[:3, :3], dtype=float),
        consts.C0, consts.C1, consts.C2,
        np.ascontiguousarray(table.part[:3, :3], dtype=float),
    ]  # fmt: skip


def table_fk(table: Table, q: FloatArray) -> FloatArray:
    """``O_T_Tbl = O_T_Torg prod_i A_i(q_i)`` (:func:`weldgen.geometry.dh.dh_chain`), shape
    ``(..., 4, 4)``, mm; the product is taken left to right from ``O_T_Torg``.

    Parameters
    ----------
    q : (..., K)
        Every table joint (fixed ones included), rad.

    Returns
    -------
    numpy.ndarray, shape (..., 4, 4)
        The table top in O, mm.
    """
    return dh_chain(q, table.dh, base=table.base)
