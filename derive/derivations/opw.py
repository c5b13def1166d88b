"""The ortho-parallel spherical-wrist (OPW) class: closed-form IK with symbolic parameters.

Every closed form here is *derived* from the generic OPW DH chain (:func:`opw_rows`,
the catalogue's section 0, in the OPW joint values ``q1..q6``) by SymPy and asserted
as an identity on the way, as :mod:`.arm` does for the WV15:

* at ``q = 0`` the arm points straight up: flange at ``(a1 + a2, b, c1 + c2 + c3 + c4)``,
  its frame parallel to the base (the OPW convention, asserted);
* the wrist centre ``W = p - c4 a`` (``p`` the flange origin, ``a`` its z axis) depends
  on ``q1..q3`` only;
* the arm plane: ``Rz(q1)^T W = (X, b, W_z)``, the lateral offset ``b`` along joint 2's
  axis; ``X = s1 sqrt(rho^2 - b^2)``, two shoulder branches, ``rho`` the distance from
  ``W`` to joint 1's axis, and ``(cos q1, sin q1) = (X W_x + b W_y, X W_y - b W_x)/rho^2``;
* ``H^2 = (X - a1)^2 + (W_z - c1)^2`` (the squared distance from ``W`` to joint 2's
  axis) is ``c2^2 + L3^2 + 2 c2 (c3 cos q3 - a2 sin q3)``, a function of ``q3`` alone;
  the linear trigonometric equation gives ``(cos q3, sin q3)``, two elbow branches,
  with the reach product ``D = ((c2 + L3)^2 - H^2)(H^2 - (c2 - L3)^2) >= 0``;
* ``(cos q23, sin q23)`` from a 2x2 linear system whose determinant is ``-H^2``;
* ``q4..q6`` from ``3_R_6 = (0_R_3)^T 0_R_6``, two wrist branches (the flip
  ``(q4 + pi, -q5, q6 + pi)``, asserted);
* ``cos q5`` as a function of ``W`` and ``a`` alone.

Symbols: OPW joint values ``q1..q6`` (rad; ``q_opw_i = sign_i q_i - offset_i`` from the
robot's own ``q``, :func:`robot_joint_values`); parameters ``a1, a2, b, c1, c3, c4``
(mm, real) and ``c2`` (mm, positive); ``L3`` (mm, positive, ``L3^2 = a2^2 + c3^2``);
the pose ``T[i, j]`` (the flange in the base frame); branch signs ``s1, s3, s5``;
``eps_len`` (mm), ``eps_ang``; the free angles ``q1_free``, ``q4_free`` (rad, OPW values;
``-offset_1`` and ``-offset_4`` give the robot's own joints 0, as the WV15 kernel).

Branch signs: shoulder ``s1 = sign(X)`` (the wrist centre in front of joint 1 along
the direction of the shoulder offset ``a1``); elbow ``s3 = sign(sin(q3 + psi3))`` with
``psi3 = atan2(a2, c3)`` (elbow up for an upright arm); wrist ``s5 = sign(sin q5)``.

Status bits (:data:`IK_STATUS_BITS`, the WV15 kernel's names and meanings):
1 out of reach (``rho^2 < b^2`` or ``D < 0``), 2 shoulder singular
(``rho^2 - b^2 < eps_len^2``: the two shoulder branches meet; where also
``rho < eps_len`` ``q1`` is free: ``q1_free`` on shoulder '+', ``q1_free + pi`` on '-'),
4 wrist singular (``|sin q5| < eps_ang``: ``q4 = q4_free``, ``q6`` carries the sum),
8 wrist centre on joint 2's axis (``H < eps_len``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from itertools import product

import numpy as np
import sympy as sp

from . import arm as wv15_arm
from .dh import DHRow, dh_chain
from .status import StatusBits, status_mask

__all__ = [
    "BRANCHES",
    "IK_STATUS_BITS",
    "OPWIK",
    "OPWIKBranches",
    "OPWSymbols",
    "class_lengths",
    "derived_opw_ik",
    "forward_kinematics",
    "linear_trig_solution",
    "opw_dh_rows",
    "opw_ik",
    "opw_ik_branches",
    "opw_measures",
    "opw_rows",
    "robot_joint_values",
]

#: The eight IK branches as sign triples (shoulder, elbow, wrist), in kernel order.
BRANCHES: tuple[tuple[int, int, int], ...] = tuple(product((1, -1), repeat=3))

#: The status bits: the WV15 kernel's own (:data:`.arm.IK_STATUS_BITS`), names and values.
IK_STATUS_BITS: StatusBits = wv15_arm.IK_STATUS_BITS


@dataclass(frozen=True)
class OPWSymbols:
    """The symbols the OPW derivation is written in (module docstring)."""

    q: tuple[sp.Symbol, ...]
    a1: sp.Symbol
    a2: sp.Symbol
    b: sp.Symbol
    c1: sp.Symbol
    c2: sp.Symbol
    c3: sp.Symbol
    c4: sp.Symbol
    L3: sp.Symbol  # sqrt(a2^2 + c3^2), a symbol so that the reach product factors
    T: sp.Matrix  # 4x4 of symbols T_i_j, the flange pose in the base frame
    s1: sp.Symbol
    s3: sp.Symbol
    s5: sp.Symbol
    eps_len: sp.Symbol
    eps_ang: sp.Symbol
    q1_free: sp.Symbol
    q4_free: sp.Symbol

    @staticmethod
    def make() -> OPWSymbols:
        q = sp.symbols("q1:7", real=True)
        a1, a2, b, c1, c3, c4 = sp.symbols("a1 a2 b c1 c3 c4", real=True)
        c2, L3 = sp.symbols("c2 L3", positive=True)
        T = sp.Matrix(4, 4, lambda i, j: sp.Symbol(f"T_{i}_{j}", real=True))
        s1, s3, s5 = sp.symbols("s1 s3 s5", real=True)
        eps_len, eps_ang = sp.symbols("eps_len eps_ang", positive=True)
        q1_free, q4_free = sp.symbols("q1_free q4_free", real=True)
        return OPWSymbols(
            q, a1, a2, b, c1, c2, c3, c4, L3, T, s1, s3, s5, eps_len, eps_ang, q1_free, q4_free
        )

    @property
    def params(self) -> tuple[sp.Symbol, ...]:
        """``(a1, a2, b, c1, c2, c3, c4)``."""
        return (self.a1, self.a2, self.b, self.c1, self.c2, self.c3, self.c4)

    def L3_value(self) -> sp.Expr:
        """``sqrt(a2^2 + c3^2)``: what the symbol ``L3`` stands for."""
        return sp.sqrt(self.a2**2 + self.c3**2)


def opw_rows(sym: OPWSymbols) -> list[DHRow]:
    """The generic OPW chain as standard DH rows ``(alpha, a, d, theta0)`` in ``q_opw``.

    ``[-pi/2, a1, c1, 0], [0, c2, b, -pi/2], [-pi/2, -a2, 0, -pi/2], [pi/2, 0, c3, 0],
    [-pi/2, 0, 0, 0], [0, 0, c4, pi]`` (the catalogue's section 0; :func:`opw_ik`
    asserts the OPW zero pose of them).
    """
    h = sp.pi / 2
    return [
        DHRow(-h, sym.a1, sym.c1, 0),
        DHRow(0, sym.c2, sym.b, -h),
        DHRow(-h, -sym.a2, 0, -h),
        DHRow(h, 0, sym.c3, 0),
        DHRow(-h, 0, 0, 0),
        DHRow(0, 0, sym.c4, sp.pi),
    ]


def opw_dh_rows(lengths: Sequence[float]) -> np.ndarray:
    """:func:`opw_rows` at numbers: ``(a1, a2, b, c1, c2, c3, c4)`` (mm) -> (6, 4) rows
    ``(alpha, a, d, theta0)`` in ``q_opw``, for numeric checks."""
    sym = OPWSymbols.make()
    values = dict(zip(sym.params, (float(v) for v in lengths), strict=True))
    return np.array(
        [
            [float(sp.sympify(e).subs(values)) for e in (r.alpha, r.a, r.d, r.offset)]
            for r in opw_rows(sym)
        ]
    )


def forward_kinematics(sym: OPWSymbols) -> list[sp.Matrix]:
    """``0_T_i`` for i = 1..6 of the generic OPW chain; the last is the flange pose."""
    return dh_chain(sym.q, opw_rows(sym))


def robot_joint_values(
    q_opw: tuple[sp.Expr, ...], signs: tuple[sp.Expr, ...], offsets: tuple[sp.Expr, ...]
) -> tuple[sp.Expr, ...]:
    """The robot's own joint values ``q_i = sign_i (q_opw_i + offset_i)`` (not wrapped)."""
    return tuple(s * (q + o) for q, s, o in zip(q_opw, signs, offsets, strict=True))


def _pw(*args: tuple[sp.Expr, sp.Basic]) -> sp.Expr:
    """``Piecewise`` without its (slow, here pointless) simplification of the conditions."""
    return sp.Piecewise(*args, evaluate=False)


def _is_zero(expr: sp.Expr) -> bool:
    e = sp.expand(expr)
    return e == 0 or sp.simplify(sp.trigsimp(e)) == 0


def _require(identity: sp.Expr, what: str) -> None:
    if not _is_zero(identity):
        raise AssertionError(f"derivation step failed: {what} is not an identity")


def _require_trig(identity: sp.Expr, qs: tuple[sp.Symbol, ...], what: str) -> None:
    """A polynomial identity in sines and cosines of the ``qs``: expanded, with
    ``sin^2 -> 1 - cos^2`` per angle, it must vanish (faster than ``simplify``)."""
    e = sp.expand(sp.expand_trig(identity))
    for q in qs:
        e = sp.expand(e.subs(sp.sin(q) ** 2, 1 - sp.cos(q) ** 2))
    if e != 0:
        raise AssertionError(f"derivation step failed: {what} is not an identity")


def _require_matrix(M: sp.Matrix, what: str) -> None:
    for e in M:
        _require(e, what)


def linear_trig_solution() -> tuple[tuple[sp.Symbol, ...], tuple[sp.Expr, sp.Expr]]:
    """``A x + B y = R``, ``x^2 + y^2 = 1`` solved by SymPy; returned with a sign ``s``.

    Returns ``((A, B, R, s, r), (x, y))`` with ``x = (A R - s B r)/(A^2 + B^2)``,
    ``y = (B R + s A r)/(A^2 + B^2)``, ``r = sqrt(A^2 + B^2 - R^2)``: asserted to be
    SymPy's two solutions for ``s = +1, -1``.
    """
    A, B, R, x, y = sp.symbols("A B R x y", real=True)
    s = sp.Symbol("s", real=True)
    r = sp.Symbol("r", nonnegative=True)
    sols = sp.solve([A * x + B * y - R, x**2 + y**2 - 1], [x, y], dict=True)
    if len(sols) != 2:
        raise AssertionError(f"the linear trigonometric equation has {len(sols)} solutions")
    root = sp.sqrt(A**2 + B**2 - R**2)
    den = A**2 + B**2
    mine = {sg: ((A * R - sg * B * root) / den, (B * R + sg * A * root) / den) for sg in (1, -1)}
    for sol in sols:
        if not any(
            all(sp.simplify(sol[v] - m[k]) == 0 for k, v in enumerate((x, y)))
            for m in mine.values()
        ):
            raise AssertionError(f"SymPy's solution {sol} is not of the signed form")
    return (A, B, R, s, r), ((A * R - s * B * r) / den, (B * R + s * A * r) / den)


@dataclass(frozen=True)
class OPWIK:
    """Closed-form IK of one branch ``(s1, s3, s5)``, staged.

    ``bindings`` ``(symbol, expr)`` in order, each in the pose entries ``T``, the
    parameters, the branch signs, ``eps_len, eps_ang, q1_free, q4_free`` and the
    bindings before it. ``q`` holds the OPW joint values ``q1..q6`` (rad), ``status``
    the bit mask of :data:`IK_STATUS_BITS`, ``H``, ``rho``, ``cos_q5`` the measures
    (``H`` depends on ``s1``, ``cos_q5`` on ``s1, s3``) and ``W`` the wrist centre
    (3x1, mm), all in the binding symbols; :meth:`flat` substitutes them away.
    """

    bindings: tuple[tuple[sp.Symbol, sp.Expr], ...]
    q: tuple[sp.Expr, ...]
    status: sp.Expr
    H: sp.Expr
    rho: sp.Expr
    cos_q5: sp.Expr
    W: sp.Matrix

    def flat(self, expr: sp.Expr) -> sp.Expr:
        """``expr`` with every binding symbol replaced by its expression."""
        out = sp.sympify(expr)
        for s, e in reversed(self.bindings):
            out = out.xreplace({s: e})
        return out


def _status(
    sym: OPWSymbols, X_sq: sp.Expr, reach: sp.Expr, wrist_sq: sp.Expr, Hsq: sp.Expr
) -> sp.Expr:
    return status_mask(
        IK_STATUS_BITS,
        {
            "OUT_OF_REACH": sp.Or(_lt(X_sq, 0), _lt(reach, 0)),
            "SHOULDER_SINGULAR": _lt(X_sq, sym.eps_len**2),
            "WRIST_SINGULAR": _lt(wrist_sq, sym.eps_ang**2),
            "ELBOW_FOLDED": _lt(Hsq, sym.eps_len**2),
        },
    )


def _assert_zero_pose(sym: OPWSymbols, T06: sp.Matrix) -> None:
    """At ``q_opw = 0`` the arm points up and the flange frame is parallel to the base."""
    T0 = T06.subs({q: 0 for q in sym.q})
    expected = sp.eye(4)
    expected[:3, 3] = sp.Matrix([sym.a1 + sym.a2, sym.b, sym.c1 + sym.c2 + sym.c3 + sym.c4])
    _require_matrix(T0 - expected, "the OPW zero pose")


def _wrist_chain(sym: OPWSymbols) -> tuple[sp.Matrix, sp.Matrix]:
    """``3_R_6(q4, q5, q6)`` and ``3_R_5(q4, q5)`` from rows 4..6 alone."""
    rows = opw_rows(sym)[3:]
    frames = dh_chain(sym.q[3:], rows)
    R36 = frames[2][:3, :3].applyfunc(sp.trigsimp)
    R35 = frames[1][:3, :3].applyfunc(sp.trigsimp)
    return R36, R35


def opw_ik(sym: OPWSymbols) -> OPWIK:
    """Derive the closed-form IK of the OPW class for the branch ``(s1, s3, s5)``.

    The branch signs and the parameters stay symbolic. Each step is asserted as a
    symbolic identity against the chain (module docstring).
    """
    frames = forward_kinematics(sym)
    T06 = frames[-1]
    q1, q2, q3, q4, q5, q6 = sym.q
    a1, a2, b, c1, c2, c3, c4, L3 = (*sym.params, sym.L3)
    _assert_zero_pose(sym, T06)

    # The wrist centre: flange origin minus c4 along the flange z axis; q1..q3 only.
    W_fk = (T06[:3, 3] - c4 * T06[:3, 2]).applyfunc(sp.trigsimp)
    if W_fk.free_symbols & {q4, q5, q6}:
        raise AssertionError("the wrist centre depends on the wrist joints")
    # The arm plane: in joint 1's frame the wrist centre is b along joint 2's axis.
    X_fk = sp.trigsimp(sp.cos(q1) * W_fk[0] + sp.sin(q1) * W_fk[1])
    _require(-sp.sin(q1) * W_fk[0] + sp.cos(q1) * W_fk[1] - b, "lateral offset b")
    H1_fk, H2_fk = sp.trigsimp(X_fk - a1), sp.trigsimp(W_fk[2] - c1)
    if (H1_fk.free_symbols | H2_fk.free_symbols) & {q1}:
        raise AssertionError("the arm-plane coordinates depend on q1")
    # H^2 (the distance from W to joint 2's axis, squared) depends on q3 alone.
    cq, sq = sp.symbols("cq3 sq3", real=True)
    Hsq_fk = sp.expand(sp.trigsimp(sp.expand(H1_fk**2 + H2_fk**2)))
    Hsq_lin = sp.expand(Hsq_fk.subs({sp.cos(q3): cq, sp.sin(q3): sq}))
    if Hsq_lin.free_symbols & {q1, q2, q3}:
        raise AssertionError(f"H^2 is not a function of q3: {Hsq_lin}")
    poly = sp.Poly(Hsq_lin, cq, sq)
    if poly.total_degree() != 1:
        raise AssertionError("H^2 is not linear in (cos q3, sin q3)")
    A3, B3, E3 = poly.coeff_monomial(cq), poly.coeff_monomial(sq), poly.coeff_monomial(1)
    _require(A3**2 + B3**2 - 4 * c2**2 * (a2**2 + c3**2), "|(A, B)| = 2 c2 L3")
    _require(E3 - c2**2 - (a2**2 + c3**2), "constant term c2^2 + L3^2")
    (A, B, R, s, r), (x_sol, y_sol) = linear_trig_solution()
    Hsq_s = sp.Symbol("Hsq", nonnegative=True)
    K = Hsq_s - c2**2 - L3**2  # = R: H^2 - c2^2 - L3^2
    reach_of_H = sp.expand(((c2 + L3) ** 2 - Hsq_s) * (Hsq_s - (c2 - L3) ** 2))
    radicand = (A**2 + B**2 - R**2).subs({A: A3, B: B3, R: K}).subs(a2**2, L3**2 - c3**2)
    _require(sp.expand(radicand) - reach_of_H, "the reach product D = A^2 + B^2 - R^2")
    den = sp.Integer(4) * c2**2 * L3**2  # A^2 + B^2
    to_elbow = {A: A3, B: B3, R: K, s: sym.s3}
    cos3_of = sp.expand(sp.numer(sp.together(x_sol)).subs(to_elbow)) / den
    sin3_of = sp.expand(sp.numer(sp.together(y_sol)).subs(to_elbow)) / den
    _require(sp.together(x_sol).as_numer_denom()[1] - (A**2 + B**2), "denominator A^2 + B^2")
    # The solved (cos q3, sin q3) satisfy both equations given r^2 = D, H^2 = Hsq.
    cs = {cq: cos3_of, sq: sin3_of}
    on = {r**2: reach_of_H, sym.s3**2: 1, L3**2: a2**2 + c3**2}
    _require(sp.expand(sp.expand(A3 * cq + B3 * sq - K).subs(cs) * den).subs(on), "elbow equation")
    unit = sp.expand(sp.expand((cq**2 + sq**2 - 1).subs(cs)) * den**2).subs(on)
    _require(sp.expand(unit).subs(on).subs(a2**2, L3**2 - c3**2), "cos^2 q3 + sin^2 q3 = 1")

    # (cos q23, sin q23) from the arm-plane coordinates: a 2x2 linear system.
    c23, s23, H1s, H2s = sp.symbols("c23 s23 H1s H2s", real=True)
    q23 = sp.Symbol("q23", real=True)
    to_23 = {sp.cos(q23): c23, sp.sin(q23): s23, sp.cos(q3): cq, sp.sin(q3): sq}
    eqs = [
        sp.expand(sp.expand_trig(sp.trigsimp(e.subs(q2, q23 - q3))).subs(to_23)) - hs
        for e, hs in ((H1_fk, H1s), (H2_fk, H2s))
    ]
    if any(e.free_symbols & {q2, q3, q23} for e in eqs):
        raise AssertionError("the arm-plane coordinates are not linear in (cos q23, sin q23)")
    M, rhs = sp.linear_eq_to_matrix(eqs, [c23, s23])
    det = sp.expand(M.det())
    Hsq_poly = E3 + A3 * cq + B3 * sq
    _require(sp.expand(det.subs(cq**2, 1 - sq**2)) + Hsq_poly, "2x2 determinant = -H^2")
    adj = M.adjugate() * rhs
    sol23 = (sp.expand(-adj[0]), sp.expand(-adj[1]))  # times H^2: divide by Hsq below

    # Numeric forms, staged: each binding is an expression in the pose entries, the
    # parameters, the signs and the bindings before it (what the kernel computes once).
    st = _Stages()
    T = sym.T
    wx, wy, wz = (st.let(f"w{k}", T[i, 3] - c4 * T[i, 2]) for i, k in enumerate("xyz"))
    rho_sq = st.let("rho_sq", wx**2 + wy**2)
    X_sq = st.let("X_sq", rho_sq - b**2)
    X = st.let("X", sym.s1 * sp.sqrt(sp.Max(0, X_sq)))
    rho_small = _lt(rho_sq, sym.eps_len**2)
    y1, x1 = st.let("y1", X * wy - b * wx), st.let("x1", X * wx + b * wy)
    cos1 = st.let("cos1", _pw((sym.s1 * sp.cos(sym.q1_free), rho_small), (x1 / rho_sq, True)))
    sin1 = st.let("sin1", _pw((sym.s1 * sp.sin(sym.q1_free), rho_small), (y1 / rho_sq, True)))
    theta1 = st.let(
        "theta1",
        _pw((sym.q1_free + (1 - sym.s1) * sp.pi / 2, rho_small), (sp.atan2(y1, x1), True)),
    )
    H1 = st.let("H1", cos1 * wx + sin1 * wy - a1)
    H2 = st.let("H2", wz - c1)
    Hsq = st.let("Hsq", H1**2 + H2**2)
    reach = st.let("reach", reach_of_H.subs(Hsq_s, Hsq))
    root = st.let("rootD", sp.sqrt(sp.Max(0, reach)))
    sub3 = {Hsq_s: Hsq, r: root}
    cos3n = st.let("cos3n", (cos3_of * den).xreplace(sub3))  # 4 c2^2 L3^2 cos q3
    sin3n = st.let("sin3n", (sin3_of * den).xreplace(sub3))
    theta3 = st.let("theta3", sp.atan2(sin3n, cos3n))
    cos3, sin3 = cos3n / den, sin3n / den
    on23 = {cq: cos3, sq: sin3, H1s: H1, H2s: H2}
    C23n = st.let("C23n", sol23[0].xreplace(on23))  # H^2 cos q23
    S23n = st.let("S23n", sol23[1].xreplace(on23))
    theta23 = st.let("theta23", sp.atan2(S23n, C23n))
    theta2 = theta23 - theta3

    # The wrist: 3_R_6 = (0_R_3)^T 0_R_6.
    R03_q23 = _in_q23(frames[2][:3, :3], sym, q23)
    on03 = {sp.cos(q1): cos1, sp.sin(q1): sin1, sp.cos(q23): C23n / Hsq, sp.sin(q23): S23n / Hsq}
    R36e = R03_q23.xreplace(on03).T * T[:3, :3]
    R36_fk, R35_fk = _wrist_chain(sym)
    a3 = R36_fk[:, 2]
    _require(a3[0] + sp.cos(q4) * sp.sin(q5), "3_a_6 x component")
    _require(a3[1] + sp.sin(q4) * sp.sin(q5), "3_a_6 y component")
    _require(a3[2] - sp.cos(q5), "3_a_6 z component")
    _require_matrix(
        R36_fk.subs({q4: q4 + sp.pi, q5: -q5, q6: q6 + sp.pi}) - R36_fk, "wrist flip of 3_R_6"
    )
    _require_matrix(
        R36_fk.subs(q5, 0) - R36_fk.subs({q5: 0, q4: 0}).subs(q6, q4 + q6), "q4 + q6 at q5 = 0"
    )
    R36 = sp.Matrix(3, 3, lambda i, j: st.let(f"R36_{i}{j}", R36e[i, j]))
    ax3, ay3, az3 = R36[0, 2], R36[1, 2], R36[2, 2]
    wrist_sq = st.let("wrist_sq", ax3**2 + ay3**2)
    wrist_small = _lt(wrist_sq, sym.eps_ang**2)
    sq45 = st.let("sq45", sp.sqrt(wrist_sq))
    s5 = sym.s5 * sq45
    theta4 = st.let(
        "theta4", _pw((sym.q4_free, wrist_small), (sp.atan2(-sym.s5 * ay3, -sym.s5 * ax3), True))
    )
    theta5 = st.let("theta5", sp.atan2(s5, az3))
    cos4 = st.let("cos4", _pw((sp.cos(sym.q4_free), wrist_small), (-sym.s5 * ax3 / sq45, True)))
    sin4 = st.let("sin4", _pw((sp.sin(sym.q4_free), wrist_small), (-sym.s5 * ay3 / sq45, True)))
    R35 = R35_fk.xreplace({sp.cos(q4): cos4, sp.sin(q4): sin4, sp.cos(q5): az3, sp.sin(q5): s5})
    R56 = R35.T * R36
    # 5_R_6 = Rz(q6 + theta0_6): read the sign of (cos q6, sin q6) off the chain.
    R56_fk = sp.simplify(R35_fk.T * R36_fk)
    k6 = _sign_of(R56_fk[0, 0], sp.cos(q6))
    _require(R56_fk[1, 0] - k6 * sp.sin(q6), "5_R_6 (1, 0) = k6 sin q6")
    theta6 = st.let("theta6", sp.atan2(k6 * R56[1, 0], k6 * R56[0, 0]))

    status = _status(sym, X_sq, reach, wrist_sq, Hsq)
    q = (theta1, theta2, theta3, theta4, theta5, theta6)
    W = sp.Matrix([wx, wy, wz])
    return OPWIK(tuple(st.bindings), q, status, sp.sqrt(Hsq), sp.sqrt(rho_sq), az3, W)


class _Stages:
    """An ordered list of ``(symbol, expr)`` bindings."""

    def __init__(self) -> None:
        self.bindings: list[tuple[sp.Symbol, sp.Expr]] = []

    def let(self, name: str, expr: sp.Expr) -> sp.Symbol:
        s = sp.Symbol(f"ik_{name}", real=True)
        self.bindings.append((s, expr))
        return s


def _lt(a: sp.Expr, b: sp.Expr) -> sp.Basic:
    return sp.StrictLessThan(a, b, evaluate=False)


def _sign_of(expr: sp.Expr, target: sp.Expr) -> int:
    """+1 or -1 where ``expr = +-target`` identically."""
    for k in (1, -1):
        if _is_zero(expr - k * target):
            return k
    raise AssertionError(f"{expr} is not +-{target}")


def _in_q23(M: sp.Matrix, sym: OPWSymbols, q23: sp.Symbol) -> sp.Matrix:
    """A matrix of ``q1, q2, q3`` written in ``q1`` and ``q23 = q2 + q3``."""
    q2, q3 = sym.q[1:3]
    M = M.applyfunc(lambda e: sp.simplify(sp.trigsimp(e).subs(q2, q23 - q3)))
    if M.free_symbols & {q2, q3}:
        raise AssertionError("0_R_3 does not depend on q2 + q3 alone")
    return M


def _turn_pi(theta: sp.Expr) -> sp.Expr:
    """``theta + pi`` wrapped into (-pi, pi] (theta in (-pi, pi])."""
    return _pw((theta - sp.pi, theta > 0), (theta + sp.pi, True))


@dataclass(frozen=True)
class OPWIKBranches:
    """The eight branches in :data:`BRANCHES` order, sharing intermediates.

    ``bindings`` ``(symbol, expr)`` in order, in the pose entries, the parameters and
    earlier bindings: each binding of :class:`OPWIK` once per combination of the signs
    it depends on (``rho^2``, ``W`` once; ``theta1``, ``H^2``, the reach product per
    shoulder; ``theta3``, ``theta23``, ``3_R_6``, the wrist-'+' angles per shoulder and
    elbow). The wrist-'-' branch is the flip ``(q4 + pi, -q5, q6 + pi)`` of the '+'
    one (at the wrist singularity ``q4`` stays ``q4_free`` and ``q6`` is kept): 2 + 4
    + 4 + 12 = 22 atan2 calls. ``q[b]`` the OPW joint values of branch ``b``,
    ``status[b]`` its bit mask, ``H[b]`` and ``cos_q5[b]`` its measures, all in the
    binding symbols.
    """

    bindings: tuple[tuple[sp.Symbol, sp.Expr], ...]
    q: tuple[tuple[sp.Expr, ...], ...]
    status: tuple[sp.Expr, ...]
    H: tuple[sp.Expr, ...]
    cos_q5: tuple[sp.Expr, ...]


def opw_ik_branches(sym: OPWSymbols, ik: OPWIK) -> OPWIKBranches:
    """All eight branches of :func:`opw_ik`; the wrist flip shares the wrist atan2 calls."""
    signs = (sym.s1, sym.s3, sym.s5)
    deps: dict[sp.Symbol, set[sp.Symbol]] = {}
    for s, e in ik.bindings:
        d = set(e.free_symbols & set(signs))
        for f in e.free_symbols & deps.keys():
            d |= deps[f]
        deps[s] = d
    bindings: list[tuple[sp.Symbol, sp.Expr]] = []
    made: dict[str, sp.Symbol] = {}
    per: dict[tuple[int, int, int], tuple[tuple[sp.Expr, ...], sp.Expr, sp.Expr, sp.Expr]] = {}
    for s1, s3 in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
        values = dict(zip(signs, (s1, s3, 1), strict=True))
        mapping: dict[sp.Symbol, sp.Symbol] = {}
        for s, e in ik.bindings:
            tag = "".join(("p" if values[g] > 0 else "m") for g in signs if g in deps[s])
            name = f"{s.name}_{tag}" if tag else s.name
            if name not in made:
                made[name] = sp.Symbol(name, real=True)
                bindings.append((made[name], e.xreplace(mapping).xreplace(values)))
            mapping[s] = made[name]

        def here(expr: sp.Expr, mapping: dict = mapping, values: dict = values) -> sp.Expr:
            return sp.sympify(expr).xreplace(mapping).xreplace(values)

        q_plus = tuple(here(e) for e in ik.q)
        status = here(ik.status)
        small = _lt(mapping[_binding(ik, "ik_wrist_sq")], sym.eps_ang**2)
        t4, t5, t6 = q_plus[3:]
        flip = (
            _pw((t4, small), (_turn_pi(t4), True)),
            -t5,
            _pw((t6, small), (_turn_pi(t6), True)),
        )
        H, c5 = here(ik.H), here(ik.cos_q5)
        per[(s1, s3, 1)] = (q_plus, status, H, c5)
        per[(s1, s3, -1)] = ((*q_plus[:3], *flip), status, H, c5)
    rows = [per[b] for b in BRANCHES]
    return OPWIKBranches(
        tuple(bindings),
        tuple(r[0] for r in rows),
        tuple(r[1] for r in rows),
        tuple(r[2] for r in rows),
        tuple(r[3] for r in rows),
    )


def _binding(ik: OPWIK, name: str) -> sp.Symbol:
    for s, _ in ik.bindings:
        if s.name == name:
            return s
    raise KeyError(name)


@cache
def derived_opw_ik() -> tuple[OPWSymbols, OPWIK]:
    """The OPW IK, derived once per process and cached, with its symbols."""
    sym = OPWSymbols.make()
    return sym, opw_ik(sym)


def opw_measures(sym: OPWSymbols, ik: OPWIK) -> dict[str, sp.Expr]:
    """The generalised measures, in the wrist centre and the approach.

    ``H`` distance from the wrist centre to joint 2's axis (per shoulder branch ``s1``);
    ``rho`` distance to joint 1's axis; ``cos_q5`` (per ``s1, s3``); ``L2 = c2`` (the
    distance between the axes of joints 2 and 3); ``L3 = sqrt(a2^2 + c3^2)`` (from the
    wrist centre to joint 3's axis); ``C = (L2 + L3)/2``. Asserted: ``H`` and ``rho``
    are those distances on the chain; ``L3`` on the chain.
    """
    frames = forward_kinematics(sym)
    W_fk = frames[-1][:3, 3] - sym.c4 * frames[-1][:3, 2]
    # joint 2's axis: through frame 1's origin along its z; joint 1's: the base z axis.
    for k, label in ((1, "H"), (0, "rho")):
        T = frames[k - 1] if k else sp.eye(4)
        o, z = T[:3, 3], T[:3, 2]
        v = W_fk - o
        dist_sq = v.dot(v) - v.dot(z) ** 2
        target = {
            "H": (sp.cos(sym.q[0]) * W_fk[0] + sp.sin(sym.q[0]) * W_fk[1] - sym.a1) ** 2
            + (W_fk[2] - sym.c1) ** 2,
            "rho": W_fk[0] ** 2 + W_fk[1] ** 2,
        }[label]
        _require_trig(dist_sq - target, sym.q[:3], f"{label}^2 is the squared distance")
    # L3: the wrist centre from joint 3's axis (frame 2's z through its origin).
    o3, z3 = frames[1][:3, 3], frames[1][:3, 2]
    v3 = W_fk - o3
    _require_trig(
        v3.dot(v3) - v3.dot(z3) ** 2 - (sym.a2**2 + sym.c3**2), sym.q[:3], "L3^2 = a2^2 + c3^2"
    )
    return {"H": ik.H, "rho": ik.rho, "cos_q5": ik.cos_q5, **class_lengths(sym)}


def class_lengths(sym: OPWSymbols) -> dict[str, sp.Expr]:
    """``L2 = c2``, ``L3 = sqrt(a2^2 + c3^2)`` and the default ``C = (L2 + L3)/2`` (mm)."""
    L2, L3 = sym.c2, sym.L3_value()
    return {"L2": L2, "L3": L3, "C": (L2 + L3) / 2}
