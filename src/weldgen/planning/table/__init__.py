"""The down-hand positioner table at run time (Section II eqs. 14-15, Section V).

For every sample the table turns the part so that the outward surface normal at the
weld point points up (world ``+z``, down-hand welding).  The closed forms are the
generated kernels of group ``table`` (``derive/table.py``); the run time calls three:
``table_branches`` (both branches of the joints and what the continuity rule reads,
the part of ``table_downhand`` without ``psi`` and the reach flags), ``table_free_qb``
(the free-angle variant) and ``table_pose`` (the forward chain of the chosen joints,
``psi`` included).  ``table_downhand`` and ``table_psi`` are the derivation's full
forms, judged by its checks and the tests.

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

Outputs are given wrapped to ``(-pi, pi]`` and unwrapped (continuous).  The forward
chain is then recomputed from the joints by the generated kernel ``table_pose``
(:func:`table_pose_from_cs`): the part ``O_T_part = O_T_Torg prod A_i(q) Tbl_T_Part =
O_T0 Rz(q_a) T1 Rz(q_b) T2_Part`` (constant rigid factors from :func:`table_transforms`,
``O_T0 = O_T_Torg T0``, ``T2_Part = T2 Tbl_T_Part``), the world weld point, ``psi`` and
the down-hand error of the world sur frame ``R_F`` of eq. 14, and the flange pose, in
one pass per sample.  The kernel takes the joints' cosines and sines: those of the
chosen branch as ``table_branches`` gives them (algebraic, no library call), and
``np.cos``/``np.sin`` of the final joints at the samples where the rule did not take a
branch's angles (a kept ``q_b``, a free ``q_a``; rare).  The table top, the world sur
frame and the torch tip are constant transforms of the kernel's outputs, computed on
first access (:class:`TablePose`).  A sample whose normal misses world ``+z`` by more
than ``DOWNHAND_TOL`` (the normal cannot be made vertical) is an error naming the
samples and the angle.  NumPy around the kernels (the table constants come from the
NumPy helpers of ``weldgen_derive.table``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Final

import numpy as np
from numpy.typing import NDArray
from weldgen_derive.table import TableConstants, TableTransforms
from weldgen_derive.table import full_joint_vector as _full_joint_vector
from weldgen_derive.table import table_constants as _derived_constants
from weldgen_derive.table import table_transforms as _derived_transforms

from ...cell import Table
from ...errors import TableError, TableUnreachableError
from ...geometry.angles import wrap_angle
from ...geometry.dh import dh_chain
from ...kernels import KernelLibrary

__all__ = [
    "AXIS_TOL",
    "DOWNHAND_TOL",
    "FREE_TOL",
    "TableConstants",
    "TableMotion",
    "TablePose",
    "TableTransforms",
    "joint_cos_sin",
    "q_fixed_of",
    "rigid_inverse",
    "solve_table",
    "solve_table_pose",
    "table_constants",
    "table_fk",
    "table_pose",
    "table_pose_from_cs",
    "table_transforms",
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


def _two_free(table: Table) -> tuple[float | None, ...]:
    """:func:`q_fixed_of`, after checking that exactly two joints are free (TableError)."""
    q_fixed = q_fixed_of(table)
    free = [i + 1 for i, q in enumerate(q_fixed) if q is None]
    if len(free) != 2:
        raise TableError(
            f"[table] dh, fixed: the down-hand table needs exactly two free joints, this one "
            f"has {len(free)} (joints {free} of {table.n_joints} are free); hold the others "
            "fixed with [table] fixed"
        )
    return q_fixed


def table_constants(table: Table) -> TableConstants:
    """``C0, C1, C2`` of ``Torg_R_Tbl(q) = C0 Rz(q_a) C1 Rz(q_b) C2`` (3x3 each).

    NumPy, from :func:`weldgen_derive.table.table_constants` (``a < b`` are the 0-based
    indices of the two free joints).

    Raises
    ------
    TableError
        The table does not have exactly two free joints.
    """
    return _derived_constants(table.dh.tolist(), _two_free(table))


def table_transforms(table: Table) -> TableTransforms:
    """``T0, T1, T2`` of ``prod_i A_i(q) = T0 Rz(q_a) T1 Rz(q_b) T2`` (rigid 4x4 each, mm).

    NumPy, from :func:`weldgen_derive.table.table_transforms`: the fixed joints and the
    DH offsets folded in, ``q_a, q_b`` the values of the two free joints (eqs. 14-15).

    Raises
    ------
    TableError
        The table does not have exactly two free joints.
    """
    return _derived_transforms(table.dh.tolist(), _two_free(table))


def table_fk(table: Table, q: FloatArray) -> FloatArray:
    """``O_T_Tbl = O_T_Torg prod_i A_i(q_i)`` (standard DH, :func:`weldgen.geometry.dh.dh_chain`),
    shape ``(..., 4, 4)``, mm; the product is taken left to right from ``O_T_Torg``.

    Parameters
    ----------
    q : (..., K)
        Every table joint (fixed ones included), rad.
    """
    return dh_chain(q, table.dh, base=table.base)


def rigid_inverse(T: FloatArray) -> FloatArray:
    """``inv(T) = [R^T, -R^T p]`` of a rigid 4x4 ``T`` (mm), exact up to round-off."""
    T = np.asarray(T, dtype=float)
    R, p = T[:3, :3], T[:3, 3]
    out = np.zeros((4, 4))
    out[:3, :3] = R.T
    out[:3, 3] = -(R.T @ p)
    out[3, 3] = 1.0
    return out


def _frozen_product(A: FloatArray, B: FloatArray) -> FloatArray:
    """``A @ B`` (stacks of matrices, or a stack by one matrix), read-only."""
    out = np.matmul(A, B)
    out.setflags(write=False)
    return out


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
        ``0``: branch ``sigma = +1`` of ``table_branches``; ``1``: ``sigma = -1``;
        ``-1``: the previous ``q_b`` was kept (free angle, or no roll needed).
    cs : (N, 4)
        ``(cos q_a, sin q_a, cos q_b, sin q_b)`` of the two free joints, as the kernel
        ``table_pose`` took them (the chosen branch's algebraic values of
        ``table_branches``; ``np.cos``/``np.sin`` of ``q_unwrapped`` where the joints are
        not a branch's); equal to the cos and sin of ``q_unwrapped`` to round-off.
    O_T_part : (N, 4, 4)
        Part frame in the world of the cell the joints were solved for, mm.
    Tbl_T_Part : (4, 4)
        That cell's part mounting ``[table] part``, mm.
    """

    q: FloatArray
    q_unwrapped: FloatArray
    psi: FloatArray
    branch: NDArray[np.int8]
    cs: FloatArray
    O_T_part: FloatArray
    Tbl_T_Part: FloatArray

    @cached_property
    def O_T_Tbl(self) -> FloatArray:
        """(N, 4, 4) table-top frame in the world, ``O_T_Torg prod A_i(q_i)``, mm;
        computed on first access as ``O_T_part inv(Tbl_T_Part)`` (a constant transform of
        the stored part frame), read-only."""
        return _frozen_product(self.O_T_part, rigid_inverse(self.Tbl_T_Part))


@dataclass(frozen=True, eq=False)
class TablePose:
    """The forward chain of the table along a seam (kernel ``table_pose``; arrays read-only,
    N samples; frames in the world O, mm, rad).

    The kernel's outputs are stored; the table top, the world sur frame and the torch
    tip, constant transforms of them, are computed on first access (cached, read-only).

    Attributes
    ----------
    O_T_part : (N, 4, 4)
        Part frame, ``O_T_Torg prod A_i(q_i) Tbl_T_Part``.
    world_point : (N, 3)
        Weld point.
    psi : (N,)
        ``atan2(O_R_sur[1, 0], O_R_sur[0, 0])`` (eq. 14), rad, wrapped to ``(-pi, pi]``.
    downhand_error : (N,)
        Angle between the world normal ``O_R_sur e_z`` and world +z, rad.
    O_T_flange : (N, 4, 4)
        Flange, ``O_T_tool tool_T_flange``.
    rz_error : (N,)
        Frobenius norm of ``O_R_sur - Rz(psi)`` (0 when down-hand, eq. 14).
    part_R_sur : (N, 3, 3)
        The sur frames the pose was computed for, in the part frame.
    Tbl_T_Part : (4, 4)
        Part frame in the table-top frame (the cell's ``[table] part``).
    tool_T_flange : (4, 4)
        The flange in the tool frame the pose was computed for (the inverse of the
        robot's tool).
    """

    O_T_part: FloatArray
    world_point: FloatArray
    psi: FloatArray
    downhand_error: FloatArray
    O_T_flange: FloatArray
    rz_error: FloatArray
    part_R_sur: FloatArray
    Tbl_T_Part: FloatArray
    tool_T_flange: FloatArray

    @cached_property
    def O_T_Tbl(self) -> FloatArray:
        """(N, 4, 4) table top, ``O_T_Torg prod A_i(q_i)``; computed on first access as
        ``O_T_part inv(Tbl_T_Part)``, read-only."""
        return _frozen_product(self.O_T_part, rigid_inverse(self.Tbl_T_Part))

    @cached_property
    def O_R_sur(self) -> FloatArray:
        """(N, 3, 3) sur frame, ``O_R_part Part_R_sur`` (``R_F`` of eq. 14); computed on
        first access from ``O_T_part`` and ``part_R_sur``, read-only."""
        return _frozen_product(self.O_T_part[:, :3, :3], self.part_R_sur)

    @cached_property
    def O_T_tool(self) -> FloatArray:
        """(N, 4, 4) torch tip, ``O_T_sur sur_T_tool`` (``O_T_sur = [O_R_sur,
        world_point]``); computed on first access as ``O_T_flange inv(tool_T_flange)``,
        read-only."""
        return _frozen_product(self.O_T_flange, rigid_inverse(self.tool_T_flange))


def joint_cos_sin(qa: FloatArray, qb: FloatArray) -> FloatArray:
    """``(cos q_a, sin q_a, cos q_b, sin q_b)`` (N, 4): the input ``cs`` of ``table_pose``."""
    out = np.empty((len(qa), 4))
    np.cos(qa, out=out[:, 0])
    np.sin(qa, out=out[:, 1])
    np.cos(qb, out=out[:, 2])
    np.sin(qb, out=out[:, 3])
    return out


def table_pose(
    table: Table,
    lib: KernelLibrary,
    q: FloatArray,
    R_part_sur: FloatArray,
    point: FloatArray | None = None,
    sur_T_tool: FloatArray | None = None,
    tool_T_flange: FloatArray | None = None,
) -> TablePose:
    """The forward chain for given table joints, one kernel call (eqs. 14-15 forward).

    :func:`table_pose_from_cs` with the joints' cosines and sines by ``np.cos``/``np.sin``.

    Parameters
    ----------
    table
        The cell's table: base ``O_T_Torg``, DH rows, fixed joints, ``Tbl_T_Part``.
    lib
        The built-in kernels (kernel ``table_pose`` of group ``table``).
    q : (N, K)
        Every table joint (fixed ones included), rad; only the two free ones are read.
    R_part_sur : (N, 3, 3)
        Sur frames in the part frame.
    point : (N, 3), optional
        Weld points in the part frame, mm (default: the part origin).
    sur_T_tool, tool_T_flange : (4, 4), optional
        Torch tip in the sur frame and flange in the tool frame, rigid, mm (default:
        the identity).

    Raises
    ------
    TableError
        Not exactly two free joints.
    """
    t = table_transforms(table)
    q = np.asarray(q, dtype=float)
    cs = joint_cos_sin(q[:, t.a], q[:, t.b])
    return table_pose_from_cs(
        table, lib, cs, R_part_sur, point, sur_T_tool, tool_T_flange, transforms=t
    )


def table_pose_from_cs(
    table: Table,
    lib: KernelLibrary,
    cs: FloatArray,
    R_part_sur: FloatArray,
    point: FloatArray | None = None,
    sur_T_tool: FloatArray | None = None,
    tool_T_flange: FloatArray | None = None,
    *,
    transforms: TableTransforms | None = None,
) -> TablePose:
    """The forward chain for the joints with cosines and sines ``cs``, one kernel call.

    ``cs`` (N, 4) is ``(cos q_a, sin q_a, cos q_b, sin q_b)`` of the two free joints
    (e.g. :attr:`TableMotion.cs`); the other arguments as :func:`table_pose`.
    ``transforms``: :func:`table_transforms` of ``table`` if the caller has it (they
    depend on the DH rows and the fixed joints only, e.g. the same for every layout
    candidate of one table); folded here otherwise. The constant products
    ``O_T_Torg T0``, ``T2 Tbl_T_Part`` and ``sur_T_tool tool_T_flange`` are folded here,
    once per call.

    Raises
    ------
    TableError
        Not exactly two free joints.
    """
    t = table_transforms(table) if transforms is None else transforms
    eye = np.eye(4)
    part = np.asarray(table.part, dtype=float)
    sur_T = eye if sur_T_tool is None else np.asarray(sur_T_tool, dtype=float)
    tool_T = eye if tool_T_flange is None else np.asarray(tool_T_flange, dtype=float)
    R_part_sur = np.ascontiguousarray(R_part_sur, dtype=float)
    n = R_part_sur.shape[0]
    O_T_part, world, psi, down, flange, rz = lib.table_pose(
        np.asarray(table.base, dtype=float) @ t.T0, t.T1, t.T2 @ part, sur_T @ tool_T,
        np.ascontiguousarray(cs, dtype=float), R_part_sur,
        np.zeros((n, 3)) if point is None else point,
        out=_one_block(lib, "table_pose", n),
    )  # fmt: skip
    return TablePose(
        O_T_part=_frozen(O_T_part), world_point=_frozen(world), psi=_frozen(psi),
        downhand_error=_frozen(down), O_T_flange=_frozen(flange), rz_error=_frozen(rz),
        part_R_sur=_read_only_view(R_part_sur), Tbl_T_Part=_frozen(part.copy()),
        tool_T_flange=_frozen(tool_T.copy()),
    )  # fmt: skip


def _one_block(lib: KernelLibrary, name: str, n: int) -> tuple[FloatArray, ...] | None:
    """Empty outputs of C kernel ``name`` for ``n`` samples, as views of one allocation.

    The memory of fresh outputs is faulted in (and zeroed by the OS) when the kernel
    first writes it; one large block (NumPy asks for huge pages above 4 MB) costs a
    fraction of several arrays of the same total (table_pose, 0.63 kB a sample when it
    also wrote the table top, sur frame and torch tip: about 5 ms less for 1e5
    samples). None on the NumPy backend (its kernels allocate their own results;
    ``out=`` would copy them).
    """
    if lib.backend != "c":
        return None
    specs = lib.manifest.kernels[name].outputs
    if any(o.dtype != np.float64 for o in specs):
        return None
    block = np.empty(n * sum(o.size for o in specs))
    views, at = [], 0
    for o in specs:
        views.append(block[at : at + n * o.size].reshape((n, *o.shape)))
        at += n * o.size
    return tuple(views)


def _cell_inputs(table: Table, consts: TableConstants) -> list[FloatArray]:
    """The shared kernel inputs ``O_R_Torg, C0, C1, C2, Tbl_R_Part``."""
    return [
        np.ascontiguousarray(table.base[:3, :3], dtype=float),
        consts.C0, consts.C1, consts.C2,
        np.ascontiguousarray(table.part[:3, :3], dtype=float),
    ]  # fmt: skip


@dataclass(frozen=True)
class _Joints:
    """The continuity rule's result: unwrapped ``qa, qb`` (N,), ``branch`` (N,) int8 (as
    :attr:`TableMotion.branch`), ``loose`` (N,) bool (``q_a`` free at a chosen branch: its
    value is the reference, not the branch's) and ``cs2`` (N, 2, 4) ``table_branches``'
    cosines and sines of both branches."""

    qa: FloatArray
    qb: FloatArray
    branch: NDArray[np.int8]
    loose: NDArray[np.bool_]
    cs2: FloatArray

    def cos_sin(self) -> FloatArray:
        """(N, 4) ``(cos q_a, sin q_a, cos q_b, sin q_b)`` of the joints: the chosen
        branch's algebraic values; ``np.cos``/``np.sin`` of ``qa, qb`` where the joints are
        not that branch's (a kept ``q_b``: branch -1; a free ``q_a``) or those are not
        finite. A whole number of turns added by the unwrapping changes cos and sin by
        round-off only (``|2 pi k| eps``)."""
        n = self.qa.shape[0]
        rows = np.arange(0, 2 * n, 2, dtype=np.intp)
        rows += self.branch  # a row of the sample before where branch is -1: replaced below
        cs = np.take(self.cs2.reshape(2 * n, 4), rows, axis=0)
        flat = cs.reshape(-1)
        redo = self.branch < 0
        redo |= self.loose
        if not np.isfinite(np.dot(flat, flat)):  # one pass; NaN only where a branch is free
            redo |= ~np.isfinite(cs).all(axis=1)
        idx = np.flatnonzero(redo)
        if idx.size:
            cs[idx] = joint_cos_sin(self.qa[idx], self.qb[idx])
        return cs


def _continuous_joints(
    lib: KernelLibrary, shared: list[FloatArray], R_part_sur: FloatArray
) -> _Joints:
    """The joints along the seam by the continuity rule of the module docstring.

    Vectorised where the rule is a plain choice between the two branches (steps 2 of the
    rule at every sample); from the first sample where step 1 or 3 applies, or a
    branch is not finite, the rule is followed sample by sample (:func:`_follow`).
    """
    n = R_part_sur.shape[0]
    qa2, qb2, abd, axis2, cs2 = lib.table_branches(
        *shared, R_part_sur, out=_one_block(lib, "table_branches", n)
    )
    qa, qb = np.zeros(n), np.zeros(n)
    branch = np.full(n, -1, dtype=np.int8)
    loose = np.zeros(n, dtype=bool)
    out = _Joints(qa, qb, branch, loose, cs2)
    if n == 0:
        return out
    i, ref = 0, (0.0, 0.0)
    while i < n:
        stop = i + _choose_branches(
            qa2[i:], qb2[i:], abd[i:], axis2[i:], ref, i, qa, qb, branch, cs2[i:, :, 2:]
        )
        if stop == n:
            break
        if stop > i:
            ref = (float(qa[stop - 1]), float(qb[stop - 1]))
        both = (qa2, qb2, abd, axis2)
        i, ref = _follow(lib, shared, R_part_sur, both, out, stop, ref)
    return out


#: Samples in the first stretch of the vectorised branch scan; each next stretch is twice
#: as long, up to ``_STRETCH_MAX`` (a kept ``q_b`` or a free ``q_a`` ends the scan early,
#: so little is computed past it, and long seams are scanned in cache-sized pieces).
_STRETCH_FIRST: Final = 1024
_STRETCH_MAX: Final = 1 << 15
_TURN: Final = 2 * math.pi


def _wrapped_square(d: FloatArray, r: FloatArray) -> None:
    """``d = wrapped_step(d) ** 2`` in place (:func:`weldgen.geometry.angles.wrapped_step`: the
    same operations, so the same bits); ``r`` a scratch array of ``d``'s shape."""
    np.divide(d, _TURN, out=r)
    np.rint(r, out=r)
    r *= _TURN
    d -= r
    d *= d


def _next_branch(a: FloatArray, b: FloatArray) -> NDArray[np.bool_]:
    """``nxt[i, k_prev]``: is branch 1 nearer than branch 0 at sample ``i + 1``, coming
    from branch ``k_prev`` at sample ``i``? Nearer: least ``da^2 + db^2`` of the steps
    wrapped to ``[-pi, pi]``. ``a, b``: (m, 2) joints of both branches; returns (m - 1, 2).

    One step pair at a time on 1-D arrays (a broadcast over the trailing axes of length
    2 runs NumPy's inner loop two elements at a time), into scratch arrays.
    """
    m = a.shape[0] - 1
    nxt = np.empty((m, 2), dtype=bool)
    cost = np.empty((2, m))
    e, r = np.empty(m), np.empty(m)
    for kp in (0, 1):
        for k in (0, 1):
            d = cost[k]
            np.subtract(a[1:, k], a[:-1, kp], out=d)
            _wrapped_square(d, r)
            np.subtract(b[1:, k], b[:-1, kp], out=e)
            _wrapped_square(e, r)
            d += e
        np.less(cost[1], cost[0], out=nxt[:, kp])
    return nxt


def _scan(first: int, nxt: NDArray[np.bool_]) -> NDArray[np.int8]:
    """Branch per sample: ``k[0] = first``, ``k[i] = nxt[i - 1, k[i - 1]]``, without a loop.

    Each step maps the previous branch by keep (``nxt = (0, 1)``), swap (``(1, 0)``) or a
    fixed branch (``(0, 0)``, ``(1, 1)``): ``k`` is the last fixed branch flipped by the
    parity of the swaps since. Fixed steps are rare (the branches near each other), so
    the last fixed branch is spread over its run by ``np.repeat``.
    """
    m = nxt.shape[0] + 1
    n0, n1 = nxt[:, 0], nxt[:, 1]
    fixed = np.empty(m, dtype=bool)
    fixed[0] = True
    np.equal(n0, n1, out=fixed[1:])
    swap = np.empty(m, dtype=bool)
    swap[0] = False
    np.greater(n0, n1, out=swap[1:])
    parity = (np.cumsum(swap, dtype=np.int64) & 1).astype(bool)
    at = np.flatnonzero(fixed)
    to = np.empty(at.size, dtype=bool)  # the fixed branch, then as if flipped since 0
    to[0] = bool(first)
    to[1:] = n0[at[1:] - 1]
    to ^= parity[at]
    k = np.repeat(to, np.diff(at, append=m))
    k ^= parity
    return k.view(np.int8)


def _unwrap_from(x: FloatArray, turns0: float) -> tuple[FloatArray, float]:
    """:func:`weldgen.geometry.angles.unwrap` continued: ``turns0`` whole turns added to ``x[0]``,
    each next step then within ``[-pi, pi]``; returns the values and the turns of the
    last (the same integers, hence the same bits, as one unwrap of the whole run)."""
    turns = np.empty_like(x)
    turns[0] = turns0
    np.divide(np.diff(x), _TURN, out=turns[1:])
    np.rint(turns[1:], out=turns[1:])
    # No step of half a turn or more (the rule): the first sample's turns throughout,
    # which is what the cumulative sum gives (but for the sign of a -0.0 start).
    if np.count_nonzero(turns[1:]) or math.copysign(1.0, turns0) < 0:
        np.negative(turns[1:], out=turns[1:])
        np.cumsum(turns, out=turns)
    else:
        turns[1:] = turns0
    last = float(turns[-1])
    turns *= _TURN
    turns += x
    return turns, last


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
    cs_b: FloatArray | None = None,
) -> int:
    """Step 2 of the rule for a stretch of samples at once; returns how far it holds.

    With both branches finite and ``q_a`` not free, the branch nearest the previous
    sample's choice is a map of the previous branch, one of: keep, swap, or a fixed
    branch. The choices then follow from the last fixed map and the parity of the swaps
    since (a scan, no Python loop). ``qa2 ...`` start at sample ``at``, ``ref`` holds the
    unwrapped joints before it; fills ``qa, qb, branch`` from ``at`` on and returns the
    number of samples before the first where the plain choice is not the rule (the kept
    ``q_b`` still solves eq. 15, ``q_a`` is free, a branch is not finite).

    The samples are taken in stretches (``_STRETCH_FIRST`` doubling to ``_STRETCH_MAX``),
    the branch, the raw joints and the whole turns carried from one to the next, so the
    result is that of one scan of the whole run, bit for bit, and a kept ``q_b`` early
    on (e.g. at the first sample) costs one short stretch, not a scan of the whole seam.

    ``cs_b`` (optional, from ``at`` on, (n, 2, 2)): ``(cos q_b, sin q_b)`` of both branches
    (``table_branches``' ``cs[..., 2:]``). With it the step 1 test reads the previous
    sample's chosen branch's values first, and evaluates the residual with ``np.cos``,
    ``np.sin`` of the unwrapped ``q_b`` (the rule's own numbers) only where that
    estimate is within a bound of ``FREE_TOL`` (:func:`_kept_candidates`): the same
    decisions as without it, much cheaper.
    """
    n = qa2.shape[0]
    s0, size = 0, _STRETCH_FIRST
    k_prev, turns_a, turns_b = -1, 0.0, 0.0
    while s0 < n:
        s1 = min(n, s0 + size)
        size = min(2 * size, _STRETCH_MAX)
        # column by column (a reduction over an axis of length 2 is slow)
        regular = np.isfinite(qa2[s0:s1, 0])
        for col in (qa2[s0:s1, 1], qb2[s0:s1, 0], qb2[s0:s1, 1]):
            regular &= np.isfinite(col)
        for col in (axis2[s0:s1, 0], axis2[s0:s1, 1]):
            regular &= col > AXIS_TOL
        irregular = not regular.all()
        if irregular:
            s1 = s0 + int(np.argmin(regular))
            if s1 == s0:
                return s0
        a, b = qa2[s0:s1], qb2[s0:s1]
        if k_prev < 0:  # from the reference
            c0 = wrap_angle(a[0] - ref[0]) ** 2 + wrap_angle(b[0] - ref[1]) ** 2
            k = _scan(1 if c0[1] < c0[0] else 0, _next_branch(a, b))
            ta0 = float(np.rint((ref[0] - a[0, k[0]]) / _TURN))
            tb0 = float(np.rint((ref[1] - b[0, k[0]]) / _TURN))
        else:  # the step into s0 from the previous stretch's last sample
            nxt = _next_branch(qa2[s0 - 1 : s1], qb2[s0 - 1 : s1])
            k = _scan(int(nxt[0, k_prev]), nxt[1:])
            ta0 = turns_a - float(np.rint((a[0, k[0]] - qa2[s0 - 1, k_prev]) / _TURN))
            tb0 = turns_b - float(np.rint((b[0, k[0]] - qb2[s0 - 1, k_prev]) / _TURN))
        pick = k.view(bool)
        ua, turns_a = _unwrap_from(np.where(pick, a[:, 1], a[:, 0]), ta0)
        ub, turns_b = _unwrap_from(np.where(pick, b[:, 1], b[:, 0]), tb0)
        out = slice(at + s0, at + s1)
        qa[out], qb[out], branch[out] = ua, ub, k
        # Step 1: where the previous q_b (the reference before the first) still solves eq. 15.
        ref_b = np.empty(s1 - s0)
        ref_b[0] = ref[1] if s0 == 0 else qb[at + s0 - 1]
        ref_b[1:] = ub[:-1]
        A, B, D = abd[s0:s1, 0], abd[s0:s1, 1], abd[s0:s1, 2]
        if cs_b is None:
            res = A * np.cos(ref_b)
            res += B * np.sin(ref_b)
            res += D
            kept = np.abs(res, out=res) <= FREE_TOL
            if kept.any():
                return s0 + int(np.argmax(kept))
        else:
            idx = _kept_candidates(A, B, D, cs_b[s0 : s1 - 1], pick[:-1], ub)
            res = A[idx] * np.cos(ref_b[idx])  # the same operations, element by element
            res += B[idx] * np.sin(ref_b[idx])
            res += D[idx]
            kept = np.abs(res, out=res) <= FREE_TOL
            if kept.any():
                return s0 + int(idx[np.argmax(kept)])
        if irregular:
            return s1
        k_prev, s0 = int(k[-1]), s1
    return n


#: Bound on ``|cos(q + 2 pi k) - c|`` (and the same for sin) relative to 1, where ``c`` is
#: table_branches' algebraic cosine of its angle ``q`` and the left side is np.cos of the
#: unwrapped angle: a few ulps each (checked near 1e-15 in derive and the tests), so
#: 1e-11 holds with a wide margin; the unwrapped angle's own rounding adds 4 eps |q|.
_CS_SLACK: Final = 1e-11


def _kept_candidates(
    A: FloatArray,
    B: FloatArray,
    D: FloatArray,
    cs_prev: FloatArray,
    pick_prev: NDArray[np.bool_],
    ub: FloatArray,
) -> NDArray[np.intp]:
    """Samples of a stretch (indices into it, ascending) where step 1 of the rule may hold.

    Sample 0 always (its reference is not this stretch's); sample ``j >= 1`` where the
    estimate ``A c + B s + D`` of eq. 15's residual at the previous sample's q_b, with
    ``(c, s)`` its branch's cos and sin (``cs_prev[j - 1, k[j - 1]]``, ``pick_prev`` the
    branch mask), is not above ``FREE_TOL`` plus the bound ``(max|A| + max|B|)
    (_CS_SLACK + 4 eps max|ub|)`` of its difference to the rule's residual with
    ``np.cos``/``np.sin`` of the unwrapped ``q_b`` (NaN estimates included).
    """
    c = np.where(pick_prev, cs_prev[:, 1, 0], cs_prev[:, 0, 0])
    s = np.where(pick_prev, cs_prev[:, 1, 1], cs_prev[:, 0, 1])
    A1, B1 = A[1:], B[1:]
    c *= A1
    s *= B1
    c += s
    c += D[1:]
    np.abs(c, out=c)
    scale = float(np.max(np.abs(A1), initial=0.0)) + float(np.max(np.abs(B1), initial=0.0))
    eps = float(np.finfo(float).eps)
    slack = _CS_SLACK + 4 * eps * float(np.max(np.abs(ub), initial=0.0))
    far = c > FREE_TOL + scale * slack
    idx = np.flatnonzero(~far)
    idx += 1
    return np.concatenate((np.zeros(1, dtype=np.intp), idx))


def _follow(
    lib: KernelLibrary,
    shared: list[FloatArray],
    R_part_sur: FloatArray,
    both: tuple[FloatArray, FloatArray, FloatArray, FloatArray],
    joints: _Joints,
    start: int,
    ref_in: tuple[float, float],
) -> tuple[int, tuple[float, float]]:
    """The rule sample by sample from ``start`` on; ``ref_in`` the unwrapped joints before it.

    Fills ``joints`` (``qa, qb, branch``; ``branch`` -1 where ``q_b`` is kept, ``loose``
    where ``q_a`` is free at a chosen branch). Stops after the first plain branch choice
    that follows a sample the plain choice did not decide (or at the end); returns the
    next sample and the reference there.
    """
    qa, qb, branch, loose = joints.qa, joints.qb, joints.branch, joints.loose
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

    def keep(i: int) -> None:
        qb[i] = ref[1]
        branch[i] = -1  # the scan before may have labelled this sample
        pending.append(i)

    for i in range(start, n):
        (A, B, D), a_k, b_k, ax_k = (x[i - start].tolist() for x in (abd, qa2, qb2, axis2))
        if abs(A * math.cos(ref[1]) + B * math.sin(ref[1]) + D) <= FREE_TOL:
            keep(i)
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
            keep(i)
            continue
        _, k, da, db = best
        ref[0] += da
        ref[1] += db
        qa[i], qb[i], branch[i] = ref[0], ref[1], k
        loose[i] = ax_k[k] <= AXIS_TOL  # q_a kept: not the branch's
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


def solve_table(
    table: Table, R_part_sur: FloatArray, lib: KernelLibrary, *, lam: FloatArray | None = None
) -> TableMotion:
    """Table joints that make every sample down-hand, continuous along the seam.

    :func:`solve_table_pose` without the weld points, torch and tool (its
    :class:`TablePose` is dropped).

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
    return solve_table_pose(table, R_part_sur, lib, lam=lam)[0]


def solve_table_pose(
    table: Table,
    R_part_sur: FloatArray,
    lib: KernelLibrary,
    *,
    point: FloatArray | None = None,
    sur_T_tool: FloatArray | None = None,
    tool_T_flange: FloatArray | None = None,
    lam: FloatArray | None = None,
) -> tuple[TableMotion, TablePose]:
    """The down-hand table joints (eqs. 14-15) and the forward chain they give.

    The joints by ``table_branches`` (of ``table_downhand``) and the continuity rule of
    the module docstring; then one ``table_pose`` pass (:func:`table_pose_from_cs`, with
    the chosen branches' cosines and sines) gives the part frame, the world weld points,
    ``psi``, the flange and the down-hand error, which is checked against
    ``DOWNHAND_TOL``.

    Parameters
    ----------
    table, R_part_sur, lib, lam
        As for :func:`solve_table`.
    point, sur_T_tool, tool_T_flange
        As for :func:`table_pose` (the weld points, mm; the torch and the inverse tool).

    Returns
    -------
    (TableMotion, TablePose)
        ``TableMotion.psi`` and ``O_T_part`` are the pose's.

    Raises
    ------
    TableError, TableUnreachableError
        As :func:`solve_table`.
    """
    consts = table_constants(table)
    shared = _cell_inputs(table, consts)
    R_part_sur = np.ascontiguousarray(R_part_sur, dtype=float)
    joints = _continuous_joints(lib, shared, R_part_sur)
    n = R_part_sur.shape[0]
    q_fixed = q_fixed_of(table)
    q = _full_joint_vector(q_fixed, joints.qa, joints.qb)
    cs = joints.cos_sin()
    pose = table_pose_from_cs(table, lib, cs, R_part_sur, point, sur_T_tool, tool_T_flange)
    miss = pose.downhand_error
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
    motion = TableMotion(
        q=_frozen(_wrapped_joints(q, q_fixed)),
        q_unwrapped=_frozen(q),
        psi=pose.psi,
        branch=_frozen_int(joints.branch),
        cs=_frozen(cs),
        O_T_part=pose.O_T_part,
        Tbl_T_Part=pose.Tbl_T_Part,
    )
    return motion, pose


def _wrapped_joints(q: FloatArray, q_fixed: tuple[float | None, ...]) -> FloatArray:
    """``wrap_angle(q)`` (N, K), bit for bit: a fixed joint's column wrapped once, and
    ``y % 2 pi`` (``wrap_angle(x) = -((pi - x) % 2 pi - pi)``, the slow part) taken only
    where ``y = pi - x`` is outside ``[0, 2 pi)``, where it is ``y`` itself."""
    out = np.empty_like(q)
    for i, value in enumerate(q_fixed):
        if value is not None:
            out[:, i] = wrap_angle(q[:1, i])
            continue
        y = np.subtract(math.pi, q[:, i], out=out[:, i])
        far = np.flatnonzero((y < 0.0) | (y >= _TURN))
        y[far] = y[far] % _TURN
        y -= math.pi
        np.negative(y, out=y)
    return out


def _frozen(a: FloatArray) -> FloatArray:
    a = np.ascontiguousarray(a, dtype=float)
    a.setflags(write=False)
    return a


def _read_only_view(a: FloatArray) -> FloatArray:
    """A read-only view of ``a`` (no copy; ``a`` itself keeps its flags)."""
    v = a.view()
    v.setflags(write=False)
    return v


def _frozen_int(a: NDArray[np.int8]) -> NDArray[np.int8]:
    a = np.ascontiguousarray(a)
    a.setflags(write=False)
    return a
