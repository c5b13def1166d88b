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

from .angles import unwrap, wrap_angle, wrapped_step
from .cell import Table
from .dh import dh_chain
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
    """``O_T_Tbl = O_T_Torg prod_i A_i(q_i)`` (standard DH, :func:`weldgen.dh.dh_chain`),
    shape ``(..., 4, 4)``, mm; the product is taken left to right from ``O_T_Torg``.

    Parameters
    ----------
    q : (..., K)
        Every table joint (fixed ones included), rad.
    """
    return dh_chain(q, table.dh, base=table.base)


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
    """``(q_a, q_b, branch)`` along the seam by the continuity rule of the module docstring.

    Vectorised where the rule is a plain choice between the two branches (steps 2 of the
    rule at every sample); from the first sample where step 1 or 3 applies, or a
    branch is not finite, the rule is followed sample by sample (:func:`_follow`).
    """
    qa2, qb2, _psi2, abd, _ab2, _disc, axis2 = lib.table_downhand(*shared, R_part_sur)
    n = R_part_sur.shape[0]
    qa, qb = np.zeros(n), np.zeros(n)
    branch = np.full(n, -1, dtype=np.int8)
    if n == 0:
        return qa, qb, branch
    i, ref = 0, (0.0, 0.0)
    while i < n:
        stop = i + _choose_branches(qa2[i:], qb2[i:], abd[i:], axis2[i:], ref, i, qa, qb, branch)
        if stop == n:
            break
        if stop > i:
            ref = (float(qa[stop - 1]), float(qb[stop - 1]))
        both = (qa2, qb2, abd, axis2)
        i, ref = _follow(lib, shared, R_part_sur, both, qa, qb, branch, stop, ref)
    return qa, qb, branch


def _choose_branches(
    qa2: FloatArray,
    qb2: FloatArray,
    abd: FloatArray,
    axis2: FloatArray,
    ref: tuple[float, float],
    at: int,
    qa: FloatArray,
    qb: FloatArray,
    branch: NDArray[np.int8],
) -> int:
    """Step 2 of the rule for a stretch of samples at once; returns how far it holds.

    With both branches finite and ``q_a`` not free, the branch nearest the previous
    sample's choice is a map of the previous branch, one of: keep, swap, or a fixed
    branch. The choices then follow from the last fixed map and the parity of the swaps
    since (a scan, no Python loop). ``qa2 ...`` start at sample ``at``, ``ref`` holds the
    unwrapped joints before it; fills ``qa, qb, branch`` from ``at`` on and returns the
    number of samples before the first where the plain choice is not the rule (the kept
    ``q_b`` still solves eq. 15, ``q_a`` is free, a branch is not finite).
    """
    n = qa2.shape[0]
    finite = np.isfinite(qa2) & np.isfinite(qb2)
    regular = finite.all(axis=1) & (axis2 > AXIS_TOL).all(axis=1)
    stop = n if regular.all() else int(np.argmin(regular))
    if stop == 0:
        return 0
    a, b = qa2[:stop], qb2[:stop]
    # cost[i, k_prev, k] from branch k_prev at sample i - 1 to branch k at sample i
    da = wrapped_step(a[1:, None, :] - a[:-1, :, None])
    db = wrapped_step(b[1:, None, :] - b[:-1, :, None])
    nxt = ((da * da + db * db)[..., 1] < (da * da + db * db)[..., 0]).astype(np.int8)
    c0 = wrap_angle(a[0] - ref[0]) ** 2 + wrap_angle(b[0] - ref[1]) ** 2  # from the reference
    first = np.int8(1 if c0[1] < c0[0] else 0)
    fixed = np.concatenate(([True], nxt[:, 0] == nxt[:, 1]))
    fixed_to = np.concatenate(([first], nxt[:, 0]))
    swap = np.concatenate(([0], ((nxt[:, 0] == 1) & (nxt[:, 1] == 0)).astype(np.int64)))
    last = np.maximum.accumulate(np.where(fixed, np.arange(stop), 0))
    turns = np.cumsum(swap)
    k = (fixed_to[last] ^ ((turns - turns[last]) & 1)).astype(np.int8)
    rows = np.arange(stop)
    ak, bk = a[rows, k], b[rows, k]
    out = slice(at, at + stop)
    qa[out], qb[out], branch[out] = unwrap(ak, ref[0]), unwrap(bk, ref[1]), k
    # Step 1: where the previous q_b (the reference before the first) still solves eq. 15.
    ref_b = np.concatenate(([ref[1]], qb[at : at + stop - 1]))
    A, B, D = abd[:stop, 0], abd[:stop, 1], abd[:stop, 2]
    kept = np.abs(A * np.cos(ref_b) + B * np.sin(ref_b) + D) <= FREE_TOL
    return int(np.argmax(kept)) if kept.any() else stop


def _follow(
    lib: KernelLibrary,
    shared: list[FloatArray],
    R_part_sur: FloatArray,
    both: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
    qa: FloatArray,
    qb: FloatArray,
    branch: NDArray[np.int8],
    start: int,
    ref_in: tuple[float, float],
) -> tuple[int, tuple[float, float]]:
    """The rule sample by sample from ``start`` on; ``ref_in`` the unwrapped joints before it.

    Stops after the first plain branch choice that follows a sample the plain choice
    did not decide (or at the end); returns the next sample and the reference there.
    """
    qa2, qb2, abd, axis2 = (x[start:] for x in both)
    pending: list[int] = []  # kept q_b, q_a not yet computed
    ref = list(ref_in)
    n = start + qa2.shape[0]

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

    for i in range(start, n):
        (A, B, D), a_k, b_k, ax_k = (x[i - start].tolist() for x in (abd, qa2, qb2, axis2))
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
        if i > start:
            return i + 1, (ref[0], ref[1])
    flush()
    return n, (ref[0], ref[1])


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
