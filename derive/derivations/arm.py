"""Cybotech WV15 (Table 1): forward kinematics and closed-form inverse kinematics.

Every closed form here is *derived* from the DH chain of Table 1 by SymPy (and
asserted as an identity on the way), not transcribed from the paper's print:

* forward kinematics ``B_T_6(q)`` (eq. 16);
* the wrist centre ``p`` (the flange origin: ``a4 = a5 = d5 = d6 = 0``) depends on
  ``q1..q3`` only, which partitions the problem (eq. 17-18);
* ``theta1`` from the arm plane, two shoulder branches (eq. 17);
* ``H^2 = a2^2 + d4^2 - 2 a2 d4 sin(theta3)``, hence ``sin(theta3)`` from ``H``;
  two elbow branches (eqs. 18-21); ``H = C = (a2 + d4)/2`` gives ``sin(theta3) = 1/2``
  for the WV15 (the paper's 30 deg; 150 deg on the other elbow branch, eq. 22);
* ``(cos theta23, sin theta23)`` from a 2x2 linear system in ``H1, H2`` (the
  appendix's ``xi_23 / (2 d4 H^2)`` and ``eta_23 / (2 d4 H^2)``);
* ``theta4..theta6`` from ``3_R_6 = (0_R_3)^T 0_R_6``, two wrist branches;
* ``cos(theta5)`` as a function of the wrist position ``p`` and approach ``a``
  alone (eq. 48 and the appendix).

Symbols: joint angles ``q1..q6`` (rad); lengths ``d1, a2, d4`` (mm, positive);
the pose ``B_T_6`` entries ``T[i, j]`` in the arm base frame B; branch signs
``s1`` (shoulder), ``s3`` (elbow), ``s5`` (wrist), each +1 or -1.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache
from itertools import product

import sympy as sp

from .dh import DHRow, dh_chain
from .status import StatusBits, status_mask

__all__ = [
    "BRANCHES",
    "WV15",
    "ArmIK",
    "ArmIKBranches",
    "ArmSymbols",
    "arm_ik",
    "arm_rows",
    "cos_theta5_appendix",
    "derived_ik",
    "forward_kinematics",
    "ik_branches",
]

#: Table 1 of the paper: d1 = a2 = d4 = 1000 mm.
WV15: dict[str, int] = {"d1": 1000, "a2": 1000, "d4": 1000}

#: The eight IK branches as sign triples (shoulder, elbow, wrist), in kernel order.
BRANCHES: tuple[tuple[int, int, int], ...] = tuple(product((1, -1), repeat=3))


@dataclass(frozen=True)
class ArmSymbols:
    """The symbols the arm derivation is written in."""

    q: tuple[sp.Symbol, ...]
    d1: sp.Symbol
    a2: sp.Symbol
    d4: sp.Symbol
    T: sp.Matrix  # 4x4 of symbols T_i_j, the pose B_T_6
    s1: sp.Symbol
    s3: sp.Symbol
    s5: sp.Symbol
    eps_len: sp.Symbol  # mm: rho and H below this are singular
    eps_ang: sp.Symbol  # sin(theta5) below this is the wrist singularity

    @staticmethod
    def make() -> ArmSymbols:
        q = sp.symbols("q1:7", real=True)
        d1, a2, d4 = sp.symbols("d1 a2 d4", positive=True)
        T = sp.Matrix(4, 4, lambda i, j: sp.Symbol(f"T_{i}_{j}", real=True))
        s1, s3, s5 = sp.symbols("s1 s3 s5", real=True)
        eps_len, eps_ang = sp.symbols("eps_len eps_ang", positive=True)
        return ArmSymbols(q, d1, a2, d4, T, s1, s3, s5, eps_len, eps_ang)


def arm_rows(sym: ArmSymbols) -> list[DHRow]:
    """Table 1 as standard DH rows (alpha, a, d), offsets zero."""
    h = sp.pi / 2
    return [
        DHRow(h, 0, sym.d1),
        DHRow(0, sym.a2, 0),
        DHRow(-h, 0, 0),
        DHRow(h, 0, sym.d4),
        DHRow(-h, 0, 0),
        DHRow(0, 0, 0),
    ]


def forward_kinematics(sym: ArmSymbols) -> list[sp.Matrix]:
    """``0_T_i`` for i = 1..6 of the WV15 (eq. 16); the last is ``B_T_6``."""
    return dh_chain(sym.q, arm_rows(sym))


def _is_zero(expr: sp.Expr) -> bool:
    return sp.simplify(sp.trigsimp(sp.expand(expr))) == 0


def _require(identity: sp.Expr, what: str) -> None:
    if not _is_zero(identity):
        raise AssertionError(f"derivation step failed: {what} is not an identity")


@dataclass(frozen=True)
class ArmIK:
    """Closed-form inverse kinematics of one branch, as expressions in ``T``.

    ``q`` holds theta1..theta6 (rad); ``status`` is an integer bit mask:
    1 = out of reach (eq. 19 violated), 2 = shoulder singular (rho < eps_len,
    theta1 free: 0 is chosen on the '+' shoulder, pi on the '-'), 4 = wrist
    singular (|sin theta5| < eps_ang, theta4 free: 0 is chosen and theta6 carries
    theta4 + theta6), 8 = wrist centre on the shoulder (H < eps_len).
    """

    q: tuple[sp.Expr, ...]
    status: sp.Expr
    H: sp.Expr
    rho: sp.Expr
    cos_q5: sp.Expr
    #: Intermediate expressions the eight-branch kernel shares between branches
    #: (:func:`ik_branches`): ``theta1``, ``theta3``, ``theta23``, ``theta4..6`` and
    #: the squares the status bits compare (``Hsq``, ``cos3_sq``, ``wrist_sq``), each
    #: still in the symbolic signs.
    parts: dict[str, sp.Expr] = field(default_factory=dict, compare=False)


#: The bits of the IK status mask of :class:`ArmIK` (kernels ``arm_ik``,
#: ``arm_ik_on_track``): out of reach (eq. 19 violated), shoulder singular
#: (``rho < eps_len``, theta1 free), wrist singular (``|sin theta5| < eps_ang``, theta4
#: free), elbow folded (wrist centre on the shoulder, ``H < eps_len``).
IK_STATUS_BITS: StatusBits = (
    ("OUT_OF_REACH", 1),
    ("SHOULDER_SINGULAR", 2),
    ("WRIST_SINGULAR", 4),
    ("ELBOW_FOLDED", 8),
)


def _status(
    sym: ArmSymbols, cos3_sq: sp.Expr, rho_sq: sp.Expr, wrist_sq: sp.Expr, Hsq: sp.Expr
) -> sp.Expr:
    """The bit mask of :class:`ArmIK` (:data:`IK_STATUS_BITS`) from the squares it compares."""
    return status_mask(
        IK_STATUS_BITS,
        {
            "OUT_OF_REACH": cos3_sq < 0,
            "SHOULDER_SINGULAR": rho_sq < sym.eps_len**2,
            "WRIST_SINGULAR": wrist_sq < sym.eps_ang**2,
            "ELBOW_FOLDED": Hsq < sym.eps_len**2,
        },
    )


def arm_ik(sym: ArmSymbols) -> ArmIK:
    """Derive the closed-form IK of the WV15 for the branch ``(s1, s3, s5)``.

    The branch signs stay symbolic; substitute +-1 for each of the eight branches.
    Each derivation step is asserted as a symbolic identity against the chain.
    """
    frames = forward_kinematics(sym)
    T06 = frames[-1]
    q1, q2, q3, q4, q5, q6 = sym.q
    d1 = sym.d1

    # Wrist partition: the flange origin is the wrist centre, a function of q1..q3.
    p_fk = T06[:3, 3]
    if p_fk.free_symbols & {q4, q5, q6}:
        raise AssertionError("wrist centre depends on the wrist joints")

    # Eq. 17: the wrist centre lies in the plane of the arm, -s1 px + c1 py = 0.
    _require(-sp.sin(q1) * p_fk[0] + sp.cos(q1) * p_fk[1], "arm-plane condition")
    # H1 = c1 px + s1 py and H2 = pz - d1 in terms of the joints.
    H1_fk = sp.trigsimp(sp.cos(q1) * p_fk[0] + sp.sin(q1) * p_fk[1])
    H2_fk = sp.trigsimp(p_fk[2] - d1)
    # Eqs. 18-21: H^2 depends on theta3 alone.
    sin3 = sp.Symbol("sin3")
    Hsq_fk = sp.trigsimp(sp.expand(H1_fk**2 + H2_fk**2))
    Hsq_lin = sp.expand(Hsq_fk.subs(sp.sin(q3), sin3))
    if Hsq_lin.free_symbols & {q1, q2, q3}:
        raise AssertionError(f"H^2 is not a function of sin(theta3): {Hsq_lin}")
    Hsq_sym = sp.Symbol("Hsq", positive=True)
    (sin3_of_H,) = sp.solve(sp.Eq(Hsq_lin, Hsq_sym), sin3)

    # (cos q23, sin q23) from H1, H2: a linear system with determinant H^2.
    c3s, s3s, c23, s23 = sp.symbols("c3s s3s c23 s23", real=True)
    H1s, H2s = sp.symbols("H1s H2s", real=True)
    to_23 = {
        sp.cos(q2): c23 * c3s + s23 * s3s,
        sp.sin(q2): s23 * c3s - c23 * s3s,
        sp.cos(q3): c3s,
        sp.sin(q3): s3s,
    }
    eqs = [
        sp.expand(sp.expand_trig(H1_fk).subs(to_23)) - H1s,
        sp.expand(sp.expand_trig(H2_fk).subs(to_23)) - H2s,
    ]
    A, rhs = sp.linear_eq_to_matrix(eqs, [c23, s23])
    det = sp.expand(A.det())
    # The determinant is H^2 once c3^2 = 1 - s3^2 and s3 = sin3_of_H (the
    # appendix's 2 d4 H^2 denominator): assert it, then divide by H^2 itself.
    _require(det.subs(c3s**2, 1 - s3s**2).subs(s3s, sin3_of_H) - Hsq_sym, "2x2 determinant = H^2")
    adj = A.adjugate() * rhs
    sol23 = {c23: sp.expand(adj[0]) / Hsq_sym, s23: sp.expand(adj[1]) / Hsq_sym}

    # Numeric form, written in the pose entries.
    T = sym.T
    px, py, pz = T[0, 3], T[1, 3], T[2, 3]
    rho = sp.sqrt(px**2 + py**2)
    rho_small = px**2 + py**2 < sym.eps_len**2
    c1 = sp.Piecewise((sym.s1, rho_small), (sym.s1 * px / rho, True))
    s1 = sp.Piecewise((0, rho_small), (sym.s1 * py / rho, True))
    H1 = c1 * px + s1 * py
    H2 = pz - d1
    Hsq = H1**2 + H2**2
    k3 = sin3_of_H.subs(Hsq_sym, Hsq)  # sin(theta3), eq. 20 rearranged
    # cos^2(theta3) = 1 - sin^2, factored by SymPy into
    # ((a2 + d4)^2 - H^2) (H^2 - (a2 - d4)^2) / (4 a2^2 d4^2): eq. 21's reach bound
    # as a product, free of the cancellation of 1 - k^2 near |k| = 1.
    cos3_sq_of_H = sp.factor(1 - sin3_of_H**2)
    _require(cos3_sq_of_H - (1 - sin3_of_H**2), "factored cos^2(theta3)")
    cos3_sq = cos3_sq_of_H.subs(Hsq_sym, Hsq)
    c3 = sym.s3 * sp.sqrt(sp.Max(0, cos3_sq))
    theta3 = sp.atan2(k3, c3)
    sub = {c3s: c3, s3s: k3, H1s: H1, H2s: H2, Hsq_sym: Hsq}
    C23 = sol23[c23].subs(sub)
    S23 = sol23[s23].subs(sub)
    theta1 = sp.atan2(s1, c1)
    theta23 = sp.atan2(S23, C23)
    theta2 = theta23 - theta3

    # Wrist: 3_R_6 = (0_R_3)^T 0_R_6 with 0_R_3 from (c1, s1, c23, s23).
    R03_q23, q23 = _in_q23(frames[2][:3, :3], sym)
    R03 = R03_q23.subs({sp.cos(q1): c1, sp.sin(q1): s1, sp.cos(q23): C23, sp.sin(q23): S23})
    R06 = T[:3, :3]
    R36 = R03.T * R06
    # Structure of 3_R_6(q4, q5, q6), derived from the chain:
    R36_fk = sp.simplify(frames[2][:3, :3].T * T06[:3, :3])
    a3 = R36_fk[:, 2]  # (-c4 s5, -s4 s5, c5)
    _require(a3[0] + sp.cos(q4) * sp.sin(q5), "3_a_6 x component")
    _require(a3[1] + sp.sin(q4) * sp.sin(q5), "3_a_6 y component")
    _require(a3[2] - sp.cos(q5), "3_a_6 z component")
    ax3, ay3, az3 = R36[0, 2], R36[1, 2], R36[2, 2]
    s5 = sym.s5 * sp.sqrt(ax3**2 + ay3**2)
    wrist_small = ax3**2 + ay3**2 < sym.eps_ang**2
    theta4 = sp.Piecewise((0, wrist_small), (sp.atan2(-sym.s5 * ay3, -sym.s5 * ax3), True))
    theta5 = sp.atan2(s5, az3)
    # theta6 from 5_R_6 = Rz(theta6) = (3_R_5)^T 3_R_6, valid also at theta5 = 0.
    R35_fk = sp.simplify(frames[2][:3, :3].T * frames[4][:3, :3])
    # cos and sin of theta4 as the normalised atan2 arguments: no function calls.
    sq45 = sp.sqrt(ax3**2 + ay3**2)
    c4 = sp.Piecewise((1, wrist_small), (-sym.s5 * ax3 / sq45, True))
    s4 = sp.Piecewise((0, wrist_small), (-sym.s5 * ay3 / sq45, True))
    c5 = az3
    R35 = R35_fk.subs({sp.cos(q4): c4, sp.sin(q4): s4, sp.cos(q5): c5, sp.sin(q5): s5})
    R56 = R35.T * R36
    theta6 = sp.atan2(R56[1, 0], R56[0, 0])

    H = sp.sqrt(Hsq)
    status = _status(sym, cos3_sq, px**2 + py**2, ax3**2 + ay3**2, Hsq)
    cos_q5 = az3
    parts = {
        "theta1": theta1, "theta3": theta3, "theta23": theta23,
        "theta4": theta4, "theta5": theta5, "theta6": theta6,
        "Hsq": Hsq, "cos3_sq": cos3_sq, "wrist_sq": ax3**2 + ay3**2,
    }  # fmt: skip
    _assert_branch_symmetries(sym, R03_q23, q23, sol23, (c3s, H1s, c23, s23), R36_fk)
    return ArmIK((theta1, theta2, theta3, theta4, theta5, theta6), status, H, rho, cos_q5, parts)


def _assert_branch_symmetries(
    sym: ArmSymbols,
    R03: sp.Matrix,
    q23: sp.Symbol,
    sol23: dict[sp.Symbol, sp.Expr],
    syms23: tuple[sp.Symbol, ...],
    R36_fk: sp.Matrix,
) -> None:
    """The identities :func:`ik_branches` builds the eight branches from.

    * wrist flip: ``3_R_6(q4 + pi, -q5, q6 + pi) = 3_R_6(q4, q5, q6)``;
    * arm mirror: ``0_R_3(q1 + pi, -q23) = 0_R_3(q1, q23) Rz(pi)``, hence
      ``3_R_6(q4, -q5, q6 + pi) = Rz(pi)^T 3_R_6(q4, q5, q6)``: the other shoulder
      with the other elbow sees the same wrist problem turned by pi about z3;
    * the 2x2 system for (cos q23, sin q23) under ``H1 -> -H1, c3 -> -c3`` (the
      other shoulder: ``H1 = s1 rho``; the other elbow) keeps ``cos q23`` and
      negates ``sin q23``: ``theta23 -> -theta23``.
    """
    q1, q4, q5, q6 = sym.q[0], *sym.q[3:]
    _require_matrix(
        R36_fk.subs({q4: q4 + sp.pi, q5: -q5, q6: q6 + sp.pi}) - R36_fk, "wrist flip of 3_R_6"
    )
    Rz_pi = sp.diag(-1, -1, 1)
    _require_matrix(R03.subs({q1: q1 + sp.pi, q23: -q23}) - R03 * Rz_pi, "arm mirror of 0_R_3")
    _require_matrix(
        R36_fk.subs({q5: -q5, q6: q6 + sp.pi}) - Rz_pi.T * R36_fk, "arm mirror of 3_R_6"
    )
    c3s, H1s, c23, s23 = syms23
    mirror = {H1s: -H1s, c3s: -c3s}
    _require(sol23[c23].subs(mirror, simultaneous=True) - sol23[c23], "mirror keeps cos q23")
    _require(sol23[s23].subs(mirror, simultaneous=True) + sol23[s23], "mirror negates sin q23")


def _require_matrix(M: sp.Matrix, what: str) -> None:
    for e in M:
        _require(e, what)


def _turn_pi(theta: sp.Expr) -> sp.Expr:
    """``theta + pi`` wrapped into (-pi, pi] (theta in (-pi, pi])."""
    return sp.Piecewise((theta - sp.pi, theta > 0), (theta + sp.pi, True))


def _reflect(theta: sp.Expr) -> sp.Expr:
    """``pi - theta`` wrapped into (-pi, pi]: ``atan2(y, -x)`` from ``atan2(y, x)``."""
    return sp.Piecewise((sp.pi - theta, theta >= 0), (-sp.pi - theta, True))


@dataclass(frozen=True)
class ArmIKBranches:
    """The eight IK branches, in :data:`BRANCHES` order, sharing their atan2 calls.

    ``bindings`` are the shared intermediates ``(symbol, expr)`` (the angles of
    the two shoulder-'+', wrist-'+' solutions and the squared measures the
    status bits compare), in the pose entries; ``q[b]`` holds theta1..theta6 of
    branch ``b`` (rad, each in (-pi, pi] but theta2, a difference of two such)
    and ``status[b]`` its bit mask (:class:`ArmIK`), both in the binding symbols.
    """

    bindings: tuple[tuple[sp.Symbol, sp.Expr], ...]
    q: tuple[tuple[sp.Expr, ...], ...]
    status: tuple[sp.Expr, ...]
    #: The binding of ``H^2`` (eq. 18), mm^2, for kernels that also output ``H``.
    Hsq: sp.Symbol


def ik_branches(sym: ArmSymbols, ik: ArmIK) -> ArmIKBranches:
    """All eight branches from two shoulder-'+' wrist solutions: 10 atan2 calls.

    Built on the identities of :func:`_assert_branch_symmetries`:

    * theta1 of the '-' shoulder is theta1 + pi (``atan2(-py, -px)``);
    * theta3 of the '-' elbow is pi - theta3 (``c3 -> -c3``);
    * the wrist flip ``(theta4, theta5, theta6) -> (theta4 + pi, -theta5,
      theta6 + pi)`` gives the '-' wrist from the '+' wrist;
    * the '-' shoulder with elbow ``s3`` has ``theta23 -> -theta23`` and the wrist
      ``(theta4, -theta5, theta6 + pi)`` of the '+' shoulder with elbow ``-s3``
      and the other wrist sign.

    At the wrist singularity (bit 4) theta4 = 0 is kept on every branch and
    theta6 carries the sum, as in :func:`arm_ik`.
    """
    P = ik.parts
    bindings: list[tuple[sp.Symbol, sp.Expr]] = []

    def bind(name: str, key: str, s3: int = 1, same: dict | None = None) -> sp.Symbol:
        """``P[key]`` of shoulder '+', elbow ``s3``, wrist '+' as a binding; ``same``
        replaces subexpressions by bindings already made (the emitted code then
        computes them once)."""
        b = sp.Symbol(name, real=True)
        expr = P[key].subs({sym.s1: 1, sym.s3: s3, sym.s5: 1})
        if same:
            replaced = expr.xreplace(same)
            if replaced == expr:
                raise AssertionError(f"{name}: the shared subexpression is not in it")
            expr = replaced
        bindings.append((b, expr))
        return b

    theta1 = bind("ik_theta1", "theta1")
    th3 = bind("ik_theta3", "theta3")
    theta3 = {1: th3, -1: _reflect(th3)}
    Hsq, cos3_sq = bind("ik_Hsq", "Hsq"), bind("ik_cos3_sq", "cos3_sq")
    theta23: dict[int, sp.Symbol] = {}
    wrist: dict[tuple[int, int], tuple[sp.Expr, ...]] = {}
    wrist_sq: dict[int, sp.Symbol] = {}
    small: dict[int, sp.Expr] = {}
    for s3, tag in ((1, "p"), (-1, "m")):
        theta23[s3] = bind(f"ik_theta23{tag}", "theta23", s3)
        wrist_sq[s3] = bind(f"ik_wrist_sq{tag}", "wrist_sq", s3)
        small[s3] = wrist_sq[s3] < sym.eps_ang**2
        # Shoulder '+', wrist '+': the only wrist atan2 calls. Their test of the wrist
        # singularity is the status bit's (one sum of squares, not a second form of it).
        # (theta4 = Piecewise((0, wrist_small), (atan2(...), True)); theta6 reads the
        # same condition through cos and sin of theta4.)
        raw_small = P["theta4"].subs({sym.s1: 1, sym.s3: s3, sym.s5: 1}).args[0][1]
        t4 = bind(f"ik_theta4{tag}", "theta4", s3, {raw_small: small[s3]})
        t5 = bind(f"ik_theta5{tag}", "theta5", s3)
        t6 = bind(f"ik_theta6{tag}", "theta6", s3, {raw_small: small[s3]})
        wrist[(s3, 1)] = (t4, t5, t6)
        # Wrist flip; at the singularity theta4 stays 0 and theta6 carries the sum.
        wrist[(s3, -1)] = (
            sp.Piecewise((0, small[s3]), (_turn_pi(t4), True)),
            -t5,
            sp.Piecewise((t6, small[s3]), (_turn_pi(t6), True)),
        )
    rho_sq = sym.T[0, 3] ** 2 + sym.T[1, 3] ** 2
    q: list[tuple[sp.Expr, ...]] = []
    status: list[sp.Expr] = []
    for s1, s3, s5 in BRANCHES:
        if s1 > 0:
            t1, t23 = theta1, theta23[s3]
            t4, t5, t6 = wrist[(s3, s5)]
            w = wrist_sq[s3]
        else:
            t1, t23 = _turn_pi(theta1), -theta23[-s3]
            m4, m5, m6 = wrist[(-s3, -s5)]
            t4, t5, t6 = m4, -m5, _turn_pi(m6)
            w = wrist_sq[-s3]
        q.append((t1, t23 - theta3[s3], theta3[s3], t4, t5, t6))
        status.append(_status(sym, cos3_sq, rho_sq, w, Hsq))
    return ArmIKBranches(tuple(bindings), tuple(q), tuple(status), Hsq)


@cache
def derived_ik() -> tuple[ArmSymbols, ArmIK]:
    """The WV15 IK, derived once per process and cached, with its symbols."""
    sym = ArmSymbols.make()
    return sym, arm_ik(sym)


def _in_q23(M: sp.Matrix, sym: ArmSymbols) -> tuple[sp.Matrix, sp.Symbol]:
    """A matrix of ``q1, q2, q3`` written in ``q1`` and ``q23 = q2 + q3`` (and ``q23``)."""
    q2, q3 = sym.q[1:3]
    q23 = sp.Symbol("q23")
    M = M.applyfunc(lambda e: sp.trigsimp(e).subs(q2, q23 - q3))
    M = M.applyfunc(sp.simplify)
    if M.free_symbols & {q2, q3}:
        raise AssertionError("0_R_3 does not depend on q2 + q3 alone")
    return M, q23


def cos_theta5_appendix(sym: ArmSymbols, *, as_printed: bool = False) -> sp.Expr:
    """The appendix's form of ``cos theta5``, with its ``eta_D`` corrected.

    ``cos q5 = (-xi1 eta23 + az xi23 H1) / (2 d4 H1 H^2)`` with
    ``H1 = s1 rho``, ``xi_D = H^2 + d4^2 - a2^2``,
    ``eta_D = s3 sqrt(4 d4^2 H^2 - xi_D^2)`` (the print has ``H`` for ``H^2``),
    ``xi23 = H1 eta_D + H2 xi_D`` and ``eta23 = H2 eta_D - H1 xi_D``. Used by the
    tests and the report to judge eq. 48 against :func:`arm_ik`. With
    ``as_printed`` the printed ``eta_D = s3 sqrt(4 d4^2 H - xi_D^2)`` is used.
    """
    T = sym.T
    px, py, pz = T[0, 3], T[1, 3], T[2, 3]
    ax, ay, az = T[0, 2], T[1, 2], T[2, 2]
    H1 = sym.s1 * sp.sqrt(px**2 + py**2)
    H2 = pz - sym.d1
    Hsq = H1**2 + H2**2
    xiD = Hsq + sym.d4**2 - sym.a2**2
    H_or_Hsq = sp.sqrt(Hsq) if as_printed else Hsq
    etaD = sym.s3 * sp.sqrt(4 * sym.d4**2 * H_or_Hsq - xiD**2)
    xi23 = H1 * etaD + H2 * xiD
    eta23 = H2 * etaD - H1 * xiD
    xi1 = px * ax + py * ay
    return (-xi1 * eta23 + az * xi23 * H1) / (2 * sym.d4 * H1 * Hsq)
