"""The track redundancy (:mod:`.track`) generalised to the OPW class (:mod:`.opw`).

As in :mod:`.track`, the wrist centre in the arm base frame moves on the line
``p(d) = alpha + beta d`` (``|beta| = 1``) and the approach ``a_B`` is constant. Here
:class:`.track.LineSymbols`' ``d1`` is the OPW ``c1`` (the height of joint 2's axis) and
``a1``, ``b`` are the shoulder and lateral offsets; ``s1`` the shoulder branch.

What stays, what changes (each derived and asserted below):

* ``rho^2(d) = p_x^2 + p_y^2`` is the quadratic of :func:`.track.solve_t1`, unchanged:
  ``d_t1`` (``rho = delta1``) keeps its closed form for any arm of the class;
* ``H^2(d) = (X(d) - a1)^2 + Z(d)^2`` with ``X = s1 sqrt(rho^2 - b^2)`` and
  ``Z = p_z - c1`` (:func:`h_squared`), not a polynomial in ``d`` once ``a1 != 0``;
* ``a1 = 0`` (any ``b``, any track): ``H^2 = |p - c1 e3|^2 - b^2`` is quadratic:
  ``d_tb = -B/A`` as printed, and ``H = C`` is the paper's ``d_ta`` with ``C^2 -> C^2 + b^2``
  (:func:`no_shoulder_offset`), valid where ``rho(d) >= |b|`` (inside that cylinder the
  pose is out of reach and a root of the squared form is spurious);
* a horizontal track (``beta_z = 0``, any ``a1``, ``b``): ``Z`` is constant, ``H`` a
  function of ``rho`` alone, so every condition becomes a condition on ``rho``, and
  ``rho^2(d)`` is quadratic (:func:`horizontal_track`):
  ``H = C`` iff ``rho^2 = b^2 + (a1 +- sqrt(C^2 - Z^2))^2`` (the root with
  ``s1 X >= 0``); the stationary points of ``H^2`` are ``d_rho_min`` (``rho' = 0``) and
  ``rho^2 = a1^2 + b^2`` (``X = a1``: ``H = |Z|``, the least ``H`` of all, reached on the
  shoulder with ``s1 a1 > 0``), and the edge ``rho = |b|`` where the track crosses
  the unreachable cylinder; each ``d`` then follows from :func:`.track.solve_t1`'s
  closed form with ``delta1`` replaced by that ``rho``;
* a vertical track (``beta_x = beta_y = 0``): ``X`` is constant, ``H^2`` quadratic in ``d``
  (:func:`vertical_track`);
* otherwise (``a1 != 0`` and a track neither horizontal nor vertical): ``H = C`` and
  ``dH^2/dd = 0`` are, after squaring away the root, quartics in ``d``
  (:func:`general_track_quartics`, degree asserted) whose real roots include the other
  shoulder's; **only here does a bracketed root remain** (Brent on ``H(d) - C`` and on
  ``dH^2/dd``, bracketed on a grid of ``H`` over the track limits widened by their span
  and twice the reach: ``weldgen.planning.track``), as the
  paper already does for the wrist constraint ``cos q5(d)`` (:func:`cos_q5_along_track`,
  numeric for every arm).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from typing import NamedTuple

import sympy as sp

from . import opw, track
from .status import StatusBits, status_mask
from .track import LineSymbols

__all__ = [
    "EVAL_STATUS_BITS",
    "LINE_TOL",
    "SOLVE_STATUS_BITS",
    "GuardedOPWTrack",
    "OPWLineSymbols",
    "assert_h_squared_is_the_iks",
    "cos_q5_along_track",
    "cos_q5_staged",
    "derived_guarded",
    "general_track_quartics",
    "guarded_opw_track",
    "h_plus",
    "h_squared",
    "horizontal_track",
    "no_shoulder_offset",
    "vertical_track",
]


@dataclass(frozen=True)
class OPWLineSymbols:
    """:class:`.track.LineSymbols` (``d1`` = ``c1``) plus ``a1``, ``b`` and ``s1``."""

    ls: LineSymbols
    a1: sp.Symbol
    b: sp.Symbol
    s1: sp.Symbol

    @staticmethod
    def make() -> OPWLineSymbols:
        a1, b, s1 = sp.symbols("a1 b s1", real=True)
        return OPWLineSymbols(LineSymbols.make(), a1, b, s1)


def _require(identity: sp.Expr, what: str) -> None:
    e = sp.expand(identity)
    if not (e == 0 or sp.simplify(e) == 0):
        raise AssertionError(f"derivation step failed: {what} is not an identity")


def h_squared(s: OPWLineSymbols, d: sp.Expr | None = None) -> sp.Expr:
    """``H^2(d) = (s1 sqrt(rho^2 - b^2) - a1)^2 + (p_z - c1)^2`` (mm^2).

    :func:`assert_h_squared_is_the_iks` asserts that this is the OPW IK's own ``H^2``
    (:func:`.opw.opw_ik`) as a function of the wrist centre.
    """
    ls = s.ls
    p = ls.p(d)
    X = s.s1 * sp.sqrt(p[0] ** 2 + p[1] ** 2 - s.b**2)
    return (X - s.a1) ** 2 + (p[2] - ls.d1) ** 2


def assert_h_squared_is_the_iks(s: OPWLineSymbols) -> None:
    """:func:`h_squared`'s form is the OPW IK's own ``H^2`` (generic pieces) of ``W``."""
    osym, oik = opw.derived_opw_ik()
    Hsq = oik.flat(oik.H**2).replace(
        lambda e: isinstance(e, sp.Piecewise), lambda e: e.args[-1].expr
    )
    w = sp.symbols("w_x w_y w_z", real=True)
    on = {osym.T[i, 3]: w[i] for i in range(3)} | {osym.c4: 0}
    on |= {osym.a1: s.a1, osym.b: s.b, osym.c1: s.ls.d1, osym.s1: s.s1}
    Hsq_w = Hsq.xreplace(on).replace(
        lambda e: isinstance(e, sp.Max), lambda e: next(a for a in e.args if a != 0)
    )
    # h_squared itself, on the line through W with no direction (p(d) = W)
    at_w = {s.ls.alpha[i]: w[i] for i in range(3)} | {s.ls.beta[i]: 0 for i in range(3)}
    mine = h_squared(s).xreplace(at_w)
    # both in the radical r = sqrt(rho^2 - b^2); compare as polynomials in r
    r = sp.Symbol("r", positive=True)
    rad = sp.sqrt(w[0] ** 2 + w[1] ** 2 - s.b**2)
    diff = sp.together((Hsq_w - mine).xreplace({rad: r}).subs(s.s1**2, 1))
    num = sp.expand(sp.numer(diff)).subs(r**2, w[0] ** 2 + w[1] ** 2 - s.b**2)
    _require(sp.expand(num).subs(s.s1**2, 1), "H^2 of the track = H^2 of the OPW IK")


def no_shoulder_offset(s: OPWLineSymbols) -> dict[str, sp.Expr]:
    """``a1 = 0``: ``H^2(d) = |p - c1 e3|^2 - b^2``, quadratic; the paper's closed forms.

    Returns ``d_tb`` (eq. 39), ``Delta`` and both ``d_ta`` (eq. 40) with ``C^2 -> C^2 + b^2``,
    all asserted: ``H^2(d_ta) = C^2`` and ``dH^2/dd (d_tb) = 0`` (canonical reduction).
    """
    ls = s.ls
    Hsq0 = h_squared(s).subs(s.a1, 0)
    Hsq0 = sp.expand(Hsq0.subs(s.s1**2, 1))
    _require(Hsq0 - (track.h_squared(ls) - s.b**2), "a1 = 0: H^2 = |p - c1 e3|^2 - b^2")
    forms = track.derive_track_forms()
    Ceff = sp.sqrt(ls.C**2 + s.b**2)
    Delta = forms.ta.Delta.xreplace({ls.C: Ceff})
    d_ta = tuple(r.xreplace({ls.C: Ceff}) for r in forms.ta.d_ta)
    for k, r in enumerate(d_ta):
        res = track.reduce_root(Hsq0.subs(ls.d, r) - ls.C**2, sp.sqrt(Delta))
        _require(res, f"a1 = 0: H^2(d_ta[{k}]) = C^2")
    _require(sp.cancel(sp.diff(Hsq0, ls.d).subs(ls.d, forms.d_tb)), "a1 = 0: H^2'(d_tb) = 0")
    return {"d_tb": forms.d_tb, "Delta": Delta, "d_ta-": d_ta[0], "d_ta+": d_ta[1]}


def horizontal_track(s: OPWLineSymbols) -> dict[str, sp.Expr]:
    """``beta_z = 0``: every condition on ``H`` becomes a condition on ``rho``.

    Returns, with ``Z = alpha_z - c1``:

    * ``rho_ta+``, ``rho_ta-``: ``rho`` where ``H = C``, ``sqrt(b^2 + (a1 +- sqrt(C^2 - Z^2))^2)``
      (SymPy's roots of ``(X - a1)^2 + Z^2 = C^2`` in ``X``, then ``rho^2 = X^2 + b^2``);
      valid on shoulder ``s1`` where ``s1 (a1 +- sqrt(C^2 - Z^2)) >= 0``;
    * ``rho_tb``: ``sqrt(a1^2 + b^2)``, where ``X = a1`` and ``H = |Z|`` is least (SymPy's
      root of ``dH^2/d(rho^2) = 0``); the other stationary point is ``d_rho_min``; where
      the track enters the cylinder ``rho < |b|`` (out of reach) the least ``H`` of a
      shoulder may instead be on its edge ``rho_edge = |b|`` (``X = 0``, the shoulders
      meet): the minimum-``H`` candidates are ``d(rho_tb)`` (shoulder ``s1 a1 > 0``),
      ``d_rho_min`` and ``d(rho_edge)``;
    * ``d(rho)``: :func:`.track.solve_t1`'s two closed-form roots with ``delta1 -> rho``.
    """
    ls = s.ls
    Z = ls.alpha[2] - ls.d1
    horiz = {ls.beta[2]: 0}
    Hsq = h_squared(s).xreplace(horiz)
    u, X = sp.symbols("u X", real=True)  # u = rho^2
    p = ls.p()
    _require(sp.diff(p[2].xreplace(horiz), ls.d), "horizontal: p_z constant")
    Hsq_u = (s.s1 * sp.sqrt(u - s.b**2) - s.a1) ** 2 + Z**2
    _require(Hsq - Hsq_u.subs(u, p[0] ** 2 + p[1] ** 2).xreplace(horiz), "H^2 = h(rho^2)")
    roots_X = sp.solve(sp.Eq((X - s.a1) ** 2 + Z**2, ls.C**2), X)
    if len(roots_X) != 2:
        raise AssertionError(f"(X - a1)^2 + Z^2 = C^2 has {len(roots_X)} roots")
    root = sp.sqrt(ls.C**2 - Z**2)
    for sg in (1, -1):
        if not any(sp.simplify(rx - (s.a1 + sg * root)) == 0 for rx in roots_X):
            raise AssertionError("H = C: X = a1 +- sqrt(C^2 - Z^2) not among SymPy's roots")
    # dH^2/du = 0 (the root with s1^2 = 1): u = a1^2 + b^2.
    dh = sp.diff(Hsq_u, u).subs(s.s1**2, 1)
    sols = sp.solve(sp.Eq(sp.simplify(dh), 0), u)
    if not any(sp.simplify(v.subs(s.s1**2, 1) - (s.a1**2 + s.b**2)) == 0 for v in sols):
        raise AssertionError(f"dH^2/d(rho^2) = 0 at {sols}, not a1^2 + b^2")
    t1 = track.derive_track_forms().t1
    rho = sp.Symbol("rho", positive=True)
    d_of_rho = tuple(r.xreplace({ls.delta1: rho}) for r in t1.d_t1)
    return {
        "Z": Z,
        "rho_ta+": sp.sqrt(s.b**2 + (s.a1 + root) ** 2),
        "rho_ta-": sp.sqrt(s.b**2 + (s.a1 - root) ** 2),
        "rho_tb": sp.sqrt(s.a1**2 + s.b**2),
        "rho_edge": sp.sqrt(s.b**2),
        "d_rho_min": t1.d_rho_min,
        "rho": rho,
        "d(rho)-": d_of_rho[0],
        "d(rho)+": d_of_rho[1],
    }


def vertical_track(s: OPWLineSymbols) -> dict[str, sp.Expr]:
    """``beta_x = beta_y = 0``: ``X`` is constant and ``H^2`` quadratic in ``d``.

    ``d_tb = (c1 - alpha_z)/beta_z``, ``d_ta = d_tb +- sqrt(C^2 - (X - a1)^2)/|beta_z|``
    (asserted: ``H^2(d_ta) = C^2``, ``dH^2/dd (d_tb) = 0``).
    """
    ls = s.ls
    vert = {ls.beta[0]: 0, ls.beta[1]: 0}
    Hsq = h_squared(s).xreplace(vert)
    X = s.s1 * sp.sqrt(ls.alpha[0] ** 2 + ls.alpha[1] ** 2 - s.b**2)
    bz = ls.beta[2]
    d_tb = (ls.d1 - ls.alpha[2]) / bz
    root = sp.sqrt(ls.C**2 - (X - s.a1) ** 2)
    _require(sp.diff(Hsq, ls.d).subs(ls.d, d_tb), "vertical: H^2'(d_tb) = 0")
    out = {"d_tb": d_tb}
    for sg, name in ((1, "d_ta+"), (-1, "d_ta-")):
        d_ta = d_tb + sg * root / bz
        _require(sp.expand(Hsq.subs(ls.d, d_ta) - ls.C**2), f"vertical: H^2({name}) = C^2")
        out[name] = d_ta
    return out


def general_track_quartics(s: OPWLineSymbols) -> dict[str, sp.Poly]:
    """``H = C`` and ``dH^2/dd = 0`` with the root squared away: quartics in ``d``.

    With ``u = rho^2(d)`` (quadratic), ``Z = p_z(d) - c1`` (linear):
    ``H = C`` iff ``2 a1 X = u - b^2 + a1^2 + Z^2 - C^2``, squared:
    ``(u - b^2 + a1^2 + Z^2 - C^2)^2 - 4 a1^2 (u - b^2) = 0``;
    ``dH^2/dd = 0`` iff ``X (u' + 2 Z Z') = a1 u'``, squared:
    ``(u - b^2)(u' + 2 Z Z')^2 - a1^2 u'^2 = 0``. Both asserted of degree 4 (generic
    ``a1``, ``beta``), both shoulders' roots together: a bracketed root remains.
    """
    ls = s.ls
    p = ls.p()
    u = p[0] ** 2 + p[1] ** 2
    Z = p[2] - ls.d1
    ta = (u - s.b**2 + s.a1**2 + Z**2 - ls.C**2) ** 2 - 4 * s.a1**2 * (u - s.b**2)
    du, dZ = sp.diff(u, ls.d), sp.diff(Z, ls.d)
    tb = (u - s.b**2) * (du + 2 * Z * dZ) ** 2 - s.a1**2 * du**2
    # Each is the product of the two shoulders' conditions: check against H^2 itself.
    Hp, Hm = (h_squared(s).subs(s.s1, sg) for sg in (1, -1))
    prod = sp.expand((Hp - ls.C**2) * (Hm - ls.C**2))
    _require(prod - sp.expand(ta), "H = C quartic = (H+^2 - C^2)(H-^2 - C^2)")
    out = {"H = C": sp.Poly(sp.expand(ta), ls.d), "dH^2/dd = 0": sp.Poly(sp.expand(tb), ls.d)}
    for name, poly in out.items():
        if poly.degree() != 4:
            raise AssertionError(f"{name}: degree {poly.degree()}, not 4")
    return out


def cos_q5_along_track() -> tuple[
    opw.OPWSymbols, LineSymbols, sp.Matrix, dict[tuple[int, int], sp.Expr]
]:
    """``cos q5(d)`` per ``(s1, s3)``: the OPW IK's ``cos_q5`` at ``W = p(d)`` and a
    symbolic approach ``a_B`` (its flange origin ``p(d) + c4 a_B``), generic pieces.

    Returns the IK symbols, the line symbols, ``a_B`` (3x1 symbols) and the four forms,
    in the IK's parameters and the line's ``alpha, beta, d``. Solved numerically
    (bracketed) as in the paper (eqs. 48-49).
    """
    osym, oik = opw.derived_opw_ik()
    ls = LineSymbols.make()
    aB = sp.Matrix(sp.symbols("a_B_x a_B_y a_B_z", real=True))
    W = ls.p()
    on = {osym.T[i, 3]: W[i] + osym.c4 * aB[i] for i in range(3)}
    on |= {osym.T[i, 2]: aB[i] for i in range(3)}
    base = oik.flat(oik.cos_q5).replace(
        lambda e: isinstance(e, sp.Piecewise), lambda e: e.args[-1].expr
    )
    forms = {
        (s1, s3): base.subs({osym.s1: s1, osym.s3: s3, osym.s5: 1}).xreplace(on)
        for s1, s3 in ((1, 1), (1, -1), (-1, 1), (-1, -1))
    }
    return osym, ls, aB, forms


# ----------------------------------------------------------- guarded kernel forms

#: Bits of :attr:`GuardedOPWTrack.status` (kernel ``opw_track_solve``): the four of
#: :data:`.track.SOLVE_STATUS_BITS` (same names and values) and ``NO_CLOSED_FORM``.
SOLVE_STATUS_BITS: StatusBits = (*track.SOLVE_STATUS_BITS, ("NO_CLOSED_FORM", 16))
#: Bits of the kernel ``opw_track_eval``: the wrist centre inside the cylinder ``rho < |b|``.
EVAL_STATUS_BITS: StatusBits = (("INSIDE_B_CYLINDER", 1),)

#: A track is horizontal in B when ``beta_z^2 <= LINE_TOL |beta|^2`` and vertical when
#: ``beta_x^2 + beta_y^2 <= LINE_TOL |beta|^2`` (``|beta_z| / |beta| <= 1e-13``): then
#: over +-5000 mm of track the neglected ``Z`` (``rho``) moves by at most 1e-9 mm.
LINE_TOL = sp.Rational(1, 10**26)


class GuardedOPWTrack(NamedTuple):
    """The closed forms of the OPW track as ``opw_track_solve`` evaluates them (shoulder
    '+'), in :class:`OPWLineSymbols` (``ls.d1`` = ``c1``); finite for finite inputs.

    ``d_tb``, ``d_ta``, ``d_t1`` are ascending pairs; ``H_min`` and ``Delta = C^2 - H_min^2``;
    ``disc1`` as :func:`.track.solve_t1`; ``status`` the mask of :data:`SOLVE_STATUS_BITS`;
    ``cases`` the case conditions ``a1 = 0``, ``vertical``, ``horizontal`` (in that
    priority) and ``no_closed_form``; every expression may use the 0/1 indicators of
    ``bindings`` (in order; :meth:`flat` substitutes them).
    """

    d_tb: tuple[sp.Expr, sp.Expr]
    H_min: sp.Expr
    Delta: sp.Expr
    d_ta: tuple[sp.Expr, sp.Expr]
    disc1: sp.Expr
    d_t1: tuple[sp.Expr, sp.Expr]
    status: sp.Expr
    cases: dict[str, sp.Basic]
    bindings: tuple[tuple[sp.Symbol, sp.Expr], ...]

    def flat(self, expr: sp.Basic) -> sp.Basic:
        """``expr`` with the indicator bindings substituted away (for lambdify)."""
        out = sp.sympify(expr)
        for sym, e in reversed(self.bindings):
            out = out.xreplace({sym: e})
        return out


class _Conditions:
    """Compound conditions as 0/1 indicator bindings.

    ``And``/``Or`` are not emitted: SymPy folds a Piecewise inside a condition back into
    them, and the NumPy printer's logical reduce needs operands of one shape (a kernel mixes
    conditions on shared and on per-sample values). Each indicator is a binding symbol
    ``otk_<n>`` (:attr:`GuardedOPWTrack.bindings`), opaque to that folding.
    """

    def __init__(self) -> None:
        self.bindings: list[tuple[sp.Symbol, sp.Expr]] = []

    def ind(self, cond: sp.Basic) -> sp.Symbol:
        sym = sp.Symbol(f"otk_{len(self.bindings)}", real=True)
        self.bindings.append((sym, sp.Piecewise((1, cond), (0, True))))
        return sym

    def all(self, *conds: sp.Basic) -> sp.Basic:
        return self.ind_all(*conds) > sp.Rational(1, 2)

    def ind_all(self, *conds: sp.Basic) -> sp.Expr:
        return sp.Mul(*(self.ind(c) for c in conds))

    def any(self, *conds: sp.Basic) -> sp.Basic:
        return sp.Add(*(self.ind(c) for c in conds)) > sp.Rational(1, 2)

    def pick(self, cases: list[tuple[sp.Expr, sp.Basic]], last: sp.Expr) -> sp.Expr:
        """``Piecewise(*cases, (last, True))`` with equal neighbours merged here (SymPy
        would merge them into an ``Or``)."""
        merged: list[tuple[sp.Expr, sp.Basic]] = []
        for v, c in cases:
            if merged and merged[-1][0] == v:
                merged[-1] = (v, self.any(merged[-1][1], c))
            else:
                merged.append((v, c))
        return sp.Piecewise(*merged, (last, True))

    def pair(
        self, cases: list[tuple[tuple[sp.Expr, sp.Expr], sp.Basic]], last: tuple[sp.Expr, sp.Expr]
    ) -> tuple[sp.Expr, sp.Expr]:
        """:meth:`pick` per component of pairs."""
        return tuple(self.pick([(v[k], c) for v, c in cases], last[k]) for k in range(2))


def h_plus(s: OPWLineSymbols, d: sp.Expr) -> sp.Expr:
    """The '+' shoulder's ``H`` at ``d`` as the kernels evaluate it:
    ``sqrt((X - a1)^2 + Z^2)``, ``X = sqrt(max(rho^2 - b^2, 0))`` (so ``X = 0`` inside the
    unreachable cylinder ``rho < |b|``)."""
    p = s.ls.p(d)
    X = sp.sqrt(sp.Max(0, p[0] ** 2 + p[1] ** 2 - s.b**2))
    return sp.sqrt((X - s.a1) ** 2 + (p[2] - s.ls.d1) ** 2)


def guarded_opw_track(s: OPWLineSymbols) -> GuardedOPWTrack:
    """Guard and select the closed forms of :func:`no_shoulder_offset`,
    :func:`vertical_track` and :func:`horizontal_track` for the '+' shoulder.

    ``d_tb`` minimises ``H`` over the reachable part of the line (``rho >= |b|``); ``d_ta``
    are the ``H = C`` points on the outer side (``X >= a1``). Per case (docs/opw.md,
    "The track, generalised"):

    * ``a1 = 0`` (exactly): ``d* = -B/A`` if ``rho(d*) >= |b|``, else the edge(s)
      ``rho = |b|`` with the smaller ``|Z|`` (both on a tie or a horizontal track);
      ``d_ta`` the roots of the quadratic with ``rho >= |b|`` (one valid root: returned
      twice);
    * vertical: ``d* = -B/A``, ``X`` constant; the ``H = C`` points only if ``X >= a1``
      and ``rho >= |b|`` (else bit 1, even where ``Delta >= 0``);
    * horizontal: ``X_t = max(a1, X_min)``, ``d_tb`` the two ``d`` of ``rho^2 = X_t^2 + b^2``
      (equal when ``X_t = X_min > 0``); ``d_ta`` those of ``rho^2 = (a1 + sqrt(C^2 - Z^2))^2
      + b^2``, both roots of :func:`.track.solve_t1` with ``delta1 -> rho``;
    * otherwise ``NO_CLOSED_FORM``: ``d_tb = d_ta = (d*, d*)``, ``H_min = H(d*)`` (a start
      for the bracketed root, not the minimum), bit 1 never set.

    Where no ``H = C`` point is found (bit 1) ``d_ta = d_tb``.
    """
    ls = s.ls
    cc = _Conditions()
    a1, b, c1, C = s.a1, s.b, ls.d1, ls.C
    al, be = ls.alpha, ls.beta
    eps = track.AXIS_EPS
    A = be.dot(be)
    A_s = sp.Max(A, eps)
    t1 = track.derive_track_forms().t1
    A_xy, B_xy, disc1 = t1.A_xy, t1.B_xy, t1.disc1
    cross = al[0] * be[1] - al[1] * be[0]
    A_xy_s = sp.Max(A_xy, eps * A_s)
    d_rm = -B_xy / A_xy_s

    def gap(v: sp.Expr) -> sp.Expr:
        """Half the distance between the two ``d`` with ``rho^2 = v`` (0 if none)."""
        return sp.sqrt(sp.Max(0, A_xy * v - cross**2)) / A_xy_s

    def Z(d: sp.Expr) -> sp.Expr:
        return al[2] + be[2] * d - c1

    def rho_sq(d: sp.Expr) -> sp.Expr:
        p = ls.p(d)
        return p[0] ** 2 + p[1] ** 2

    g = ls.g()
    d_star = -be.dot(g) / A_s
    v_star = g + be * d_star
    vertical = A_xy <= LINE_TOL * A_s
    horizontal = be[2] ** 2 <= LINE_TOL * A_s
    a1_zero = sp.Eq(a1, 0)
    star = (d_star, d_star)

    # a1 = 0: H^2 = |p - c1 e3|^2 - b^2 where rho >= |b|.
    star_ok = cc.any(rho_sq(d_star) >= b**2, vertical)
    e = (d_rm - gap(b**2), d_rm + gap(b**2))
    ze = (sp.Abs(Z(e[0])), sp.Abs(Z(e[1])))
    tb0 = cc.pair(
        [
            (star, star_ok),
            (e, horizontal),
            ((e[0], e[0]), ze[0] < ze[1]),
            ((e[1], e[1]), ze[1] < ze[0]),
        ],
        e,
    )
    H0_sq = sp.Piecewise(
        (sp.Max(0, v_star.dot(v_star) - b**2), rho_sq(d_star) >= b**2),
        (h_plus(s, d_star) ** 2, vertical),
        (sp.Min(ze[0], ze[1]) ** 2, True),
    )
    rad0 = C**2 + b**2 - v_star.dot(v_star)
    root0 = sp.sqrt(sp.Max(0, rad0) / A_s)
    r = (d_star - root0, d_star + root0)
    ok = [cc.all(rad0 >= 0, rho_sq(x) >= b**2) for x in r]
    ta0 = cc.pair([(r, cc.all(*ok)), ((r[0], r[0]), ok[0]), ((r[1], r[1]), ok[1])], tb0)
    no_ta0 = sp.Not(cc.any(*ok))

    # vertical, a1 != 0: X constant, H^2 = (X - a1)^2 + Z^2 quadratic.
    u_v = rho_sq(d_star)
    X_v = sp.sqrt(sp.Max(0, u_v - b**2))
    Hv_sq = (X_v - a1) ** 2 + Z(d_star) ** 2
    root_v = sp.sqrt(sp.Max(0, C**2 - Hv_sq) / A_s)
    ok_v = cc.all(u_v >= b**2, X_v >= a1, Hv_sq <= C**2)
    ta_v = cc.pair([((d_star - root_v, d_star + root_v), ok_v)], star)

    # horizontal, a1 != 0: conditions on rho.
    Z_h = Z(d_rm)
    X_min = sp.sqrt(sp.Max(0, cross**2 - A_xy * b**2) / A_xy_s)
    half_tb = sp.Piecewise((gap(a1**2 + b**2), a1 > X_min), (gap(b**2), True))
    tb_h = (d_rm - half_tb, d_rm + half_tb)
    Hh_sq = (sp.Max(a1, X_min) - a1) ** 2 + Z_h**2
    X_o = a1 + sp.sqrt(sp.Max(0, C**2 - Z_h**2))
    ok_h = cc.all(Z_h**2 <= C**2, X_o >= X_min)
    half_ta = gap(X_o**2 + b**2)
    ta_h = cc.pair([((d_rm - half_ta, d_rm + half_ta), ok_h)], tb_h)

    closed = cc.any(a1_zero, vertical, horizontal)
    d_tb = cc.pair([(tb0, a1_zero), (star, vertical), (tb_h, horizontal)], star)
    d_ta = cc.pair([(ta0, a1_zero), (ta_v, vertical), (ta_h, horizontal)], star)
    H_min_sq = sp.Piecewise(
        (H0_sq, a1_zero), (Hv_sq, vertical), (Hh_sq, horizontal), (h_plus(s, d_star) ** 2, True)
    )
    not0, notv = sp.Not(a1_zero), sp.Not(vertical)
    no_ta = cc.any(
        cc.all(a1_zero, no_ta0),
        cc.all(not0, vertical, sp.Not(ok_v)),
        cc.all(not0, notv, horizontal, sp.Not(ok_h)),
    )
    xy_ok = A_xy >= eps * A_s
    root1 = sp.sqrt(sp.Max(0, disc1)) / A_xy_s
    d_t1 = tuple(sp.Piecewise((d_rm + sg * root1, xy_ok), (d_star, True)) for sg in (-1, 1))
    status = status_mask(
        SOLVE_STATUS_BITS,
        {
            "H_OUT_OF_REACH": no_ta,
            "RHO_OUT_OF_REACH": disc1 < 0,
            "AXIS_ALONG_Z": A_xy < eps * A_s,
            "AXIS_DEGENERATE": eps > A,
            "NO_CLOSED_FORM": sp.Not(closed),
        },
    )
    H_min = sp.sqrt(H_min_sq)
    cases = {
        "a1 = 0": a1_zero,
        "vertical": vertical,
        "horizontal": horizontal,
        "no_closed_form": sp.Not(closed),
    }
    return GuardedOPWTrack(
        d_tb, H_min, C**2 - H_min_sq, d_ta, disc1, d_t1, status, cases, tuple(cc.bindings)
    )


def cos_q5_staged(
    position: sp.Matrix, approach: sp.Matrix, values: dict[sp.Symbol, sp.Expr]
) -> tuple[tuple[tuple[sp.Symbol, sp.Expr], ...], dict[tuple[int, int], tuple[sp.Expr, sp.Expr]]]:
    """The OPW IK's own ``cos q5`` and ``H^2`` per ``(s1, s3)``, staged for a kernel.

    ``position`` and ``approach`` (3x1) stand for the flange origin and z axis in the arm
    base frame, ``values`` maps the IK's parameters (``a1..c4``, ``L3``) and ``eps_len``
    to kernel expressions; ``q1_free`` is 0 (on joint 1's axis). Returns the bindings
    (those :func:`.opw.opw_ik` needs for ``cos q5``, once per combination of the signs
    they depend on, in order) and ``{(s1, s3): (cos q5, H^2)}`` in the binding symbols.
    """
    osym, oik = opw.derived_opw_ik()
    signs = (osym.s1, osym.s3)
    by_name = {s.name: s for s, _ in oik.bindings}
    wanted = {by_name["ik_R36_22"], by_name["ik_Hsq"]}
    needed: set[sp.Symbol] = set()
    for sym, expr in reversed(oik.bindings):
        if sym in wanted or sym in needed:
            needed.add(sym)
            needed |= expr.free_symbols & set(by_name.values())
    deps: dict[sp.Symbol, set[sp.Symbol]] = {}
    for sym, expr in oik.bindings:
        d = set(expr.free_symbols & set(signs))
        for f in expr.free_symbols & deps.keys():
            d |= deps[f]
        deps[sym] = d
    on = {osym.T[i, 3]: position[i] for i in range(3)}
    on |= {osym.T[i, 2]: approach[i] for i in range(3)}
    on |= dict(values) | {osym.q1_free: 0}
    bindings: list[tuple[sp.Symbol, sp.Expr]] = []
    made: dict[str, sp.Symbol] = {}
    out: dict[tuple[int, int], tuple[sp.Expr, sp.Expr]] = {}
    for s1, s3 in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
        here = dict(zip(signs, (s1, s3), strict=True))
        mapping: dict[sp.Symbol, sp.Symbol] = {}
        for sym, expr in oik.bindings:
            if sym not in needed:
                continue
            tag = "".join("p" if here[g] > 0 else "m" for g in signs if g in deps[sym])
            name = "c5_" + sym.name.removeprefix("ik_") + (f"_{tag}" if tag else "")
            if name not in made:
                made[name] = sp.Symbol(name, real=True)
                bindings.append((made[name], expr.xreplace(mapping).xreplace(here).xreplace(on)))
            mapping[sym] = made[name]
        out[(s1, s3)] = (mapping[by_name["ik_R36_22"]], mapping[by_name["ik_Hsq"]])
    return tuple(bindings), out


@cache
def derived_guarded() -> tuple[OPWLineSymbols, GuardedOPWTrack]:
    """:func:`guarded_opw_track` on fresh symbols, once per process, with the symbols."""
    s = OPWLineSymbols.make()
    return s, guarded_opw_track(s)
