"""The linear track: redundancy resolution in closed form (Section IV, eqs. 25-49, 56-58).

Paper: Ahmad & Luo, Section IV "Singularity Avoidance And Coordination of the Redundant
Joints" (eqs. 25-49), Steps 1-8, and Section V item 9 (eqs. 56-58). Lengths in mm,
angles in rad. Every closed form is *derived* here by SymPy (solving the first-order
conditions and the quadratics) and asserted as an identity on the way; the print is
only compared against, in :func:`paper_track_special_case`.

The general track (docs/cell-file.md, ``[track]``)
--------------------------------------------
``O_T_B(d) = [R_o, o + u d]``: ``R_o`` the rotation of ``origin``, ``o`` its position,
``u`` the axis (a unit vector in O). For a world wrist centre ``P_w`` the wrist centre in
the arm base frame B is affine in ``d`` (eqs. 27, 30, 44)::

    p(d) = R_o^T (P_w - o - u d) = alpha + beta d,
    alpha = R_o^T (P_w - o),   beta = -R_o^T u   (|beta| = |u| = 1).

The approach ``a_B = R_o^T a_w`` does not depend on ``d`` (the track only translates;
Step 3). With ``g = alpha - d1 e3`` (the wrist centre seen from the shoulder at ``d = 0``)

    ``H^2(d) = |p(d) - d1 e3|^2 = A d^2 + 2 B d + G``,
    ``A = beta.beta``, ``B = beta.g``, ``G = g.g``                          (eq. 31)

and ``phi = H^2 - C^2``, ``f = phi^2 / 2`` (eqs. 31-32), ``C = (a2 + d4)/2`` (eq. 22).

First-order conditions (eqs. 36-38)
-----------------------------------
With ``x = (p, d)``, ``h(x) = p - alpha - beta d = 0`` (eq. 33 reduced to position, the
orientation being the arm's), ``L = f + lambda.h``: ``dL/dp = 0`` gives
``lambda = -2 phi (p - d1 e3)`` and ``dL/dd = -lambda.beta = 0``; on ``h = 0`` this is
``f'(d) = phi(d) phi'(d) = 0``: (a) ``phi = 0`` or (b) ``beta.(p - d1 e3) = 0`` (eq. 38).

* (b): ``d_tb = -B/A`` (eq. 39), ``H_min^2 = H^2(d_tb) = |g + beta d_tb|^2``.
* (a): ``d_ta = d_tb -+ sqrt(Delta)`` (eq. 40) with
  ``Delta = d_tb^2 - (G - C^2)/A = (C^2 - H_min^2)/A``: real iff ``H_min <= C``.
* Second order (eqs. 41-42): ``phi(d) = A (d - d_tb)^2 - A Delta``, so
  ``f''(d_tb) = -2 A^2 Delta`` and ``f''(d_ta) = 4 A^2 Delta``: for ``Delta > 0`` the two
  ``d_ta`` are the (global, ``f = 0``) minima and ``d_tb`` a local maximum; for
  ``Delta < 0`` ``d_tb`` is the only stationary point and the global minimum
  (``f`` is a quartic with leading coefficient ``A^2/2 > 0``).

Shoulder constraint (eqs. 43-47)
--------------------------------
``rho^2(d) = p_x^2 + p_y^2 = A_xy d^2 + 2 B_xy d + G_xy`` with
``A_xy = beta_x^2 + beta_y^2``, ``B_xy = alpha_x beta_x + alpha_y beta_y``,
``G_xy = alpha_x^2 + alpha_y^2``. ``rho^2 = delta1^2`` has the roots
``d_t1 = (-B_xy -+ sqrt(disc1)) / A_xy`` (eq. 47), and by Lagrange's identity the
discriminant is ``disc1 = B_xy^2 - A_xy (G_xy - delta1^2)
= A_xy delta1^2 - (alpha_x beta_y - alpha_y beta_x)^2``, free of cancellation.
``disc1 < 0``: the track never brings ``rho`` down to ``delta1`` (the constraint cannot
become active). ``A_xy`` is not 1 in general even with ``|u| = 1``: it is 0 when the track
runs along the arm's z axis (then ``rho`` is constant along the track), and 1 only when
the track is horizontal in B.

The wrist constraint (eqs. 48-49)
---------------------------------
``cos theta5(d)`` is the arm's own closed form (:func:`weldgen_derive.derivations.arm.arm_ik`,
``ArmIK.cos_q5``, a function of the wrist centre and approach only) evaluated at
``p = p(d)``, ``a = a_B``; one expression per shoulder/elbow branch ``(s1, s3)``. It is
solved numerically (Brent) by the coordinator, as in the paper.

The paper's own track (eqs. 28-30, 39-40, 56-58): what is printed, what is consistent
---------------------------------------------------------------------------------------
Printed: ``O_T_track = Z A0``, ``Z = [R_z, P_z]``, ``A0 = [R_0, e3 d_t]``,
``R_z = rot(z, theta_z)``, ``R_0 = rot(x', -pi/2)``, ``P_z = trans(x', a_q)``.

* Taken literally, ``Z A0 = [R_z R_0, P_z + R_z e3 d_t]`` (eq. 29 is exactly this
  product) moves the base along ``R_z e3 = e3``, *vertically*, and lays the arm on its
  side (``z_B = R_z R_0 e3`` horizontal). Then ``d_tb = z_w`` (eq. 39 with
  ``R_0(3,3) = 0``), which cannot be eq. 56 (``d_tb`` in ``x_w, y_w`` only). Rejected.
* Translating along A0's own z instead (``A0 = [R_0, R_0 e3 d_t]``) gives the
  horizontal direction of eq. 56 but keeps the arm on its side: ``beta = -e3``, so
  ``rho`` is constant along the track (eq. 58 impossible) and ``d_tb`` gains ``-d1``.
  Rejected.
* The reading that makes eqs. 29-30, 38-39, 42, 56 and 57 consistent: the arm stands
  upright (``z_B = z_O``, as eq. 31's ``p_z - d1`` and Section V's "z position of the
  weld more or less constant, joints 2 and 3 move little" require), and the track is
  horizontal: the ``x'``-twist belongs to Z, i.e. eq. 28's ``R_z`` is
  ``rot(z, theta_z) rot(x', -sigma pi/2)`` (its z axis is the track direction) and
  ``R_0 = rot(x', sigma pi/2)`` twists back, ``R_z R_0 = rot(z, theta_z)``. Then
  ``P_z = a_q (cos theta_z, sin theta_z, 0)``, ``u = sigma (-sin theta_z, cos theta_z, 0)``,
  ``R_0(3,3) = 0`` and ``beta = -R_0^T e3 = (0, -sigma, 0)``: eq. 38(b) is ``p_y = 0``,
  the wrist centre in the arm's x-z plane, ``theta1 = 0 or 180 deg`` (as the paper says
  of the ``d_tb`` state). ``sigma = +1`` matches eqs. 56-57 (the adopted reading);
  ``sigma = -1`` keeps the printed ``R_0 = rot(x', -pi/2)`` and matches eq. 58's first
  term but flips eqs. 56-57. ``x_w, y_w, z_w`` are the world coordinates of the wrist
  centre ``P_w`` and ``H_w^2 = x_w^2 + y_w^2 + (z_w - d1)^2``; ``H^2(d_t = 0) = G =
  H_w^2 - 2 a_q x'_w + a_q^2`` with ``x'_w = x_w cos theta_z + y_w sin theta_z``.

Verdicts (numeric evidence: :func:`paper_track_special_case`, 2000 seeded random
samples of ``theta_z, a_q, x_w, y_w, z_w, d1, C, delta1``, residual =
max |printed - derived| / max(1, |derived|); 0 = a SymPy identity):

* eq. 29, 30, 38, 42, 47, 56: agree (symbolic identities, residual 0); eq. 39 agrees for
  any constant ``R_z``, ``R_0`` (500 random rotation pairs: 8e-14).
* eq. 37: ``lambda = -4 phi (...)`` is ``-2 phi (...)`` for ``f = phi^2/2`` (eq. 32); the
  4 belongs to ``f = phi^2``. Immaterial: only ``lambda.beta = 0`` is used.
* eq. 40: agrees where ``x'_w >= 0`` (``sqrt(x_w^2 + y_w^2 - d_tb^2) = |x'_w|``; 2e-12);
  for a wrist centre on the other side the inner root needs the sign of ``x'_w`` (3e4).
* eq. 44-45: ``alpha``, ``beta`` printed with both signs flipped (= ``-p(d)``, against
  eq. 30 and eq. 42); harmless for eqs. 46-47, which are even in ``(alpha, beta)``.
* eq. 56: agrees (``sigma = +1``; residual 2, i.e. ``-d_tb``, under ``sigma = -1``).
* eq. 57: typo ``y_w cos theta_z + y_w sin theta_z`` -> ``x_w cos theta_z + y_w sin theta_z``
  (printed 3e3; corrected: identity).
* eq. 58: typo in the centre (``x_w sin - y_w cos`` -> ``d_tb = -x_w sin + y_w cos``: for an
  upright arm the point of the track nearest to ``P_w`` in plan minimises both ``H`` and
  ``rho``, so eqs. 56 and 58 must share their centre whatever ``sigma``; residual 2) and
  in the radicand (``(x_w cos - y_w sin)^2`` -> ``(x_w cos + y_w sin - a_q)^2``, the
  squared distance in plan from the track line to ``P_w``; 1e4, still wrong for
  ``a_q = 0``; corrected: identity).
* eq. 28's printed ``R_z``, ``R_0`` taken literally: ``d_tb = z_w`` (1.7e3 from eq. 56).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from typing import NamedTuple

import numpy as np
import sympy as sp

from . import arm
from .dh import homogeneous, rot_x, rot_z
from .status import StatusBits, status_mask
from .verify import random_rotation

__all__ = [
    "AXIS_EPS",
    "E3",
    "GuardedSolution",
    "LineSymbols",
    "PaperFinding",
    "PaperSymbols",
    "TrackForms",
    "TrackSymbols",
    "affine_wrist",
    "approach_in_base",
    "cos_theta5_along_track",
    "derive_track_forms",
    "guarded_solution",
    "h_squared",
    "h_squared_coefficients",
    "kkt_identities",
    "lagrange_fonc",
    "objective",
    "on_track",
    "paper_frames",
    "paper_frames_literal",
    "paper_track_special_case",
    "phi",
    "reduce_root",
    "rho_squared",
    "second_order",
    "solve_t1",
    "solve_ta",
    "solve_tb",
    "track_of_transform",
    "track_pose",
    "wrist_in_base",
]

#: ``e3 = (0, 0, 1)``.
E3 = sp.Matrix([0, 0, 1])

#: Dimensionless guard of the kernels: ``|u|^2`` below this is a degenerate axis, and
#: ``A_xy / A`` below this a track along the arm's z axis (rho constant along the track).
AXIS_EPS = sp.Rational(1, 10**12)

Mat = sp.Matrix


def _vector(name: str) -> Mat:
    return sp.Matrix([sp.Symbol(f"{name}_{i}", real=True) for i in range(3)])


def _is_zero(expr: sp.Expr) -> bool:
    e = sp.expand(expr)
    return e == 0 or sp.simplify(e) == 0


def _require(identity: sp.Expr, what: str) -> None:
    if not _is_zero(identity):
        raise AssertionError(f"derivation step failed: {what} is not an identity")


# --------------------------------------------------------------------------- the track


@dataclass(frozen=True)
class TrackSymbols:
    """Symbols of the general track and of one sample (names as the kernel arguments)."""

    R_o: Mat  # 3x3, rotation of B in O (constant along the track)
    o: Mat  # position of B in O at d = 0, mm
    u: Mat  # track axis in O, unit
    P_w: Mat  # world wrist centre, mm
    a_w: Mat  # world approach (z of frame 6), unit
    d: sp.Symbol  # track position, mm
    eps_len: sp.Symbol  # mm

    @staticmethod
    def make() -> TrackSymbols:
        R_o = sp.Matrix(3, 3, lambda i, j: sp.Symbol(f"R_o_{i}_{j}", real=True))
        d = sp.Symbol("d", real=True)
        eps_len = sp.Symbol("eps_len", positive=True)
        return TrackSymbols(
            R_o, _vector("o"), _vector("u"), _vector("P_w"), _vector("a_w"), d, eps_len
        )


def track_pose(R_o: Mat, o: Mat, u: Mat, d: sp.Expr) -> Mat:
    """``O_T_B(d) = [R_o, o + u d]`` (CONTRACT ``[track]``; eqs. 25, 28-29), 4x4."""
    return homogeneous(R_o, o + u * d)


def wrist_in_base(R_o: Mat, o: Mat, u: Mat, P_w: Mat, d: sp.Expr) -> Mat:
    """``p(d) = R_o^T (P_w - o - u d)``: the wrist centre in B (eqs. 27, 30), mm."""
    return R_o.T * (P_w - o - u * d)


def affine_wrist(R_o: Mat, o: Mat, u: Mat, P_w: Mat) -> tuple[Mat, Mat]:
    """``(alpha, beta)`` with ``p(d) = alpha + beta d`` (eq. 44), asserted against eq. 30."""
    d = sp.Dummy("d", real=True)
    p = wrist_in_base(R_o, o, u, P_w, d)
    alpha = p.subs(d, 0)
    beta = p.diff(d)
    for i in range(3):
        _require(p[i] - alpha[i] - beta[i] * d, f"p(d) affine in d, component {i}")
    return alpha, beta


def approach_in_base(R_o: Mat, a_w: Mat) -> Mat:
    """``a_B = R_o^T a_w`` (Step 3's ``(R_z R_0)^T R_w e3``), independent of ``d``."""
    return R_o.T * a_w


# ----------------------------------------------------------- closed forms on the line


@dataclass(frozen=True)
class LineSymbols:
    """The line ``p(d) = alpha + beta d`` in B and the constants of Section IV."""

    alpha: Mat
    beta: Mat
    d: sp.Symbol
    d1: sp.Symbol
    C: sp.Symbol
    delta1: sp.Symbol

    @staticmethod
    def make() -> LineSymbols:
        alpha = sp.Matrix(sp.symbols("alpha_x alpha_y alpha_z", real=True))
        beta = sp.Matrix(sp.symbols("beta_x beta_y beta_z", real=True))
        d = sp.Symbol("d", real=True)
        d1, C, delta1 = sp.symbols("d1 C delta1", positive=True)
        return LineSymbols(alpha, beta, d, d1, C, delta1)

    def p(self, d: sp.Expr | None = None) -> Mat:
        """``alpha + beta d`` (eq. 44)."""
        return self.alpha + self.beta * (self.d if d is None else d)

    def g(self) -> Mat:
        """``alpha - d1 e3``: the wrist centre from the shoulder at ``d = 0``."""
        return self.alpha - self.d1 * E3


def h_squared(ls: LineSymbols, d: sp.Expr | None = None) -> sp.Expr:
    """``H^2(d) = |p(d) - d1 e3|^2`` (eqs. 18, 31), mm^2."""
    v = ls.p(d) - ls.d1 * E3
    return (v.T * v)[0, 0]


def phi(ls: LineSymbols, d: sp.Expr | None = None) -> sp.Expr:
    """``phi = H^2 - C^2`` (eq. 31)."""
    return h_squared(ls, d) - ls.C**2


def objective(ls: LineSymbols, d: sp.Expr | None = None) -> sp.Expr:
    """``f = phi^2 / 2`` (eq. 32)."""
    return phi(ls, d) ** 2 / 2


def rho_squared(ls: LineSymbols, d: sp.Expr | None = None) -> sp.Expr:
    """``rho^2(d) = p_x^2 + p_y^2`` (eqs. 23, 43)."""
    p = ls.p(d)
    return p[0] ** 2 + p[1] ** 2


class Quadratic(NamedTuple):
    """``A d^2 + 2 B d + G``."""

    A: sp.Expr
    B: sp.Expr
    G: sp.Expr


def _quadratic(expr: sp.Expr, d: sp.Symbol) -> Quadratic:
    poly = sp.Poly(sp.expand(expr), d)
    if poly.degree() != 2:
        raise AssertionError(f"not a quadratic in {d}: {expr}")
    c2, c1, c0 = (poly.coeff_monomial(d**k) for k in (2, 1, 0))
    return Quadratic(c2, c1 / 2, c0)


def h_squared_coefficients(ls: LineSymbols) -> Quadratic:
    """``H^2 = A d^2 + 2 B d + G`` read off SymPy's polynomial, asserted equal to
    ``A = beta.beta``, ``B = beta.g``, ``G = g.g`` (eq. 31)."""
    q = _quadratic(h_squared(ls), ls.d)
    g, b = ls.g(), ls.beta
    _require(q.A - b.dot(b), "A = beta.beta")
    _require(q.B - b.dot(g), "B = beta.g")
    _require(q.G - g.dot(g), "G = g.g")
    return Quadratic(b.dot(b), b.dot(g), g.dot(g))


class LagrangeFonc(NamedTuple):
    """The first-order conditions of ``L = f + lambda.h`` (eqs. 36-38)."""

    lam: Mat  # lambda solved from dL/dp = 0
    dL_dd: sp.Expr  # dL/dd with lambda and h = 0 substituted: equals f'(d)
    factors: tuple[sp.Expr, ...]  # phi(d) and beta.(p(d) - d1 e3), eq. 38 (a), (b)


def lagrange_fonc(ls: LineSymbols) -> LagrangeFonc:
    """Solve ``grad L = 0`` for ``x = (p, d)``, ``h = p - alpha - beta d`` (eqs. 36-38).

    Asserts ``dL/dd = f'(d) = 2 phi(d) (beta.(p(d) - d1 e3))`` on ``h = 0``.
    """
    p = _vector("p")
    lam = _vector("lambda")
    H2 = ((p - ls.d1 * E3).T * (p - ls.d1 * E3))[0, 0]
    f = (H2 - ls.C**2) ** 2 / 2
    h = p - ls.alpha - ls.beta * ls.d
    L = f + (lam.T * h)[0, 0]
    sol = sp.solve([sp.diff(L, pi) for pi in p], list(lam), dict=True)
    if len(sol) != 1:
        raise AssertionError(f"dL/dp = 0 has {len(sol)} solutions for lambda")
    lam_sol = lam.subs(sol[0])
    _require(
        (lam_sol + 2 * (H2 - ls.C**2) * (p - ls.d1 * E3)).norm() ** 2, "lambda = -2 phi (p - d1 e3)"
    )
    on_line = dict(zip(p, ls.p(), strict=True))
    dL_dd = sp.diff(L, ls.d).subs(dict(zip(lam, lam_sol, strict=True))).subs(on_line)
    _require(dL_dd - sp.diff(objective(ls), ls.d), "dL/dd = f'(d) on h = 0")
    stationary = ls.beta.dot(ls.p() - ls.d1 * E3)
    _require(dL_dd - 2 * phi(ls) * stationary, "f' = 2 phi beta.(p - d1 e3)")
    return LagrangeFonc(lam_sol, dL_dd, (phi(ls), stationary))


def solve_tb(ls: LineSymbols) -> sp.Expr:
    """``d_tb``: ``dH^2/dd = 0`` (eq. 38b) solved by SymPy, returned as ``-B/A`` (eq. 39)."""
    (root,) = sp.solve(sp.diff(h_squared(ls), ls.d), ls.d)
    A, B, _ = h_squared_coefficients(ls)
    _require(sp.together(root + B / A), "d_tb = -B/A")
    return -B / A


class TaSolution(NamedTuple):
    """``d_ta = d_tb -+ sqrt(Delta)`` (eq. 40): both roots, ``Delta`` and ``H_min^2``."""

    d_ta: tuple[sp.Expr, sp.Expr]  # minus, plus
    Delta: sp.Expr  # (C^2 - H_min^2) / A
    H_min_sq: sp.Expr  # |g + beta d_tb|^2


def solve_ta(ls: LineSymbols) -> TaSolution:
    """Solve ``phi(d) = 0`` (``H = C``, eq. 38a) by SymPy and write the roots as
    ``d_tb -+ sqrt(Delta)`` with the cancellation-free ``Delta = (C^2 - H_min^2)/A``."""
    roots = sp.solve(phi(ls), ls.d)
    if len(roots) != 2:
        raise AssertionError(f"phi = 0 has {len(roots)} roots")
    A, _, G = h_squared_coefficients(ls)
    d_tb = solve_tb(ls)
    v = ls.g() + ls.beta * d_tb
    H_min_sq = v.dot(v)
    Delta = (ls.C**2 - H_min_sq) / A
    r1, r2 = roots
    _require(sp.together((r1 + r2) / 2 - d_tb), "mean of the d_ta roots = d_tb")
    _require(sp.together(((r1 - r2) / 2) ** 2 - Delta), "half-gap^2 of the d_ta roots = Delta")
    _require(sp.together(Delta - (d_tb**2 - (G - ls.C**2) / A)), "Delta = d_tb^2 - (G - C^2)/A")
    _require(sp.together(H_min_sq - h_squared(ls, d_tb)), "H_min^2 = H^2(d_tb)")
    root = sp.sqrt(Delta)
    return TaSolution((d_tb - root, d_tb + root), Delta, H_min_sq)


class T1Solution(NamedTuple):
    """``rho^2(d) = delta1^2`` (eqs. 46-47)."""

    d_t1: tuple[sp.Expr, sp.Expr]  # minus, plus
    disc1: sp.Expr  # A_xy delta1^2 - (alpha_x beta_y - alpha_y beta_x)^2
    A_xy: sp.Expr
    B_xy: sp.Expr
    d_rho_min: sp.Expr  # -B_xy / A_xy, where rho is smallest


def solve_t1(ls: LineSymbols) -> T1Solution:
    """Solve ``rho^2(d) = delta1^2`` by SymPy; roots ``(-B_xy -+ sqrt(disc1)) / A_xy``
    with the discriminant in Lagrange-identity form (eq. 47)."""
    eq = rho_squared(ls) - ls.delta1**2
    roots = sp.solve(eq, ls.d)
    if len(roots) != 2:
        raise AssertionError(f"rho^2 = delta1^2 has {len(roots)} roots")
    A_xy, B_xy, G0 = _quadratic(eq, ls.d)
    (ax, ay, _), (bx, by, _) = ls.alpha, ls.beta
    _require(A_xy - (bx**2 + by**2), "A_xy")
    _require(B_xy - (ax * bx + ay * by), "B_xy")
    A_xy, B_xy = bx**2 + by**2, ax * bx + ay * by
    disc1 = A_xy * ls.delta1**2 - (ax * by - ay * bx) ** 2
    _require(disc1 - (B_xy**2 - A_xy * G0), "disc1 (Lagrange's identity)")
    d_rho_min = -B_xy / A_xy
    r1, r2 = roots
    _require(sp.together((r1 + r2) / 2 - d_rho_min), "mean of the d_t1 roots")
    _require(sp.together(((r1 - r2) / 2) ** 2 - disc1 / A_xy**2), "half-gap^2 of the d_t1 roots")
    _require(
        sp.together(sp.diff(rho_squared(ls), ls.d).subs(ls.d, d_rho_min)), "rho' (d_rho_min) = 0"
    )
    root = sp.sqrt(disc1) / A_xy
    return T1Solution((d_rho_min - root, d_rho_min + root), disc1, A_xy, B_xy, d_rho_min)


@dataclass(frozen=True)
class TrackForms:
    """Every closed form on the line, in :class:`LineSymbols` (ungarded)."""

    ls: LineSymbols
    quad: Quadratic
    fonc: LagrangeFonc
    d_tb: sp.Expr
    ta: TaSolution
    t1: T1Solution


@cache
def derive_track_forms() -> TrackForms:
    """Derive (and assert) all closed forms of Section IV on the general line."""
    ls = LineSymbols.make()
    return TrackForms(
        ls, h_squared_coefficients(ls), lagrange_fonc(ls), solve_tb(ls), solve_ta(ls), solve_t1(ls)
    )


def reduce_root(expr: sp.Expr, root: sp.Expr) -> sp.Expr:
    """Canonical form of ``expr`` in which ``root = sqrt(X)`` appears at most linearly.

    Substitutes a symbol ``r`` for the root, reduces ``r^2 -> X`` and cancels the two
    rational coefficients; an identity reduces to exactly 0.
    """
    r = sp.Dummy("r")
    radicand = root**2
    terms = sp.collect(sp.expand(expr.xreplace({root: r})), r, evaluate=False)
    even, odd = sp.Integer(0), sp.Integer(0)
    for power, coeff in terms.items():
        k = sp.degree(power, r) if power != 1 else 0
        if k % 2:
            odd += coeff * radicand ** (k // 2)
        else:
            even += coeff * radicand ** (k // 2)
    return sp.cancel(sp.together(even)) + sp.cancel(sp.together(odd)) * root


def kkt_identities(forms: TrackForms) -> dict[str, sp.Expr]:
    """Expressions that must vanish identically (the KKT reasoning of eqs. 36-42),
    each reduced to canonical form: every value is exactly 0.

    ``phi(d_ta) = 0`` (both roots), ``dH^2/dd (d_tb) = 0``, the completed square
    ``phi(d) = A (d - d_tb)^2 - A Delta``, ``f' = phi phi'`` with ``phi' = 2 A (d - d_tb)``,
    ``rho^2(d_t1) = delta1^2`` (both roots) and ``rho^2`` smallest at ``d_rho_min``.
    """
    ls, (A, _, _) = forms.ls, forms.quad
    d, ta, t1 = ls.d, forms.ta, forms.t1
    root_ta, root_t1 = sp.sqrt(ta.Delta), sp.sqrt(t1.disc1)
    out = {f"phi(d_ta[{k}])": reduce_root(phi(ls, r), root_ta) for k, r in enumerate(ta.d_ta)}
    out["dH2/dd(d_tb)"] = sp.cancel(sp.diff(h_squared(ls), d).subs(d, forms.d_tb))
    out["phi completed square"] = sp.cancel(phi(ls) - (A * (d - forms.d_tb) ** 2 - A * ta.Delta))
    out["f' = phi phi'"] = sp.cancel(sp.diff(objective(ls), d) - phi(ls) * 2 * A * (d - forms.d_tb))
    for k, r in enumerate(t1.d_t1):
        out[f"rho^2(d_t1[{k}]) - delta1^2"] = reduce_root(
            rho_squared(ls, r) - ls.delta1**2, root_t1
        )
    out["d rho^2/dd(d_rho_min)"] = sp.cancel(sp.diff(rho_squared(ls), d).subs(d, t1.d_rho_min))
    return out


def second_order(forms: TrackForms) -> dict[str, tuple[sp.Expr, sp.Expr]]:
    """``f''`` at the stationary points and its derived closed form (eqs. 41-42).

    ``f''(d_tb) = -2 A^2 Delta`` (a minimum iff ``Delta < 0``, i.e. ``H_min > C``) and
    ``f''(d_ta) = 4 A^2 Delta`` (a minimum when ``Delta > 0``; ``f(d_ta) = 0``). Returns
    ``name -> (f'' evaluated, closed form)``.
    """
    ls, (A, _, _) = forms.ls, forms.quad
    f2 = sp.diff(objective(ls), ls.d, 2)
    Delta = forms.ta.Delta
    out = {"f''(d_tb)": (f2.subs(ls.d, forms.d_tb), -2 * A**2 * Delta)}
    for k, r in enumerate(forms.ta.d_ta):
        out[f"f''(d_ta[{k}])"] = (f2.subs(ls.d, r), 4 * A**2 * Delta)
    return out


def on_track(expr: sp.Expr, ls: LineSymbols, alpha: Mat, beta: Mat) -> sp.Expr:
    """Substitute a concrete line ``(alpha, beta)`` into a closed form."""
    sub = dict(zip(ls.alpha, alpha, strict=True)) | dict(zip(ls.beta, beta, strict=True))
    return sp.sympify(expr).xreplace(sub)


# -------------------------------------------------------------- guarded kernel forms


#: The bits of :attr:`GuardedSolution.status` (kernel ``track_solve``): ``H = C`` out of
#: the track's reach (``Delta < 0``), ``rho > delta1`` along the whole track
#: (``disc1 < 0``), the track along the arm's z axis (``rho`` constant), a degenerate
#: track axis (``|u|^2 < AXIS_EPS``).
SOLVE_STATUS_BITS: StatusBits = (
    ("H_OUT_OF_REACH", 1),
    ("RHO_OUT_OF_REACH", 2),
    ("AXIS_ALONG_Z", 4),
    ("AXIS_DEGENERATE", 8),
)


class GuardedSolution(NamedTuple):
    """The closed forms as the kernels evaluate them: finite for every finite input.

    ``status`` bits: 1 ``Delta < 0`` (``H = C`` is out of the track's reach; both
    ``d_ta`` are ``d_tb``), 2 ``disc1 < 0`` (``rho > delta1`` along the whole track; both
    ``d_t1`` are ``d_rho_min``), 4 the track runs along the arm's z axis
    (``A_xy < AXIS_EPS A``: ``rho`` constant; both ``d_t1`` are ``d_tb``), 8 degenerate
    axis (``|u|^2 < AXIS_EPS``: ``A`` taken as ``AXIS_EPS``; the ``d`` are meaningless).
    The divisions use ``max(A, AXIS_EPS)`` and ``max(A_xy, AXIS_EPS A)``, so no flag
    condition is re-expressed: each bit tests the very value that is output.
    """

    d_tb: sp.Expr
    Delta: sp.Expr
    d_ta: tuple[sp.Expr, sp.Expr]
    H_min: sp.Expr
    disc1: sp.Expr
    d_t1: tuple[sp.Expr, sp.Expr]
    status: sp.Expr


def guarded_solution(forms: TrackForms) -> GuardedSolution:
    """Guard the divisions and square roots of :func:`derive_track_forms`."""
    ls = forms.ls
    A, B, _ = forms.quad
    A_safe = sp.Max(A, AXIS_EPS)
    d_tb = -B / A_safe
    v = ls.g() + ls.beta * d_tb
    H_min_sq = v.dot(v)
    Delta = (ls.C**2 - H_min_sq) / A_safe
    root = sp.sqrt(sp.Max(0, Delta))
    t1 = forms.t1
    eps_xy = AXIS_EPS * A_safe
    xy_ok = t1.A_xy >= eps_xy
    A_xy_safe = sp.Max(t1.A_xy, eps_xy)
    root1 = sp.sqrt(sp.Max(0, t1.disc1)) / A_xy_safe
    centre1 = -t1.B_xy / A_xy_safe
    d_t1 = tuple(sp.Piecewise((centre1 + s * root1, xy_ok), (d_tb, True)) for s in (-1, 1))
    status = status_mask(
        SOLVE_STATUS_BITS,
        {
            "H_OUT_OF_REACH": Delta < 0,
            "RHO_OUT_OF_REACH": t1.disc1 < 0,
            "AXIS_ALONG_Z": t1.A_xy < eps_xy,
            "AXIS_DEGENERATE": A < AXIS_EPS,
        },
    )
    return GuardedSolution(
        d_tb, Delta, (d_tb - root, d_tb + root), sp.sqrt(H_min_sq), t1.disc1, d_t1, status
    )


# ------------------------------------------------------------------ the wrist, eq. 48


@cache
def _arm() -> tuple[arm.ArmSymbols, arm.ArmIK]:
    return arm.derived_ik()


def cos_theta5_along_track(
    ts: TrackSymbols, dims: dict[str, int] | None = None
) -> dict[tuple[int, int], sp.Expr]:
    """``cos theta5(d)`` per ``(s1, s3)`` (eqs. 48-49): the arm's ``cos_q5`` at
    ``p = p(d)``, ``a = a_B = R_o^T a_w``; arm lengths ``dims`` (default Table 1)."""
    dims = dims or arm.WV15
    sym, ik = _arm()
    allowed = {sym.T[i, j] for i in range(3) for j in (2, 3)}
    allowed |= {sym.eps_len, sym.d1, sym.a2, sym.d4, sym.s1, sym.s3}
    if not ik.cos_q5.free_symbols <= allowed:
        raise AssertionError("the arm's cos_q5 depends on more than p and a")
    p = wrist_in_base(ts.R_o, ts.o, ts.u, ts.P_w, ts.d)
    a = approach_in_base(ts.R_o, ts.a_w)
    sub = {sym.T[i, 3]: p[i] for i in range(3)} | {sym.T[i, 2]: a[i] for i in range(3)}
    sub |= {sym.eps_len: ts.eps_len, sym.d1: dims["d1"], sym.a2: dims["a2"], sym.d4: dims["d4"]}
    return {
        (s1, s3): ik.cos_q5.subs({sym.s1: s1, sym.s3: s3}).xreplace(sub)
        for s1, s3 in ((1, 1), (1, -1), (-1, 1), (-1, -1))
    }


# ----------------------------------------------------- the paper's track, eqs. 28-58


@dataclass(frozen=True)
class PaperSymbols:
    """Section V's track parameters (``theta_z``, ``a_q``) and the wrist centre in O."""

    theta_z: sp.Symbol
    a_q: sp.Symbol
    P_w: Mat  # (x_w, y_w, z_w)
    d_t: sp.Symbol
    d1: sp.Symbol
    C: sp.Symbol
    delta1: sp.Symbol

    @staticmethod
    def make() -> PaperSymbols:
        theta_z, a_q, d_t = sp.symbols("theta_z a_q d_t", real=True)
        P_w = sp.Matrix(sp.symbols("x_w y_w z_w", real=True))
        d1, C, delta1 = sp.symbols("d1 C delta1", positive=True)
        return PaperSymbols(theta_z, a_q, P_w, d_t, d1, C, delta1)


def paper_frames(ps: PaperSymbols, sigma: int = 1) -> tuple[Mat, Mat]:
    """``Z``, ``A0`` (eq. 28) under the consistent reading: the ``x'``-twist in Z.

    ``R_z = rot(z, theta_z) rot(x', -sigma pi/2)``, ``P_z = a_q x'`` (``trans(x', a_q)``,
    ``x' = rot(z, theta_z) e1``), ``R_0 = rot(x', sigma pi/2)``, ``A0 = [R_0, e3 d_t]``.
    """
    Rz0 = rot_z(ps.theta_z)
    R_z = Rz0 * rot_x(-sigma * sp.pi / 2)
    P_z = ps.a_q * Rz0[:, 0]
    return homogeneous(R_z, P_z), homogeneous(rot_x(sigma * sp.pi / 2), E3 * ps.d_t)


def paper_frames_literal(ps: PaperSymbols) -> tuple[Mat, Mat]:
    """``Z``, ``A0`` with the printed ``R_z = rot(z, theta_z)``, ``R_0 = rot(x', -pi/2)``."""
    Rz0 = rot_z(ps.theta_z)
    return homogeneous(Rz0, ps.a_q * Rz0[:, 0]), homogeneous(rot_x(-sp.pi / 2), E3 * ps.d_t)


def track_of_transform(T: Mat, d: sp.Symbol) -> tuple[Mat, Mat, Mat]:
    """``(R_o, o, u)`` of a track transform ``T(d) = [R_o, o + u d]`` (asserted)."""
    R_o = T[:3, :3].applyfunc(sp.simplify)
    if d in R_o.free_symbols:
        raise AssertionError("the track rotates the base")
    pos = T[:3, 3]
    o = pos.subs(d, 0).applyfunc(sp.simplify)
    u = pos.diff(d).applyfunc(sp.simplify)
    for i in range(3):
        _require(pos[i] - o[i] - u[i] * d, f"track position affine in d, component {i}")
    return R_o, o, u


class PaperFinding(NamedTuple):
    """One printed equation judged against the derivation."""

    printed: sp.Expr
    derived: sp.Expr
    verdict: str
    #: max |printed - derived| / max(1, |derived|) over seeded samples; for the purely
    #: symbolic entries (eqs. 29, 30, 38b, 42, 44-45) 0.0 = identity, 1.0 = not.
    residual: float


@dataclass(frozen=True)
class _Specialised:
    """The general closed forms on one track model, in :class:`PaperSymbols`."""

    R_o: Mat
    o: Mat
    u: Mat
    alpha: Mat
    beta: Mat
    d_tb: sp.Expr
    Delta: sp.Expr
    t1_centre: sp.Expr
    t1_radicand: sp.Expr  # (half-gap of the d_t1 roots)^2 = disc1 / A_xy^2


def _specialise(ps: PaperSymbols, frames: tuple[Mat, Mat]) -> _Specialised:
    forms = derive_track_forms()
    ls = forms.ls
    R_o, o, u = track_of_transform(frames[0] * frames[1], ps.d_t)
    alpha, beta = (v.applyfunc(sp.simplify) for v in affine_wrist(R_o, o, u, ps.P_w))
    consts = {ls.d1: ps.d1, ls.C: ps.C, ls.delta1: ps.delta1}

    def sub(e: sp.Expr) -> sp.Expr:
        return sp.simplify(on_track(e, ls, alpha, beta).xreplace(consts))

    t1 = forms.t1
    return _Specialised(
        R_o,
        o,
        u,
        alpha,
        beta,
        sub(forms.d_tb),
        sub(forms.ta.Delta),
        sub(t1.d_rho_min),
        sub(t1.disc1 / t1.A_xy**2),
    )


def _residual(
    printed: sp.Expr, derived: sp.Expr, symbols: list[sp.Symbol], samples: np.ndarray
) -> float:
    if sp.simplify(printed - derived) == 0:
        return 0.0
    fp = sp.lambdify(symbols, printed, modules="numpy")
    fd = sp.lambdify(symbols, derived, modules="numpy")
    cols = list(samples.T)
    p = np.broadcast_to(np.asarray(fp(*cols), dtype=float), (samples.shape[0],))
    d = np.broadcast_to(np.asarray(fd(*cols), dtype=float), (samples.shape[0],))
    return float((np.abs(p - d) / np.maximum(1.0, np.abs(d))).max()) if len(d) else 0.0


def _paper_samples(
    ps: PaperSymbols, rng: np.random.Generator, n: int
) -> tuple[list[sp.Symbol], np.ndarray]:
    symbols = [ps.theta_z, ps.a_q, *ps.P_w, ps.d1, ps.C, ps.delta1]
    lo = np.array([-np.pi, -1500, -2500, -2500, 0, 500, 500, 10])
    hi = np.array([np.pi, 1500, 2500, 2500, 2000, 1500, 1500, 300])
    return symbols, rng.uniform(lo, hi, (n, len(lo)))


def _finding(
    printed: sp.Expr, derived: sp.Expr, verdict: str, symbols: list[sp.Symbol], samples: np.ndarray
) -> PaperFinding:
    return PaperFinding(printed, derived, verdict, _residual(printed, derived, symbols, samples))


def _general_eq39_residual(rng: np.random.Generator, n: int) -> float:
    """Eq. 39 ``d_tb = (P_w - P_z)^T R_z e3 - R_0(3,3) d1`` for random constant
    rotations ``R_z``, ``R_0`` (the paper: "can be any constant matrices")."""
    forms = derive_track_forms()
    ls = forms.ls
    f = sp.lambdify([*ls.alpha, *ls.beta, ls.d1], forms.d_tb, modules="numpy")
    worst = 0.0
    for _ in range(n):
        R_z, R_0 = (random_rotation(rng) for _ in range(2))
        P_z, P_w = rng.uniform(-2000, 2000, (2, 3))
        d1 = rng.uniform(500, 1500)
        R = R_z @ R_0
        alpha, beta = R.T @ (P_w - P_z), -R_0.T @ np.array([0.0, 0.0, 1.0])
        derived = f(*alpha, *beta, d1)
        printed = (P_w - P_z) @ R_z[:, 2] - R_0[2, 2] * d1
        worst = max(worst, abs(printed - derived) / max(1.0, abs(derived)))
    return worst


def _structure_findings(
    ps: PaperSymbols, reading: _Specialised, frames: tuple[Mat, Mat]
) -> dict[str, PaperFinding]:
    """Eqs. 29, 30, 37, 38, 42, 44-45: symbolic checks of the printed structure."""
    Z, A0 = frames
    R_z, P_z, R_0 = Z[:3, :3], Z[:3, 3], A0[:3, :3]
    P_track = (Z * A0)[:3, 3]
    p_printed = (R_z * R_0).T * (ps.P_w - P_z - R_z * E3 * ps.d_t)
    p_derived = reading.alpha + reading.beta * ps.d_t
    tangent_printed = -R_0[2, :].T
    alpha_45, beta_45 = -(R_z * R_0).T * (ps.P_w - P_z), R_0[2, :].T
    stationary = reading.beta.dot(p_derived - ps.d1 * E3)

    def vec_gap(a: Mat, b: Mat) -> sp.Expr:
        return sp.simplify((a - b).T * (a - b))[0, 0]

    return {
        "eq29": PaperFinding(
            (P_z + R_z * E3 * ps.d_t)[0],
            P_track[0],
            "agrees: P_track = P_z + R_z e3 d_t is the product Z A0 "
            "(A0's translation is in Z's frame)",
            float(vec_gap(P_z + R_z * E3 * ps.d_t, P_track) != 0),
        ),
        "eq30": PaperFinding(
            p_printed[0],
            p_derived[0],
            "agrees: p = (R_z R_0)^T (P_w - P_z - R_z e3 d_t)",
            float(vec_gap(p_printed, p_derived) != 0),
        ),
        "eq42": PaperFinding(
            tangent_printed[1],
            reading.beta[1],
            "agrees: on M (the tangent of h = 0) dp = -R_0(3, :)^T dd_t, "
            "and |dp|^2 = dd_t^2 as |beta| = 1",
            float(
                vec_gap(tangent_printed, reading.beta) != 0
                or sp.simplify(reading.beta.dot(reading.beta) - 1) != 0
            ),
        ),
        "eq44-45": PaperFinding(
            (alpha_45 + beta_45 * ps.d_t)[0],
            -p_derived[0],
            "sign convention: alpha = -(R_z R_0)^T (P_w - P_z), beta = +R_0(3, :)^T give -p(d), "
            "against eqs. 30 "
            "and 42; harmless: eqs. 46-47 are even in (alpha, beta)",
            float(vec_gap(alpha_45 + beta_45 * ps.d_t, -p_derived) != 0),
        ),
        "eq38b": PaperFinding(
            (E3.T * R_0 * (p_derived - ps.d1 * E3))[0, 0],
            -stationary,
            "agrees: e3^T R_0 (p - d1 e3) = -beta.(p - d1 e3), zero at d_tb; here it is p_y, "
            "so theta1 = 0 or 180 deg at d_tb",
            float(sp.simplify((E3.T * R_0 * (p_derived - ps.d1 * E3))[0, 0] + stationary) != 0),
        ),
    }


def paper_track_special_case(
    seed: int = 20261213, n: int = 2000, sigma: int = 1
) -> dict[str, PaperFinding]:
    """Judge the paper's printed track equations against the general derivation.

    ``sigma = +1`` is the adopted reading (see the module docstring), ``-1`` the one
    that keeps the printed ``R_0 = rot(x', -pi/2)``. Residuals: seeded random
    evaluation (``n`` samples of ``theta_z, a_q, x_w, y_w, z_w, d1, C, delta1``).
    """
    rng = np.random.default_rng(seed)
    ps = PaperSymbols.make()
    symbols, samples = _paper_samples(ps, rng, n)
    frames = paper_frames(ps, sigma)
    r = _specialise(ps, frames)
    (x, y, z), c, s, a_q = ps.P_w, sp.cos(ps.theta_z), sp.sin(ps.theta_z), ps.a_q
    Hw2 = x**2 + y**2 + (z - ps.d1) ** 2
    dtb56 = -x * s + y * c
    x_prime = sp.lambdify(symbols, x * c + y * s, modules="numpy")(*samples.T)
    out = _structure_findings(ps, r, frames)
    out["eq37"] = _eq37_finding()
    out["eq39"] = PaperFinding(
        (ps.P_w - frames[0][:3, 3]).dot(frames[0][:3, 2]) - frames[1][2, 2] * ps.d1,
        r.d_tb,
        "agrees for any constant R_z, R_0 (residual over random rotations); here R_0(3,3) = 0",
        _general_eq39_residual(rng, 500),
    )
    out["eq40"] = _finding(
        dtb56**2 + ps.C**2 - Hw2 - (a_q**2 - 2 * a_q * sp.sqrt(x**2 + y**2 - dtb56**2)),
        r.Delta,
        "agrees where x'_w = x_w cos theta_z + y_w sin theta_z >= 0 "
        "(sqrt(x_w^2 + y_w^2 - d_tb^2) = |x'_w|; "
        "residual over those samples); otherwise the inner root needs the sign of x'_w",
        symbols,
        samples[x_prime >= 0],
    )
    out["eq40[x'<0]"] = out["eq40"]._replace(
        verdict="differs where x'_w < 0: the inner root must be x'_w, not |x'_w|",
        residual=_residual(out["eq40"].printed, r.Delta, symbols, samples[x_prime < 0]),
    )
    ok56 = "agrees" if sigma == 1 else "sign convention: d_t measured along -u (sigma = -1 reading)"
    out["eq56"] = _finding(dtb56, r.d_tb, ok56 + "; independent of a_q", symbols, samples)
    out["eq57"] = _finding(
        dtb56**2 + ps.C**2 - Hw2 - a_q**2 + 2 * a_q * (y * c + y * s),
        r.Delta,
        "typo: 2 a_q (y_w cos theta_z + y_w sin theta_z) -> "
        "2 a_q (x_w cos theta_z + y_w sin theta_z)",
        symbols,
        samples,
    )
    out["eq57 corrected"] = _finding(
        dtb56**2 + ps.C**2 - Hw2 - a_q**2 + 2 * a_q * (x * c + y * s),
        r.Delta,
        "agrees" if sigma == 1 else "agrees (Delta is even in d_t)",
        symbols,
        samples,
    )
    out["eq58 centre"] = _finding(
        x * s - y * c,
        r.t1_centre,
        "typo: the centre is d_tb = -x_w sin theta_z + y_w cos theta_z (eq. 56)"
        if sigma == 1
        else "agrees under sigma = -1, which contradicts eq. 56",
        symbols,
        samples,
    )
    out["eq58 radicand"] = _finding(
        ps.delta1**2 - (x * c - y * s) ** 2,
        r.t1_radicand,
        "typo: (x_w cos theta_z - y_w sin theta_z)^2 -> "
        "(x_w cos theta_z + y_w sin theta_z - a_q)^2",
        symbols,
        samples,
    )
    out["eq58 radicand corrected"] = _finding(
        ps.delta1**2 - (x * c + y * s - a_q) ** 2, r.t1_radicand, "agrees", symbols, samples
    )
    out["eq58 radicand [a_q = 0]"] = _finding(
        ps.delta1**2 - (x * c - y * s) ** 2,
        r.t1_radicand.subs(a_q, 0),
        "typo even for a track through O (a_q = 0): the sign of y_w sin theta_z",
        symbols,
        samples,
    )
    out["eq47"] = _eq47_finding(rng, n)
    out["eq28 literal"] = _literal_finding(ps, dtb56, symbols, samples)
    return out


def _eq37_finding() -> PaperFinding:
    forms = derive_track_forms()
    ls, lam = forms.ls, forms.fonc.lam
    p = _vector("p")
    H2 = ((p - ls.d1 * E3).T * (p - ls.d1 * E3))[0, 0]
    printed = -4 * (H2 - ls.C**2) * (p[0])
    ratio = sp.simplify(printed / lam[0])
    return PaperFinding(
        printed,
        lam[0],
        "factor: lambda = -2 phi (p - d1 e3) for f = phi^2/2 (eq. 32); "
        "the printed 4 belongs to f = phi^2; "
        "immaterial (only lambda.beta = 0 is used); lambda^T R_0^T e3 = 0 agrees",
        float(abs(ratio - 1)),
    )


def _eq47_finding(rng: np.random.Generator, n: int) -> PaperFinding:
    """Eq. 47's root formula against SymPy's roots of ``rho^2 = delta1^2``."""
    forms = derive_track_forms()
    ls = forms.ls
    (ax, ay, _), (bx, by, _) = ls.alpha, ls.beta
    ab, bb = ax * bx + ay * by, bx**2 + by**2
    printed = (-ab + sp.sqrt(ab**2 - bb * (ax**2 + ay**2 - ls.delta1**2))) / bb
    derived = forms.t1.d_t1[1]
    symbols = [*ls.alpha, *ls.beta, ls.delta1]
    samples = np.column_stack(
        [rng.uniform(-2000, 2000, (n, 3)), rng.normal(size=(n, 3)), rng.uniform(10, 3000, n)]
    )
    samples[:, 3:6] /= np.linalg.norm(samples[:, 3:6], axis=1, keepdims=True)
    real = np.asarray(sp.lambdify(symbols, forms.t1.disc1, modules="numpy")(*samples.T)) >= 0
    return _finding(
        printed, derived, "agrees (plus root; the minus root likewise)", symbols, samples[real]
    )


def _literal_finding(
    ps: PaperSymbols, dtb56: sp.Expr, symbols: list[sp.Symbol], samples: np.ndarray
) -> PaperFinding:
    lit = _specialise(ps, paper_frames_literal(ps))
    return _finding(
        dtb56,
        lit.d_tb,
        "the printed R_z = rot(z, theta_z), R_0 = rot(x', -pi/2) taken literally give a "
        f"vertical track (u = {list(lit.u)}) and the arm on its side; then d_tb = {lit.d_tb}, "
        "not eq. 56: rejected",
        symbols,
        samples,
    )
