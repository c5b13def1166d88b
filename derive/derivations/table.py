"""Down-hand inverse kinematics of a two-axis positioner (Section II eqs. 14-15, Section V).

Paper: Ahmad & Luo, Section II "Kinematic Coordination of the Table" and "Inverse
Kinematics Of The Welding Table" (eqs. 14-15), Section V item 1 (the pitch-roll table).
Angles in rad, lengths in mm; only rotations matter to the joints (translations of the
table do not change which way the normal points), the forward chain (:func:`derive_pose`)
carries the translations too.

The table is a chain of standard DH rows ``(alpha, a, d, offset)``,
``A_i = Rz(theta_i + offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``, of which exactly two
revolute joints ``a < b`` are variable and the others are held at fixed values.  Its
rotation is therefore

    ``Torg_R_Tbl(q) = C0 Rz(q_a) C1 Rz(q_b) C2``

with constant rotations (see :func:`table_constants`)
``C0 = prod_{i<a} Rz(theta_i + off_i) Rx(alpha_i) . Rz(off_a)``,
``C1 = Rx(alpha_a) . prod_{a<i<b} (...) . Rz(off_b)`` and
``C2 = Rx(alpha_b) . prod_{i>b} (...)``; ``q_a, q_b`` are the joint variables
``theta_a, theta_b`` (offsets excluded).

Down-hand condition (eq. 14)
----------------------------
``O_R_Torg Torg_R_Tbl(q) Tbl_R_Part Part_R_sur = R_F = Rz(psi)``: the sur frame's z axis
(the outward surface normal ``a_sur``) maps to world ``+z``; ``psi`` is the remaining
rotation about world z.  With ``g = O_R_Torg^T e_z`` (world up in Torg) and
``m = Tbl_R_Part a_part`` (the normal in Tbl) the third column reads
``Rz(q_a) C1 Rz(q_b) w = h`` with ``w = C2 m``, ``h = C0^T g``.  Rotations about z
keep the z component, so with ``c = C1^T e_z`` (third row of C1):

    ``A cos q_b + B sin q_b + D = 0``,
    ``A = c_x w_x + c_y w_y``, ``B = c_y w_x - c_x w_y``, ``D = c_z w_z - h_z``

(eq. 15's "``a c + b s + c = 0``"), so ``q_b = atan2(B, A) + sigma acos(-D / sqrt(A^2 + B^2))``,
``sigma = +-1``, whose cosine and sine follow from ``A, B, D`` by the angle-sum formulas
(:func:`cos_sin_qb`; ``Rz(q_b)`` below is formed from them, no library call).  Then
``v = C1 Rz(q_b) w`` has ``v_z = h_z`` and ``q_a = atan2(Y, X)``,
``Y = v_x h_y - v_y h_x``, ``X = v_x h_x + v_y h_y``, turns ``(v_x, v_y)`` onto
``(h_x, h_y)`` (``cos q_a = X / hypot(X, Y)``, ``sin q_a = Y / hypot(X, Y)``); finally
``psi = atan2(R_F[1, 0], R_F[0, 0])``.

Faults and the free angle
-------------------------
* ``A^2 + B^2 = 0``: ``w`` lies along the ``q_b`` axis (the normal along the roll axis),
  ``q_b`` is free.  The runtime keeps the previous sample's ``q_b`` and evaluates
  :attr:`DownhandForms.qa_of_qb` and :attr:`DownhandForms.psi_of_q` with it.
* ``D^2 - (A^2 + B^2) > 0``: no ``q_b`` makes this normal vertical (unreachable).
  The ``acos`` argument is clamped to ``[-1, 1]`` so the kernel returns the nearest
  attitude instead of NaN; the runtime must flag ``disc > tol`` as an error.
* ``v_x^2 + v_y^2 = 0``: the ``q_a`` axis is vertical and ``q_a`` is free (same rule).

Forward chain (``table_pose``)
------------------------------
With the joints known, the whole table is
``O_T_Tbl = O_T_Torg prod_i A_i(q) = O_T0 Rz(q_a) T1 Rz(q_b) T2`` with the constant rigid
factors of :func:`table_transforms` (fixed joints and DH offsets folded in; the
rotation blocks of ``T0, T1, T2`` are ``C0, C1, C2``).  :func:`derive_pose` goes on to
the part ``O_T_part = O_T_Tbl Tbl_T_Part``, the world weld point, eq. 14's
``R_F = O_R_part Part_R_sur`` (the world sur frame), ``psi``, the down-hand error
``atan2(sqrt(n_x^2 + n_y^2), n_z)`` of ``n = R_F e_z``, ``|R_F - Rz(psi)|_F`` and the
flange ``O_T_flange = O_T_sur sur_T_tool tool_T_flange``.  Constant products are folded
at run time (``O_T0 = O_T_Torg T0``, ``T2_Part = T2 Tbl_T_Part``, ``sur_T_flange =
sur_T_tool tool_T_flange``: a moved table base changes only ``O_T0``), and the joints
enter as their cosines and sines, which the IK gives algebraically
(``cos(atan2(y, x)) = x / hypot(x, y)``, :func:`cos_sin_qb`): the chain makes no
trigonometric call.  The table top ``O_T_part inv(Tbl_T_Part)`` and the torch tip
``O_T_flange inv(tool_T_flange)`` are left to the run time (computed when asked for).

Section V table
---------------
Rows ``alpha = (-pi/2, +pi/2, 0)``, ``a = d = offset = 0``, joint 1 fixed at 0:
``C0 = Rx(-pi/2)``, ``C1 = Rx(pi/2)``, ``C2 = I``.  With ``O_R_Torg = I`` (g = e_z):
``h = (0, -1, 0)``, ``c = (0, 1, 0)``, hence ``A = m_y``, ``B = m_x``, ``D = 0`` (every normal
is reachable), ``theta3 = q_b = atan2(m_x, m_y) + sigma pi/2`` (roll brings the normal into
the pitch plane) and ``theta2 = q_a = atan2(sigma sqrt(m_x^2 + m_y^2), m_z)`` (pitch by the
normal's angle from the table axis); ``q_b`` is free for ``m = +-e_z``.

Where the print is wrong
------------------------
eq. 15's double sum ``[sum_j sum_i u_i r_ij q_j]`` has lost its indices: it is the
matrix product ``Torg_R_Tbl = [u_ij] R_F [q_ij]``, entry ``(k, l) = sum_i sum_j u_ki r_ij q_jl``
with ``[u_ij] = O_R_Torg^T`` and ``[q_ij] = (Tbl_R_Part Part_R_sur)^T``.
The paper's triangular equation "``a c_psi + b s_psi + c = 0``" is in ``psi``: it is what
an entry of ``Torg_R_Tbl(q)`` that does not depend on the joints gives.  For the
Section V table ``Torg_R_Tbl[1, 2] = 0`` identically, so ``([u] Rz(psi) [q])[1, 2] = 0`` is
such an equation (checked in the tests: the ``psi`` derived here satisfies it).  A
general two-joint table need not have a constant entry, so this module eliminates
through the normal column instead; the triangular equation is then in ``q_b`` and
``psi`` follows from the joints.  Both routes give the same solutions.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import sympy as sp
from numpy.typing import NDArray

from .dh import dh_frames_numeric, dh_link_numeric, rot_z
from .verify import random_rotation

__all__ = [
    "DownhandForms",
    "PoseForms",
    "PoseInputs",
    "TableConstants",
    "TableInputs",
    "TableTransforms",
    "check_downhand",
    "check_downhand_branches",
    "cos_sin_qb",
    "derive_downhand",
    "derive_pose",
    "full_joint_vector",
    "matrix_symbols",
    "normal_in_tbl",
    "rigid",
    "solve_psi",
    "solve_qa",
    "solve_qb",
    "table_constants",
    "table_transforms",
    "triangular_coefficients",
    "world_up_in_torg",
]

Mat = sp.ImmutableMatrix
FloatArray = NDArray[np.float64]
Links = tuple[FloatArray, ...]  # the factors of one DH link, multiplied left to right
E_Z = sp.ImmutableMatrix([0, 0, 1])


def matrix_symbols(name: str) -> Mat:
    """3x3 matrix of real symbols ``name_ij`` (row ``i``, column ``j``, from 0)."""
    return Mat(3, 3, lambda i, j: sp.Symbol(f"{name}_{i}{j}", real=True))


@dataclass(frozen=True)
class TableInputs:
    """Symbolic inputs of the down-hand kernel (one kernel serves every table).

    Per cell: ``O_R_Torg`` (table base in world), ``C0, C1, C2`` (:func:`table_constants`),
    ``Tbl_R_Part``.  Per sample: ``Part_R_sur = [n_sur o_sur a_sur]`` and the branch
    sign ``sigma`` (+1 or -1).
    """

    O_R_Torg: Mat = field(default_factory=lambda: matrix_symbols("O_R_Torg"))
    C0: Mat = field(default_factory=lambda: matrix_symbols("C0"))
    C1: Mat = field(default_factory=lambda: matrix_symbols("C1"))
    C2: Mat = field(default_factory=lambda: matrix_symbols("C2"))
    Tbl_R_Part: Mat = field(default_factory=lambda: matrix_symbols("Tbl_R_Part"))
    Part_R_sur: Mat = field(default_factory=lambda: matrix_symbols("Part_R_sur"))
    sigma: sp.Symbol = field(default_factory=lambda: sp.Symbol("sigma", real=True))

    def symbols(self) -> tuple[sp.Symbol, ...]:
        """All 55 inputs in kernel order: the six matrices row-major, then ``sigma``."""
        mats = (self.O_R_Torg, self.C0, self.C1, self.C2, self.Tbl_R_Part, self.Part_R_sur)
        return (*(s for M in mats for s in M), self.sigma)


# ----------------------------------------------------------------- derivation steps


def world_up_in_torg(O_R_Torg: Mat) -> Mat:
    """``g = O_R_Torg^T e_z``: world up in the table base frame (3x1)."""
    return Mat(O_R_Torg.T * E_Z)


def normal_in_tbl(Tbl_R_Part: Mat, Part_R_sur: Mat) -> Mat:
    """``m = Tbl_R_Part a_part``: the surface normal in the table-top frame (3x1)."""
    return Mat(Tbl_R_Part * Part_R_sur[:, 2])


def triangular_coefficients(C1: Mat, w: Mat, h: Mat) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """``(A, B, D)`` of ``A cos q_b + B sin q_b + D = 0`` (eq. 15's triangular equation).

    The z component of ``Rz(q_a) C1 Rz(q_b) w = h`` with ``w = C2 m``, ``h = C0^T g``;
    ``c = C1[2, :]``: ``A = c_x w_x + c_y w_y``, ``B = c_y w_x - c_x w_y``,
    ``D = c_z w_z - h_z``.
    """
    cx, cy, cz = C1[2, 0], C1[2, 1], C1[2, 2]
    return cx * w[0] + cy * w[1], cy * w[0] - cx * w[1], cz * w[2] - h[2]


def solve_qb(A: sp.Expr, B: sp.Expr, D: sp.Expr, sigma: sp.Expr) -> sp.Expr:
    """``q_b = atan2(B, A) + sigma acos(clamp(-D / sqrt(A^2 + B^2), -1, 1))`` (rad).

    Both roots of ``A cos q_b + B sin q_b + D = 0`` (``sigma = +-1``).  Singular for
    ``A^2 + B^2 = 0`` (``q_b`` free); clamped when ``|D| > sqrt(A^2 + B^2)`` (unreachable).
    """
    ratio = -D / sp.sqrt(A**2 + B**2)
    return sp.atan2(B, A) + sigma * sp.acos(sp.Min(1, sp.Max(-1, ratio)))


def _rz_cs(c: sp.Expr, s: sp.Expr) -> Mat:
    """``Rz(q)`` from ``c = cos q``, ``s = sin q``."""
    return Mat([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _qa_terms(C1: Mat, w: Mat, h: Mat, rz_b: Mat) -> tuple[sp.Expr, sp.Expr, sp.Expr]:
    """``(Y, X, v_x^2 + v_y^2)`` with ``q_a = atan2(Y, X)``, ``v = C1 Rz(q_b) w``;
    ``rz_b`` stands for ``Rz(q_b)``."""
    v = C1 * rz_b * w
    return v[0] * h[1] - v[1] * h[0], v[0] * h[0] + v[1] * h[1], v[0] ** 2 + v[1] ** 2


def solve_qa(C1: Mat, w: Mat, h: Mat, qb: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    """``q_a`` turning ``v = C1 Rz(q_b) w`` onto ``h`` about z, and ``v_x^2 + v_y^2``.

    Returns ``(atan2(v_x h_y - v_y h_x, v_x h_x + v_y h_y), v_x^2 + v_y^2)``; the
    second is zero when the ``q_a`` axis carries the normal (``q_a`` free).
    """
    y, x, axis_norm2 = _qa_terms(C1, w, h, rot_z(qb))
    return sp.atan2(y, x), axis_norm2


def cos_sin_qb(A: sp.Expr, B: sp.Expr, D: sp.Expr, sigma: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    """``(cos q_b, sin q_b)`` of :func:`solve_qb` without trigonometric calls.

    With ``rho = sqrt(A^2 + B^2)``, ``r = clamp(-D / rho, -1, 1)`` (the same clamped
    ratio) and ``cos(atan2(B, A)) = A / rho``, ``sin(atan2(B, A)) = B / rho``,
    ``cos(acos r) = r``, ``sin(acos r) = sqrt((1 - r)(1 + r))`` (``>= 0``; the factored
    form keeps its relative accuracy next to ``r = +-1``), the angle-sum formulas give
    ``cos q_b = (A r - sigma B sqrt(1 - r^2)) / rho``,
    ``sin q_b = (B r + sigma A sqrt(1 - r^2)) / rho``. NaN where ``rho = 0`` (``q_b`` free).
    """
    inv_rho = 1 / sp.sqrt(A**2 + B**2)
    r = sp.Min(1, sp.Max(-1, -D * inv_rho))
    s = sp.sqrt((1 - r) * (1 + r))
    return (A * r - sigma * B * s) * inv_rho, (B * r + sigma * A * s) * inv_rho


def _first_column(inputs: TableInputs, rz_a: Mat, rz_b: Mat) -> Mat:
    """``R_F[:, 0]`` up to a positive factor, with ``rz_a``, ``rz_b`` standing for
    ``Rz(q_a)``, ``Rz(q_b)``."""
    u = inputs.Tbl_R_Part * inputs.Part_R_sur[:, 0]
    for M in (inputs.C2, rz_b, inputs.C1, rz_a, inputs.C0, inputs.O_R_Torg):
        u = M * u
    return Mat(u)


def solve_psi(inputs: TableInputs, qa: sp.Expr, qb: sp.Expr) -> sp.Expr:
    """``psi = atan2(R_F[1, 0], R_F[0, 0])`` with ``R_F`` the full product of eq. 14 (rad).

    Only the first column of ``R_F`` is formed, as a chain of matrix-vector products
    applied to ``n_part = Part_R_sur[:, 0]``.
    """
    u = _first_column(inputs, rot_z(qa), rot_z(qb))
    return sp.atan2(u[1], u[0])


def _solve_psi_scaled(inputs: TableInputs, y: sp.Expr, x: sp.Expr, rz_b: Mat) -> sp.Expr:
    """:func:`solve_psi` with ``q_a = atan2(y, x)`` substituted compactly (``rz_b`` for
    ``Rz(q_b)``).

    ``Rz(atan2(y, x)) = N^-1 [[x, -y, 0], [y, x, 0], [0, 0, N]]``, ``N = sqrt(x^2 + y^2)``;
    ``atan2`` is invariant under the positive factor ``N``, so it is dropped.
    """
    nrm = sp.sqrt(x**2 + y**2)
    u = _first_column(inputs, Mat([[x, -y, 0], [y, x, 0], [0, 0, nrm]]), rz_b)
    return sp.atan2(u[1], u[0])


@dataclass(frozen=True)
class DownhandForms:
    """Closed forms of the down-hand table IK (inputs: :meth:`TableInputs.symbols`).

    Attributes
    ----------
    inputs
        The input symbols.
    qa_sym, qb_sym
        Free joint symbols used by the ``*_of_*`` forms (for the free-angle case).
    A, B, D
        Coefficients of ``A cos q_b + B sin q_b + D = 0``.
    ab2
        ``A^2 + B^2`` (zero: ``q_b`` free).
    disc
        ``D^2 - (A^2 + B^2)`` (positive: normal unreachable).
    qb
        Joint ``b`` (rad), branch ``sigma``.
    qa_of_qb, axis_a_norm2_of_qb
        Joint ``a`` and ``v_x^2 + v_y^2`` as functions of ``qb_sym``.
    psi_of_q
        ``psi`` as a function of ``qa_sym, qb_sym``.
    qa, axis_a_norm2, psi
        The same with ``qb`` (and ``qa``) substituted: functions of the inputs only;
        ``Rz(q_b)`` is formed from ``cos_qb, sin_qb`` (no trigonometric call).
    cos_qb, sin_qb
        ``cos q_b``, ``sin q_b`` of branch ``sigma`` from ``A, B, D`` (:func:`cos_sin_qb`).
    cos_qa, sin_qa
        ``cos q_a = X / N``, ``sin q_a = Y / N`` of ``q_a = atan2(Y, X)``,
        ``N = sqrt(X^2 + Y^2)`` (NaN where ``q_a`` is free, ``N = 0``).
    psi_of_qb
        ``psi`` with ``q_a = qa_of_qb`` substituted compactly: a function of ``qb_sym``.
    residual_of_qb
        ``A cos(qb_sym) + B sin(qb_sym) + D``: zero when ``qb_sym`` makes the normal
        vertical (eq. 15); the runtime keeps a previous ``q_b`` (the free angle) where
        this is at round-off level.
    """

    inputs: TableInputs
    qa_sym: sp.Symbol
    qb_sym: sp.Symbol
    A: sp.Expr
    B: sp.Expr
    D: sp.Expr
    ab2: sp.Expr
    disc: sp.Expr
    qb: sp.Expr
    qa_of_qb: sp.Expr
    axis_a_norm2_of_qb: sp.Expr
    psi_of_q: sp.Expr
    qa: sp.Expr
    axis_a_norm2: sp.Expr
    psi: sp.Expr
    psi_of_qb: sp.Expr
    residual_of_qb: sp.Expr
    cos_qb: sp.Expr
    sin_qb: sp.Expr
    cos_qa: sp.Expr
    sin_qa: sp.Expr


def derive_downhand(inputs: TableInputs | None = None) -> DownhandForms:
    """Derive the down-hand joint angles of a two-variable-joint table (eqs. 14-15).

    Parameters
    ----------
    inputs
        The symbolic inputs (default: a fresh :class:`TableInputs`).  Any entries may be
        replaced by numbers, e.g. to specialise to one table.

    Returns
    -------
    DownhandForms
        See its attributes; ``qa, qb, psi, ab2, disc, axis_a_norm2`` depend on the
        inputs and ``sigma`` only.
    """
    inp = inputs if inputs is not None else TableInputs()
    qa_sym = sp.Symbol("q_a", real=True)
    qb_sym = sp.Symbol("q_b", real=True)
    g = world_up_in_torg(inp.O_R_Torg)
    m = normal_in_tbl(inp.Tbl_R_Part, inp.Part_R_sur)
    w = Mat(inp.C2 * m)
    h = Mat(inp.C0.T * g)
    A, B, D = triangular_coefficients(inp.C1, w, h)
    qb = solve_qb(A, B, D, inp.sigma)
    qa_of_qb, axis_of_qb = solve_qa(inp.C1, w, h, qb_sym)
    psi_of_q = solve_psi(inp, qa_sym, qb_sym)
    cos_qb, sin_qb = cos_sin_qb(A, B, D, inp.sigma)
    rz_b = _rz_cs(cos_qb, sin_qb)
    y, x, axis_norm2 = _qa_terms(inp.C1, w, h, rz_b)
    y_b, x_b, _ = _qa_terms(inp.C1, w, h, rot_z(qb_sym))
    inv_n = 1 / sp.sqrt(x**2 + y**2)
    return DownhandForms(
        inputs=inp,
        qa_sym=qa_sym,
        qb_sym=qb_sym,
        A=A,
        B=B,
        D=D,
        ab2=A**2 + B**2,
        disc=D**2 - (A**2 + B**2),
        qb=qb,
        qa_of_qb=qa_of_qb,
        axis_a_norm2_of_qb=axis_of_qb,
        psi_of_q=psi_of_q,
        qa=sp.atan2(y, x),
        axis_a_norm2=axis_norm2,
        psi=_solve_psi_scaled(inp, y, x, rz_b),
        psi_of_qb=_solve_psi_scaled(inp, y_b, x_b, rot_z(qb_sym)),
        residual_of_qb=A * sp.cos(qb_sym) + B * sp.sin(qb_sym) + D,
        cos_qb=cos_qb,
        sin_qb=sin_qb,
        cos_qa=x * inv_n,
        sin_qa=y * inv_n,
    )


# ------------------------------------------- the forward chain: table top to flange


def rigid(top: Mat) -> Mat:
    """The 4x4 rigid transform whose rows 0-2 are ``top`` (3x4) and last row ``0 0 0 1``."""
    return Mat.vstack(Mat(top), Mat([[0, 0, 0, 1]]))


@dataclass(frozen=True)
class PoseInputs:
    """Symbolic inputs of the forward chain of Step 1 (rigid transforms: rows 0-2, mm).

    Per cell, with every constant product folded at run time: ``O_T0 = O_T_Torg T0``
    (the table base with the constant DH factor before joint ``a``), ``T1``,
    ``T2_Part = T2 Tbl_T_Part`` (the factor after joint ``b`` with the part mounting;
    ``T0, T1, T2`` of :func:`table_transforms`) and ``sur_T_flange = sur_T_tool
    tool_T_flange`` (the torch ``Sph(beta1, beta2, r_stk)``, :mod:`.torch_frame`, then the
    inverse of the robot's flange-to-tool transform). Per sample: ``cs = (cos q_a,
    sin q_a, cos q_b, sin q_b)`` of the joints (4x1; from the IK's algebraic forms,
    :attr:`DownhandForms.cos_qa` ..., no trigonometric call here), the sur frame
    ``Part_R_sur`` (3x3) and the weld point ``p`` (3x1, part frame, mm).
    """

    O_T0: Mat
    T1: Mat
    T2_Part: Mat
    sur_T_flange: Mat
    cs: Mat
    Part_R_sur: Mat
    p: Mat


@dataclass(frozen=True)
class PoseForms:
    """The forward chain of Step 1 as named intermediates (see :func:`derive_pose`).

    ``bindings`` ``(symbol, expr)`` in order, each expr reading the inputs and earlier
    bindings; the other attributes are expressions in the inputs and the bindings.
    4x4 results have the constant last row ``0 0 0 1``. The table top, the world sur
    frame (``O_R_part Part_R_sur``) and the torch tip are constant transforms of these
    (``O_T_Tbl = O_T_part inv(Tbl_T_Part)``, ``O_T_tool = O_T_flange inv(tool_T_flange)``),
    left to the run time.
    """

    bindings: tuple[tuple[sp.Symbol, sp.Expr], ...]
    O_T_part: Mat
    world_point: Mat
    psi: sp.Expr
    downhand_error: sp.Expr
    O_T_flange: Mat
    rz_error: sp.Expr


class _Binder:
    """Names every non-atomic entry of a matrix product, so that each product of the
    chain is computed once and the next reads its entries (no expression blow-up)."""

    def __init__(self) -> None:
        self.bindings: list[tuple[sp.Symbol, sp.Expr]] = []

    def scalar(self, name: str, expr: sp.Expr) -> sp.Expr:
        expr = sp.sympify(expr)
        if expr.is_Atom:
            return expr
        sym = sp.Symbol(name, real=True)
        self.bindings.append((sym, expr))
        return sym

    def matrix(self, name: str, M: Mat) -> Mat:
        rows, cols = M.shape
        if cols == 1:
            return Mat(rows, 1, [self.scalar(f"{name}_{i}", M[i, 0]) for i in range(rows)])
        return Mat(rows, cols, lambda i, j: self.scalar(f"{name}_{i}_{j}", M[i, j]))


def derive_pose(inp: PoseInputs) -> PoseForms:
    """Everything Step 1 needs once the table joints are known (eqs. 14-15 forward).

    * ``O_T_part = O_T_Torg prod_i A_i(q) Tbl_T_Part = O_T0 Rz(q_a) T1 Rz(q_b) T2_Part``
      (the part frame in the world; :func:`table_transforms` folds the fixed joints and
      DH offsets, ``Rz`` is formed from the given cos and sin), the world weld point
      ``O_T_part p``;
    * ``O_R_sur = O_R_part Part_R_sur``, the left side ``R_F`` of eq. 14;
    * ``psi = atan2(R_F[1, 0], R_F[0, 0])`` (eq. 14, as :func:`solve_psi`), in
      ``(-pi, pi]`` (``-pi`` is given as ``pi``);
    * the down-hand error ``atan2(sqrt(n_x^2 + n_y^2), n_z)`` of the world normal
      ``n = R_F e_z`` (rad; 0 when eq. 14 holds);
    * ``rz_error = |R_F - Rz(psi)|_F`` (Frobenius norm, at least the largest entry's
      magnitude; 0 when eq. 14 holds; a sum of squares: NaN in, NaN out), with
      ``cos psi = R_F[0, 0] / h``, ``sin psi = R_F[1, 0] / h``, ``h = hypot(R_F[0, 0],
      R_F[1, 0])`` (``cos(atan2(y, x)) = x / hypot(x, y)``: no further trigonometry);
    * the flange ``O_T_flange = O_T_sur sur_T_flange`` (``O_T_sur = [R_F, weld point]``,
      ``sur_T_flange = sur_T_tool tool_T_flange``; mm).

    Rotations about z only turn the first two columns: ``M Rz(q)`` costs 12
    multiplications. Every product is bound (:class:`_Binder`), left to right.
    """
    b = _Binder()
    ca, sa, cb, sb = inp.cs

    def rz(c: sp.Expr, s: sp.Expr) -> Mat:
        return rigid(Mat([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0]]))

    after_qa = b.matrix("after_qa", (rigid(inp.O_T0) * rz(ca, sa))[:3, :])
    after_T1 = b.matrix("after_T1", (rigid(after_qa) * rigid(inp.T1))[:3, :])
    after_qb = b.matrix("after_qb", (rigid(after_T1) * rz(cb, sb))[:3, :])
    part = b.matrix("part", (rigid(after_qb) * rigid(inp.T2_Part))[:3, :])
    R_part, o_part = part[:, :3], part[:, 3]
    weld = b.matrix("weld", Mat(R_part * inp.p + o_part))
    sur = b.matrix("sur", Mat(R_part * inp.Part_R_sur))
    angle = sp.atan2(sur[1, 0], sur[0, 0])
    psi_raw = b.scalar("psi_w", angle)  # in [-pi, pi]; -pi (y = -0, x < 0) reported as pi
    psi = sp.Piecewise((sp.pi, sp.Eq(psi_raw, -sp.pi)), (psi_raw, True))
    n = sur[:, 2]
    downhand = b.scalar("downhand_w", sp.atan2(sp.sqrt(n[0] ** 2 + n[1] ** 2), n[2]))
    # cos(atan2(y, x)) = x / sqrt(x^2 + y^2) (SymPy's own evaluation): Rz(psi) without a
    # library call
    c, s = sp.cos(angle), sp.sin(angle)
    rz_psi = Mat([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    rz_error = b.scalar(
        "rz_w", sp.sqrt(sum((sur[i, j] - rz_psi[i, j]) ** 2 for i in range(3) for j in range(3)))
    )
    flange = Mat(rigid(Mat.hstack(sur, weld)) * rigid(inp.sur_T_flange))
    return PoseForms(
        bindings=tuple(b.bindings),
        O_T_part=rigid(part),
        world_point=weld,
        psi=psi,
        downhand_error=downhand,
        O_T_flange=flange,
        rz_error=rz_error,
    )


# ------------------------------------------------------------ numeric (run time too)


def _rx(t: float) -> FloatArray:
    c, s = np.cos(t), np.sin(t)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rz(t: float) -> FloatArray:
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class TableConstants:
    """Constant factors of ``Torg_R_Tbl = C0 Rz(q_a) C1 Rz(q_b) C2`` (NumPy, 3x3 each).

    ``a``, ``b`` are the 0-based indices of the two variable joints (``a < b``).
    """

    C0: FloatArray
    C1: FloatArray
    C2: FloatArray
    a: int
    b: int


def _variable_joints(
    dh_rows: Sequence[Sequence[float]], q_fixed: Sequence[float | None]
) -> tuple[int, int]:
    """The 0-based indices ``a < b`` of the two variable joints (ValueError otherwise)."""
    if len(dh_rows) != len(q_fixed):
        raise ValueError(f"{len(dh_rows)} DH rows but {len(q_fixed)} joint entries")
    free = [i for i, q in enumerate(q_fixed) if q is None]
    if len(free) != 2:
        raise ValueError(f"the down-hand table needs exactly two variable joints, got {len(free)}")
    return free[0], free[1]


def table_constants(
    dh_rows: Sequence[Sequence[float]], q_fixed: Sequence[float | None]
) -> TableConstants:
    """Constant rotations ``C0, C1, C2`` of a table with exactly two variable joints.

    NumPy only (usable at run time).

    Parameters
    ----------
    dh_rows
        ``[(alpha, a, d, offset), ...]`` standard DH rows (rad, mm, mm, rad).
    q_fixed
        One entry per row: the joint value ``theta_i`` (rad, offset excluded) of a fixed
        joint, or ``None`` for a variable one.  Exactly two entries must be ``None``.

    Returns
    -------
    TableConstants
        ``C0 = prod_{i<a} Rz(theta_i + off_i) Rx(alpha_i) . Rz(off_a)``,
        ``C1 = Rx(alpha_a) . prod_{a<i<b} (...) . Rz(off_b)``,
        ``C2 = Rx(alpha_b) . prod_{i>b} (...)``.

    Raises
    ------
    ValueError
        If the lengths differ or the number of variable joints is not two.
    """
    a, b = _variable_joints(dh_rows, q_fixed)
    return TableConstants(*_split_chain(dh_rows, q_fixed, _rz, _rotation_links), a, b)


def _rotation_links(theta: float | None, d: float, a: float, alpha: float) -> Links:
    """The rotation part of one DH link: ``Rz(theta) Rx(alpha)``, or ``Rx(alpha)`` alone
    after a variable joint (``theta is None``)."""
    return (_rx(alpha),) if theta is None else (_rz(theta), _rx(alpha))


def _rigid_links(theta: float | None, d: float, a: float, alpha: float) -> Links:
    """One whole DH link ``Rz(theta) Tz(d) Tx(a) Rx(alpha)`` (4x4, mm), with ``theta = 0``
    after a variable joint (``theta is None``)."""
    return (dh_link_numeric(0.0 if theta is None else theta, alpha, a, d),)


def _split_chain(
    dh_rows: Sequence[Sequence[float]],
    q_fixed: Sequence[float | None],
    rz: Callable[[float], FloatArray],
    links: Callable[[float | None, float, float, float], Links],
) -> list[FloatArray]:
    """The DH chain cut at its two variable joints into three constant factors.

    Each fixed row contributes ``links(theta_i + off_i, d_i, a_i, alpha_i)``; a variable
    row closes the current factor with ``rz(off_i)`` and opens the next with
    ``links(None, d_i, a_i, alpha_i)``. The products are taken left to right, one factor
    at a time. Rows as :func:`table_constants`; ``q_fixed`` has exactly two ``None``.
    """
    size = rz(0.0).shape[0]
    mats = [np.eye(size) for _ in range(3)]
    seg = 0
    for (alpha, a, d, offset), q in zip(dh_rows, q_fixed, strict=True):
        if q is None:  # a variable joint closes one factor and opens the next
            mats[seg] = mats[seg] @ rz(offset)
            seg += 1
            factors = links(None, d, a, alpha)
        else:
            factors = links(float(q) + offset, d, a, alpha)
        for f in factors:
            mats[seg] = mats[seg] @ f
    return mats


def _rz4(t: float) -> FloatArray:
    T = np.eye(4)
    T[:3, :3] = _rz(t)
    return T


@dataclass(frozen=True)
class TableTransforms:
    """Constant factors of ``prod_i A_i(q) = T0 Rz(q_a) T1 Rz(q_b) T2`` (NumPy 4x4 each, mm).

    ``a``, ``b`` are the 0-based indices of the two variable joints (``a < b``); the
    rotation blocks of ``T0, T1, T2`` are ``C0, C1, C2`` of :func:`table_constants`.
    """

    T0: FloatArray
    T1: FloatArray
    T2: FloatArray
    a: int
    b: int


def table_transforms(
    dh_rows: Sequence[Sequence[float]], q_fixed: Sequence[float | None]
) -> TableTransforms:
    """Constant rigid factors ``T0, T1, T2`` of the whole table chain (eqs. 14-15 forward).

    NumPy only (usable at run time). With ``A_i = Rz(theta_i + off_i) Tz(d_i) Tx(a_i)
    Rx(alpha_i)`` and ``Rz(q + off) = Rz(q) Rz(off)`` (rotations about z commute):

    * ``T0 = prod_{i<a} A_i(theta_i) . Rz(off_a)``,
    * ``T1 = Tz(d_a) Tx(a_a) Rx(alpha_a) . prod_{a<i<b} A_i(theta_i) . Rz(off_b)``,
    * ``T2 = Tz(d_b) Tx(a_b) Rx(alpha_b) . prod_{i>b} A_i(theta_i)``,

    so ``prod_i A_i = T0 Rz(q_a) T1 Rz(q_b) T2`` with ``q_a, q_b`` the joint values
    (offsets excluded). Arguments and errors as :func:`table_constants`.
    """
    ia, ib = _variable_joints(dh_rows, q_fixed)
    return TableTransforms(*_split_chain(dh_rows, q_fixed, _rz4, _rigid_links), ia, ib)


def full_joint_vector(
    q_fixed: Sequence[float | None], qa: FloatArray, qb: FloatArray
) -> FloatArray:
    """All table joints ``(..., K)``: the fixed values with ``qa``, ``qb`` in the two gaps."""
    free = iter((qa, qb))
    joints = [np.asarray(next(free) if q is None else q, dtype=float) for q in q_fixed]
    return np.stack(np.broadcast_arrays(*joints), axis=-1)


# ------------------------------------------------------------------ numeric check


def _chain(dh_rows: Sequence[Sequence[float]], q: Sequence[float]) -> FloatArray:
    return dh_frames_numeric(dh_rows, q)[-1]


@dataclass(frozen=True)
class _Case:
    """One random table, base, part mounting, reachable sur frame and the joints used."""

    dh: list[tuple[float, ...]]
    q_fixed: list[float | None]
    O_R_Torg: FloatArray
    Tbl_R_Part: FloatArray
    Part_R_sur: FloatArray
    q_true: FloatArray


def _random_case(rng: np.random.Generator) -> _Case:
    k = int(rng.integers(2, 6))
    free = sorted(int(i) for i in rng.choice(k, 2, replace=False))
    dh = [
        tuple(
            float(v)
            for v in (
                rng.uniform(-np.pi, np.pi),
                *rng.uniform(-500, 500, 2),
                rng.uniform(-np.pi, np.pi),
            )
        )
        for _ in range(k)
    ]
    q_fixed = [None if i in free else float(rng.uniform(-np.pi, np.pi)) for i in range(k)]
    O_R_Torg, Tbl_R_Part = random_rotation(rng), random_rotation(rng)
    q_true = full_joint_vector(q_fixed, *rng.uniform(-np.pi, np.pi, 2))
    m = _chain(dh, q_true)[:3, :3].T @ O_R_Torg[2]  # reachable by construction
    a_part = Tbl_R_Part.T @ m
    n_part = np.cross(a_part, rng.normal(size=3))
    n_part /= np.linalg.norm(n_part)
    S = np.column_stack([n_part, np.cross(a_part, n_part), a_part])
    return _Case(dh, q_fixed, O_R_Torg, Tbl_R_Part, S, q_true)


def _evaluate_branches(
    cases: list[_Case],
) -> list[tuple[FloatArray, FloatArray, FloatArray]]:
    """``(qa, qb, psi)`` of both branches (sigma = +1, -1) from the derived closed forms."""
    forms = derive_downhand()
    f = sp.lambdify(
        forms.inputs.symbols(), [forms.qa, forms.qb, forms.psi], modules="numpy", cse=True
    )
    consts = [table_constants(c.dh, c.q_fixed) for c in cases]
    mats = [
        np.array([c.O_R_Torg for c in cases]),
        *(np.array([getattr(k, name) for k in consts]) for name in ("C0", "C1", "C2")),
        np.array([c.Tbl_R_Part for c in cases]),
        np.array([c.Part_R_sur for c in cases]),
    ]
    flat = [M[:, i, j] for M in mats for i in range(3) for j in range(3)]
    n = len(cases)
    out = []
    for sigma in (1.0, -1.0):
        qa, qb, psi = (np.broadcast_to(v, (n,)) for v in f(*flat, np.full(n, sigma)))
        out.append((qa, qb, psi))
    return out


def check_downhand(*, seed: int = 0, n: int = 1000) -> float:
    """Max down-hand residual of :func:`derive_downhand` over ``n`` random tables.

    Each case draws a table of 2-5 DH rows (random constants, two random variable
    joints, random fixed values), random ``O_R_Torg`` and ``Tbl_R_Part``, and a normal
    that some joint values make vertical.  Both branches (``sigma = +-1``) are evaluated
    from the derived closed forms; the residual is recomputed from the full numeric DH
    product (the textbook 4x4 link matrix, not ``C0, C1, C2``):
    ``max(|R_F e_z - e_z|, |R_F - Rz(psi)|)`` with
    ``R_F = O_R_Torg Torg_R_Tbl(q) Tbl_R_Part Part_R_sur``.
    """
    rng = np.random.default_rng(seed)
    cases = [_random_case(rng) for _ in range(n)]
    worst = 0.0
    for qa, qb, psi in _evaluate_branches(cases):
        for c, qa_k, qb_k, psi_k in zip(cases, qa, qb, psi, strict=True):
            R_tbl = _chain(c.dh, full_joint_vector(c.q_fixed, qa_k, qb_k))[:3, :3]
            R_F = c.O_R_Torg @ R_tbl @ c.Tbl_R_Part @ c.Part_R_sur
            res = max(np.abs(R_F[:, 2] - [0.0, 0.0, 1.0]).max(), np.abs(R_F - _rz(psi_k)).max())
            worst = max(worst, float(res))
    return worst


def check_downhand_branches(*, seed: int = 0, n: int = 1000) -> FloatArray:
    """Per case, the distance (rad) from the joints that generated the normal to the
    nearer of the two derived branches (wrapped to ``[-pi, pi]``), shape ``(n,)``.

    Generically a reachable normal has exactly these two solutions, so the generating
    joints must be one of them; the distance grows like ``sqrt(eps)`` only where the
    two branches merge (``disc -> 0``).
    """
    rng = np.random.default_rng(seed)
    cases = [_random_case(rng) for _ in range(n)]
    truth = np.array([[c.q_true[i] for i, q in enumerate(c.q_fixed) if q is None] for c in cases])
    dist = []
    for qa, qb, _psi in _evaluate_branches(cases):
        d = np.angle(np.exp(1j * (np.stack([qa, qb], -1) - truth)))
        dist.append(np.abs(d).max(axis=-1))
    return np.minimum(*dist)
